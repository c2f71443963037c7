// The paper's experiments, run (shortened where that suffices) on the simulated arm and checked
// against what the paper describes. Each threshold says why it is what it is.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "experiment.hpp"

namespace hitask::app {
namespace {

std::string scenario(const std::string& name) {
  return std::string(HITASK_SOURCE_DIR) + "/scenarios/" + name + ".yaml";
}

double max_abs(const std::vector<double>& v, std::size_t from = 0) {
  double m = 0.0;
  for (std::size_t i = from; i < v.size(); ++i)
    m = std::max(m, std::abs(v[i]));
  return m;
}

// Standard deviation of the cycle-to-cycle change of a series: how much a command chatters.
double step_spread(const std::vector<double>& v, std::size_t from) {
  std::vector<double> d;
  for (std::size_t i = from + 1; i < v.size(); ++i)
    d.push_back(v[i] - v[i - 1]);
  const double mean = std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
  double ss = 0.0;
  for (double x : d)
    ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(d.size()));
}

double qd_spread(const RunLog& log, std::size_t from) {
  double worst = 0.0;
  for (int j = 1; j <= log.dof; ++j) {
    worst = std::max(worst, step_spread(log.series("qd_v_" + std::to_string(j)), from));
  }
  return worst;
}

// Largest deviation of any joint's qd_v sample from the mean of its two neighbours, from row
// `from` on: a one-cycle spike in an otherwise smooth command.
double max_kink(const RunLog& log, std::size_t from) {
  double worst = 0.0;
  for (int j = 1; j <= log.dof; ++j) {
    const std::vector<double> qd = log.series("qd_v_" + std::to_string(j));
    for (std::size_t i = std::max<std::size_t>(from, 1); i + 1 < qd.size(); ++i)
      worst = std::max(worst, std::abs(qd[i] - 0.5 * (qd[i - 1] + qd[i + 1])));
  }
  return worst;
}

// The hard top level: checked on what the robot actually saw.
//  - q_v within the position limits: the shaping bounds q_v + T qd_v exactly (1e-9 rad slack
//    for rounding).
//  - |qd_v| <= v_max: a bound of every level QP, so only solver tolerance (1e-7 rad/s).
//  - |K (q_v - q)| <= tau_max: the shaping bounds the torque for the q measured at the start of
//    the cycle; during the 2 ms the arm moves under the spring and mostly towards q_v, but a
//    contact can push it back. 2 % of the limit covers that within one period.
//  - |qd_v - qd_v_prev| <= a_max T (the acceleration limit; the run starts at rest): a bound of
//    every level QP, so solver tolerance again. A cycle in which position or torque safety
//    overrode it is counted by the run (acceleration_overrides); the paper's scenarios have none.
void expect_limits_held(const RunLog& log) {
  ASSERT_EQ(log.acceleration_overrides.size(), static_cast<std::size_t>(log.dof));
  for (int j = 0; j < log.dof; ++j) {
    const std::string idx = std::to_string(j + 1);
    const std::vector<double> qd = log.series("qd_v_" + idx);
    const double step_max = log.limits.acceleration_max(j) * log.period;
    int over = 0;
    double worst = 0.0;
    for (std::size_t i = 0; i < qd.size(); ++i) {
      const double step = std::abs(qd[i] - (i == 0 ? 0.0 : qd[i - 1]));
      worst = std::max(worst, step);
      over += step > step_max + 1e-7 ? 1 : 0;
    }
    EXPECT_EQ(over, log.acceleration_overrides[static_cast<std::size_t>(j)])
        << "joint " << idx << ": largest step " << worst << " rad/s, bound " << step_max;
    EXPECT_EQ(log.acceleration_overrides[static_cast<std::size_t>(j)], 0) << "joint " << idx;
    const std::vector<double> q_v = log.series("q_v_" + idx);
    const auto [lo, hi] = std::minmax_element(q_v.begin(), q_v.end());
    EXPECT_GE(*lo, log.limits.position_min(j) - 1e-9) << "joint " << idx;
    EXPECT_LE(*hi, log.limits.position_max(j) + 1e-9) << "joint " << idx;
    EXPECT_LE(max_abs(log.series("qd_v_" + idx)), log.limits.velocity_max(j) + 1e-7)
        << "joint " << idx;
    EXPECT_LE(max_abs(log.series("tau_" + idx)), 1.02 * log.limits.torque_max(j))
        << "joint " << idx;
  }
}

std::size_t row_at(const RunLog& log, double t) {
  return std::min(log.rows.size() - 1, static_cast<std::size_t>(std::lround(t / log.period)));
}

// Time at which |y| of the physical tool first stays below `tol`.
double settle_time_y(const RunLog& log, double tol) {
  const std::vector<double> y = log.series("p_y");
  for (std::size_t i = y.size(); i-- > 0;) {
    if (std::abs(y[i]) > tol)
      return static_cast<double>(i + 1) * log.period;
  }
  return 0.0;
}

TEST(Table2, ForceBandHoldsTheArmAtTheWallWhileYAndZConverge) {
  RunOverrides shortened;
  shortened.duration = 8.0;  // contact happens at about 3.5 s, steady well before 8 s
  const RunLog log = run_experiment(scenario("table2_point_to_point"), shortened);
  expect_limits_held(log);
  EXPECT_EQ(log.failed_cycles, 0);

  const std::size_t steady = row_at(log, 6.0);
  const std::vector<double> h = log.series("h_fx");
  const std::vector<double> h_true = log.series("h_true_fx");
  for (std::size_t i = steady; i < log.rows.size(); ++i) {
    // The force band [5, 10] N, with 0.05 N for the rate-bound discretization.
    EXPECT_GE(h[i], 5.0 - 0.05);
    EXPECT_LE(h[i], 10.0 + 0.05);
    // The estimate is the real contact force at rest (within 2 %).
    EXPECT_NEAR(h[i], h_true[i], 0.2);
  }
  // The wall is at x = 0.70 m: the tool touches it (force > 5 N) and stops within the contact
  // spring's compression at 10 N (2 mm), short of the goal x = 0.8 m.
  const double x = log.value(log.rows.size() - 1, "p_x");
  EXPECT_GT(x, 0.69);
  EXPECT_LT(x, 0.705);
  // Contact came before x could reach 0.8.
  EXPECT_LT(max_abs(log.series("p_x")), 0.8);
  // y converges to its target; z converges to within 15 mm: the x row, which cannot be met,
  // still pulls on z through the arm's coupled Cartesian stiffness (the force row blocks the
  // direction that would load the wall), a bias that vanishes without the x row (Fig5 test).
  EXPECT_LT(std::abs(log.value(log.rows.size() - 1, "p_v_y")), 2e-3);
  EXPECT_LT(std::abs(log.value(log.rows.size() - 1, "p_v_z") - 0.3), 15e-3);
  // Orientation held (priority 2). While the joints accelerate from rest (the first 0.85 s) the
  // force task above it uses the acceleration window of every joint to raise the lag force
  // towards its band, and the orientation error grows to about 1.2 mrad; from then on it stays
  // below 0.1 mrad.
  const std::size_t accelerated = row_at(log, 1.0);
  for (const char* axis : {"orientation.rx", "orientation.ry", "orientation.rz"}) {
    const std::vector<double> o = log.series(axis);
    EXPECT_LT(max_abs(o), 2e-3);
    EXPECT_LT(max_abs(o, accelerated), 1e-4);
  }
  // At rest against the wall the command is smooth: no one-cycle spikes. With frozen rows
  // widened by an absolute 1e-9, the joint-centring level took the arm's self-motion in some
  // cycles and not in others (spikes of 0.02 to 0.06 rad/s from t = 5.3 s); with the margin
  // scaled like the solver's tolerance the largest deviation is about 2e-5 rad/s.
  EXPECT_LT(max_kink(log, row_at(log, 4.5)), 1e-3);
}

TEST(Table2, FiveNewtonMetreLimitBindsAndSlowsTheMotion) {
  RunOverrides shortened;
  shortened.duration = 8.0;  // y settles in both runs; the 5 Nm arm rests at the wall from 6 s
  const RunLog fast = run_experiment(scenario("table2_point_to_point"), shortened);
  const RunLog slow = run_experiment(scenario("table2_point_to_point_5nm"), shortened);
  expect_limits_held(slow);
  // The limit binds: some joint's torque reaches 98 % of 5 Nm.
  double peak = 0.0;
  for (int j = 1; j <= slow.dof; ++j)
    peak = std::max(peak, max_abs(slow.series("tau_" + std::to_string(j))));
  EXPECT_GT(peak, 0.98 * 5.0);
  // And it is the bottleneck: the 15 Nm run uses more than 5 Nm somewhere.
  double fast_peak = 0.0;
  for (int j = 1; j <= fast.dof; ++j)
    fast_peak = std::max(fast_peak, max_abs(fast.series("tau_" + std::to_string(j))));
  EXPECT_GT(fast_peak, 6.0);
  // The command no longer chatters once the arm rests against the wall (from 6 s; the
  // alternation at the acceleration bound between 2.8 s and 5.6 s is described in
  // docs/experiments.md, and the acceleration bound caps its steps above).
  double rest_step = 0.0;
  for (int j = 1; j <= slow.dof; ++j) {
    const std::vector<double> qd = slow.series("qd_v_" + std::to_string(j));
    for (std::size_t i = row_at(slow, 6.0); i < qd.size(); ++i)
      rest_step = std::max(rest_step, std::abs(qd[i] - qd[i - 1]));
  }
  EXPECT_LT(rest_step, 1e-3) << "largest step of qd_v at rest, rad/s";
  // Slower: y needs at least 20 % longer to settle within 1 cm.
  const double t_fast = settle_time_y(fast, 0.01);
  const double t_slow = settle_time_y(slow, 0.01);
  EXPECT_GT(t_slow, 1.2 * t_fast) << "15 Nm: " << t_fast << " s, 5 Nm: " << t_slow << " s";
}

TEST(Fig4, ForearmRollReachesItsLimitAndTheRestOfTheTaskIsCompletedWithoutIt) {
  RunOverrides shortened;
  shortened.duration = 7.0;  // the limit event at about 3.4 s, every task settled by 6 s
  const RunLog log = run_experiment(scenario("fig4_joint_limit"), shortened);
  expect_limits_held(log);
  EXPECT_EQ(log.failed_cycles, 0);
  // Joint 5 (KUKA's A4) reaches its -120 deg limit between 3 and 4 s (the paper: about 3.5 s)
  // and stays there: within 2 % of its range's half-width to the end.
  const std::vector<double> q5 = log.series("q_norm_5");
  std::size_t reached = q5.size();
  for (std::size_t i = 0; i < q5.size() && reached == q5.size(); ++i) {
    if (q5[i] <= -0.99)
      reached = i;
  }
  ASSERT_LT(reached, q5.size()) << "joint 5 never reached its limit";
  const double t_reached = static_cast<double>(reached) * log.period;
  EXPECT_GT(t_reached, 3.0);
  EXPECT_LT(t_reached, 4.0);
  for (std::size_t i = reached; i < q5.size(); ++i)
    ASSERT_LT(q5[i], -0.98) << "joint 5 left its limit at t = " << log.rows[i][0];
  // No other joint is at a limit; the rest of the task is completed with those six.
  const std::size_t end = log.rows.size() - 1;
  for (int j = 1; j <= log.dof; ++j) {
    if (j != 5) {
      EXPECT_LT(std::abs(log.value(end, "q_norm_" + std::to_string(j))), 0.9) << "joint " << j;
    }
  }
  for (const char* axis : {"orientation.rx", "orientation.ry", "orientation.rz"})
    EXPECT_LT(std::abs(log.value(end, axis)), 1e-4);
  EXPECT_GE(log.value(end, "h_fx"), 5.0 - 0.05);  // force in its band, at the wall
  EXPECT_LE(log.value(end, "h_fx"), 10.0 + 0.05);
  EXPECT_NEAR(log.value(end, "h_true_fx"), log.value(end, "h_fx"), 0.2);
  EXPECT_LT(max_abs(log.series("p_x")), 0.8);
  EXPECT_LT(std::abs(log.value(end, "p_v_y")), 5e-3);
  EXPECT_LT(std::abs(log.value(end, "p_v_z") - 0.3), 2e-2);
}

TEST(Table3, CupStaysLevelAndInItsBoxWhileTheArmYields) {
  RunOverrides shortened;
  shortened.duration = 6.0;  // the first push (+x, 1 s to 5 s) and the release after it
  const RunLog log = run_experiment(scenario("table3_cup_holding"), shortened);
  expect_limits_held(log);
  EXPECT_EQ(log.failed_cycles, 0);
  // The cup stays level (priority 1): orientation error below 1 mrad.
  for (const char* axis : {"orientation.rx", "orientation.ry", "orientation.rz"})
    EXPECT_LT(max_abs(log.series(axis)), 1e-3);
  // The virtual tool stays inside the box (priority 2), within 1 mm of rate-bound overshoot.
  const double lo[] = {0.2, 0.2, 0.4};
  const double hi[] = {0.5, 0.5, 0.7};
  const char* axis[] = {"p_v_x", "p_v_y", "p_v_z"};
  for (int a = 0; a < 3; ++a) {
    const std::vector<double> p = log.series(axis[a]);
    EXPECT_GE(*std::min_element(p.begin(), p.end()), lo[a] - 1e-3) << axis[a];
    EXPECT_LE(*std::max_element(p.begin(), p.end()), hi[a] + 1e-3) << axis[a];
  }
  // The arm yields: under the 25 N push it moves at least 10 cm towards +x, to the box face.
  const double x0 = log.value(0, "p_v_x");
  const double x_push = log.value(row_at(log, 4.5), "p_v_x");
  EXPECT_GT(x_push - x0, 0.1);
  // Once the push is gone (5 s on) the joint torques return to zero (the lowest-priority task):
  // the arm rests where the push left it instead of springing back.
  for (int j = 1; j <= log.dof; ++j) {
    EXPECT_LT(std::abs(log.value(log.rows.size() - 1, "tau_" + std::to_string(j))), 0.05);
  }
}

TEST(Fig5, RhoZeroIsUnsteadyAndRemovingTheXRowMakesItSteady) {
  RunOverrides shortened;
  shortened.duration = 6.0;  // contact at about 3.5 s; the chatter, if any, starts before
  const RunLog regularized = run_experiment(scenario("table2_point_to_point"), shortened);
  const RunLog rho0 = run_experiment(scenario("fig5_rho0"), shortened);
  const RunLog no_x = run_experiment(scenario("fig5_rho0_no_x"), shortened);
  for (const RunLog* log : {&rho0, &no_x})
    expect_limits_held(*log);
  const std::size_t from = row_at(regularized, 4.0);
  const double s_reg = qd_spread(regularized, from);
  const double s_rho0 = qd_spread(rho0, from);
  const double s_no_x = qd_spread(no_x, from);
  // Steady runs change qd_v by well under 0.1 mrad/s per cycle; the unsteady one bounces
  // between the ends of its acceleration window (a_max T = 0.035 rad/s) from cycle to cycle. A
  // factor of 10 separates them with a wide margin.
  EXPECT_GT(s_rho0, 10.0 * s_reg) << "rho=0: " << s_rho0 << ", rho=0.01: " << s_reg;
  EXPECT_GT(s_rho0, 10.0 * s_no_x) << "rho=0: " << s_rho0 << ", no x row: " << s_no_x;
  // Without the x row, y and z converge exactly.
  EXPECT_LT(std::abs(no_x.value(no_x.rows.size() - 1, "p_v_y")), 2e-3);
  EXPECT_LT(std::abs(no_x.value(no_x.rows.size() - 1, "p_v_z") - 0.3), 2e-3);
}

TEST(Run, IsDeterministic) {
  RunOverrides shortened;
  shortened.duration = 0.5;
  const RunLog a = run_experiment(scenario("table3_cup_holding"), shortened);
  const RunLog b = run_experiment(scenario("table3_cup_holding"), shortened);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  const int skip_from = a.column("qp_us");  // timings differ run to run
  for (std::size_t r = 0; r < a.rows.size(); ++r) {
    for (int c = 0; c < skip_from; ++c) {
      ASSERT_EQ(a.rows[r][static_cast<std::size_t>(c)], b.rows[r][static_cast<std::size_t>(c)])
          << a.columns[static_cast<std::size_t>(c)] << " at row " << r;
    }
  }
}

TEST(Run, OverridesReplaceTheFileValues) {
  RunOverrides o;
  o.duration = 0.1;
  o.rho = 0.5;
  o.solver = "active_set";
  const RunLog log = run_experiment(scenario("table3_cup_holding"), o);
  EXPECT_EQ(log.rows.size(), 50u);
  EXPECT_EQ(log.rho, 0.5);
  o.solver = "no_such_solver";
  try {
    run_experiment(scenario("table3_cup_holding"), o);
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_solver"), std::string::npos) << e.what();
  }
}

// Two arms in one cascade (scenarios/dual_arm_decoupled.yaml): each arm moves as in its own
// single-arm run. The arms share no joint, row or contact, so the cascade separates; what remains
// is the last level of each arm, whose QP under seven nearly dependent frozen rows determines the
// redundant joints only to about the solver's tolerance times its multipliers (~1e6): the runs
// drift apart there by a few 1e-5 rad (docs/experiments.md, "Two arms in one cascade").
TEST(Scenario, DualArmDecoupledMovesEachArmAsItsSingleArmRun) {
  RunOverrides shortened;
  shortened.duration = 8.0;  // the left arm's contact at about 3.5 s, both right pushes started
  const RunLog dual = run_experiment(scenario("dual_arm_decoupled"), shortened);
  const RunLog left = run_experiment(scenario("table2_point_to_point"), shortened);
  const RunLog right = run_experiment(scenario("table3_cup_holding"), shortened);
  ASSERT_EQ(dual.dof, 14);
  ASSERT_EQ(dual.rows.size(), left.rows.size());
  ASSERT_EQ(dual.failed_cycles, 0);
  double worst_left = 0.0, worst_right = 0.0;
  for (int j = 1; j <= 7; ++j) {
    const std::vector<double> a = dual.series("q_v_" + std::to_string(j));
    const std::vector<double> b = left.series("q_v_" + std::to_string(j));
    const std::vector<double> c = dual.series("q_v_" + std::to_string(j + 7));
    const std::vector<double> d = right.series("q_v_" + std::to_string(j));
    for (std::size_t r = 0; r < a.size(); ++r) {
      worst_left = std::max(worst_left, std::abs(a[r] - b[r]));
      worst_right = std::max(worst_right, std::abs(c[r] - d[r]));
    }
  }
  EXPECT_LE(worst_left, 2e-4) << "rad";
  EXPECT_LE(worst_right, 2e-4) << "rad";
  // The left arm still stops at the wall with its force in the band.
  const std::vector<double> fx = dual.series("left_contact_force.fx");
  EXPECT_GE(fx.back(), 5.0 - 0.05);
  EXPECT_LE(fx.back(), 10.0 + 0.05);
}

}  // namespace
}  // namespace hitask::app
