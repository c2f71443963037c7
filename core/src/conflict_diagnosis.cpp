#include "hitask/core/conflict_diagnosis.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>

#include "hitask/core/error.hpp"

namespace hitask {

namespace {

enum Stage : int { kJointLimits = 0, kHigherLevels = 1, kSameLevel = 2 };

// True if a multiplier of this sign holds the constraint at `side` (QpSolution's convention:
// positive at the upper bound) and is large enough to count.
bool binds(ActiveSide side, double multiplier, double normal_norm, double tolerance) {
  if (!(std::abs(multiplier) * normal_norm > tolerance))
    return false;
  switch (side) {
    case ActiveSide::upper:
      return multiplier > 0.0;
    case ActiveSide::lower:
      return multiplier < 0.0;
    case ActiveSide::equality:
      return true;
    case ActiveSide::inactive:
      return false;
  }
  return false;
}

}  // namespace

std::string_view to_string(BlockerKind kind) {
  switch (kind) {
    case BlockerKind::joint_position:
      return "joint_position";
    case BlockerKind::joint_velocity:
      return "joint_velocity";
    case BlockerKind::joint_acceleration:
      return "joint_acceleration";
    case BlockerKind::joint_torque:
      return "joint_torque";
    case BlockerKind::higher_task:
      return "higher_task";
    case BlockerKind::same_level_task:
      return "same_level_task";
  }
  return "unknown";
}

std::string_view side_name(ActiveSide side) {
  switch (side) {
    case ActiveSide::lower:
      return "lower";
    case ActiveSide::upper:
      return "upper";
    case ActiveSide::equality:
      return "both";
    case ActiveSide::inactive:
      break;
  }
  return "none";
}

BlockerKind blocker_kind(BoundSource source) {
  switch (source) {
    case BoundSource::velocity:
      return BlockerKind::joint_velocity;
    case BoundSource::acceleration:
      return BlockerKind::joint_acceleration;
    case BoundSource::torque:
      return BlockerKind::joint_torque;
    case BoundSource::position:
    case BoundSource::none:
      break;
  }
  return BlockerKind::joint_position;
}

double TaskConflict::total_share() const {
  double total = unreachable + regularization;
  for (const Blocker& blocker : blockers())
    total += blocker.share;
  return total;
}

void ConflictSettings::validate() const {
  const auto check = [](const char* field, double value) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      throw InvalidArgument(std::string("conflict settings: ") + field +
                            " must be finite and > 0, got " + std::to_string(value));
    }
  };
  check("slack_tolerance", slack_tolerance);
  check("binding_tolerance", binding_tolerance);
  check("rank_tolerance", rank_tolerance);
}

void ConflictAnalyzer::setup(int joints, int max_task_rows, int max_rows, int max_groups,
                             const ConflictSettings& settings) {
  settings.validate();
  if (joints < 1 || max_task_rows < 0 || max_rows < 0 || max_groups < 0)
    throw InvalidArgument("conflict analyzer: sizes must be >= 0 (joints >= 1)");
  settings_ = settings;
  n_ = joints;
  const int rows = std::max(max_rows, 1);
  const int task_rows = std::max(max_task_rows, 1);
  candidates_.assign(static_cast<std::size_t>(rows), Candidate{});
  order_.assign(static_cast<std::size_t>(rows), 0);
  normals_.setZero(n_, rows);
  slacks_.setZero(rows);
  basis_.setZero(n_, n_);
  range_.setZero(task_rows, task_rows);
  work_.setZero(n_);
  task_work_.setZero(task_rows);
  task_slack_.setZero(task_rows);
  v_.setZero(n_);
  groups_ = std::max(max_groups, 1);
  count_ = 0;
  dropped_ = 0;
}

TaskConflict ConflictAnalyzer::make_conflict() const {
  TaskConflict conflict;
  conflict.blocker_storage.resize(static_cast<std::size_t>(groups_));
  return conflict;
}

void ConflictAnalyzer::begin_level(int level, int tasks) {
  level_ = level;
  tasks_ = tasks;
  count_ = 0;
  dropped_ = 0;
}

void ConflictAnalyzer::push(const Candidate& candidate,
                            const Eigen::Ref<const Eigen::VectorXd>& normal) {
  if (count_ >= static_cast<int>(candidates_.size())) {
    ++dropped_;
    return;
  }
  Candidate& slot = candidates_[static_cast<std::size_t>(count_)];
  slot = candidate;
  slot.column = count_;
  // The group and its place in the cascade's order: stage, level, index, kind.
  slot.key = (static_cast<std::uint64_t>(candidate.stage) << 56) |
             (static_cast<std::uint64_t>(candidate.origin.level + 1) << 40) |
             (static_cast<std::uint64_t>(candidate.origin.index) << 8) |
             static_cast<std::uint64_t>(candidate.origin.kind);
  normals_.col(count_) = normal;
  ++count_;
}

void ConflictAnalyzer::add_task_row(int task, const Eigen::Ref<const Eigen::VectorXd>& normal,
                                    double slack) {
  Candidate candidate;
  candidate.origin = ConstraintOrigin{BlockerKind::same_level_task, level_, task};
  candidate.stage = kSameLevel;
  candidate.side = slack > 0.0 ? ActiveSide::upper : ActiveSide::lower;
  candidate.task = task;
  // A soft row's multiplier is its slack.
  candidate.binding = binds(candidate.side, slack, normal.norm(), settings_.binding_tolerance);
  if (count_ < static_cast<int>(candidates_.size()))
    slacks_(count_) = slack;
  push(candidate, normal);
}

void ConflictAnalyzer::add_joint_bound(int joint, ActiveSide side, double multiplier,
                                       BoundSource source) {
  if (!binds(side, multiplier, 1.0, settings_.binding_tolerance))
    return;
  Candidate candidate;
  candidate.origin = ConstraintOrigin{blocker_kind(source), -1, joint};
  candidate.stage = kJointLimits;
  candidate.side = side;
  candidate.binding = true;
  work_.setZero();
  work_(joint) = 1.0;
  push(candidate, work_);
}

void ConflictAnalyzer::add_hard_row(const ConstraintOrigin& origin,
                                    const Eigen::Ref<const Eigen::VectorXd>& normal,
                                    ActiveSide side, double multiplier) {
  if (!binds(side, multiplier, normal.norm(), settings_.binding_tolerance))
    return;
  Candidate candidate;
  candidate.origin = origin;
  candidate.stage = origin.kind == BlockerKind::higher_task ? kHigherLevels : kJointLimits;
  if (origin.kind != BlockerKind::higher_task)
    candidate.origin.level = -1;
  candidate.side = side;
  candidate.binding = true;
  push(candidate, normal);
}

namespace {
// w -= (q_k . w) q_k for the rank columns q_k of a column-major basis. Plain loops: the vectors
// have a handful of entries, where Eigen's dynamic-size kernels cost more in setup than in work.
void orthogonalize(const double* basis, Eigen::Index stride, int rank, int size, double* w) {
  for (int k = 0; k < rank; ++k) {
    const double* q = basis + k * stride;
    double dot = 0.0;
    for (int i = 0; i < size; ++i)
      dot += q[i] * w[i];
    for (int i = 0; i < size; ++i)
      w[i] -= dot * q[i];
  }
}
double norm_of(const double* w, int size) {
  double sum = 0.0;
  for (int i = 0; i < size; ++i)
    sum += w[i] * w[i];
  return std::sqrt(sum);
}
}  // namespace

bool ConflictAnalyzer::extend_basis(Eigen::Ref<Eigen::MatrixXd> basis, int& rank,
                                    Eigen::Ref<Eigen::VectorXd> w) const {
  const auto size = static_cast<int>(w.size());
  double* data = w.data();
  const double norm = norm_of(data, size);
  if (rank >= basis.rows() || !(norm > 0.0))
    return false;
  // Classical Gram-Schmidt, repeated once where the first pass cancelled most of w (nearly
  // dependent rows): "twice is enough" for orthogonality to rounding.
  orthogonalize(basis.data(), basis.outerStride(), rank, size, data);
  double rest = norm_of(data, size);
  if (rank > 0 && rest < 0.5 * norm) {
    orthogonalize(basis.data(), basis.outerStride(), rank, size, data);
    rest = norm_of(data, size);
  }
  if (!(rest > settings_.rank_tolerance * norm))
    return false;
  double* column = basis.data() + rank * basis.outerStride();
  for (int i = 0; i < size; ++i)
    column[i] = data[i] / rest;
  ++rank;
  return true;
}

void ConflictAnalyzer::analyse_task(int task, TaskConflict& out) {
  out.unmet = false;
  out.slack_norm = 0.0;
  out.unreachable = 0.0;
  out.regularization = 0.0;
  out.blocker_count = 0;

  // The task's rows: their slacks s_t and v = A_t' s_t.
  int m = 0;
  v_.setZero();
  const int capacity = static_cast<int>(task_slack_.size());
  for (int c = 0; c < count_; ++c) {
    const Candidate& row = candidates_[static_cast<std::size_t>(c)];
    if (row.stage != kSameLevel || row.task != task)
      continue;
    if (m >= capacity) {
      ++dropped_;
      continue;
    }
    task_slack_(m) = slacks_(c);
    order_[static_cast<std::size_t>(m)] = c;
    v_ += slacks_(c) * normals_.col(c);
    ++m;
  }
  const auto s = task_slack_.head(m);
  const double s2 = s.squaredNorm();
  out.slack_norm = std::sqrt(s2);
  if (!(out.slack_norm > settings_.slack_tolerance))
    return;
  out.unmet = true;

  // 1. The part of s_t outside range(A_t), spanned by A_t's columns (one per joint).
  auto range = range_.topLeftCorner(m, m);
  int rank = 0;
  for (int j = 0; j < n_ && rank < m; ++j) {
    auto column = task_work_.head(m);
    for (int r = 0; r < m; ++r)
      column(r) = normals_(j, order_[static_cast<std::size_t>(r)]);
    extend_basis(range, rank, column);
  }
  double reachable = 0.0;
  for (int k = 0; k < rank; ++k)
    reachable += std::pow(range.col(k).dot(s), 2);
  const double u = rank == m ? 0.0 : std::clamp(1.0 - reachable / s2, 0.0, 1.0);
  out.unreachable = u;
  const double v2 = v_.squaredNorm();
  if (!(v2 > 0.0) || u >= 1.0) {
    out.unreachable = 1.0;
    return;
  }

  // 2. Binding constraints in the cascade's order, one group per (stage, level, index, kind).
  int candidates = 0;
  for (int c = 0; c < count_; ++c) {
    const Candidate& row = candidates_[static_cast<std::size_t>(c)];
    if (row.binding && !(row.stage == kSameLevel && row.task == task))
      order_[static_cast<std::size_t>(candidates++)] = c;
  }
  std::sort(order_.begin(), order_.begin() + candidates, [this](int a, int b) {
    const auto& ka = candidates_[static_cast<std::size_t>(a)].key;
    const auto& kb = candidates_[static_cast<std::size_t>(b)].key;
    return ka != kb ? ka < kb : a < b;
  });

  rank = 0;
  double explained = 0.0;
  const auto storage = static_cast<int>(out.blocker_storage.size());
  // Stop once the basis spans joint space or v is explained: later groups add nothing.
  for (int g = 0; g < candidates && rank < n_ && explained < 1.0 - 1e-15;) {
    const Candidate& first =
        candidates_[static_cast<std::size_t>(order_[static_cast<std::size_t>(g)])];
    double gained = 0.0;
    ActiveSide side = first.side;
    int end = g;
    for (; end < candidates; ++end) {
      const Candidate& row =
          candidates_[static_cast<std::size_t>(order_[static_cast<std::size_t>(end)])];
      if (row.key != first.key)
        break;
      if (row.side != side)
        side = ActiveSide::equality;  // a band held at both sides by different rows
      work_ = normals_.col(row.column);
      if (extend_basis(basis_, rank, work_))
        gained += std::pow(basis_.col(rank - 1).dot(v_), 2);
    }
    g = end;
    if (!(gained > 0.0))
      continue;
    const double share = std::min(gained / v2, 1.0);
    explained += share;
    if (out.blocker_count >= storage) {
      ++dropped_;
      continue;
    }
    out.blocker_storage[static_cast<std::size_t>(out.blocker_count++)] =
        Blocker{first.origin.kind, first.origin.level, first.origin.index, side, share * (1.0 - u)};
  }
  // 3. The rest of v is rho qd's.
  out.regularization = std::max(0.0, 1.0 - explained) * (1.0 - u);
  if (explained > 1.0) {  // rounding: rescale so the shares sum to one
    for (int b = 0; b < out.blocker_count; ++b)
      out.blocker_storage[static_cast<std::size_t>(b)].share /= explained;
  }
}

void ConflictAnalyzer::finish(std::span<TaskConflict> out) {
  const int tasks = std::min(tasks_, static_cast<int>(out.size()));
  for (int t = 0; t < tasks; ++t)
    analyse_task(t, out[static_cast<std::size_t>(t)]);
}

}  // namespace hitask
