// A coupling task written outside the library: the position of frame `b` relative to frame `a`,
// sigma = p_b(q_v) - p_a(q_v) (m, base axes), A = Jv_b - Jv_a. Two arms holding a bar keep it at
// the bar's length and direction while another task moves the bar (scenarios/dual_arm_carry.yaml).
// It uses the public task API only: Task::set_frames names the two frames, the resolver binds
// them, and evaluate() reads both from the TaskContext.
#pragma once

#include <memory>
#include <string>
#include <utility>

#include "hitask/core/task.hpp"
#include "hitask/tasks/parameters.hpp"
#include "hitask/tasks/registry.hpp"

namespace carry {

class RelativePositionTask final : public hitask::Task {
 public:
  static constexpr std::string_view kType = "relative_position";

  RelativePositionTask(std::string name, std::string a, std::string b) : Task(std::move(name), 3) {
    set_frames({std::move(a), std::move(b)});
  }
  std::string_view type() const override { return kType; }
  // Only the joints on the two frames' paths move them: a sparse level keeps the rest out.
  void jacobian_pattern(const hitask::TaskStructureContext& context,
                        Eigen::Ref<hitask::JacobianPattern> pattern) const override {
    pattern.setConstant(false);
    for (const int frame : frame_indices()) {
      for (const int joint : context.frame_joints(frame))
        pattern.col(joint).setConstant(true);
    }
  }

 protected:
  void evaluate(const hitask::TaskContext& context, Eigen::Ref<Eigen::VectorXd> sigma,
                Eigen::Ref<Eigen::MatrixXd> jacobian) override {
    const int a = frame_indices()[0];
    const int b = frame_indices()[1];
    sigma = context.pose_v_of(b).position - context.pose_v_of(a).position;
    jacobian = context.jacobian_v_of(b).topRows<3>() - context.jacobian_v_of(a).topRows<3>();
  }
};

/// Registers `relative_position` (fields `from`, `to`: frame names, plus the common ones with
/// axes x, y, z) in `registry`.
inline void register_relative_position(hitask::TaskRegistry& registry) {
  registry.add(
      std::string(RelativePositionTask::kType),
      [](const hitask::TaskParameters& p, const hitask::TaskSetup& setup) {
        const std::string from = p.word("from");
        const std::string to = p.word("to");
        if (setup.robot != nullptr) {
          for (const char* key : {"from", "to"}) {
            const std::string frame = p.word(key);
            if (setup.robot->find_frame(frame) < 0) {
              p.fail(key, "unknown frame '" + frame +
                              "'; the robot's frames are: " + setup.robot->frame_list());
            }
          }
        }
        auto task = std::make_unique<RelativePositionTask>(p.name(), from, to);
        static constexpr std::string_view kAxes[] = {"x", "y", "z"};
        hitask::apply_common_parameters(*task, p, kAxes);
        return task;
      },
      "position of frame `to` relative to frame `from` (m, base axes)");
}

}  // namespace carry
