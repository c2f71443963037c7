// Copyright (c) hitask contributors. BSD-3-Clause.
// Robot models: limits, kinematics and (for KdlRobot) the dynamics the simulator uses.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "hitask/core/error.hpp"
#include "hitask/robots/kdl_robot.hpp"

namespace hitask::python {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// The kinematics calls expect n finite entries and do not check (real-time path); Python does.
void check_q(const RobotModel& robot, const Eigen::Ref<const VectorXd>& q, const char* what) {
  if (q.size() != robot.dof()) {
    throw InvalidArgument(std::string(what) + ": expected " + std::to_string(robot.dof()) +
                          " entries, got " + std::to_string(q.size()));
  }
  if (!q.allFinite())
    throw InvalidArgument(std::string(what) + ": every entry must be finite");
}

void bind_limits(py::module_& m) {
  py::class_<JointLimits>(m, "JointLimits")
      .def(py::init<>())
      .def_static("unlimited", &JointLimits::unlimited, py::arg("dof"))
      .def_readwrite("position_min", &JointLimits::position_min)
      .def_readwrite("position_max", &JointLimits::position_max)
      .def_readwrite("velocity_max", &JointLimits::velocity_max)
      .def_readwrite("acceleration_max", &JointLimits::acceleration_max)
      .def_readwrite("torque_max", &JointLimits::torque_max)
      .def_property_readonly("size", &JointLimits::size)
      .def("validate", &JointLimits::validate, py::arg("dof"),
           py::arg("what") = std::string("joint limits"));
}

void bind_chain_options(py::module_& m) {
  py::class_<ChainOptions>(m, "ChainOptions")
      .def(py::init<>())
      .def_readwrite("base_link", &ChainOptions::base_link)
      .def_readwrite("tip_link", &ChainOptions::tip_link)
      .def_property(
          "tool_position", [](const ChainOptions& o) { return o.tool_offset.position; },
          [](ChainOptions& o, const Eigen::Vector3d& p) { o.tool_offset.position = p; })
      .def_property(
          "tool_rotation", [](const ChainOptions& o) { return o.tool_offset.rotation; },
          [](ChainOptions& o, const Eigen::Matrix3d& r) { o.tool_offset.rotation = r; })
      .def_readwrite("gravity_vector", &ChainOptions::gravity_vector)
      .def(
          "add_frame",
          [](ChainOptions& o, const std::string& name, const std::string& link,
             const Eigen::Vector3d& position, const Eigen::Matrix3d& rotation) {
            Pose offset;
            offset.position = position;
            offset.rotation = rotation;
            o.frames.push_back(FrameDefinition{name, link, offset});
          },
          py::arg("name"), py::arg("link"), py::arg("position") = Eigen::Vector3d::Zero(),
          py::arg("rotation") = Eigen::Matrix3d::Identity(),
          "A frame fixed to `link` by an offset (position in m, rotation: frame axes in link "
          "axes)")
      .def_property_readonly("frames", [](const ChainOptions& o) {
        py::list out;
        for (const FrameDefinition& f : o.frames)
          out.append(py::make_tuple(f.name, f.link, VectorXd(f.offset.position),
                                    MatrixXd(f.offset.rotation)));
        return out;
      });
}

void bind_robot_model(py::module_& m) {
  py::class_<RobotModel>(m, "RobotModel")
      .def_property_readonly("dof", &RobotModel::dof)
      .def_property_readonly("joint_names", &RobotModel::joint_names)
      .def_property_readonly("limits", &RobotModel::limits)
      .def(
          "forward_kinematics",
          [](const RobotModel& r, const Eigen::Ref<const VectorXd>& q) {
            check_q(r, q, "q");
            Pose tool;
            r.forward_kinematics(q, tool);
            return py::make_tuple(VectorXd(tool.position), MatrixXd(tool.rotation));
          },
          py::arg("q"), "(position (3,), rotation (3, 3)) of the tool at q")
      .def(
          "jacobian",
          [](const RobotModel& r, const Eigen::Ref<const VectorXd>& q) {
            check_q(r, q, "q");
            Jacobian jacobian(6, r.dof());
            r.jacobian(q, jacobian);
            return MatrixXd(jacobian);
          },
          py::arg("q"), "6 x n geometric Jacobian (linear rows, then angular) at q")
      .def_property_readonly("has_tool_frame", &RobotModel::has_tool_frame)
      .def_property_readonly("frame_names",
                             [](const RobotModel& r) {
                               std::vector<std::string> names;
                               for (int f = r.has_tool_frame() ? 0 : 1; f < r.frame_count(); ++f)
                                 names.push_back(r.frame_name(f));
                               return names;
                             })
      .def(
          "frame_joints",
          [](const RobotModel& r, const std::string& frame) {
            const int f = r.find_frame(frame);
            if (f < 0) {
              throw InvalidArgument("unknown frame '" + frame +
                                    "'; the robot's frames are: " + r.frame_list());
            }
            return r.frame_joints(f);
          },
          py::arg("frame"), "The joints (0-based) on the path from the base to the frame")
      .def(
          "frame_pose_and_jacobian",
          [](const RobotModel& r, const Eigen::Ref<const VectorXd>& q, const std::string& frame) {
            check_q(r, q, "q");
            const int f = r.find_frame(frame);
            if (f < 0) {
              throw InvalidArgument("unknown frame '" + frame +
                                    "'; the robot's frames are: " + r.frame_list());
            }
            std::vector<Pose> poses(1);
            std::vector<Jacobian> jacobians(1, Jacobian::Zero(6, r.dof()));
            r.frames_pose_and_jacobian(q, {f}, poses, jacobians);
            return py::make_tuple(VectorXd(poses[0].position), MatrixXd(poses[0].rotation),
                                  MatrixXd(jacobians[0]));
          },
          py::arg("q"), py::arg("frame"),
          "(position (3,), rotation (3, 3), 6 x n Jacobian) of a named frame at q");
}

void bind_kdl_robot(py::module_& m) {
  py::class_<KdlRobot, RobotModel>(m, "KdlRobot")
      .def(py::init<const KdlRobot&>(), py::arg("other"))
      .def_static("from_urdf_file", &KdlRobot::from_urdf_file, py::arg("path"),
                  py::arg("options") = ChainOptions{})
      .def_static("from_urdf_string", &KdlRobot::from_urdf_string, py::arg("urdf"),
                  py::arg("options") = ChainOptions{}, py::arg("source") = "URDF text")
      .def_static("builtin", &KdlRobot::builtin, py::arg("name"),
                  py::arg("options") = ChainOptions{})
      .def("set_limits", &KdlRobot::set_limits, py::arg("limits"))
      .def_property_readonly("robot_name", &KdlRobot::robot_name)
      .def_property_readonly("source", &KdlRobot::source)
      .def_property_readonly("base_link", &KdlRobot::base_link)
      .def_property_readonly("tip_link", &KdlRobot::tip_link)
      .def_property_readonly("is_chain", &KdlRobot::is_chain)
      .def_property_readonly(
          "load_warnings", &KdlRobot::load_warnings,
          "What loaded but looks wrong (a massless moving link), one message each")
      .def(
          "mass_matrix",
          [](const KdlRobot& r, const Eigen::Ref<const VectorXd>& q) {
            check_q(r, q, "q");
            MatrixXd M(r.dof(), r.dof());
            r.mass_matrix(q, M);
            return M;
          },
          py::arg("q"))
      .def(
          "gravity",
          [](const KdlRobot& r, const Eigen::Ref<const VectorXd>& q) {
            check_q(r, q, "q");
            VectorXd g(r.dof());
            r.gravity(q, g);
            return g;
          },
          py::arg("q"))
      .def(
          "coriolis",
          [](const KdlRobot& r, const Eigen::Ref<const VectorXd>& q,
             const Eigen::Ref<const VectorXd>& qd) {
            check_q(r, q, "q");
            check_q(r, qd, "qd");
            VectorXd c(r.dof());
            r.coriolis(q, qd, c);
            return c;
          },
          py::arg("q"), py::arg("qd"))
      .def("__repr__", [](const KdlRobot& r) {
        return "KdlRobot('" + r.robot_name() + "', dof=" + std::to_string(r.dof()) + ")";
      });

  m.def("builtin_robot_names", &builtin_robot_names);
  m.def(
      "load_robot",
      [](const std::string& name_or_path, const ChainOptions& options) {
        return load_robot(name_or_path, options);
      },
      py::arg("name_or_urdf"), py::arg("options") = ChainOptions{},
      "A built-in robot (see builtin_robot_names()) or a URDF file");
}

}  // namespace

void bind_robots(py::module_& m) {
  bind_limits(m);
  bind_chain_options(m);
  bind_robot_model(m);
  bind_kdl_robot(m);
}

}  // namespace hitask::python
