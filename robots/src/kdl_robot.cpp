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
        prismatic(data.chain.getNrOfJoints(), 0) {
    unsigned int j = 0;
    for (unsigned int s = 0; s < data.chain.getNrOfSegments(); ++s) {
      const KDL::Joint::JointType type = data.chain.getSegment(s).getJoint().getType();
      if (type != KDL::Joint::Fixed)
        prismatic[j++] = type == KDL::Joint::TransAxis;
    }
    build_constants();
  }

  Impl(const Impl& other) : Impl(other.data, other.tool_offset, other.gravity_vector) {}
  Impl& operator=(const Impl&) = delete;

  void load(const Eigen::Ref<const Eigen::VectorXd>& values, KDL::JntArray& target) const {
    eigen_assert(values.size() == target.data.size());
    target.data = values;
  }

  // The chain as constant frames between joint motions, built once from the KDL chain at
  // q = 0: tool = C_0 M_0(q_0) C_1 M_1(q_1) ... M_{n-1}(q_{n-1}) C_n, where M_j is a rotation
  // about (or a translation along) z of a frame whose z axis is joint j's axis and whose origin
  // lies on it. Fixed segments are folded into the C's. Per cycle this is one sincos, a rotation
  // of two columns and one constant frame product per joint, with no KDL frame temporaries.
  struct Constant {
    Eigen::Matrix3d rotation;
    Eigen::Vector3d position;
  };
  std::vector<Constant> constants;  // n + 1 frames C_0 ... C_n

  static Constant to_constant(const KDL::Frame& f) {
    Constant c;
    for (int r = 0; r < 3; ++r) {
      c.position(r) = f.p(r);
      for (int k = 0; k < 3; ++k)
        c.rotation(r, k) = f.M(r, k);
    }
    return c;
  }

  static Constant compose(const Constant& a, const Constant& b) {
    return Constant{a.rotation * b.rotation, a.rotation * b.position + a.position};
  }

  // A rotation whose third column is the unit vector `z`.
  static Eigen::Matrix3d basis_with_z(const Eigen::Vector3d& z) {
    Eigen::Matrix3d Q;
    if (z == Eigen::Vector3d::UnitZ()) {
      Q.setIdentity();
      return Q;
    }
    const Eigen::Vector3d helper =
        std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d x = helper.cross(z).normalized();
    Q.col(0) = x;
    Q.col(1) = z.cross(x);
    Q.col(2) = z;
    return Q;
  }

  void build_constants() {
    constants.clear();
    Constant accumulated{Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()};
    for (unsigned int s = 0; s < data.chain.getNrOfSegments(); ++s) {
      const KDL::Segment& segment = data.chain.getSegment(s);
      const KDL::Joint& joint = segment.getJoint();
      const Constant at_zero = to_constant(segment.pose(0.0));
      if (joint.getType() == KDL::Joint::Fixed) {
        accumulated = compose(accumulated, at_zero);
        continue;
      }
      const KDL::Vector a = joint.JointAxis();
      const KDL::Vector o = joint.JointOrigin();
      const Eigen::Vector3d axis(a.x(), a.y(), a.z());
      const Eigen::Vector3d origin(o.x(), o.y(), o.z());
      // Segment pose at q: the motion about the axis line through `origin` applied to its pose
      // at 0, = Frame(Q, origin) M(q) Frame(Q^T, -Q^T origin) pose(0).
      const Eigen::Matrix3d Q = basis_with_z(axis);
      constants.push_back(compose(accumulated, Constant{Q, origin}));
      accumulated = compose(Constant{Q.transpose(), -(Q.transpose() * origin)}, at_zero);
    }
    constants.push_back(accumulated);
  }

  // The tool frame and, if `J` is given, the Jacobian (base axes, reference point at the tool
  // point). Column j is [a x (p_tool - o); a] for a revolute joint with axis a through o and
  // [a; 0] for a prismatic one. Equivalent to KDL's ChainJntToJacSolver (which the tests
  // cross-check through the DH reference) but without its per-column reference-point shifts.
  void tool_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& values, Pose& tool, Jacobian* J) {
    eigen_assert(values.size() + 1 == static_cast<Eigen::Index>(constants.size()));
    Eigen::Matrix3d R = constants[0].rotation;
    Eigen::Vector3d p = constants[0].position;
    const int n = static_cast<int>(constants.size()) - 1;
    for (int j = 0; j < n; ++j) {
      if (J != nullptr) {
        axes.col(j) = R.col(2);
        origins.col(j) = p;
      }
      if (prismatic[static_cast<std::size_t>(j)]) {
        p += values(j) * R.col(2);
      } else {
        const double c = std::cos(values(j));
        const double sn = std::sin(values(j));
        const Eigen::Vector3d x = R.col(0);
        R.col(0) = c * x + sn * R.col(1);
        R.col(1) = c * R.col(1) - sn * x;
      }
      const Constant& next = constants[static_cast<std::size_t>(j) + 1];
      p.noalias() += R * next.position;
      R = (R * next.rotation).eval();
    }
    tool.position = p;
    tool.rotation = R;
    if (J == nullptr)
      return;
    for (int c = 0; c < n; ++c) {
      const Eigen::Vector3d a = axes.col(c);
      if (prismatic[static_cast<std::size_t>(c)]) {
        J->col(c) << a, Eigen::Vector3d::Zero();
      } else {
        J->col(c) << a.cross(tool.position - origins.col(c)), a;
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
const std::vector<std::string>& KdlRobot::load_warnings() const {
  return impl_->data.warnings;
}

const std::vector<BodyInertial>& KdlRobot::bodies() const {
  return impl_->data.bodies;
}

const std::vector<VisualShape>& KdlRobot::visuals() const {
  return impl_->data.visuals;
}

void KdlRobot::set_limits(const JointLimits& limits) {
  limits.validate(dof(), impl_->data.source + " joint limits");
  impl_->data.limits = limits;
}

void KdlRobot::forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q, Pose& tool) const {
  Impl& w = *impl_;
  w.tool_and_jacobian(q, tool, nullptr);
}

void KdlRobot::jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Jacobian& jacobian) const {
  Impl& w = *impl_;
  eigen_assert(jacobian.cols() == dof());
  w.tool_and_jacobian(q, w.scratch, &jacobian);
}

void KdlRobot::pose_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Pose& tool,
                                 Jacobian& jacobian) const {
  Impl& w = *impl_;
  eigen_assert(jacobian.cols() == dof());
  w.tool_and_jacobian(q, tool, &jacobian);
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
