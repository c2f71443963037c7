// The conflict attribution on the paper's runs: its invariants in every cycle, the Table II
// contact phase re-computed independently from a recording (column-pivoted QR instead of the
// analyzer's Gram-Schmidt), summary.json, and the what-if re-solves of replay --explain.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/QR>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <tuple>

#include "experiment.hpp"
#include "explain.hpp"
#include "hitask/core/error.hpp"
#include "hitask/core/resolver.hpp"
#include "hitask/robots/kdl_robot.hpp"
#include "hitask/solvers/registry.hpp"
#include "hitask/tasks/builtin_tasks.hpp"
#include "qp_replay.hpp"
#include "summary_json.hpp"

namespace hitask::app {
namespace {

std::string scenario(const std::string& name) {
  return std::string(HITASK_SOURCE_DIR) + "/scenarios/" + name + ".yaml";
}

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("hitask_conflict_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// Every unmet task in every cycle of the whole Table II and Table III runs: shares in [0, 1]
// summing to one.
TEST(ConflictRun, SharesPartitionEveryUnmetTaskInEveryCycleOfTableIIAndTableIII) {
  for (const char* name : {"table2_point_to_point", "table3_cup_holding"}) {
    SCOPED_TRACE(name);
    const RunLog log = run_experiment(scenario(name));
    EXPECT_TRUE(log.diagnosed);
    EXPECT_GT(log.share_bounds.attributions, 1000);
    EXPECT_LE(log.share_bounds.worst_sum_error, 1e-9);
    EXPECT_GE(log.share_bounds.smallest, 0.0);
    EXPECT_LE(log.share_bounds.largest, 1.0 + 1e-12);
  }
}

// The LBR IV stretched straight up (q = 0): no joint moves the tool point along the arm, so a
// position task asking to go higher is unmet along an unreachable direction, and nothing else.
TEST(ConflictRun, MotionAlongTheStretchedArmIsUnreachable) {
  KdlRobot robot = KdlRobot::builtin("lbr4");
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(7);
  Pose tool;
  robot.forward_kinematics(q, tool);
  CartesianPoseTask up("up");
  up.set_subspace(Eigen::MatrixXd::Identity(6, 6).topRows(3));
  up.set_target(tool.position + Eigen::Vector3d(0.0, 0.0, 0.1));
  std::vector<Task*> stack{&up};
  ResolverOptions options;
  options.diagnose_conflicts = true;
  Resolver resolver(robot, 200.0 * Eigen::MatrixXd::Identity(7, 7), stack,
                    make_backend("active_set"), options);
  Eigen::VectorXd qd(7);
  const ResolverReport& report = resolver.resolve(q, q, Eigen::VectorXd::Zero(7), qd);
  ASSERT_EQ(report.outcome, ResolveOutcome::ok);
  const TaskConflict& conflict = report.levels[0].conflicts[0];
  ASSERT_TRUE(conflict.unmet);
  EXPECT_NEAR(conflict.unreachable, 1.0, 1e-9);
  EXPECT_NEAR(conflict.total_share(), 1.0, 1e-12);
  EXPECT_LT(qd.norm(), 1e-9);  // nothing to gain by moving
}

// Binding constraints of a re-solved level in the cascade's order, the test's own way: one
// matrix of unit normals per group, keyed (stage, level, index).
struct Group {
  std::tuple<int, int, int> key;
  std::vector<Eigen::VectorXd> normals;
};

double projected_share(const std::vector<Eigen::VectorXd>& normals, const Eigen::VectorXd& v) {
  if (normals.empty())
    return 0.0;
  Eigen::MatrixXd N(v.size(), static_cast<Eigen::Index>(normals.size()));
  for (std::size_t c = 0; c < normals.size(); ++c)
    N.col(static_cast<Eigen::Index>(c)) = normals[c].normalized();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(N);
  qr.setThreshold(1e-8);
  const Eigen::Index rank = qr.rank();
  const Eigen::MatrixXd Q = Eigen::MatrixXd(qr.householderQ()).leftCols(rank);
  return (Q.transpose() * v).squaredNorm() / v.squaredNorm();
}

// The independent attribution of the position task (level 3) of one recorded cycle: shares of
// the joint limits, of contact_force (level 1) and of orientation (level 2).
std::map<std::string, double> recompute_position(const QpRecord& record) {
  const LevelOrigins& o = *record.origins;
  const QpProblem& p = record.problem;
  const int dof = o.dof;
  std::unique_ptr<QpBackend> backend = make_backend("active_set");
  backend->setup(p.dims(), QpOptions{});
  QpSolution solution(p.dims());
  EXPECT_TRUE(is_usable(backend->solve(p, solution, nullptr)));
  const int own = o.own_rows;
  const Eigen::MatrixXd A = p.C().topLeftCorner(own, dof);
  const Eigen::VectorXd s = solution.x().tail(own);
  const Eigen::VectorXd v = A.transpose() * s;

  const auto binds = [](ActiveSide side, double multiplier, double norm) {
    if (std::abs(multiplier) * norm <= 1e-7)
      return false;
    return side == ActiveSide::equality || (side == ActiveSide::upper && multiplier > 0) ||
           (side == ActiveSide::lower && multiplier < 0);
  };
  std::map<std::tuple<int, int, int>, std::vector<Eigen::VectorXd>> groups;
  for (int j = 0; j < dof; ++j) {
    const ActiveSide side = solution.active.bound(j);
    if (binds(side, solution.bound_multipliers()(j), 1.0))
      groups[{0, -1, j}].push_back(Eigen::VectorXd::Unit(dof, j));
  }
  for (int q = own; q < p.rows(); ++q) {
    const Eigen::VectorXd a = p.C().row(q).head(dof).transpose();
    if (!binds(solution.active.row(q), solution.row_multipliers()(q), a.norm()))
      continue;
    const ConstraintOrigin& origin = o.rows[static_cast<std::size_t>(q)];
    const bool torque = origin.kind == BlockerKind::joint_torque;
    groups[{torque ? 0 : 1, torque ? -1 : origin.level, origin.index}].push_back(a);
  }
  std::map<std::string, double> shares{
      {"joints", 0.0}, {"contact_force", 0.0}, {"orientation", 0.0}};
  std::vector<Eigen::VectorXd> span;
  double before = 0.0;
  for (const auto& [key, normals] : groups) {
    span.insert(span.end(), normals.begin(), normals.end());
    const double now = projected_share(span, v);
    const std::string who = std::get<0>(key) == 0   ? "joints"
                            : std::get<1>(key) == 0 ? "contact_force"
                                                    : "orientation";
    shares[who] += now - before;
    before = now;
  }
  shares["regularization"] = 1.0 - before;
  return shares;
}

TEST(ConflictRun, TableIIContactPhaseBlockersAgreeWithAnIndependentQrRecomputation) {
  const auto dir = temp_dir("table2");
  const std::string file = (dir / "table2.jsonl").string();
  RunOverrides overrides;
  overrides.duration = 3.1;
  overrides.record_qps = file;
  (void)run_experiment(scenario("table2_point_to_point"), overrides);
  const QpRecording recording = read_qp_recording(file);
  int checked = 0;
  for (long cycle : {1100L, 1250L, 1500L}) {  // in contact, A1 off its velocity limit: 2.2-3 s
    SCOPED_TRACE("cycle " + std::to_string(cycle));
    const QpRecord* record = nullptr;
    for (const QpRecord& r : recording.records) {
      if (r.cycle == cycle && r.level == 2)
        record = &r;
    }
    ASSERT_NE(record, nullptr);
    ASSERT_TRUE(record->origins.has_value());
    const std::map<std::string, double> expected = recompute_position(*record);

    std::map<std::string, double> got{
        {"joints", 0.0}, {"contact_force", 0.0}, {"orientation", 0.0}, {"regularization", 0.0}};
    bool found = false;
    for (const ExplainedTask& task : explain_cycle(recording, cycle)) {
      if (task.name != "position")
        continue;
      found = true;
      for (const ExplainedCause& cause : task.causes) {
        const std::string& label = cause.label;
        if (label.find("contact_force") != std::string::npos)
          got["contact_force"] += cause.share;
        else if (label.find("orientation") != std::string::npos)
          got["orientation"] += cause.share;
        else if (label.find(" limit") != std::string::npos)
          got["joints"] += cause.share;
        else if (label == kRegularizationLabel)
          got["regularization"] += cause.share;
        else
          EXPECT_LT(cause.share, 1e-9) << label;  // unreachable: the 3 rows have full rank
      }
    }
    ASSERT_TRUE(found);
    for (const auto& [who, share] : expected)
      EXPECT_NEAR(got[who], share, 1e-6) << who;
    // The position task is held back by the frozen rows above it, both of them, not by rho.
    EXPECT_GT(got["orientation"], 0.05);
    EXPECT_GT(got["contact_force"], 0.05);
    EXPECT_LT(got["regularization"], 0.05);
    ++checked;
  }
  EXPECT_EQ(checked, 3);
  std::filesystem::remove_all(dir);
}

TEST(ConflictRun, ExplainWhatIfRemovingTheBlockersRecoversTheTask) {
  const auto dir = temp_dir("whatif");
  const std::string file = (dir / "table2.jsonl").string();
  RunOverrides overrides;
  overrides.duration = 1.3;
  overrides.record_qps = file;
  (void)run_experiment(scenario("table2_point_to_point"), overrides);
  const QpRecording recording = read_qp_recording(file);
  const std::vector<ExplainedTask> tasks = explain_cycle(recording, 600);
  bool position = false;
  for (const ExplainedTask& task : tasks) {
    EXPECT_GT(task.slack_norm, 0.0);
    double total = 0.0;
    for (const ExplainedCause& cause : task.causes)
      total += cause.share;
    EXPECT_NEAR(total, 1.0, 1e-9) << task.name;
    if (task.name != "position")
      continue;
    position = true;
    // Removing every constraint that blocks it can only lower the level's optimum; the task
    // gets most of its rate back (the regularization's part stays).
    EXPECT_GT(task.recovered_all, 0.0);
    EXPECT_LE(task.recovered_all, 1.0 + 1e-9);
  }
  EXPECT_TRUE(position);
  EXPECT_THROW(explain_cycle(recording, 100000), InvalidArgument);
  std::filesystem::remove_all(dir);
}

TEST(ConflictRun, SummaryJsonCarriesTasksBlockersJointsAndLatency) {
  RunOverrides overrides;
  overrides.duration = 1.0;
  const RunLog log = run_experiment(scenario("table2_point_to_point"), overrides);
  const nlohmann::json doc = nlohmann::json::parse(summary_json(log));
  EXPECT_EQ(doc.at("format"), kSummaryFormat);
  EXPECT_EQ(doc.at("cycles"), 500);
  ASSERT_EQ(doc.at("tasks").size(), 4u);
  ASSERT_EQ(doc.at("joints").size(), 7u);
  bool position_blocked_by_orientation = false;
  for (const auto& task : doc.at("tasks")) {
    for (const char* field :
         {"name", "level", "type", "final_sigma", "sigma_min", "sigma_max", "in_band",
          "unmet_cycles", "unreachable", "regularization", "blockers"}) {
      EXPECT_TRUE(task.contains(field)) << field;
    }
    if (task.at("unmet_cycles").get<int>() == 0)
      continue;
    double total = task.at("unreachable").get<double>() + task.at("regularization").get<double>();
    for (const auto& blocker : task.at("blockers")) {
      total += blocker.at("share").get<double>();
      EXPECT_TRUE(blocker.at("name").is_string());
      const std::string kind = blocker.at("kind");
      EXPECT_EQ(blocker.at("level").get<int>() == 0, kind.rfind("joint_", 0) == 0) << kind;
      if (task.at("name") == "position" && blocker.at("name") == "orientation")
        position_blocked_by_orientation = true;
    }
    EXPECT_NEAR(total, 1.0, 1e-9) << task.at("name");
  }
  EXPECT_TRUE(position_blocked_by_orientation);
  EXPECT_TRUE(doc.at("joints")[0].at("velocity_max").is_number());
  EXPECT_TRUE(doc.at("latency_us").at("cycle").contains("p99"));

  overrides.diagnose = false;
  const RunLog plain = run_experiment(scenario("table2_point_to_point"), overrides);
  EXPECT_FALSE(plain.diagnosed);
  const nlohmann::json off = nlohmann::json::parse(summary_json(plain));
  EXPECT_EQ(off.at("diagnosis"), false);
  EXPECT_EQ(off.at("tasks")[2].at("unmet_cycles"), 0);
}

}  // namespace
}  // namespace hitask::app
