// Joint-limit shaping (docs/resolver.md): the paper's formula, every edge case it is
// silent on, the coupled-stiffness torque rows, and a randomized fuzz of the invariants.
#include "hitask/core/joint_limit_shaping.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "allocation_counter.hpp"
#include "hitask/core/error.hpp"

namespace hitask {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double T = 0.002;

JointLimits one_joint(double q_max, double v_max, double a_max, double tau_max) {
  JointLimits limits = JointLimits::unlimited(1);
  limits.position_min(0) = -q_max;
  limits.position_max(0) = q_max;
  limits.velocity_max(0) = v_max;
  limits.acceleration_max(0) = a_max;
  limits.torque_max(0) = tau_max;
  return limits;
}

JointLimitShapingOptions options(bool acceleration_step = false) {
  JointLimitShapingOptions o;
  o.period = T;
  o.acceleration_step_bound = acceleration_step;
  return o;
}

// The discrete-time braking bound of the header, found by brute force: the largest v such that
// the steps v, v - aT, v - 2aT, ... (the last one cut at zero) cover at most d.
double braking(double a_max, double d) {
  const double step = a_max * T;
  const auto distance = [&](double v) {
    double total = 0.0;
    for (double s = v; s > 0.0; s -= step)
      total += T * s;
    return total;
  };
  double lo = 0.0;
  double hi = 10.0;  // rad/s, above every speed of these tests
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (distance(mid) <= d ? lo : hi) = mid;
  }
  return lo;
}

Eigen::VectorXd v1(double x) {
  return Eigen::VectorXd::Constant(1, x);
}

TEST(JointLimitShaping, MatchesThePaperFormulaInside) {
  // q_max 1 rad, v_max 0.5 rad/s, a_max 10 rad/s^2, tau_max 15 Nm, K = 200.
  JointLimitShaper shaper(one_joint(1.0, 0.5, 10.0, 15.0), Eigen::MatrixXd::Constant(1, 1, 200.0),
                          options());
  const double q = 0.9;
  const double q_v = 0.95;
  shaper.shape(v1(q), v1(q_v), v1(0.0));
  const double q_lo = std::max(-1.0, q - 15.0 / 200.0);
  const double q_hi = std::min(1.0, q + 15.0 / 200.0);
  const double lo = std::max({(q_lo - q_v) / T, -0.5, -braking(10.0, q_v - q_lo)});
  const double hi = std::min({(q_hi - q_v) / T, 0.5, braking(10.0, q_hi - q_v)});
  EXPECT_NEAR(shaper.lower()(0), lo, 1e-9);
  EXPECT_NEAR(shaper.upper()(0), hi, 1e-9);
  EXPECT_LE(shaper.lower()(0), 0.0);
  EXPECT_GE(shaper.upper()(0), 0.0);
  EXPECT_EQ(shaper.flags()[0], joint_inside);
  EXPECT_FALSE(shaper.has_torque_rows());
}

TEST(JointLimitShaping, BrakingBoundNearTheLimit) {
  JointLimitShaper shaper(one_joint(1.0, 5.0, 2.0, kInf), Eigen::MatrixXd::Constant(1, 1, 200.0),
                          options());
  shaper.shape(v1(0.99), v1(0.99), v1(0.0));
  EXPECT_NEAR(shaper.upper()(0), braking(2.0, 0.01), 1e-9);
  // Below sqrt(2 a d), the continuous-time bound, by about a T / 2.
  EXPECT_NEAR(shaper.upper()(0), std::sqrt(2 * 2.0 * 0.01) - 0.5 * 2.0 * T, 1e-4);
  // Exactly at the limit with no acceleration limit: zero, not NaN (inf * 0).
  JointLimitShaper no_accel(one_joint(1.0, 5.0, kInf, kInf), Eigen::MatrixXd::Constant(1, 1, 1.0),
                            options());
  no_accel.shape(v1(1.0), v1(1.0), v1(0.0));
  EXPECT_EQ(no_accel.upper()(0), 0.0);
  EXPECT_EQ(no_accel.lower()(0), -5.0);
}

TEST(JointLimitShaping, NoLimitsGiveAnInfiniteBoxNotNaN) {
  JointLimitShaper shaper(JointLimits::unlimited(3), Eigen::MatrixXd::Identity(3, 3),
                          options(true));
  shaper.shape(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(3), Eigen::VectorXd::Zero(3));
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(shaper.lower()(j), -kInf);
    EXPECT_EQ(shaper.upper()(j), kInf);
  }
}

TEST(JointLimitShaping, SetPointBelowThePositionRangeIsSteeredBackAtMostVmax) {
  JointLimitShaper shaper(one_joint(1.0, 0.5, 10.0, kInf), Eigen::MatrixXd::Constant(1, 1, 200.0),
                          options());
  // Far outside: the full return in one period would exceed v_max, so lo = v_max.
  shaper.shape(v1(-1.2), v1(-1.2), v1(0.0));
  EXPECT_DOUBLE_EQ(shaper.lower()(0), 0.5);
  EXPECT_GE(shaper.upper()(0), shaper.lower()(0));
  EXPECT_LE(shaper.upper()(0), 0.5);
  EXPECT_TRUE(shaper.flags()[0] & joint_outside_range);
  // Just outside: lo is the step that lands exactly on the limit.
  shaper.shape(v1(-1.0005), v1(-1.0005), v1(0.0));
  EXPECT_NEAR(shaper.lower()(0), 0.0005 / T, 1e-9);
  EXPECT_GE(shaper.upper()(0), shaper.lower()(0));
}

TEST(JointLimitShaping, SetPointAboveThePositionRange) {
  JointLimitShaper shaper(one_joint(1.0, 0.5, 10.0, kInf), Eigen::MatrixXd::Constant(1, 1, 200.0),
                          options());
  shaper.shape(v1(1.3), v1(1.3), v1(0.0));
  EXPECT_DOUBLE_EQ(shaper.upper()(0), -0.5);
  EXPECT_LE(shaper.lower()(0), shaper.upper()(0));
  EXPECT_GE(shaper.lower()(0), -0.5);
}

TEST(JointLimitShaping, ContactPushedTheArmPastTheTorqueLimit) {
  // tau_max 5 Nm, K 200: the set point may be at most 0.025 rad from q. A contact pushed q to
  // 0.1 while q_v = 0.2: tau = 20 Nm > 5. The box must reduce the deflection.
  JointLimitShaper shaper(one_joint(2.0, 0.5, 10.0, 5.0), Eigen::MatrixXd::Constant(1, 1, 200.0),
                          options());
  shaper.shape(v1(0.1), v1(0.2), v1(0.0));
  EXPECT_TRUE(shaper.flags()[0] & joint_outside_range);
  EXPECT_DOUBLE_EQ(shaper.upper()(0), -0.5);  // back towards q at v_max
  EXPECT_LE(shaper.lower()(0), shaper.upper()(0));
  // Slightly past: the step lands exactly on q + tau_max / K.
  shaper.shape(v1(0.1), v1(0.1 + 0.025 + 0.0004), v1(0.0));
  EXPECT_NEAR(shaper.upper()(0), -0.0004 / T, 1e-9);
  const double next = 0.1 + 0.025 + 0.0004 + T * shaper.upper()(0);
  EXPECT_NEAR(200.0 * (next - 0.1), 5.0, 1e-9);
}

TEST(JointLimitShaping, TorqueRangeBeyondThePositionRangeTorqueWins) {
  // q = 1.2 (held by the environment beyond q_max = 1), tau_max / K = 0.05: the torque range
  // [1.15, 1.25] misses [-1, 1]. The torque limit wins: the set point goes to 1.15.
  JointLimitShaper shaper(one_joint(1.0, 0.5, 10.0, 10.0), Eigen::MatrixXd::Constant(1, 1, 200.0),
                          options());
  shaper.shape(v1(1.2), v1(1.0), v1(0.0));
  EXPECT_TRUE(shaper.flags()[0] & joint_range_conflict);
  EXPECT_TRUE(shaper.flags()[0] & joint_outside_range);
  EXPECT_LE(shaper.lower()(0), shaper.upper()(0));
  EXPECT_GT(shaper.lower()(0), 0.0);
  EXPECT_LE(shaper.lower()(0), 0.5);
  // Already at the collapsed point: the box is (close to) zero, not empty.
  shaper.shape(v1(1.2), v1(1.15), v1(0.0));
  EXPECT_LE(shaper.lower()(0), shaper.upper()(0));
  EXPECT_NEAR(shaper.lower()(0), 0.0, 1e-9);
}

TEST(JointLimitShaping, AccelerationStepBoundIntersects) {
  JointLimitShaper shaper(one_joint(1.0, 0.5, 10.0, kInf), Eigen::MatrixXd::Constant(1, 1, 200.0),
                          options(true));
  shaper.shape(v1(0.0), v1(0.0), v1(0.1));
  EXPECT_NEAR(shaper.lower()(0), 0.1 - 10.0 * T, 1e-15);
  EXPECT_NEAR(shaper.upper()(0), 0.1 + 10.0 * T, 1e-15);
  EXPECT_FALSE(shaper.flags()[0] & joint_acceleration_relaxed);
}

TEST(JointLimitShaping, PositionSafetyWinsOverTheAccelerationStep) {
  // Moving at 0.5 rad/s, 0.0001 rad before the limit: braking needs more than a_max T per step.
  JointLimitShaper shaper(one_joint(1.0, 0.5, 10.0, kInf), Eigen::MatrixXd::Constant(1, 1, 200.0),
                          options(true));
  shaper.shape(v1(0.9999), v1(0.9999), v1(0.5));
  EXPECT_LE(shaper.lower()(0), shaper.upper()(0));
  EXPECT_TRUE(shaper.flags()[0] & joint_acceleration_relaxed);
  // The box is the point nearest to the acceleration interval that keeps the limit.
  EXPECT_NEAR(shaper.upper()(0), std::min(0.0001 / T, braking(10.0, 0.0001)), 1e-9);
  EXPECT_DOUBLE_EQ(shaper.lower()(0), shaper.upper()(0));
  EXPECT_LE(0.9999 + T * shaper.upper()(0), 1.0 + 1e-15);
}

// The braking bound and the acceleration step agree: a joint driven at its upper bound every
// cycle, from full speed until it rests at its limit, never needs a step larger than a_max T.
TEST(JointLimitShaping, BrakingAlongTheBoundStopsAtTheLimitWithinTheAccelerationStep) {
  for (const double a_max : {10.0, 17.45, 300.0}) {
    JointLimitShaper shaper(one_joint(1.0, 0.5, a_max, kInf),
                            Eigen::MatrixXd::Constant(1, 1, 200.0), options(true));
    double q_v = 0.0;
    double qd = 0.5;
    int cycles = 0;
    for (; cycles < 5000 && (qd > 1e-12 || q_v < 1.0 - 1e-12); ++cycles) {
      shaper.shape(v1(q_v), v1(q_v), v1(qd));
      ASSERT_FALSE(shaper.flags()[0] & joint_acceleration_relaxed)
          << "a_max " << a_max << " at q_v " << q_v << ", qd " << qd;
      qd = shaper.upper()(0);
      q_v += T * qd;
      ASSERT_LE(q_v, 1.0 + 1e-12);
    }
    EXPECT_NEAR(q_v, 1.0, 1e-9) << "a_max " << a_max;
    EXPECT_LT(cycles, 5000);
  }
}

TEST(JointLimitShaping, NonFiniteInputGivesAZeroBox) {
  JointLimitShaper shaper(one_joint(1.0, 0.5, 10.0, 5.0), Eigen::MatrixXd::Constant(1, 1, 200.0),
                          options(true));
  shaper.shape(v1(std::nan("")), v1(0.0), v1(0.0));
  EXPECT_EQ(shaper.lower()(0), 0.0);
  EXPECT_EQ(shaper.upper()(0), 0.0);
  EXPECT_TRUE(shaper.combined_flags() & joint_invalid_input);
  // A non-finite previous command only disables the acceleration step.
  shaper.shape(v1(0.0), v1(0.0), v1(kInf));
  EXPECT_LT(shaper.lower()(0), 0.0);
  EXPECT_GT(shaper.upper()(0), 0.0);
}

TEST(JointLimitShaping, SetupRejectsMisuse) {
  const JointLimits limits = one_joint(1.0, 0.5, 10.0, 5.0);
  JointLimitShapingOptions bad = options();
  bad.period = 0.0;
  EXPECT_THROW(JointLimitShaper(limits, Eigen::MatrixXd::Constant(1, 1, 200.0), bad),
               InvalidArgument);
  EXPECT_THROW(JointLimitShaper(limits, Eigen::MatrixXd::Constant(1, 1, -1.0), options()),
               InvalidArgument);
  EXPECT_THROW(JointLimitShaper(limits, Eigen::MatrixXd::Identity(2, 2), options()),
               InvalidArgument);
}

Eigen::MatrixXd coupled_stiffness(int n) {
  Eigen::MatrixXd K = 200.0 * Eigen::MatrixXd::Identity(n, n);
  for (int i = 0; i + 1 < n; ++i)
    K(i, i + 1) = K(i + 1, i) = 40.0;
  return K;
}

TEST(JointLimitShaping, CoupledStiffnessGivesTorqueRows) {
  const int n = 3;
  JointLimits limits = JointLimits::unlimited(n);
  limits.position_min.setConstant(-2.0);
  limits.position_max.setConstant(2.0);
  limits.velocity_max.setConstant(1.0);
  limits.torque_max.setConstant(5.0);
  const Eigen::MatrixXd K = coupled_stiffness(n);
  JointLimitShaper shaper(limits, K, options());
  ASSERT_TRUE(shaper.has_torque_rows());
  EXPECT_EQ(shaper.torque_row_count(), n);
  EXPECT_TRUE(shaper.torque_matrix().isApprox(T * K));
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd q_v(n);
  q_v << 0.01, -0.005, 0.0;
  shaper.shape(q, q_v, Eigen::VectorXd::Zero(n));
  const Eigen::VectorXd tau = K * (q_v - q);
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(shaper.torque_lower()(i), -5.0 - tau(i), 1e-12);
    EXPECT_NEAR(shaper.torque_upper()(i), 5.0 - tau(i), 1e-12);
  }
  EXPECT_TRUE(shaper.safe_command().isZero());
  // The box carries no torque term: it is the position/velocity box.
  EXPECT_DOUBLE_EQ(shaper.upper()(0), 1.0);
  // Torque exceeded far beyond what one step at v_max can correct: the safe command reduces
  // every torque, at no more than v_max.
  q_v << 0.1, -0.05, 0.02;
  shaper.shape(q, q_v, Eigen::VectorXd::Zero(n));
  const Eigen::VectorXd tau_before = K * (q_v - q);
  const Eigen::VectorXd next = q_v + T * shaper.safe_command();
  const Eigen::VectorXd next_tau = K * (next - q);
  const Eigen::VectorXd product = shaper.torque_matrix() * shaper.safe_command();
  for (int i = 0; i < n; ++i) {
    EXPECT_GE(product(i), shaper.torque_lower()(i) - 1e-12);
    EXPECT_LE(product(i), shaper.torque_upper()(i) + 1e-12);
    EXPECT_LE(std::abs(shaper.safe_command()(i)), 1.0 + 1e-12);
    EXPECT_LT(std::abs(next_tau(i)), std::abs(tau_before(i)) + 1e-9);
  }
}

// Randomized: limits, stiffness (diagonal and coupled), states inside and outside, previous
// commands; checks every invariant of docs/resolver.md.
TEST(JointLimitShaping, FuzzNeverNaNNeverEmptyAndSafe) {
  std::mt19937 rng(20260101);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 7;
  int outside_seen = 0;
  int conflicts_seen = 0;
  int relaxed_seen = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    JointLimits limits = JointLimits::unlimited(n);
    for (int j = 0; j < n; ++j) {
      const double q_max = 0.2 + 2.0 * u(rng);
      limits.position_min(j) = -q_max;
      limits.position_max(j) = q_max;
      limits.velocity_max(j) = u(rng) < 0.1 ? kInf : 0.05 + 2.0 * u(rng);
      limits.acceleration_max(j) = u(rng) < 0.1 ? kInf : 0.5 + 20.0 * u(rng);
      limits.torque_max(j) = u(rng) < 0.1 ? kInf : 1.0 + 50.0 * u(rng);
    }
    const bool coupled = trial % 3 == 0;
    const Eigen::MatrixXd K =
        coupled ? coupled_stiffness(n)
                : Eigen::MatrixXd((50.0 + 400.0 * u(rng)) * Eigen::VectorXd::Ones(n).asDiagonal());
    const bool acceleration_step = trial % 2 == 0;
    JointLimitShaper shaper(limits, K, options(acceleration_step));
    Eigen::VectorXd q(n), q_v(n), prev(n);
    for (int j = 0; j < n; ++j) {
      const double range = limits.position_max(j);
      q(j) = (2.0 * u(rng) - 1.0) * range * 1.3;
      const double deflection =
          (2.0 * u(rng) - 1.0) * std::min(0.3, 2.0 * limits.torque_max(j) / K(j, j));
      q_v(j) = u(rng) < 0.1 ? limits.position_max(j) : q(j) + deflection;
      prev(j) = (2.0 * u(rng) - 1.0) * 2.0;
    }
    shaper.shape(q, q_v, prev);
    const Eigen::VectorXd& lo = shaper.lower();
    const Eigen::VectorXd& hi = shaper.upper();
    const Eigen::VectorXd& safe = shaper.safe_command();
    for (int j = 0; j < n; ++j) {
      ASSERT_FALSE(std::isnan(lo(j)));
      ASSERT_FALSE(std::isnan(hi(j)));
      ASSERT_LE(lo(j), hi(j)) << "trial " << trial << " joint " << j;
      ASSERT_GE(safe(j), lo(j));
      ASSERT_LE(safe(j), hi(j));
      const std::uint8_t f = shaper.flags()[static_cast<std::size_t>(j)];
      outside_seen += (f & joint_outside_range) ? 1 : 0;
      conflicts_seen += (f & joint_range_conflict) ? 1 : 0;
      relaxed_seen += (f & joint_acceleration_relaxed) ? 1 : 0;
      // Never faster than v_max (the return to the range included).
      ASSERT_LE(std::abs(lo(j)), limits.velocity_max(j) * (1.0 + 1e-12)) << "trial " << trial;
      ASSERT_LE(std::abs(hi(j)), limits.velocity_max(j) * (1.0 + 1e-12)) << "trial " << trial;
      // The allowed position range of this joint (torque part only for a diagonal K).
      double r_lo = limits.position_min(j);
      double r_hi = limits.position_max(j);
      if (!coupled) {
        r_lo = std::max(r_lo, q(j) - limits.torque_max(j) / K(j, j));
        r_hi = std::min(r_hi, q(j) + limits.torque_max(j) / K(j, j));
      }
      if (r_lo <= r_hi && q_v(j) >= r_lo && q_v(j) <= r_hi) {
        // Inside: the next set point stays inside, whatever qd_v in the box is chosen.
        ASSERT_GE(q_v(j) + T * lo(j), r_lo - 1e-12) << "trial " << trial << " joint " << j;
        ASSERT_LE(q_v(j) + T * hi(j), r_hi + 1e-12) << "trial " << trial << " joint " << j;
        if (!acceleration_step) {
          ASSERT_LE(lo(j), 0.0);
          ASSERT_GE(hi(j), 0.0);
        }
      } else if (r_lo <= r_hi && q_v(j) < r_lo) {
        ASSERT_GT(lo(j), 0.0);                        // steered back, never further out
        ASSERT_LE(q_v(j) + T * hi(j), r_hi + 1e-12);  // never overshoots the range's far end
        if (!acceleration_step) {
          ASSERT_LE(q_v(j) + T * lo(j), r_lo + 1e-12);
        }
      } else if (r_lo <= r_hi && q_v(j) > r_hi) {
        ASSERT_LT(hi(j), 0.0);
        ASSERT_GE(q_v(j) + T * lo(j), r_lo - 1e-12);
        if (!acceleration_step) {
          ASSERT_GE(q_v(j) + T * hi(j), r_hi - 1e-12);
        }
      }
    }
    if (coupled) {
      const Eigen::VectorXd product = shaper.torque_matrix() * safe;
      for (int i = 0; i < n; ++i) {
        ASSERT_FALSE(std::isnan(shaper.torque_lower()(i)));
        ASSERT_FALSE(std::isnan(shaper.torque_upper()(i)));
        ASSERT_GE(product(i), shaper.torque_lower()(i) - 1e-9);
        ASSERT_LE(product(i), shaper.torque_upper()(i) + 1e-9);
      }
    }
  }
  EXPECT_GT(outside_seen, 100);
  EXPECT_GT(conflicts_seen, 10);
  EXPECT_GT(relaxed_seen, 10);
}

TEST(JointLimitShaping, ShapeDoesNotAllocate) {
  JointLimits limits = JointLimits::unlimited(7);
  limits.torque_max.setConstant(10.0);
  limits.acceleration_max.setConstant(17.0);
  JointLimitShaper diagonal(limits, 200.0 * Eigen::MatrixXd::Identity(7, 7), options(true));
  JointLimitShaper coupled(limits, coupled_stiffness(7), options(true));
  Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  Eigen::VectorXd q_v = Eigen::VectorXd::Constant(7, 0.01);
  Eigen::VectorXd prev = Eigen::VectorXd::Zero(7);
  test::AllocationScope scope;
  for (int i = 0; i < 1000; ++i) {
    q(i % 7) += 1e-4;
    diagonal.shape(q, q_v, prev);
    coupled.shape(q, q_v, prev);
  }
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace hitask
