#include "hitask/robots/kdl_robot.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <sstream>

#include "builtin_urdf.hpp"
#include "hitask/core/error.hpp"
#include "urdf_chain.hpp"

namespace hitask {

// The KDL solvers keep a reference to the chain, so the chain lives here, before them, and an
// Impl never moves (KdlRobot holds it by pointer).
struct KdlRobot::Impl {
  detail::ChainData data;
  Pose tool_offset;
  Eigen::Vector3d gravity_vector;

  KDL::ChainFkSolverPos_recursive fk_solver;
  KDL::ChainDynParam dyn_solver;

  // Workspaces, sized at construction.
  KDL::JntArray q;
  KDL::JntArray qd;
  KDL::JntArray torque;
  KDL::Frame frame;
  KDL::JntSpaceInertiaMatrix mass;
  Eigen::Matrix<double, 3, Eigen::Dynamic> axes;     // joint axes in base axes
  Eigen::Matrix<double, 3, Eigen::Dynamic> origins;  // points on the joint axes, base frame
  std::vector<char> prismatic;
  Pose scratch;

  Impl(detail::ChainData chain_data, const Pose& tool, const Eigen::Vector3d& gravity)
      : data(std::move(chain_data)),
        tool_offset(tool),
        gravity_vector(gravity),
        fk_solver(data.chain),
        dyn_solver(data.chain, KDL::Vector(gravity.x(), gravity.y(), gravity.z())),
        q(data.chain.getNrOfJoints()),
        qd(data.chain.getNrOfJoints()),
        torque(data.chain.getNrOfJoints()),
        mass(data.chain.getNrOfJoints()),
        axes(3, data.chain.getNrOfJoints()),
        origins(3, data.chain.getNrOfJoints()),
        prismatic(data.chain.getNrOfJoints(), 0) {}

  Impl(const Impl& other) : Impl(other.data, other.tool_offset, other.gravity_vector) {}
  Impl& operator=(const Impl&) = delete;

  void load(const Eigen::Ref<const Eigen::VectorXd>& values, KDL::JntArray& target) const {
    eigen_assert(values.size() == target.data.size());
    target.data = values;
  }

  // One pass over the chain: the tool frame and the Jacobian (base axes, reference point at the
  // tool point). Column j is [a x (p_tool - o); a] for a revolute joint with axis a through o
  // and [a; 0] for a prismatic one. Equivalent to KDL's ChainJntToJacSolver (which the tests
  // cross-check through the DH reference) but without its per-column reference-point shifts.
  void tool_and_jacobian(Pose& tool, Jacobian& J) {
    frame = KDL::Frame::Identity();
    unsigned int j = 0;
    for (unsigned int s = 0; s < data.chain.getNrOfSegments(); ++s) {
      const KDL::Segment& segment = data.chain.getSegment(s);
      const KDL::Joint& joint = segment.getJoint();
      if (joint.getType() == KDL::Joint::Fixed) {
        frame = frame * segment.pose(0.0);
        continue;
      }
      const KDL::Vector axis = frame.M * joint.JointAxis();
      const KDL::Vector origin = frame * joint.JointOrigin();
      for (int r = 0; r < 3; ++r) {
        axes(r, j) = axis(r);
        origins(r, j) = origin(r);
      }
      prismatic[j] = joint.getType() == KDL::Joint::TransAxis;
      frame = frame * segment.pose(q(j));
      ++j;
    }
    store(frame, tool);
    for (unsigned int c = 0; c < j; ++c) {
      const Eigen::Vector3d a = axes.col(c);
      if (prismatic[c]) {
        J.col(c) << a, Eigen::Vector3d::Zero();
      } else {
        J.col(c) << a.cross(tool.position - origins.col(c)), a;
      }
    }
  }

  static void store(const KDL::Frame& f, Pose& pose) {
    pose.position << f.p.x(), f.p.y(), f.p.z();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        pose.rotation(r, c) = f.M(r, c);
    }
  }
};

KdlRobot::KdlRobot(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
KdlRobot::KdlRobot(const KdlRobot& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
KdlRobot& KdlRobot::operator=(const KdlRobot& other) {
  if (this != &other)
    impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}
KdlRobot::KdlRobot(KdlRobot&& other) noexcept = default;
KdlRobot& KdlRobot::operator=(KdlRobot&& other) noexcept = default;
KdlRobot::~KdlRobot() = default;

KdlRobot KdlRobot::from_urdf_string(const std::string& urdf, const ChainOptions& options,
                                    const std::string& source) {
  if (!options.gravity_vector.allFinite()) {
    throw InvalidArgument(source + ": gravity vector has a non-finite entry");
  }
  return KdlRobot(std::make_unique<Impl>(detail::chain_from_urdf(urdf, options, source),
                                         options.tool_offset, options.gravity_vector));
}

KdlRobot KdlRobot::from_urdf_file(const std::string& path, const ChainOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InvalidArgument("URDF file '" + path + "' cannot be opened (missing or unreadable)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad())
    throw InvalidArgument("URDF file '" + path + "' cannot be read");
  return from_urdf_string(text.str(), options, "URDF file '" + path + "'");
}

KdlRobot KdlRobot::builtin(const std::string& name, const ChainOptions& options) {
  return from_urdf_string(builtin_robot_urdf(name), options, "built-in robot '" + name + "'");
}

int KdlRobot::dof() const {
  return static_cast<int>(impl_->data.joint_names.size());
}
const std::vector<std::string>& KdlRobot::joint_names() const {
  return impl_->data.joint_names;
}
const JointLimits& KdlRobot::limits() const {
  return impl_->data.limits;
}
const std::string& KdlRobot::robot_name() const {
  return impl_->data.robot_name;
}
const std::string& KdlRobot::source() const {
  return impl_->data.source;
}
const std::string& KdlRobot::base_link() const {
  return impl_->data.base_link;
}
const std::string& KdlRobot::tip_link() const {
  return impl_->data.tip_link;
}
const Pose& KdlRobot::tool_offset() const {
  return impl_->tool_offset;
}
const Eigen::Vector3d& KdlRobot::gravity_vector() const {
  return impl_->gravity_vector;
}
const std::vector<JointKind>& KdlRobot::joint_kinds() const {
  return impl_->data.joint_kinds;
}
const std::vector<BodyInertial>& KdlRobot::bodies() const {
  return impl_->data.bodies;
}

void KdlRobot::set_limits(const JointLimits& limits) {
  limits.validate(dof(), impl_->data.source + " joint limits");
  impl_->data.limits = limits;
}

void KdlRobot::forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q, Pose& tool) const {
  Impl& w = *impl_;
  w.load(q, w.q);
  w.fk_solver.JntToCart(w.q, w.frame);
  Impl::store(w.frame, tool);
}

void KdlRobot::jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Jacobian& jacobian) const {
  Impl& w = *impl_;
  w.load(q, w.q);
  eigen_assert(jacobian.cols() == dof());
  w.tool_and_jacobian(w.scratch, jacobian);
}

void KdlRobot::pose_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Pose& tool,
                                 Jacobian& jacobian) const {
  Impl& w = *impl_;
  w.load(q, w.q);
  eigen_assert(jacobian.cols() == dof());
  w.tool_and_jacobian(tool, jacobian);
}

void KdlRobot::body_pose(const Eigen::Ref<const Eigen::VectorXd>& q, int index, Pose& pose) const {
  Impl& w = *impl_;
  eigen_assert(index >= 0 && index < static_cast<int>(w.data.bodies.size()));
  w.load(q, w.q);
  w.fk_solver.JntToCart(w.q, w.frame, index + 1);
  Impl::store(w.frame, pose);
}

void KdlRobot::mass_matrix(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::MatrixXd& M) const {
  Impl& w = *impl_;
  w.load(q, w.q);
  w.dyn_solver.JntToMass(w.q, w.mass);
  M = w.mass.data;
}

void KdlRobot::coriolis(const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                        Eigen::Ref<Eigen::VectorXd> c) const {
  Impl& w = *impl_;
  w.load(q, w.q);
  w.load(qd, w.qd);
  w.dyn_solver.JntToCoriolis(w.q, w.qd, w.torque);
  c = w.torque.data;
}

void KdlRobot::gravity(const Eigen::Ref<const Eigen::VectorXd>& q,
                       Eigen::Ref<Eigen::VectorXd> g) const {
  Impl& w = *impl_;
  w.load(q, w.q);
  w.dyn_solver.JntToGravity(w.q, w.torque);
  g = w.torque.data;
}

void KdlRobot::check_configuration(const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const std::string& what) const {
  if (q.size() != dof()) {
    throw InvalidArgument(what + ": has " + std::to_string(q.size()) + " entries, expected " +
                          std::to_string(dof()) + " (one per joint of " + robot_name() + ")");
  }
  for (int j = 0; j < dof(); ++j) {
    if (!std::isfinite(q(j))) {
      throw InvalidArgument(what + ": entry " + std::to_string(j + 1) + " (joint '" +
                            joint_names()[static_cast<std::size_t>(j)] + "') is not finite");
    }
  }
}

std::vector<std::string> builtin_robot_names() {
  std::vector<std::string> names;
  for (const detail::BuiltinUrdf& entry : detail::builtin_urdfs())
    names.emplace_back(entry.name);
  return names;
}

bool is_builtin_robot(const std::string& name) {
  for (const detail::BuiltinUrdf& entry : detail::builtin_urdfs()) {
    if (entry.name == name)
      return true;
  }
  return false;
}

std::string builtin_robot_urdf(const std::string& name) {
  for (const detail::BuiltinUrdf& entry : detail::builtin_urdfs()) {
    if (entry.name == name)
      return std::string(entry.urdf);
  }
  std::string names;
  for (const std::string& n : builtin_robot_names())
    names += (names.empty() ? "" : ", ") + n;
  throw InvalidArgument("unknown built-in robot '" + name + "'; built-in robots are: " + names);
}

KdlRobot load_robot(const std::string& name_or_path, const ChainOptions& options) {
  if (is_builtin_robot(name_or_path)) {
    return KdlRobot::builtin(name_or_path, options);
  }
  if (!std::ifstream(name_or_path)) {
    std::string names;
    for (const std::string& n : builtin_robot_names())
      names += (names.empty() ? "" : ", ") + n;
    throw InvalidArgument("robot '" + name_or_path + "' is neither a built-in robot (" + names +
                          ") nor a readable URDF file");
  }
  return KdlRobot::from_urdf_file(name_or_path, options);
}

}  // namespace hitask
