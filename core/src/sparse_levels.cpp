#include "sparse_levels.hpp"

#include <algorithm>

#include "hitask/core/resolver.hpp"

namespace hitask::detail {

void SparseLevels::setup(const std::vector<TaskLevel>& levels, const TaskStructureContext& context,
                         int dof, std::span<const int> level_capacity,
                         const Eigen::MatrixXd& torque, double rho) {
  n_ = dof;
  rho_ = rho;
  torque_ = torque;
  full_.clear();
  int total = 0;
  int widest = 0;
  for (const TaskLevel& level : levels) {
    for (const Task* task : level.tasks) {
      JacobianPattern full = JacobianPattern::Constant(task->full_dimension(), dof, true);
      task->jacobian_pattern(context, full);
      full_.push_back(std::move(full));
      total += task->rows();
      widest = std::max(widest, task->rows());
    }
  }
  task_rows_.assign(full_.size(), -1);  // the first refresh() derives every pattern
  revision_.assign(full_.size(), 0);
  offsets_.assign(levels.size(), -1);
  stacked_ = JacobianPattern::Constant(std::max(total, 1), dof, true);
  outside_ = Eigen::MatrixXd::Zero(std::max(total, 1), dof);
  rows_ = JacobianPattern::Constant(std::max(widest, 1), dof, true);
  row_start_.assign(static_cast<std::size_t>(total) + 1, 0);
  row_columns_.assign(static_cast<std::size_t>(total) * static_cast<std::size_t>(dof), 0);
  epoch_ = 0;

  const auto torque_entries = static_cast<int>((torque_.array() != 0.0).count());
  levels_.assign(levels.size(), LevelPattern{});
  int above = 0;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const int m = level_capacity[i];
    LevelPattern& L = levels_[i];
    L.capacity = SparseCapacity{dof + m, (m + above) * dof + torque_entries + m};
    const auto columns = static_cast<std::size_t>(dof + m) + 1;
    const auto hessian = static_cast<std::size_t>(L.capacity.hessian);
    const auto constraints = static_cast<std::size_t>(L.capacity.constraints);
    L.h_start.reserve(columns);
    L.h_rows.reserve(hessian);
    L.c_start.reserve(columns);
    L.c_rows.reserve(constraints);
    L.constant.reserve(constraints);
    L.gather_entry.reserve(constraints);
    L.gather_from.reserve(constraints);
    above += m;
  }
}

SparseCapacity SparseLevels::capacity(int level) const {
  return levels_[static_cast<std::size_t>(level)].capacity;
}

void SparseLevels::refresh(const std::vector<TaskLevel>& levels,
                           std::span<const int> offsets) noexcept {
  bool changed = !std::equal(offsets.begin(), offsets.end(), offsets_.begin(), offsets_.end());
  std::size_t t = 0;
  for (const TaskLevel& level : levels) {
    for (const Task* task : level.tasks) {
      changed =
          changed || task->rows() != task_rows_[t] || task->structure_revision() != revision_[t];
      ++t;
    }
  }
  if (!changed)
    return;
  ++epoch_;
  std::copy(offsets.begin(), offsets.end(), offsets_.begin());
  t = 0;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    int row = offsets[i];
    for (const Task* task : levels[i].tasks) {
      const int m = task->rows();
      auto rows = rows_.topRows(m);
      task->row_pattern(full_[t], rows);
      stacked_.middleRows(row, m) = rows;
      outside_.middleRows(row, m) = (1.0 - rows.cast<double>().array()).matrix();
      task_rows_[t] = m;
      revision_[t] = task->structure_revision();
      row += m;
      ++t;
    }
  }
  // Row by row over the column-major pattern: only when the structure changed.
  std::size_t entry = 0;
  const auto total = static_cast<int>(row_start_.size()) - 1;
  for (int r = 0; r < total; ++r) {
    row_start_[static_cast<std::size_t>(r)] = static_cast<int>(entry);
    for (int c = 0; c < n_; ++c) {
      if (stacked_(r, c))
        row_columns_[entry++] = c;
    }
  }
  row_start_[static_cast<std::size_t>(total)] = static_cast<int>(entry);
}

void SparseLevels::squared_norms(const Eigen::MatrixXd& A,
                                 Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  for (Eigen::Index r = 0; r < out.size(); ++r) {
    double sum = 0.0;
    for (int e = row_start_[static_cast<std::size_t>(r)];
         e < row_start_[static_cast<std::size_t>(r) + 1]; ++e) {
      const double a = A(r, row_columns_[static_cast<std::size_t>(e)]);
      sum += a * a;
    }
    out(r) = sum;
  }
}

void SparseLevels::row_products(const Eigen::MatrixXd& A, int first, const Eigen::VectorXd& x,
                                Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  for (Eigen::Index k = 0; k < out.size(); ++k) {
    const auto r = static_cast<std::size_t>(first + k);
    double sum = 0.0;
    for (int e = row_start_[r]; e < row_start_[r + 1]; ++e) {
      const int c = row_columns_[static_cast<std::size_t>(e)];
      sum += A(static_cast<Eigen::Index>(r), c) * x(c);
    }
    out(k) = sum;
  }
}

int SparseLevels::first_row_off_pattern(const Eigen::MatrixXd& A, int used) const noexcept {
  double off = 0.0;
  for (int c = 0; c < n_; ++c)
    off += A.col(c).head(used).cwiseAbs().cwiseProduct(outside_.col(c).head(used)).sum();
  if (off == 0.0)
    return -1;
  for (int r = 0; r < used; ++r) {
    for (int c = 0; c < n_; ++c) {
      if (outside_(r, c) != 0.0 && A(r, c) != 0.0)
        return r;
    }
  }
  return -1;  // only a NaN on the pattern made the sum non-zero: the QP's validation names it
}

void SparseLevels::build(int level, const LevelLayout& layout, const Eigen::MatrixXd& A) noexcept {
  LevelPattern& L = levels_[static_cast<std::size_t>(level)];
  const int m = layout.rows;
  const int hard = m + layout.frozen;  // the task rows, then the frozen rows
  const int torque_rows = layout.torque_rows;
  L.h_start.clear();
  L.h_rows.clear();
  for (int j = 0; j < n_ + m; ++j) {  // H = diag(rho I, I)
    L.h_start.push_back(j);
    L.h_rows.push_back(j);
  }
  L.h_start.push_back(n_ + m);

  L.c_start.clear();
  L.c_rows.clear();
  L.constant.clear();
  L.gather_entry.clear();
  L.gather_from.clear();
  const auto stride = static_cast<int>(A.rows());
  for (int j = 0; j < n_; ++j) {
    L.c_start.push_back(static_cast<int>(L.c_rows.size()));
    for (int r = 0; r < hard; ++r) {
      const int stacked = layout.offset + r;
      if (!stacked_(stacked, j))
        continue;
      L.gather_entry.push_back(static_cast<int>(L.c_rows.size()));
      L.gather_from.push_back(j * stride + stacked);
      L.c_rows.push_back(r);
      L.constant.push_back(0.0);
    }
    for (int k = 0; k < torque_rows; ++k) {
      if (torque_(k, j) != 0.0) {
        L.c_rows.push_back(hard + k);
        L.constant.push_back(torque_(k, j));
      }
    }
  }
  for (int r = 0; r < m; ++r) {  // the slacks' -I
    L.c_start.push_back(static_cast<int>(L.c_rows.size()));
    L.c_rows.push_back(r);
    L.constant.push_back(-1.0);
  }
  L.c_start.push_back(static_cast<int>(L.c_rows.size()));
  L.epoch = epoch_;
}

bool SparseLevels::write(int level, const LevelLayout& layout, const Eigen::MatrixXd& A,
                         QpProblem& problem) noexcept {
  LevelPattern& L = levels_[static_cast<std::size_t>(level)];
  const QpDims dims{n_ + layout.rows,
                    layout.rows + layout.frozen + static_cast<int>(torque_.rows())};
  if (L.epoch != epoch_ || problem.dims() != dims) {
    build(level, layout, A);
    if (!problem.set_pattern(dims, L.h_start, L.h_rows, L.c_start, L.c_rows))
      return false;
    auto h = problem.H_values();
    h.head(n_).setConstant(rho_);
    h.tail(layout.rows).setOnes();
    std::copy(L.constant.begin(), L.constant.end(), problem.C_values().data());
  }
  auto values = problem.C_values();
  const double* a = A.data();
  for (std::size_t e = 0; e < L.gather_entry.size(); ++e)
    values(L.gather_entry[e]) = a[L.gather_from[e]];
  return true;
}

}  // namespace hitask::detail
