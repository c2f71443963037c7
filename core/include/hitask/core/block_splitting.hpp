// A QP whose variables fall into independent blocks, solved one block at a time.
//
// Two variables are coupled if an entry of H links them or a row of C has both. The connected
// components of that relation are the blocks: each holds its variables, the rows on them and
// their bounds, and no entry of H or C links two blocks. The QP is then the sum of one QP per
// block, and its solution is theirs side by side. A workcell of arms that share no task is such
// a QP at every level (docs/resolver.md, "Independent blocks"): solved by blocks its cost grows
// with the number of arms, solved whole with the cube of the level's size.
#pragma once

#include <memory>
#include <string_view>

#include "hitask/core/active_set.hpp"
#include "hitask/core/qp_backend.hpp"
#include "hitask/core/qp_problem.hpp"
#include "hitask/core/qp_solution.hpp"

namespace hitask {

/// A backend that finds a QP's blocks every solve and solves each with its own fresh instance
/// of `whole` (QpBackend::fresh_instance); a QP of one block, or any QP if `whole` has no fresh
/// instances, is solved by `whole` itself. Its status is the worst of the blocks' (a block that
/// fails does not change the others' answers). Validation is of the whole QP, as `whole` would
/// do it, so a defect names the entry in the whole QP.
///
/// Allocation: the first solve of a block larger than any seen at that position sets up its
/// instance (it allocates, like setup()); solves whose blocks fit the instances already set up
/// do not allocate. A control loop whose levels keep their row counts allocates in its first
/// cycle only. Not thread-safe.
class BlockSplittingBackend final : public QpBackend {
 public:
  /// `whole` is not owned and must outlive this object.
  explicit BlockSplittingBackend(QpBackend& whole);
  ~BlockSplittingBackend() override;
  BlockSplittingBackend(const BlockSplittingBackend&) = delete;
  BlockSplittingBackend& operator=(const BlockSplittingBackend&) = delete;

  /// The name of `whole`: the blocks are solved by its kind.
  std::string_view name() const noexcept override;
  /// Sets up `whole` and the block finder for `capacity`.
  void setup(QpDims capacity, const QpOptions& options) override;
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start = nullptr) noexcept override;
  QpDims capacity() const noexcept override;
  /// True: a sparse QP's blocks come from its pattern in one pass over its entries, and each
  /// block is handed to its solver as a dense copy (or whole, in the sparse form, if `whole`
  /// takes it and there is one block). A QP of one block whose `whole` has no fresh instances
  /// is solved by `whole` as it is, so in the sparse form only if `whole` takes it.
  bool takes_sparse() const noexcept override;

  /// The number of blocks of the last solve (1 when it was solved whole, 0 before any).
  int last_block_count() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hitask
