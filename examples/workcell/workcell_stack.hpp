// The task stack of a workcell of `arms` LBR IV (the built-in robot workcell_lbr4_N, arm k
// mounted k x 1.0 m along -y): the paper's Table II stack on every arm, each arm's target moved
// with its mount, the levels merged across the arms (level 1 holds every arm's force task,
// level 2 every orientation task, ...). The arms share no joint and no row, so every level's
// QP is `arms` independent blocks (ResolverOptions::split_blocks). The coupled cell adds at
// level 2 a relative-position task between each pair of neighbouring tools (the carry
// example's `relative_position`, examples/dual_arm_carry/; register it before building the
// stack), which joins all the arms into one block from level 2 on.
#pragma once

#include <string>

namespace workcell {

/// The stack as YAML (parse it with hitask::parse_task_stack).
inline std::string workcell_stack(int arms, bool coupled = false) {
  std::string yaml = "robot: workcell_lbr4_" + std::to_string(arms) +
                     "\ncontrol_rate: 500\nstiffness: 200\nrho: 0.01\n"
                     "freezing: shifted_band\nbackend: active_set\nlimits:\n"
                     "  position_deg: 120\n  velocity_deg: 20\n  acceleration_deg: 1000\n"
                     "  torque: 15\ntasks:\n";
  const auto id = [](int k) { return (k < 10 ? "arm0" : "arm") + std::to_string(k); };
  const auto level = [&](const auto& task) {
    yaml += "  - level:\n";
    for (int k = 0; k < arms; ++k)
      yaml += "      - {" + task(k) + "}\n";
  };
  level([&](int k) {
    return "type: wrench, name: " + id(k) + "_force, frame: " + id(k) +
           "_tool, axes: [x], min: 5, max: 10, gain: 100";
  });
  level([&](int k) {
    return "type: cartesian_pose, name: " + id(k) + "_orientation, frame: " + id(k) +
           "_tool, axes: [rx, ry, rz], reference_orientation: initial, target: 0, gain: 3";
  });
  if (coupled) {
    // Each tool held 1 m from its neighbour along -y, as the mounts are: the same target as
    // the position tasks below, so the two agree.
    for (int k = 0; k + 1 < arms; ++k) {
      yaml += "      - {type: relative_position, name: " + id(k) + "_" + id(k + 1) +
              ", from: " + id(k) + "_tool, to: " + id(k + 1) +
              "_tool, target: [0.0, -1.0, 0.0], gain: 3}\n";
    }
  }
  level([&](int k) {
    return "type: cartesian_pose, name: " + id(k) + "_position, frame: " + id(k) +
           "_tool, axes: [x, y, z], target: [0.8, " + std::to_string(-1.0 * k) + ", 0.3], gain: 3";
  });
  level([&](int k) {
    std::string joints;
    for (const char* j : {"A1", "A2", "E1", "A3", "A4", "A5", "A6"})
      joints += (joints.empty() ? "" : ", ") + id(k) + "_" + j;
    return "type: joint_position, name: " + id(k) + "_centre, joints: [" + joints +
           "], target: 0, gain: 0.3";
  });
  return yaml;
}

}  // namespace workcell
