// The resolver's setup and its cycle, step by step as in the paper (docs/resolver.md). A level's
// QP is built in level_builder.cpp, its warm start in warm_start.cpp, conflicts attributed in
// resolver_diagnosis.cpp.
#include "hitask/core/resolver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>

#include "hitask/core/error.hpp"
#include "hitask/core/numeric.hpp"
#include "sparse_levels.hpp"

namespace hitask {

namespace {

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

QpBackend& checked(const std::unique_ptr<QpBackend>& backend) {
  if (!backend)
    throw InvalidArgument("resolver: the QP backend is null");
  return *backend;
}

}  // namespace

TaskHierarchy::TaskHierarchy(std::vector<TaskLevel> levels) : levels(std::move(levels)) {}

TaskHierarchy::TaskHierarchy(std::span<Task* const> one_task_per_level) {
  levels.reserve(one_task_per_level.size());
  for (std::size_t i = 0; i < one_task_per_level.size(); ++i) {
    Task* task = one_task_per_level[i];
    if (task == nullptr)
      throw InvalidArgument("resolver: task " + std::to_string(i + 1) + " of the stack is null");
    levels.push_back(TaskLevel{task->name(), {task}});
  }
}

Resolver::Resolver(const RobotModel& model, const Eigen::MatrixXd& stiffness,
                   TaskHierarchy hierarchy, QpBackend& backend, const ResolverOptions& options)
    : model_(model),
      backend_(&backend),
      options_(options),
      levels_(std::move(hierarchy.levels)),
      n_(model.dof()),
      // The tool's estimate reads the tool's path only (its Jacobian is zero elsewhere).
      wrench_(std::max(model.dof(), 1), options.wrench_damping,
              model.has_tool_frame() && model.dof() > 0 ? model.frame_joints(0)
                                                        : std::vector<int>{}) {
  setup(stiffness);
}

Resolver::Resolver(const RobotModel& model, const Eigen::MatrixXd& stiffness,
                   TaskHierarchy hierarchy, std::unique_ptr<QpBackend> backend,
                   const ResolverOptions& options)
    : Resolver(model, stiffness, std::move(hierarchy), checked(backend), options) {
  owned_backend_ = std::move(backend);
}

Resolver::~Resolver() = default;

void Resolver::setup(const Eigen::MatrixXd& stiffness) {
  options_.validate();
  if (n_ < 1)
    throw InvalidArgument("resolver: the robot model has no joints");
  model_.limits().validate(n_, "resolver: robot model limits");
  validate_stiffness(stiffness, n_, "resolver: stiffness K");
  stiffness_ = stiffness;
  stiffness_diagonal_ = is_diagonal(stiffness_);  // K is fixed from here on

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

  bind_task_frames();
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

  // Each level's own backend is sized for that level; a shared one for the largest.
  level_backends_ = LevelBackends(*backend_, level_count, options_.split_blocks);
  level_backends_.setup(level_dims, capacity, options_.qp);

  // A level whose backend takes the sparse form gets its QP in it.
  std::vector<std::uint8_t> sparse_level(level_count, 0);
  for (std::size_t i = 0; i < level_count; ++i)
    sparse_level[i] = options_.sparse_levels && level_backends_.backend(i).takes_sparse() ? 1 : 0;
  sparse_.reset();
  if (std::find(sparse_level.begin(), sparse_level.end(), 1) != sparse_level.end()) {
    sparse_ = std::make_unique<detail::SparseLevels>();
    const Eigen::MatrixXd no_torque_rows;
    sparse_->setup(levels_, TaskStructureContext{model_, stiffness_}, n_, level_capacity_,
                   shaper_.has_torque_rows() ? shaper_.torque_matrix() : no_torque_rows,
                   options_.rho);
  }

  problems_.clear();
  problems_.resize(level_count);
  structure_rows_.assign(level_count, -1);
  solutions_.clear();
  solutions_.resize(level_count);
  for (std::size_t i = 0; i < level_count; ++i) {
    if (sparse_level[i] != 0)
      problems_[i].reserve_sparse(level_dims[i], sparse_->capacity(static_cast<int>(i)));
    else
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

  report_ = ResolverReport{};
  report_.levels.resize(level_count);
  for (std::size_t i = 0; i < level_count; ++i) {
    report_.levels[i].slack_storage.setZero(std::max(level_capacity_[i], 1));
    report_.levels[i].rows = level_capacity_[i];
  }
  setup_diagnosis();
}

// Names to model frame indices: "" is the tool frame (-1, the context's tool members); any
// other name is computed once per cycle in frames_.
void Resolver::bind_task_frames() {
  std::vector<int> frames;
  std::vector<int> wrench_frames;
  for (const TaskLevel& level : levels_) {
    for (Task* task : level.tasks) {
      std::vector<int> indices;
      for (const std::string& name : task->frames()) {
        int index = -1;
        if (name.empty()) {
          if (!model_.has_tool_frame()) {
            throw InvalidArgument("resolver: task '" + task->name() +
                                  "' acts on the tool frame, but the robot has none (its tree "
                                  "branches and no tip link was named); give the task a frame, "
                                  "one of: " +
                                  model_.frame_list());
          }
        } else {
          index = model_.find_frame(name);
          if (index < 0) {
            throw InvalidArgument("resolver: task '" + task->name() + "': unknown frame '" + name +
                                  "'; the robot's frames are: " + model_.frame_list());
          }
          if (std::find(frames.begin(), frames.end(), index) == frames.end())
            frames.push_back(index);
          if (task->reads_wrench() &&
              std::find(wrench_frames.begin(), wrench_frames.end(), index) == wrench_frames.end())
            wrench_frames.push_back(index);
        }
        indices.push_back(index);
      }
      task->bind_frames(std::move(indices));
    }
  }
  frames_.setup(model_, frames, wrench_frames, options_.wrench_damping);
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

  const TaskContext context{q_,        q_v_,       tool_v_, jacobian_v_,     tool_,
                            jacobian_, stiffness_, wrench_, options_.period, &frames_};
  for (std::size_t i = 0; i < levels_.size(); ++i) {
    int row = level_offset_[i];
    for (Task* task : levels_[i].tasks) {
      const int m = task->rows();
      task->fill_rows(context, A_.middleRows(row, m), sd_min_.segment(row, m),
                      sd_max_.segment(row, m), sigma_.segment(row, m));
      row += m;
    }
  }
  if (sparse_)
    return true;  // follow_sparse_patterns() takes the norms over the patterns
  // The rows' norms by A's contiguous columns (a row of the column-major A is strided).
  auto squares = frozen_margin_.head(offset);
  squares.setZero();
  for (int c = 0; c < n_; ++c)
    squares += A_.col(c).head(offset).cwiseAbs2();
  take_margins(offset);
  return true;
}

void Resolver::take_margins(int used) noexcept {
  for (int r = 0; r < used; ++r)
    frozen_margin_(r) = scaled_margin(frozen_margin_(r));
}

double Resolver::scaled_margin(double squared_norm) const noexcept {
  const double tolerance = options_.qp.primal_tolerance;
  return squared_norm > 1.0 ? tolerance * std::sqrt(squared_norm) : tolerance;
}

void Resolver::write_safe_command(Eigen::Ref<Eigen::VectorXd> qd_v) noexcept {
  qd_v = shaper_.safe_command();
}

void Resolver::clear_report() noexcept {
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
}

bool Resolver::solve_level(int level, bool timed) noexcept {
  const auto i = static_cast<std::size_t>(level);
  LevelReport& report = report_.levels[i];
  QpSolution& solution = solutions_[i];
  const QpProblem& problem = problems_[i];
  QpBackend& backend = level_backends_.backend(i);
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
    return false;
  }
  has_previous_[i] = 1;
  report.active_constraints = solution.active.count();
  return true;
}

const ResolverReport& Resolver::resolve(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const Eigen::Ref<const Eigen::VectorXd>& q_v,
                                        const Eigen::Ref<const Eigen::VectorXd>& qd_v_prev,
                                        Eigen::Ref<Eigen::VectorXd> qd_v) noexcept {
  const bool timed = options_.measure_time;
  const auto start = now_if(timed);
  clear_report();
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

  // Section III: kinematics at the set point and the robot, the wrench estimate, the joint
  // limits as bounds on qd_v, then each task's rows.
  model_.pose_and_jacobian(q_v_, tool_v_, jacobian_v_);
  model_.pose_and_jacobian(q_, tool_, jacobian_);
  wrench_.update(jacobian_, stiffness_, stiffness_diagonal_, q_v_, q_);
  frames_.update(model_, q_v_, q_, stiffness_, stiffness_diagonal_);
  shaper_.shape(q_, q_v_, qd_v_prev);
  report_.shaping_flags = shaper_.combined_flags();
  if (shaper_.has_torque_rows()) {
    torque_min_ = shaper_.torque_lower();
    torque_max_ = shaper_.torque_upper();
  }
  if (!fill_tasks() || (sparse_ && !follow_sparse_patterns())) {
    write_safe_command(qd_v);
    return invalid();
  }

  // The cascade: each level's QP under the frozen rows of the levels above.
  int last_good = -1;
  for (int level = 0; level < level_count(); ++level) {
    if (!build_level(level)) {
      report_.levels[static_cast<std::size_t>(level)].status = QpStatus::invalid_problem;
      report_.failed_level = level;
      break;
    }
    prepare_warm_start(level);
    if (!solve_level(level, timed)) {
      report_.failed_level = level;
      break;
    }
    store_slack(level);
    LevelReport& report = report_.levels[static_cast<std::size_t>(level)];
    report.slack_norm =
        report.slack_storage.head(level_rows_[static_cast<std::size_t>(level)]).norm();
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
