// Copyright (c) hitask contributors. BSD-3-Clause.
#include "soak.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <sstream>

#include "allocation_counter.hpp"

namespace hitask::test {

namespace {

/// active_set, keeping a copy of the last problem each level solved (for HITASK_SOAK_DEBUG).
class KeepingBackend final : public QpBackend {
 public:
  KeepingBackend() : inner_(make_backend("active_set")) {}
  std::string_view name() const noexcept override { return inner_->name(); }
  void setup(QpDims capacity, const QpOptions& options) override {
    inner_->setup(capacity, options);
    for (auto& p : last)
      p.reserve(capacity);
  }
  QpDims capacity() const noexcept override { return inner_->capacity(); }
  QpStatus solve(const QpProblem& problem, QpSolution& solution,
                 const ActiveSet* warm_start) noexcept override {
    if (keep && level_ < 8) {
      QpProblem& p = last[static_cast<std::size_t>(level_)];
      p.resize(problem.dims());
      p.H() = problem.H();
      p.g() = problem.g();
      p.C() = problem.C();
      p.lbC() = problem.lbC();
      p.ubC() = problem.ubC();
      p.lb() = problem.lb();
      p.ub() = problem.ub();
    }
    ++level_;
    return inner_->solve(problem, solution, warm_start);
  }
  void begin_cycle() { level_ = 0; }
  bool keep = false;
  std::array<QpProblem, 8> last;

 private:
  std::unique_ptr<QpBackend> inner_;
  int level_ = 0;
};

void print_problem(const QpProblem& p) {
  const Eigen::IOFormat f(17, Eigen::DontAlignCols, ", ", ", ", "", "", "[", "]");
  std::fprintf(stderr, "{\"n\":%d,\"m\":%d", p.variables(), p.rows());
  const auto field = [&](const char* name, const auto& v) {
    std::ostringstream o;
    o << v.format(f);
    std::fprintf(stderr, ",\"%s\":[%s]", name, o.str().c_str());
  };
  Eigen::MatrixXd Ht = p.H().transpose(), Ct = p.C().transpose();
  field("H", Eigen::Map<const Eigen::VectorXd>(Ht.data(), Ht.size()).transpose());
  field("g", p.g().transpose());
  field("C", Eigen::Map<const Eigen::VectorXd>(Ct.data(), Ct.size()).transpose());
  field("lbC", p.lbC().transpose());
  field("ubC", p.ubC().transpose());
  field("lb", p.lb().transpose());
  field("ub", p.ub().transpose());
  std::fprintf(stderr, "}\n");
}

}  // namespace

std::string SoakResult::report() const {
  std::ostringstream out;
  out << "cycles " << cycles << ", wall time " << wall_seconds << " s, resolve() mean "
      << mean_resolve_us << " us, max " << max_resolve_us << " us\n";
  out << "allocations in resolve(): " << allocations
      << (counts_malloc ? " (operator new and malloc counted)" : " (operator new counted)") << "\n";
  out << "outcomes:";
  for (int i = 0; i < kOutcomeCount; ++i)
    out << " " << to_string(static_cast<ResolveOutcome>(i)) << "="
        << outcome[static_cast<std::size_t>(i)];
  out << "\nlevel statuses:";
  for (int i = 0; i < kQpStatusCount; ++i)
    out << " " << to_string(static_cast<QpStatus>(i)) << "="
        << level_status[static_cast<std::size_t>(i)];
  out << "\ninjected: " << injected_nonfinite << " NaN measurements, " << injected_spikes
      << " spikes; " << target_changes << " targets (" << far_targets << " 2 m away), " << walls
      << " walls, " << contact_cycles << " cycles in contact, max contact force "
      << max_contact_force << " N\n";
  out << "conflict attribution: " << attributions
      << " unmet task-cycles, worst |sum of shares - 1| " << worst_share_sum_error << "\n";
  out << "limits: non-finite commands " << limits.nonfinite_commands
      << ", nonzero invalid_input commands " << limits.invalid_input_nonzero
      << ", worst box violation " << limits.worst_box_violation << " rad/s, worst |qd_v| - v_max "
      << limits.worst_velocity_excess << " rad/s, worst q_v beyond limits "
      << limits.worst_position_excess << " rad, worst |tau| - tau_max "
      << limits.worst_torque_excess << " Nm, max |qd_v| " << limits.max_abs_command
      << " rad/s, joint-cycles with the torque range beyond a position limit "
      << limits.range_conflict_joint_cycles << "\n";
  return out.str();
}

SoakResult run_soak(const SoakOptions& options) {
  auto owned = std::make_unique<KeepingBackend>();
  KeepingBackend* keeping = owned.get();
  const bool debug = std::getenv("HITASK_SOAK_DEBUG") != nullptr;
  keeping->keep = debug;
  int printed = 0;
  Controller c(table2_stack_path(), std::move(owned),
               [&](ResolverOptions& o) { o.diagnose_conflicts = options.diagnose; });
  const int n = c.robot.dof();
  const double T = c.resolver->options().period;
  QuasiStaticPlant plant(c.robot, c.stack.stiffness);
  const Eigen::VectorXd start = table2_start_pose();
  plant.reset(start);
  Task& position = c.task("position");
  Task& force = c.task("contact_force");

  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };

  Eigen::VectorXd q_v = start;
  Eigen::VectorXd qd_prev = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd qd_v = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd q(n);
  Eigen::Vector3d target;
  Eigen::Matrix<double, 1, 1> band_lo, band_hi;
  Pose tool;

  SoakResult res;
  res.counts_malloc = counts_malloc();
  long next_episode = 0;
  double total_us = 0.0;
  const auto wall_start = std::chrono::steady_clock::now();
  for (long k = 0; k < options.cycles; ++k) {
    if (k == next_episode) {
      next_episode = k + static_cast<long>(uniform(500, 3000));
      // A new position target: mostly in the workspace in front of the robot, sometimes 2 m away.
      target = Eigen::Vector3d(uniform(0.3, 0.8), uniform(-0.5, 0.5), uniform(0.2, 0.8));
      if (unit(rng) < 0.1) {
        Eigen::Vector3d d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
        target += 2.0 * d.normalized();
        ++res.far_targets;
      }
      position.set_target(target);
      ++res.target_changes;
      band_lo(0) = uniform(0.0, 10.0);
      band_hi(0) = band_lo(0) + uniform(1.0, 10.0);
      force.set_bounds(band_lo, band_hi);
      // Contacts: a wall appears 1-30 cm ahead of the tool in a random direction, or none.
      plant.planes.clear();
      c.robot.forward_kinematics(plant.q(), tool);
      if (unit(rng) < 0.6) {
        Eigen::Vector3d d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
        d.normalize();
        ContactPlane wall;
        wall.normal = -d;
        wall.point = tool.position + uniform(0.01, 0.3) * d;
        wall.law.stiffness = uniform(1000.0, 20000.0);
        plant.planes.push_back(wall);
        ++res.walls;
      }
      plant.push = unit(rng) < 0.3
                       ? Eigen::Vector3d(uniform(-20, 20), uniform(-20, 20), uniform(-20, 20))
                       : Eigen::Vector3d::Zero();
      plant.settle(q_v);
    }

    q = plant.q();
    const double fault = unit(rng);
    if (fault < 1e-4) {
      q(static_cast<int>(uniform(0, n - 1e-9))) = std::numeric_limits<double>::quiet_NaN();
      ++res.injected_nonfinite;
    } else if (fault < 2e-4) {
      q(static_cast<int>(uniform(0, n - 1e-9))) += 0.2;
      ++res.injected_spikes;
    }

    std::size_t allocations = 0;
    const auto t0 = std::chrono::steady_clock::now();
    const ResolverReport* report = nullptr;
    keeping->begin_cycle();
    {
      AllocationScope scope;
      report = &c.resolver->resolve(q, q_v, qd_prev, qd_v);
      allocations = scope.count();
    }
    const double us =
        1e-3 * static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                       std::chrono::steady_clock::now() - t0)
                                       .count());
    total_us += us;
    res.max_resolve_us = std::max(res.max_resolve_us, us);
    res.allocations += allocations;
    ++res.outcome[static_cast<std::size_t>(report->outcome)];
    for (const LevelReport& level : report->levels)
      ++res.level_status[static_cast<std::size_t>(level.status)];
    c.check(q, q_v, qd_v, *report, res.limits);
    for (const LevelReport& level : report->levels) {
      for (const TaskConflict& conflict : level.conflicts) {
        if (!conflict.unmet)
          continue;
        ++res.attributions;
        res.worst_share_sum_error =
            std::max(res.worst_share_sum_error, std::abs(conflict.total_share() - 1.0));
      }
    }
    if (debug && report->failed_level >= 0 && printed < 3) {
      ++printed;
      const int l = report->failed_level;
      std::fprintf(
          stderr, "cycle %ld: level %d %s, shaping flags %d, walls %zu\n", k, l,
          std::string(to_string(report->levels[static_cast<std::size_t>(l)].status)).c_str(),
          report->shaping_flags, plant.planes.size());
      print_problem(keeping->last[static_cast<std::size_t>(l)]);
    }

    q_v += T * qd_v;
    qd_prev = qd_v;
    plant.settle(q_v);
    const double f = plant.contact_force().norm();
    if (f > 0.0)
      ++res.contact_cycles;
    res.max_contact_force = std::max(res.max_contact_force, f);
    if (options.progress_every > 0 && (k + 1) % options.progress_every == 0)
      std::fprintf(stderr, "soak: %ld cycles\n", k + 1);
  }
  res.cycles = options.cycles;
  res.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  res.mean_resolve_us = options.cycles > 0 ? total_us / static_cast<double>(options.cycles) : 0.0;
  return res;
}

}  // namespace hitask::test
