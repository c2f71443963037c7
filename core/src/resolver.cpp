#include "hitask/core/resolver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "hitask/core/error.hpp"

namespace hitask {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using Clock = std::chrono::steady_clock;

// The clock is read only when the options ask for times (ResolverOptions::measure_time).
Clock::time_point now_if(bool timed) {
  return timed ? Clock::now() : Clock::time_point{};
}

std::int64_t elapsed_ns_if(bool timed, Clock::time_point since) {
  if (!timed)
    return 0;
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - since).count();
}

std::vector<TaskLevel> one_task_per_level(std::span<Task* const> stack) {
  std::vector<TaskLevel> levels;
  levels.reserve(stack.size());
  for (std::size_t i = 0; i < stack.size(); ++i) {
    if (stack[i] == nullptr) {
      throw InvalidArgument("resolver: task " + std::to_string(i + 1) + " of the stack is null");
    }
    levels.push_back(TaskLevel{stack[i]->name(), {stack[i]}});
  }
  return levels;
}

QpBackend& checked(const std::unique_ptr<QpBackend>& backend) {
  if (!backend)
    throw InvalidArgument("resolver: the QP backend is null");
  return *backend;
}

}  // namespace

std::string_view to_string(ResolveOutcome outcome) {
  switch (outcome) {
    case ResolveOutcome::ok:
      return "ok";
    case ResolveOutcome::level_failed:
      return "level_failed";
    case ResolveOutcome::top_level_failed:
      return "top_level_failed";
    case ResolveOutcome::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

std::string ResolverReport::summary() const {
  std::string out = "outcome " + std::string(to_string(outcome));
  if (failed_level >= 0)
    out += ", failed level " + std::to_string(failed_level + 1);
  out += ", command from " + (command_level >= 0 ? "level " + std::to_string(command_level + 1)
                                                 : std::string("the safe fallback"));
  out += ", cycle " + std::to_string(total_time_ns) + " ns (QP " + std::to_string(qp_time_ns) +
         " ns)\n";
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const LevelReport& level = levels[i];
    out += "  level " + std::to_string(i + 1) + ": " + std::string(to_string(level.status)) + ", " +
           std::to_string(level.rows) + " rows (QP " + std::to_string(level.qp_rows) +
           "), |s| = " + std::to_string(level.slack_norm) + ", " +
           std::to_string(level.active_constraints) + " active, " +
           std::to_string(level.iterations) + " iterations, " +
           std::to_string(level.solve_time_ns) + " ns\n";
  }
  return out;
}

void ResolverOptions::validate() const {
  const auto fail = [](const std::string& field, const std::string& expected, double value) {
    throw InvalidArgument("resolver options: " + field + " must be " + expected + ", got " +
                          std::to_string(value));
  };
  if (!(period > 0.0) || !std::isfinite(period))
    fail("period", "finite and > 0 s", period);
  if (!(rho >= 0.0) || !std::isfinite(rho))
    fail("rho", "finite and >= 0", rho);
  try {
    conflict.validate();
  } catch (const InvalidArgument& error) {
    throw InvalidArgument(std::string("resolver options: conflict: ") + error.what());
  }
  if (!(wrench_damping >= 0.0) || !std::isfinite(wrench_damping)) {
    fail("wrench_damping", "finite and >= 0", wrench_damping);
  }
  switch (freeze_mode) {
    case FreezeMode::shifted_band:
    case FreezeMode::relax_violated_side:
      break;
    default:
      fail("freeze_mode", "shifted_band or relax_violated_side", static_cast<int>(freeze_mode));
  }
  switch (equality_slacks) {
    case EqualitySlacks::keep:
    case EqualitySlacks::single_joint:
    case EqualitySlacks::all:
      break;
    default:
      fail("equality_slacks", "keep, single_joint or all", static_cast<int>(equality_slacks));
  }
  switch (warm_start) {
    case WarmStartMode::none:
    case WarmStartMode::previous_cycle:
    case WarmStartMode::previous_cycle_or_level_above:
    case WarmStartMode::level_above:
      break;
    default:
      fail("warm_start", "a WarmStartMode value", static_cast<int>(warm_start));
  }
  if (backend.empty())
    throw InvalidArgument("resolver options: backend name is empty");
  try {
    qp.validate();
  } catch (const InvalidArgument& error) {
    throw InvalidArgument(std::string("resolver options: qp: ") + error.what());
  }
}

JointLimitShapingOptions ResolverOptions::shaping() const {
  JointLimitShapingOptions shaping;
  shaping.period = period;
  shaping.acceleration_step_bound = acceleration_step_bound;
  return shaping;
}

Resolver::Resolver(const RobotModel& model, const Eigen::MatrixXd& stiffness,
                   std::vector<TaskLevel> levels, QpBackend& backend,
                   const ResolverOptions& options)
    : model_(model),
      backend_(&backend),
      options_(options),
      levels_(std::move(levels)),
      n_(model.dof()),
      wrench_(std::max(model.dof(), 1), options.wrench_damping) {
  setup(stiffness);
}

Resolver::Resolver(const RobotModel& model, const Eigen::MatrixXd& stiffness,
                   std::span<Task* const> stack, QpBackend& backend, const ResolverOptions& options)
    : Resolver(model, stiffness, one_task_per_level(stack), backend, options) {}

Resolver::Resolver(const RobotModel& model, const Eigen::MatrixXd& stiffness,
                   std::vector<TaskLevel> levels, std::unique_ptr<QpBackend> backend,
                   const ResolverOptions& options)
    : Resolver(model, stiffness, std::move(levels), checked(backend), options) {
  owned_backend_ = std::move(backend);
}

Resolver::Resolver(const RobotModel& model, const Eigen::MatrixXd& stiffness,
                   std::span<Task* const> stack, std::unique_ptr<QpBackend> backend,
                   const ResolverOptions& options)
    : Resolver(model, stiffness, one_task_per_level(stack), std::move(backend), options) {}

void Resolver::setup(const Eigen::MatrixXd& stiffness) {
  options_.validate();
  if (n_ < 1)
    throw InvalidArgument("resolver: the robot model has no joints");
  model_.limits().validate(n_, "resolver: robot model limits");
  validate_stiffness(stiffness, n_, "resolver: stiffness K");
  stiffness_ = stiffness;

  const std::size_t level_count = levels_.size();
  level_capacity_.assign(level_count, 0);
  task_capacity_.clear();
  int max_level_rows = 0;
  total_rows_ = 0;
  for (std::size_t i = 0; i < level_count; ++i) {
    TaskLevel& level = levels_[i];
    if (level.tasks.empty()) {
      throw InvalidArgument("resolver: level " + std::to_string(i + 1) + " ('" + level.name +
                            "') has no tasks");
    }
    for (Task* task : level.tasks) {
      if (task == nullptr) {
        throw InvalidArgument("resolver: level " + std::to_string(i + 1) + " ('" + level.name +
                              "') holds a null task");
      }
      task->prepare(n_);
      task_capacity_.push_back(task->rows());
      level_capacity_[i] += task->rows();
    }
    max_level_rows = std::max(max_level_rows, level_capacity_[i]);
    total_rows_ += level_capacity_[i];
  }

  shaper_.setup(model_.limits(), stiffness_, options_.shaping());
  const int torque_rows = shaper_.torque_row_count();
  const QpDims capacity{n_ + max_level_rows, total_rows_ + torque_rows};
  warm_.reserve(capacity);

  std::vector<QpDims> level_dims(level_count);
  int above_rows = 0;
  for (std::size_t i = 0; i < level_count; ++i) {
    level_dims[i] = QpDims{n_ + level_capacity_[i], level_capacity_[i] + above_rows + torque_rows};
    above_rows += level_capacity_[i];
  }

  // One backend per level if the given one can be duplicated, else it solves every level.
  owned_level_backends_.clear();
  for (std::size_t i = 1; i < level_count; ++i) {
    std::unique_ptr<QpBackend> fresh = backend_->fresh_instance();
    if (!fresh) {
      owned_level_backends_.clear();
      break;
    }
    owned_level_backends_.push_back(std::move(fresh));
  }
  const bool per_level = owned_level_backends_.size() + 1 == level_count;
  level_backend_.assign(level_count, backend_);
  // Folded levels leave the solver's slack search nothing to find (a row with a slack and at
  // most one joint is exactly a row single_joint folds); it would cost each solve a scan.
  QpOptions backend_options = options_.qp;
  if (options_.equality_slacks != EqualitySlacks::keep)
    backend_options.eliminate_equality_slacks = false;
  if (per_level) {
    for (std::size_t i = 0; i < level_count; ++i) {
      if (i > 0)
        level_backend_[i] = owned_level_backends_[i - 1].get();
      level_backend_[i]->setup(level_dims[i], backend_options);
    }
  } else {
    backend_->setup(capacity, backend_options);
  }

  problems_.clear();
  problems_.resize(level_count);
  structure_rows_.assign(level_count, -1);
  keeps_slack_.assign(level_count, {});
  slack_count_.assign(level_count, 0);
  eliminated_joint_.assign(level_count, {});
  condensed_.assign(level_count, kPaperForm);
  for (std::size_t i = 0; i < level_count; ++i) {
    keeps_slack_[i].assign(static_cast<std::size_t>(level_capacity_[i]), 1);
    eliminated_joint_[i].assign(static_cast<std::size_t>(level_capacity_[i]), -1);
  }
  solutions_.clear();
  solutions_.resize(level_count);
  for (std::size_t i = 0; i < level_count; ++i) {
    problems_[i].reserve(level_dims[i]);
    solutions_[i].reserve(level_dims[i]);
  }
  has_previous_.assign(level_count, 0);
  level_rows_.assign(level_count, 0);
  level_offset_.assign(level_count, 0);

  q_.setZero(n_);
  q_v_.setZero(n_);
  jacobian_v_.setZero(6, n_);
  jacobian_.setZero(6, n_);
  A_.setZero(std::max(total_rows_, 1), n_);
  const int stacked = std::max(total_rows_, 1);
  sd_min_.setZero(stacked);
  sd_max_.setZero(stacked);
  sigma_.setZero(stacked);
  frozen_min_.setZero(stacked);
  frozen_max_.setZero(stacked);
  achieved_.setZero(stacked);
  frozen_margin_.setZero(stacked);
  torque_margin_.setZero(n_);
  if (shaper_.has_torque_rows()) {
    for (int r = 0; r < n_; ++r)
      torque_margin_(r) = scaled_margin(shaper_.torque_matrix().row(r).squaredNorm());
  }
  torque_min_.setZero(n_);
  torque_max_.setZero(n_);
  torque_product_.setZero(n_);
  command_.setZero(n_);
  condensed_row_.setZero(n_);

  report_ = ResolverReport{};
  report_.levels.resize(level_count);
  for (std::size_t i = 0; i < level_count; ++i) {
    report_.levels[i].slack_storage.setZero(std::max(level_capacity_[i], 1));
    report_.levels[i].rows = level_capacity_[i];
  }
  setup_diagnosis();
}

void Resolver::reset_warm_start() noexcept {
  std::fill(has_previous_.begin(), has_previous_.end(), std::uint8_t{0});
}

bool Resolver::fill_tasks() noexcept {
  // Row counts of this cycle, then offsets: lowest priority first in the stacked storage.
  std::size_t flat = 0;
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    int rows = 0;
    for (const Task* task : levels_[i].tasks) {
      if (task->rows() > task_capacity_[flat])
        return false;
      rows += task->rows();
      ++flat;
    }
    level_rows_[i] = rows;
  }
  int offset = 0;
  for (std::size_t k = levels_.size(); k-- > 0;) {
    level_offset_[k] = offset;
    offset += level_rows_[k];
  }

  const TaskContext context{q_,        q_v_,       tool_v_, jacobian_v_,    tool_,
                            jacobian_, stiffness_, wrench_, options_.period};
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    int row = level_offset_[i];
    for (Task* task : levels_[i].tasks) {
      const int m = task->rows();
      task->fill_rows(context, A_.middleRows(row, m), sd_min_.segment(row, m),
                      sd_max_.segment(row, m), sigma_.segment(row, m));
      row += m;
    }
  }
  // The rows' norms by A's contiguous columns (a row of the column-major A is strided).
  auto squares = frozen_margin_.head(offset);
  squares.setZero();
  for (int c = 0; c < n_; ++c)
    squares += A_.col(c).head(offset).cwiseAbs2();
  for (int r = 0; r < offset; ++r)
    frozen_margin_(r) = scaled_margin(frozen_margin_(r));
  return true;
}

double Resolver::scaled_margin(double squared_norm) const noexcept {
  const double tolerance = options_.qp.primal_tolerance;
  return squared_norm > 1.0 ? tolerance * std::sqrt(squared_norm) : tolerance;
}

void Resolver::select_slack_rows(int level) noexcept {
  const auto i = static_cast<std::size_t>(level);
  const int m = level_rows_[i];
  if (options_.equality_slacks == EqualitySlacks::keep) {
    slack_count_[i] = m;  // every row keeps its slack (the flags stay set from setup)
    return;
  }
  const int offset = level_offset_[i];
  int count = 0;
  for (int r = 0; r < m; ++r) {
    const double lo = sd_min_(offset + r);
    bool keeps = !(lo == sd_max_(offset + r) && std::isfinite(lo));
    // The row's joint: its only nonzero entry (-1: none, -2: more than one).
    int joint = -1;
    for (int c = 0; c < n_ && !keeps && joint != -2; ++c) {
      if (A_(offset + r, c) != 0.0)
        joint = joint == -1 ? c : -2;
    }
    if (options_.equality_slacks == EqualitySlacks::single_joint && joint == -2)
      keeps = true;
    keeps_slack_[i][static_cast<std::size_t>(r)] = keeps ? 1 : 0;
    eliminated_joint_[i][static_cast<std::size_t>(r)] = joint;
    count += keeps ? 1 : 0;
  }
  slack_count_[i] = count;
}

namespace {
// H += a a', g -= target a for column-major H (n x n, leading dimension ld). The columns of H
// and a never overlap; saying so lets the compiler vectorize the column updates.
void add_outer_product(const double* __restrict a, double target, int n, double* __restrict h,
                       Eigen::Index ld, double* __restrict g) {
  for (int c = 0; c < n; ++c) {
    double* __restrict column = h + c * ld;
    const double ac = a[c];
    for (int k = 0; k < n; ++k)
      column[k] += ac * a[k];
    g[c] -= target * ac;
  }
}
}  // namespace

namespace {
// rows [first, first + count) of A into rows [to, to + count) of C, column by column: both are
// column-major, so each column is one contiguous copy (Eigen's block assignment of these few
// short columns costs several times more).
void copy_rows(const Eigen::MatrixXd& A, int first, int count, QpProblem::MatrixView& C, int to) {
  for (Eigen::Index c = 0; c < A.cols(); ++c)
    std::copy_n(A.col(c).data() + first, count, C.col(c).data() + to);
}
}  // namespace

void Resolver::write_condensed_objective(int level) noexcept {
  // H_qq = rho I + sum_E a_r' a_r and g_q = -sum_E sd_r a_r' over the rows E that gave up their
  // slack: the expansion of 1/2 |a_r qd_v - sd_r|^2 without its constant.
  const auto i = static_cast<std::size_t>(level);
  const int m = level_rows_[i];
  const int offset = level_offset_[i];
  QpProblem& problem = problems_[i];
  auto H = problem.H();
  auto g = problem.g();
  bool single_joints = true;
  bool folded = false;
  for (int r = 0; r < m; ++r) {
    if (keeps_slack_[i][static_cast<std::size_t>(r)] != 0)
      continue;
    folded = true;
    single_joints = single_joints && eliminated_joint_[i][static_cast<std::size_t>(r)] != -2;
  }
  if (condensed_[i] == kFoldedDense || !single_joints)
    H.topLeftCorner(n_, n_).setZero();
  H.diagonal().head(n_).setConstant(options_.rho);
  g.head(n_).setZero();
  condensed_[i] = !folded ? kPaperForm : single_joints ? kFoldedDiagonal : kFoldedDense;
  for (int r = 0; r < m; ++r) {
    if (keeps_slack_[i][static_cast<std::size_t>(r)] != 0)
      continue;
    const double target = sd_min_(offset + r);
    if (single_joints) {  // one entry a on joint j: H_jj += a^2, g_j -= sd a
      const int j = eliminated_joint_[i][static_cast<std::size_t>(r)];
      if (j >= 0) {
        const double a = A_(offset + r, j);
        H(j, j) += a * a;
        g(j) -= target * a;
      }
      continue;
    }
    // Rank-one updates of H's contiguous columns; H(i, c) and H(c, i) sum the same products in
    // the same order, so H is exactly symmetric.
    double* a = condensed_row_.data();
    for (int c = 0; c < n_; ++c)
      a[c] = A_(offset + r, c);
    add_outer_product(a, target, n_, &H.coeffRef(0, 0), H.outerStride(), g.data());
  }
}

void Resolver::build_level(int level) noexcept {
  const auto i = static_cast<std::size_t>(level);
  select_slack_rows(level);
  const int m = level_rows_[i];
  const int k = slack_count_[i];  // soft rows that keep their slack (all m unless eliminated)
  const int offset = level_offset_[i];
  const int used = levels_.empty() ? 0 : level_offset_[0] + level_rows_[0];
  const int frozen = used - offset - m;
  const int torque_rows = shaper_.torque_row_count();
  const int variables = n_ + k;
  QpProblem& problem = problems_[i];
  const QpDims dims{variables, k + frozen + torque_rows};

  if (structure_rows_[i] != k || problem.dims() != dims) {
    // The parts that depend only on the row counts: H = diag(rho I, I), g = 0, the slacks'
    // -I, the zero slack columns of the frozen and torque rows, the torque matrix, unbounded
    // slacks. Written once, kept while the level's row counts stay the same.
    problem.resize(dims);
    auto H = problem.H();
    H.setZero();
    H.diagonal().head(n_).setConstant(options_.rho);
    H.diagonal().tail(k).setOnes();
    problem.g().setZero();
    auto C = problem.C();
    C.setZero();
    C.block(0, n_, k, k).diagonal().setConstant(-1.0);
    if (torque_rows > 0)
      C.block(k + frozen, 0, torque_rows, n_) = shaper_.torque_matrix();
    problem.lb().tail(k).setConstant(-kInf);
    problem.ub().tail(k).setConstant(kInf);
    structure_rows_[i] = k;
    condensed_[i] = kPaperForm;
  }

  // Views taken after any resize (an Eigen block cannot be re-pointed by assignment).
  auto C = problem.C();
  auto lb = problem.lb();
  auto ub = problem.ub();
  auto lbC = problem.lbC();
  auto ubC = problem.ubC();
  if (k == m) {
    copy_rows(A_, offset, m, C, 0);
    lbC.head(m) = sd_min_.segment(offset, m);
    ubC.head(m) = sd_max_.segment(offset, m);
  } else {
    int p = 0;
    for (int r = 0; r < m; ++r) {
      if (keeps_slack_[i][static_cast<std::size_t>(r)] == 0)
        continue;
      C.row(p).head(n_) = A_.row(offset + r);
      lbC(p) = sd_min_(offset + r);
      ubC(p) = sd_max_(offset + r);
      ++p;
    }
  }
  // Also when no row gave up its slack this cycle but H still holds an earlier cycle's fold (a
  // level whose row count changed can keep its dims): the loop then writes rho I back.
  if (k < m || condensed_[i] != kPaperForm)
    write_condensed_objective(level);
  if (frozen > 0) {
    copy_rows(A_, offset + m, frozen, C, k);
    lbC.segment(k, frozen) = frozen_min_.segment(offset + m, frozen);
    ubC.segment(k, frozen) = frozen_max_.segment(offset + m, frozen);
  }
  if (torque_rows > 0) {
    lbC.tail(torque_rows) = torque_min_;
    ubC.tail(torque_rows) = torque_max_;
  }
  lb.head(n_) = shaper_.lower();
  ub.head(n_) = shaper_.upper();
}

void Resolver::prepare_warm_start(int level) noexcept {
  const auto i = static_cast<std::size_t>(level);
  LevelReport& report = report_.levels[i];
  report.warm_start_source = 0;
  if (options_.warm_start == WarmStartMode::none)
    return;

  const QpDims dims = problems_[i].dims();
  const bool previous = has_previous_[i] != 0 && solutions_[i].active.dims() == dims;
  const bool above = level > 0;
  const bool use_above =
      above && (options_.warm_start == WarmStartMode::level_above ||
                (options_.warm_start == WarmStartMode::previous_cycle_or_level_above && !previous));
  if (!use_above) {
    if (previous) {
      warm_.assign(solutions_[i].active);
      report.warm_start_source = 1;
    }
    return;
  }

  // The level above's soft rows are this level's first frozen rows (after its own k slack
  // rows), followed by the same frozen and torque rows; its first n bounds are the joint bounds.
  // An eliminated (equality) row of the level above holds as an equality. Own rows from this
  // level's previous cycle if available.
  const ActiveSet& from = solutions_[i - 1].active;
  const int k = slack_count_[i];
  const int m_above = level_rows_[i - 1];
  const int k_above = slack_count_[i - 1];
  warm_.resize(dims);
  warm_.clear();
  if (previous) {
    for (int r = 0; r < k; ++r)
      warm_.set_row(r, solutions_[i].active.row(r));
  }
  const std::vector<std::uint8_t>& keeps_above = keeps_slack_[i - 1];
  int p = 0;  // the level above's QP row
  for (int r = 0; r < m_above && k + r < dims.rows; ++r) {
    const bool kept = keeps_above[static_cast<std::size_t>(r)] != 0;
    warm_.set_row(k + r, kept ? from.row(p++) : ActiveSide::equality);
  }
  for (int q = k_above; q < from.dims().rows && k + m_above + (q - k_above) < dims.rows; ++q)
    warm_.set_row(k + m_above + (q - k_above), from.row(q));
  for (int j = 0; j < n_; ++j)
    warm_.set_bound(j, from.bound(j));
  report.warm_start_source = 2;
}

void Resolver::store_slack(int level) noexcept {
  // s_r from the QP's slack where the row kept one, else s_r = a_r qd_v - sd_r (equality row).
  const auto i = static_cast<std::size_t>(level);
  const int m = level_rows_[i];
  const int k = slack_count_[i];
  const int offset = level_offset_[i];
  const auto x = solutions_[i].x();
  auto slack = report_.levels[i].slack_storage.head(m);
  if (k == m) {
    slack = x.tail(m);
    return;
  }
  int p = 0;
  for (int r = 0; r < m; ++r) {
    const int joint = eliminated_joint_[i][static_cast<std::size_t>(r)];
    if (keeps_slack_[i][static_cast<std::size_t>(r)] != 0)
      slack(r) = x(n_ + p++);
    else if (joint >= 0)  // a row on one joint: the product is one term
      slack(r) = A_(offset + r, joint) * x(joint) - sd_min_(offset + r);
    else if (joint == -1)  // a zero row
      slack(r) = -sd_min_(offset + r);
    else
      slack(r) = A_.row(offset + r).dot(x.head(n_)) - sd_min_(offset + r);
  }
}

void Resolver::freeze_level(int level) noexcept {
  const auto i = static_cast<std::size_t>(level);
  const int m = level_rows_[i];
  const int offset = level_offset_[i];
  const auto x = solutions_[i].x();
  // The command candidate: the level's qd_v clamped into the shaped box (the backend meets the
  // bounds only within its tolerance).
  command_ = x.head(n_).cwiseMax(shaper_.lower()).cwiseMin(shaper_.upper());
  const auto slack = report_.levels[i].slack_storage.head(m);
  for (int r = 0; r < m; ++r) {
    const double s = slack(r);
    double lo = sd_min_(offset + r);
    double hi = sd_max_(offset + r);
    if (options_.freeze_mode == FreezeMode::shifted_band) {
      lo += s;
      hi += s;
    } else {
      lo += std::min(s, 0.0);
      hi += std::max(s, 0.0);
    }
    frozen_min_(offset + r) = lo;
    frozen_max_(offset + r) = hi;
  }
  // Every hard row of the levels below (frozen rows of this level and all above, torque rows)
  // is widened just enough to contain the clamped command plus the primal tolerance, so that
  // each lower level's QP is feasible and never degenerates to a single point. The tolerance
  // is taken in the units the solver judges the row in (scaled by max(1, |a_r|)): a wrench
  // row (entries ~1e3) may be missed by 1e-6 in a solved level, and a margin of 1e-9 made
  // the room such a row leaves the levels below a matter of rounding (docs/resolver.md,
  // Freezing). This relaxes a level's achieved error by at most the solver's tolerance.
  const int used = level_offset_[0] + level_rows_[0];
  auto achieved = achieved_.segment(offset, used - offset);
  // Coefficient-based: a few rows of 7 entries, far too small for the GEMV kernel.
  achieved.noalias() = A_.middleRows(offset, used - offset).lazyProduct(command_);
  for (int r = 0; r < used - offset; ++r) {
    const double margin = frozen_margin_(offset + r);
    frozen_min_(offset + r) = std::min(frozen_min_(offset + r), achieved(r) - margin);
    frozen_max_(offset + r) = std::max(frozen_max_(offset + r), achieved(r) + margin);
  }
  if (shaper_.has_torque_rows()) {
    torque_product_.noalias() = shaper_.torque_matrix().lazyProduct(command_);
    for (int r = 0; r < n_; ++r) {
      torque_min_(r) = std::min(torque_min_(r), torque_product_(r) - torque_margin_(r));
      torque_max_(r) = std::max(torque_max_(r), torque_product_(r) + torque_margin_(r));
    }
  }
}

void Resolver::write_safe_command(Eigen::Ref<Eigen::VectorXd> qd_v) noexcept {
  qd_v = shaper_.safe_command();
}

const ResolverReport& Resolver::resolve(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& q_v,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd_v_prev,
                                        Eigen::Ref<Eigen::VectorXd> qd_v) noexcept {
  const bool timed = options_.measure_time;
  const auto start = now_if(timed);
  report_.outcome = ResolveOutcome::ok;
  report_.failed_level = -1;
  report_.command_level = -1;
  report_.qp_time_ns = 0;
  report_.shaping_flags = 0;
  for (LevelReport& level : report_.levels) {
    level.status = QpStatus::not_run;
    level.slack_norm = 0.0;
    level.active_constraints = 0;
    level.iterations = 0;
    level.solve_time_ns = 0;
    level.warm_start_source = 0;
    for (TaskConflict& conflict : level.conflicts) {
      conflict.unmet = false;
      conflict.blocker_count = 0;
    }
  }

  const auto invalid = [&]() -> const ResolverReport& {
    report_.outcome = ResolveOutcome::invalid_input;
    report_.total_time_ns = elapsed_ns_if(timed, start);
    return report_;
  };
  if (qd_v.size() != n_)
    return invalid();
  if (q.size() != n_ || q_v.size() != n_ || qd_v_prev.size() != n_ || !q.allFinite() ||
      !q_v.allFinite()) {
    qd_v.setZero();
    return invalid();
  }
  q_ = q;
  q_v_ = q_v;

  model_.pose_and_jacobian(q_v_, tool_v_, jacobian_v_);
  model_.pose_and_jacobian(q_, tool_, jacobian_);
  wrench_.update(jacobian_, stiffness_, q_v_, q_);
  shaper_.shape(q_, q_v_, qd_v_prev);
  report_.shaping_flags = shaper_.combined_flags();
  if (shaper_.has_torque_rows()) {
    torque_min_ = shaper_.torque_lower();
    torque_max_ = shaper_.torque_upper();
  }

  if (!fill_tasks()) {
    write_safe_command(qd_v);
    return invalid();
  }

  int last_good = -1;
  for (int level = 0; level < level_count(); ++level) {
    const auto i = static_cast<std::size_t>(level);
    LevelReport& report = report_.levels[i];
    build_level(level);
    prepare_warm_start(level);
    QpSolution& solution = solutions_[i];
    const QpProblem& problem = problems_[i];
    QpBackend& backend = *level_backend_[i];
    solution.resize(problem.dims());
    const ActiveSet* warm = report.warm_start_source != 0 ? &warm_ : nullptr;
    const auto solve_start = now_if(timed);
    QpStatus status = backend.solve(problem, solution, warm);
    if (!is_usable(status) && warm != nullptr) {
      // A warm start never decides the outcome: a failed warm-started solve is repeated cold.
      status = backend.solve(problem, solution, nullptr);
      report.warm_start_source = 0;
    }
    // Backends promise a finite x; a usable status with a non-finite x (a broken backend) must
    // never become the command.
    if (is_usable(status) && !solution.x().allFinite())
      status = QpStatus::numerical_error;
    report.solve_time_ns = elapsed_ns_if(timed, solve_start);
    report_.qp_time_ns += report.solve_time_ns;
    report.status = status;
    report.rows = level_rows_[i];
    report.qp_rows = problem.rows();
    report.iterations = solution.iterations;
    if (!is_usable(status)) {
      has_previous_[i] = 0;
      report_.failed_level = level;
      break;
    }
    has_previous_[i] = 1;
    report.active_constraints = solution.active.count();
    store_slack(level);
    report.slack_norm = report.slack_storage.head(level_rows_[i]).norm();
    if (options_.diagnose_conflicts)
      diagnose_level(level);
    freeze_level(level);
    last_good = level;
  }

  if (last_good >= 0) {
    qd_v = command_;  // the last good level's qd_v, clamped into the shaped box
    report_.command_level = last_good;
  } else {
    write_safe_command(qd_v);
  }
  if (report_.failed_level == 0) {
    report_.outcome = ResolveOutcome::top_level_failed;
  } else if (report_.failed_level > 0) {
    report_.outcome = ResolveOutcome::level_failed;
  }
  report_.total_time_ns = elapsed_ns_if(timed, start);
  return report_;
}

Eigen::Block<const Eigen::MatrixXd> Resolver::task_matrix(int level) const {
  const auto i = static_cast<std::size_t>(level);
  return Eigen::Block<const Eigen::MatrixXd>(A_, level_offset_[i], 0, level_rows_[i], n_);
}

Eigen::VectorBlock<const Eigen::VectorXd> Resolver::rate_lower(int level) const {
  const auto i = static_cast<std::size_t>(level);
  return Eigen::VectorBlock<const Eigen::VectorXd>(sd_min_, level_offset_[i], level_rows_[i]);
}

Eigen::VectorBlock<const Eigen::VectorXd> Resolver::rate_upper(int level) const {
  const auto i = static_cast<std::size_t>(level);
  return Eigen::VectorBlock<const Eigen::VectorXd>(sd_max_, level_offset_[i], level_rows_[i]);
}

Eigen::VectorBlock<const Eigen::VectorXd> Resolver::sigma(int level) const {
  const auto i = static_cast<std::size_t>(level);
  return Eigen::VectorBlock<const Eigen::VectorXd>(sigma_, level_offset_[i], level_rows_[i]);
}

Eigen::VectorBlock<const Eigen::VectorXd> Resolver::frozen_lower(int level) const {
  const auto i = static_cast<std::size_t>(level);
  return Eigen::VectorBlock<const Eigen::VectorXd>(frozen_min_, level_offset_[i], level_rows_[i]);
}

Eigen::VectorBlock<const Eigen::VectorXd> Resolver::frozen_upper(int level) const {
  const auto i = static_cast<std::size_t>(level);
  return Eigen::VectorBlock<const Eigen::VectorXd>(frozen_max_, level_offset_[i], level_rows_[i]);
}

}  // namespace hitask
