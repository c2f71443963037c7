#include "hitask/core/block_splitting.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "block_splitting_kernels.hpp"
#include "hitask/core/qp_check.hpp"

namespace hitask {

using detail::any_nonzero;
using detail::kZeroRun;

namespace {

// Worse statuses win when the blocks' statuses are combined into the QP's.
int severity(QpStatus s) {
  switch (s) {
    case QpStatus::solved:
      return 0;
    case QpStatus::solved_inaccurate:
      return 1;
    case QpStatus::iteration_limit:
      return 2;
    case QpStatus::numerical_error:
      return 3;
    case QpStatus::infeasible:
      return 4;
    case QpStatus::invalid_problem:
      return 5;
    case QpStatus::not_run:
      return 6;
  }
  return 6;
}

// One block's QP, its solution, warm start and solver.
struct Block {
  std::unique_ptr<QpBackend> solver;
  QpDims capacity;
  QpProblem problem;
  QpSolution solution;
  ActiveSet warm;
};

}  // namespace

struct BlockSplittingBackend::Impl {
  QpBackend* whole = nullptr;
  QpOptions block_options;
  QpDims cap;
  int last_blocks = 0;

  // The blocks of the last solve: block_of_variable / block_of_row, and each block's variables
  // and rows in order (starts[b] .. starts[b + 1] into the concatenated lists).
  std::vector<int> parent;  // union-find over the variables
  std::vector<int> first_variable_of_row;
  std::vector<int> block_of_variable;
  std::vector<int> block_of_row;
  std::vector<int> variables;
  std::vector<int> variable_starts;
  std::vector<int> rows;
  std::vector<int> row_starts;
  std::vector<int> local_variable;  // each variable's and row's position in its block
  std::vector<int> local_row;
  std::vector<Block> blocks;

  int root(int j) {
    while (parent[static_cast<std::size_t>(j)] != j) {
      int& p = parent[static_cast<std::size_t>(j)];
      p = parent[static_cast<std::size_t>(p)];  // path halving
      j = p;
    }
    return j;
  }
  // The smaller index becomes the root, so that a block's root is its first variable.
  void join(int a, int b) {
    a = root(a);
    b = root(b);
    if (a != b)
      parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }

  // Row i of C has an entry in column j: joins j to the row's first variable.
  void join_row(int i, int j) {
    int& first = first_variable_of_row[static_cast<std::size_t>(i)];
    if (first < 0)
      first = j;
    else
      join(first, j);
  }

  // The sparse form's pattern links the variables: one pass over its entries.
  void join_sparse(const QpProblem& p) {
    const auto H = p.sparse_H();
    const auto C = p.sparse_C();
    for (int j = 0; j < p.variables(); ++j) {
      for (int k = H.outerIndexPtr()[j]; k < H.outerIndexPtr()[j + 1]; ++k) {
        if (H.innerIndexPtr()[k] != j)
          join(H.innerIndexPtr()[k], j);
      }
      for (int k = C.outerIndexPtr()[j]; k < C.outerIndexPtr()[j + 1]; ++k)
        join_row(C.innerIndexPtr()[k], j);
    }
  }

  // The dense form's nonzeros link the variables: a pass over all of H and C.
  void join_dense(const QpProblem& p) {
    const int n = p.variables();
    const int m = p.rows();
    const auto H = p.H();
    const auto C = p.C();
    for (int j = 0; j < n; ++j) {
      const double* h = H.col(j).data();
      // Mostly the diagonal alone: the column is skipped in runs of zeros.
      for (int k0 = 0; k0 < n; k0 += kZeroRun) {
        const int k1 = std::min(n, k0 + kZeroRun);
        if (!any_nonzero(h + k0, k1 - k0))
          continue;
        for (int k = k0; k < k1; ++k) {
          if (h[k] != 0.0 && k != j)
            join(k, j);
        }
      }
      const double* c = C.col(j).data();
      for (int i0 = 0; i0 < m; i0 += kZeroRun) {
        const int i1 = std::min(m, i0 + kZeroRun);
        if (!any_nonzero(c + i0, i1 - i0))
          continue;
        for (int i = i0; i < i1; ++i) {
          if (c[i] != 0.0)
            join_row(i, j);
        }
      }
    }
  }

  // Finds the blocks of p; returns their number.
  int find_blocks(const QpProblem& p) {
    const int n = p.variables();
    const int m = p.rows();
    for (int j = 0; j < n; ++j)
      parent[static_cast<std::size_t>(j)] = j;
    std::fill_n(first_variable_of_row.begin(), m, -1);
    if (p.is_sparse())
      join_sparse(p);
    else
      join_dense(p);
    int count = 0;
    for (int j = 0; j < n; ++j) {
      const int r = root(j);
      block_of_variable[static_cast<std::size_t>(j)] =
          r == j ? count++ : block_of_variable[static_cast<std::size_t>(r)];
    }
    // A row without entries constrains no variable; it goes with the first block.
    for (int i = 0; i < m; ++i) {
      const int first = first_variable_of_row[static_cast<std::size_t>(i)];
      block_of_row[static_cast<std::size_t>(i)] =
          first < 0 ? 0 : block_of_variable[static_cast<std::size_t>(first)];
    }
    list_members(block_of_variable, n, count, variable_starts, variables, local_variable);
    list_members(block_of_row, m, count, row_starts, rows, local_row);
    return count;
  }

  // A counting sort of the members by block, keeping their order; `local`: each member's
  // position in its block.
  static void list_members(const std::vector<int>& block_of, int size, int count,
                           std::vector<int>& starts, std::vector<int>& members,
                           std::vector<int>& local) {
    std::fill_n(starts.begin(), count + 1, 0);
    for (int k = 0; k < size; ++k)
      ++starts[static_cast<std::size_t>(block_of[static_cast<std::size_t>(k)]) + 1];
    for (int b = 0; b < count; ++b)
      starts[static_cast<std::size_t>(b) + 1] += starts[static_cast<std::size_t>(b)];
    // A running position per block, shifted back to the starts afterwards.
    for (int k = 0; k < size; ++k) {
      const auto b = static_cast<std::size_t>(block_of[static_cast<std::size_t>(k)]);
      const int at = starts[b]++;
      members[static_cast<std::size_t>(at)] = k;
    }
    for (int b = count; b > 0; --b)
      starts[static_cast<std::size_t>(b)] = starts[static_cast<std::size_t>(b) - 1];
    starts[0] = 0;
    for (int b = 0; b < count; ++b) {
      const auto i = static_cast<std::size_t>(b);
      for (int at = starts[i]; at < starts[i + 1]; ++at)
        local[static_cast<std::size_t>(members[static_cast<std::size_t>(at)])] = at - starts[i];
    }
  }

  QpDims block_dims(int b) const {
    const auto i = static_cast<std::size_t>(b);
    return {variable_starts[i + 1] - variable_starts[i], row_starts[i + 1] - row_starts[i]};
  }

  // Makes sure block b has a solver and storage for its size; false if that failed (the QP is
  // then solved whole). Allocates only for a block larger than any seen at position b.
  bool ready(int b) noexcept {
    const QpDims dims = block_dims(b);
    try {
      if (blocks.size() <= static_cast<std::size_t>(b))
        blocks.resize(static_cast<std::size_t>(b) + 1);
      Block& block = blocks[static_cast<std::size_t>(b)];
      if (block.solver != nullptr && block.capacity.holds(dims))
        return true;
      if (block.solver == nullptr)
        block.solver = whole->fresh_instance();
      if (block.solver == nullptr)
        return false;
      const QpDims grown{std::max(dims.variables, block.capacity.variables),
                         std::max(dims.rows, block.capacity.rows)};
      block.solver->setup(grown, block_options);
      block.problem.reserve(grown);
      block.solution.reserve(grown);
      block.warm.reserve(grown);
      block.capacity = grown;
      return true;
    } catch (...) {
      return false;
    }
  }

  static void gather_dense_matrices(const QpProblem& p, const int* vars, const int* rws,
                                    QpProblem& q) {
    auto H = q.H();
    auto C = q.C();
    const auto pH = p.H();
    const auto pC = p.C();
    for (int c = 0; c < q.variables(); ++c) {
      const int j = vars[c];
      for (int r = 0; r < q.variables(); ++r)
        H(r, c) = pH(vars[r], j);
      for (int r = 0; r < q.rows(); ++r)
        C(r, c) = pC(rws[r], j);
    }
  }

  // Every entry of a block's columns lies in the block: each is placed at its local position.
  void gather_sparse_matrices(const QpProblem& p, const int* vars, QpProblem& q) const {
    auto H = q.H();
    auto C = q.C();
    H.setZero();
    C.setZero();
    const auto pH = p.sparse_H();
    const auto pC = p.sparse_C();
    for (int c = 0; c < q.variables(); ++c) {
      const int j = vars[c];
      for (int k = pH.outerIndexPtr()[j]; k < pH.outerIndexPtr()[j + 1]; ++k) {
        const int r = local_variable[static_cast<std::size_t>(pH.innerIndexPtr()[k])];
        H(r, c) = pH.valuePtr()[k];
        H(c, r) = pH.valuePtr()[k];
      }
      for (int k = pC.outerIndexPtr()[j]; k < pC.outerIndexPtr()[j + 1]; ++k)
        C(local_row[static_cast<std::size_t>(pC.innerIndexPtr()[k])], c) = pC.valuePtr()[k];
    }
  }

  void gather(const QpProblem& p, const ActiveSet* warm, int b) {
    Block& block = blocks[static_cast<std::size_t>(b)];
    const QpDims dims = block_dims(b);
    const int* vars = variables.data() + variable_starts[static_cast<std::size_t>(b)];
    const int* rws = rows.data() + row_starts[static_cast<std::size_t>(b)];
    QpProblem& q = block.problem;
    q.resize(dims);
    if (p.is_sparse())
      gather_sparse_matrices(p, vars, q);
    else
      gather_dense_matrices(p, vars, rws, q);
    for (int c = 0; c < dims.variables; ++c) {
      const int j = vars[c];
      q.g()(c) = p.g()(j);
      q.lb()(c) = p.lb()(j);
      q.ub()(c) = p.ub()(j);
    }
    for (int r = 0; r < dims.rows; ++r) {
      q.lbC()(r) = p.lbC()(rws[r]);
      q.ubC()(r) = p.ubC()(rws[r]);
    }
    if (warm != nullptr) {
      block.warm.resize(dims);
      for (int c = 0; c < dims.variables; ++c)
        block.warm.set_bound(c, warm->bound(vars[c]));
      for (int r = 0; r < dims.rows; ++r)
        block.warm.set_row(r, warm->row(rws[r]));
    }
  }

  void scatter(int b, QpSolution& s) const {
    const Block& block = blocks[static_cast<std::size_t>(b)];
    const QpDims dims = block_dims(b);
    const int* vars = variables.data() + variable_starts[static_cast<std::size_t>(b)];
    const int* rws = rows.data() + row_starts[static_cast<std::size_t>(b)];
    const QpSolution& t = block.solution;
    for (int c = 0; c < dims.variables; ++c) {
      s.x()(vars[c]) = t.x()(c);
      s.bound_multipliers()(vars[c]) = t.bound_multipliers()(c);
      s.active.set_bound(vars[c], t.active.bound(c));
    }
    for (int r = 0; r < dims.rows; ++r) {
      s.row_multipliers()(rws[r]) = t.row_multipliers()(r);
      s.active.set_row(rws[r], t.active.row(r));
    }
  }

  QpStatus solve(const QpProblem& p, QpSolution& s, const ActiveSet* warm) noexcept {
    last_blocks = 1;
    if (p.variables() == 0 || !cap.holds(p.dims()) || !s.capacity().holds(p.dims()))
      return whole->solve(p, s, warm);
    const int count = find_blocks(p);
    // A sparse QP of one block still goes through a block's dense copy when `whole` takes only
    // the dense form.
    if (count <= 1 && (!p.is_sparse() || whole->takes_sparse()))
      return whole->solve(p, s, warm);
    for (int b = 0; b < count; ++b) {
      if (!ready(b))
        return whole->solve(p, s, warm);
    }
    const ActiveSet* guess = warm != nullptr && warm->dims() == p.dims() ? warm : nullptr;
    // Every block's warm start is read before s (whose active set may be the warm start) is
    // written.
    for (int b = 0; b < count; ++b)
      gather(p, guess, b);
    last_blocks = count;
    s.resize(p.dims());
    s.defect = ProblemDefect{};
    QpStatus status = QpStatus::solved;
    s.iterations = 0;
    s.objective = 0.0;
    s.primal_residual = 0.0;
    s.dual_residual = 0.0;
    for (int b = 0; b < count; ++b) {
      Block& block = blocks[static_cast<std::size_t>(b)];
      block.solution.resize(block.problem.dims());
      const QpStatus st = block.solver->solve(block.problem, block.solution,
                                              guess != nullptr ? &block.warm : nullptr);
      if (severity(st) > severity(status))
        status = st;
      scatter(b, s);
      s.iterations += block.solution.iterations;
      s.objective += block.solution.objective;
      s.primal_residual = std::max(s.primal_residual, block.solution.primal_residual);
      s.dual_residual = std::max(s.dual_residual, block.solution.dual_residual);
    }
    s.status = status;
    if (status == QpStatus::invalid_problem) {
      // A block's defect is named in its own indices; the whole QP's first one is named here,
      // as a whole solve would name it (an entry outside the supported range if that was it).
      ProblemDefect defect = find_defect(p, cap);
      if (!defect)
        defect = find_range_defect(p);
      if (defect)
        s.reject(defect);
      else
        s.status = QpStatus::numerical_error;  // not expected: every entry is in some block
    }
    return s.status;
  }
};

BlockSplittingBackend::BlockSplittingBackend(QpBackend& whole) : impl_(std::make_unique<Impl>()) {
  impl_->whole = &whole;
}

BlockSplittingBackend::~BlockSplittingBackend() = default;

std::string_view BlockSplittingBackend::name() const noexcept {
  return impl_->whole->name();
}

void BlockSplittingBackend::setup(QpDims capacity, const QpOptions& options) {
  Impl& d = *impl_;
  d.whole->setup(capacity, options);
  d.block_options = options;
  d.cap = capacity;
  const auto n = static_cast<std::size_t>(std::max(capacity.variables, 0));
  const auto m = static_cast<std::size_t>(std::max(capacity.rows, 0));
  d.parent.assign(n, 0);
  d.first_variable_of_row.assign(m, -1);
  d.block_of_variable.assign(n, 0);
  d.block_of_row.assign(m, 0);
  d.variables.assign(n, 0);
  d.variable_starts.assign(n + 1, 0);
  d.rows.assign(m, 0);
  d.row_starts.assign(n + 1, 0);
  d.local_variable.assign(n, 0);
  d.local_row.assign(m, 0);
  d.blocks.clear();
  // Positions for as many blocks as there can be, so that solve() never grows the vector.
  d.blocks.reserve(n);
  d.last_blocks = 0;
}

QpStatus BlockSplittingBackend::solve(const QpProblem& problem, QpSolution& solution,
                                      const ActiveSet* warm_start) noexcept {
  return impl_->solve(problem, solution, warm_start);
}

bool BlockSplittingBackend::takes_sparse() const noexcept {
  return true;
}

QpDims BlockSplittingBackend::capacity() const noexcept {
  return impl_->cap;
}

int BlockSplittingBackend::last_block_count() const noexcept {
  return impl_->last_blocks;
}

}  // namespace hitask
