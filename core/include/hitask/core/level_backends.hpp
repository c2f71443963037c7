// One QP backend per priority level: shared by the resolver and by the replay of its recordings,
// so that both give the levels their backends the same way.
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "hitask/core/qp_backend.hpp"
#include "hitask/core/qp_options.hpp"
#include "hitask/core/qp_problem.hpp"

namespace hitask {

/// The backends that solve the levels of a stack. `first` solves level 1 and each further level
/// gets a fresh instance of it (QpBackend::fresh_instance), so that what a backend caches between
/// solves belongs to one level. If any instance cannot be made, `first` solves every level.
/// Construction and setup allocate; backend() does not.
class LevelBackends {
 public:
  LevelBackends() = default;
  /// `first` is not owned and must outlive this object.
  LevelBackends(QpBackend& first, std::size_t level_count, bool split_blocks = false);

  /// True if every level has its own backend (always for a single level), false if the levels
  /// share `first` (also for no level at all).
  bool per_level() const noexcept { return per_level_; }
  /// The number of distinct backends: one per level, or 1 when they share `first`.
  std::size_t distinct() const noexcept { return per_level_ ? by_level_.size() : 1; }
  /// Which of the distinct backends solves `level`: the level's own, or 0 when shared.
  std::size_t slot(std::size_t level) const noexcept { return per_level_ ? level : 0; }
  /// The backend that solves `level` (< level_count).
  QpBackend& backend(std::size_t level) const noexcept { return *by_level_[level]; }

  /// Sets up each level's own backend for that level's dims (level_dims: one per level), or the
  /// shared `first` once for `shared_capacity`.
  void setup(std::span<const QpDims> level_dims, QpDims shared_capacity, const QpOptions& options);
  /// Sets up every distinct backend for the same capacity.
  void setup(QpDims capacity, const QpOptions& options);

 private:
  /// The backend of every level when they share one (before construction: `first`).
  QpBackend& shared() const { return by_level_.empty() ? *first_ : *by_level_[0]; }

  QpBackend* first_ = nullptr;
  std::vector<std::unique_ptr<QpBackend>> fresh_;  // levels 2.. when per_level_
  std::vector<std::unique_ptr<QpBackend>> split_;  // the block splitters, with split_blocks
  std::vector<QpBackend*> by_level_;               // the backend of each level
  bool per_level_ = false;
};

}  // namespace hitask
