#include "hitask/core/joint_limit_shaping.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "hitask/core/error.hpp"
#include "hitask/core/impedance.hpp"
#include "hitask/core/numeric.hpp"

namespace hitask {

namespace {

// The largest speed from which steps slowing down by a T each stop within distance d (see the
// header). In units of a T per speed and a T^2 per distance: m = floor(beta(u)) full braking
// steps, where beta (beta + 1) / 2 = u, and then x = u / (m + 1) + m / 2.
double braking_speed(double acceleration_max, double distance, double period) {
  if (!(distance > 0.0))
    return 0.0;
  if (std::isinf(distance) || std::isinf(acceleration_max))
    return kInfinity;
  const double step = acceleration_max * period;
  const double u = distance / (step * period);
  // Far from the end (or a T^2 below the doubles' range) the two forms agree to 1e-6 relative.
  if (!(u < 1e12))
    return std::sqrt(2.0 * acceleration_max * distance);
  const double m = std::floor(std::sqrt(0.25 + 2.0 * u) - 0.5);
  return step * (u / (m + 1.0) + 0.5 * m);
}

struct Box {
  double lo;
  double hi;
  std::uint8_t flags;
  BoundSource lo_source;
  BoundSource hi_source;
};

// A bound and the limit it comes from; raise_to/lower_to keep the tighter of two.
struct Term {
  double value;
  BoundSource source;
};
Term raise_to(Term bound, double value, BoundSource source) {
  return value > bound.value ? Term{value, source} : bound;
}
Term lower_to(Term bound, double value, BoundSource source) {
  return value < bound.value ? Term{value, source} : bound;
}

// The velocity box that keeps q_v + T qd in [r_lo, r_hi] (r_lo <= r_hi), or steers it back.
// `lo_range`/`hi_range` say which limit set each end of the range (position or torque).
Box position_box(double q_v, double r_lo, double r_hi, BoundSource lo_range, BoundSource hi_range,
                 double v_max, double a_max, double period) {
  constexpr BoundSource velocity = BoundSource::velocity;
  Term lo{-kInfinity, BoundSource::none};
  Term hi{kInfinity, BoundSource::none};
  std::uint8_t flags = joint_inside;
  if (q_v < r_lo) {
    flags |= joint_outside_range;
    lo = lower_to(Term{(r_lo - q_v) / period, lo_range}, v_max, velocity);
    hi = lower_to(hi, (r_hi - q_v) / period, hi_range);
    hi = lower_to(hi, v_max, velocity);
    hi = lower_to(hi, braking_speed(a_max, r_hi - q_v, period), hi_range);
    if (hi.value < lo.value) {
      hi = lo;
      flags |= joint_braking_relaxed;
    }
  } else if (q_v > r_hi) {
    flags |= joint_outside_range;
    hi = raise_to(Term{(r_hi - q_v) / period, hi_range}, -v_max, velocity);
    lo = raise_to(lo, (r_lo - q_v) / period, lo_range);
    lo = raise_to(lo, -v_max, velocity);
    lo = raise_to(lo, -braking_speed(a_max, q_v - r_lo, period), lo_range);
    if (lo.value > hi.value) {
      lo = hi;
      flags |= joint_braking_relaxed;
    }
  } else {
    // Every term is <= 0 on the lower side and >= 0 on the upper side: zero is inside.
    lo = raise_to(lo, (r_lo - q_v) / period, lo_range);
    lo = raise_to(lo, -v_max, velocity);
    lo = raise_to(lo, -braking_speed(a_max, q_v - r_lo, period), lo_range);
    hi = lower_to(hi, (r_hi - q_v) / period, hi_range);
    hi = lower_to(hi, v_max, velocity);
    hi = lower_to(hi, braking_speed(a_max, r_hi - q_v, period), hi_range);
  }
  return Box{lo.value, hi.value, flags, lo.source, hi.source};
}

// Intersects [lo, hi] with [prev - a T, prev + a T]; if they do not meet, collapses the box to
// its end nearest to the acceleration interval. Returns true if that relaxation was needed by
// more than rounding (a joint braking along its bound meets the interval's end exactly).
bool apply_acceleration_step(double& lo, double& hi, BoundSource& lo_source, BoundSource& hi_source,
                             double prev, double a_max, double period) {
  if (std::isinf(a_max))
    return false;
  const double step = a_max * period;
  const double a_lo = prev - step;
  const double a_hi = prev + step;
  const double rounding = 1e-12 * (std::abs(prev) + step);
  if (a_hi < lo) {
    hi = lo;
    hi_source = lo_source;
    return a_hi < lo - rounding;
  }
  if (a_lo > hi) {
    lo = hi;
    lo_source = hi_source;
    return a_lo > hi + rounding;
  }
  if (a_lo > lo) {
    lo = a_lo;
    lo_source = BoundSource::acceleration;
  }
  if (a_hi < hi) {
    hi = a_hi;
    hi_source = BoundSource::acceleration;
  }
  return false;
}

double clamp_to(double x, double lo, double hi) {
  return std::min(std::max(x, lo), hi);
}

}  // namespace

void JointLimitShapingOptions::validate() const {
  if (!(period > 0.0) || !std::isfinite(period)) {
    throw InvalidArgument("joint-limit shaping: period must be finite and > 0 s, got " +
                          std::to_string(period));
  }
}

JointLimitShaper::JointLimitShaper(const JointLimits& limits, const Eigen::MatrixXd& stiffness,
                                   const JointLimitShapingOptions& options) {
  setup(limits, stiffness, options);
}

void JointLimitShaper::setup(const JointLimits& limits, const Eigen::MatrixXd& stiffness,
                             const JointLimitShapingOptions& options) {
  options.validate();
  const int n = limits.size();
  limits.validate(n, "joint-limit shaping: limits");
  validate_stiffness(stiffness, n, "joint-limit shaping: stiffness K");
  options_ = options;
  limits_ = limits;
  stiffness_ = stiffness;
  coupled_ = false;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      if (r != c && stiffness(r, c) != 0.0)
        coupled_ = true;
    }
  }
  torque_range_.resize(n);
  for (int j = 0; j < n; ++j)
    torque_range_(j) = limits.torque_max(j) / stiffness(j, j);
  lower_.setZero(n);
  upper_.setZero(n);
  torque_matrix_ = options.period * stiffness;
  torque_lower_.setZero(n);
  torque_upper_.setZero(n);
  safe_.setZero(n);
  torque_.setZero(n);
  product_.setZero(n);
  flags_.assign(static_cast<std::size_t>(n), joint_inside);
  lower_source_.assign(static_cast<std::size_t>(n), BoundSource::none);
  upper_source_.assign(static_cast<std::size_t>(n), BoundSource::none);
  combined_ = 0;
}

void JointLimitShaper::shape(const Eigen::Ref<const Eigen::VectorXd>& q,
                             const Eigen::Ref<const Eigen::VectorXd>& q_v,
                             const Eigen::Ref<const Eigen::VectorXd>& qd_v_prev) noexcept {
  const int n = dof();
  const double T = options_.period;
  combined_ = 0;
  bool valid = true;
  for (int j = 0; j < n; ++j) {
    if (!std::isfinite(q(j)) || !std::isfinite(q_v(j)))
      valid = false;
  }

  // Coupled K: the torque limit becomes rows; find first the step that brings every joint
  // torque back within its limit by scaling the deflection uniformly (zero if none exceeds).
  double reduction = 0.0;
  if (coupled_ && valid) {
    product_ = q_v - q;  // deflection (product_ is reused below)
    torque_.noalias() = stiffness_ * product_;
    for (int i = 0; i < n; ++i) {
      const double magnitude = std::abs(torque_(i));
      if (magnitude > limits_.torque_max(i)) {
        reduction = std::max(reduction, 1.0 - limits_.torque_max(i) / magnitude);
      }
    }
  }

  for (int j = 0; j < n; ++j) {
    std::uint8_t flags = joint_inside;
    if (!valid) {
      lower_(j) = 0.0;
      upper_(j) = 0.0;
      flags_[static_cast<std::size_t>(j)] = joint_invalid_input;
      lower_source_[static_cast<std::size_t>(j)] = BoundSource::none;
      upper_source_[static_cast<std::size_t>(j)] = BoundSource::none;
      combined_ |= joint_invalid_input;
      continue;
    }
    double r_lo = limits_.position_min(j);
    double r_hi = limits_.position_max(j);
    BoundSource lo_range = BoundSource::position;
    BoundSource hi_range = BoundSource::position;
    if (!coupled_) {
      const double t_lo = q(j) - torque_range_(j);
      const double t_hi = q(j) + torque_range_(j);
      if (t_lo > r_hi) {
        // The environment holds the arm beyond q_max by more than K^-1 tau_max: torque wins.
        r_lo = r_hi = t_lo;
        lo_range = hi_range = BoundSource::torque;
        flags |= joint_range_conflict;
      } else if (t_hi < r_lo) {
        r_lo = r_hi = t_hi;
        lo_range = hi_range = BoundSource::torque;
        flags |= joint_range_conflict;
      } else {
        if (t_lo > r_lo) {
          r_lo = t_lo;
          lo_range = BoundSource::torque;
        }
        if (t_hi < r_hi) {
          r_hi = t_hi;
          hi_range = BoundSource::torque;
        }
      }
    }
    const Box box = position_box(q_v(j), r_lo, r_hi, lo_range, hi_range, limits_.velocity_max(j),
                                 limits_.acceleration_max(j), T);
    lower_(j) = box.lo;
    upper_(j) = box.hi;
    lower_source_[static_cast<std::size_t>(j)] = box.lo_source;
    upper_source_[static_cast<std::size_t>(j)] = box.hi_source;
    flags |= box.flags;
    flags_[static_cast<std::size_t>(j)] = flags;
  }

  if (!valid) {
    safe_.setZero();
    torque_lower_.setZero();
    torque_upper_.setZero();
    return;
  }

  // The safe command before the acceleration step bound.
  if (coupled_) {
    // Torque-reducing step, slowed down uniformly to respect v_max, then clamped into the box.
    double scale = 1.0;
    for (int j = 0; j < n; ++j) {
      safe_(j) = -reduction * (q_v(j) - q(j)) / T;
      const double speed = std::abs(safe_(j));
      if (speed > limits_.velocity_max(j))
        scale = std::min(scale, limits_.velocity_max(j) / speed);
    }
    for (int j = 0; j < n; ++j)
      safe_(j) = clamp_to(scale * safe_(j), lower_(j), upper_(j));
    // Rows: -tau_max - tau <= T K qd_v <= tau_max - tau, widened just enough to hold the safe
    // command (only needed where position safety or v_max forbids the full torque correction).
    product_.noalias() = torque_matrix_ * safe_;
    for (int i = 0; i < n; ++i) {
      torque_lower_(i) = std::min(-limits_.torque_max(i) - torque_(i), product_(i));
      torque_upper_(i) = std::max(limits_.torque_max(i) - torque_(i), product_(i));
    }
  } else {
    for (int j = 0; j < n; ++j)
      safe_(j) = clamp_to(0.0, lower_(j), upper_(j));
  }

  if (options_.acceleration_step_bound) {
    for (int j = 0; j < n; ++j) {
      if (!std::isfinite(qd_v_prev(j))) {
        flags_[static_cast<std::size_t>(j)] |= joint_invalid_input;
        continue;
      }
      double lo = lower_(j);
      double hi = upper_(j);
      if (apply_acceleration_step(lo, hi, lower_source_[static_cast<std::size_t>(j)],
                                  upper_source_[static_cast<std::size_t>(j)], qd_v_prev(j),
                                  limits_.acceleration_max(j), T)) {
        flags_[static_cast<std::size_t>(j)] |= joint_acceleration_relaxed;
      }
      lower_(j) = lo;
      upper_(j) = hi;
    }
    if (coupled_) {
      // Keep a common point of box and torque rows: the safe command clamped into the new box if
      // it still meets the rows, else the box is widened back to the safe command (torque
      // safety wins over the acceleration bound).
      for (int j = 0; j < n; ++j)
        torque_(j) = clamp_to(safe_(j), lower_(j), upper_(j));
      product_.noalias() = torque_matrix_ * torque_;
      bool meets_rows = true;
      for (int i = 0; i < n; ++i) {
        const double slack = 1e-12 * (1.0 + std::abs(product_(i)));
        if (product_(i) < torque_lower_(i) - slack || product_(i) > torque_upper_(i) + slack) {
          meets_rows = false;
        }
      }
      if (meets_rows) {
        safe_ = torque_;
      } else {
        for (int j = 0; j < n; ++j) {
          if (safe_(j) < lower_(j) || safe_(j) > upper_(j)) {
            flags_[static_cast<std::size_t>(j)] |= joint_acceleration_relaxed;
          }
          if (safe_(j) < lower_(j))
            lower_source_[static_cast<std::size_t>(j)] = BoundSource::torque;
          if (safe_(j) > upper_(j))
            upper_source_[static_cast<std::size_t>(j)] = BoundSource::torque;
          lower_(j) = std::min(lower_(j), safe_(j));
          upper_(j) = std::max(upper_(j), safe_(j));
        }
      }
    } else {
      for (int j = 0; j < n; ++j)
        safe_(j) = clamp_to(0.0, lower_(j), upper_(j));
    }
  }

  for (int j = 0; j < n; ++j)
    combined_ |= flags_[static_cast<std::size_t>(j)];
}

}  // namespace hitask
