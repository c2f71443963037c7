#include "hitask/robots/kdl_robot.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <kdl/chaindynparam.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/jntspaceinertiamatrix.hpp>
#include <kdl/tree.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <sstream>
#include <tuple>

#include "builtin_urdf.hpp"
#include "hitask/core/error.hpp"
#include "urdf_tree.hpp"

namespace hitask {

namespace {

// A rigid transform as Eigen blocks: the kinematics below compose these without KDL temporaries.
struct Constant {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

Constant to_constant(const KDL::Frame& f) {
  Constant c;
  for (int r = 0; r < 3; ++r) {
    c.position(r) = f.p(r);
    for (int k = 0; k < 3; ++k)
      c.rotation(r, k) = f.M(r, k);
  }
  return c;
}

Constant compose(const Constant& a, const Constant& b) {
  return Constant{a.rotation * b.rotation, a.rotation * b.position + a.position};
}

// A rotation whose third column is the unit vector `z`.
Eigen::Matrix3d basis_with_z(const Eigen::Vector3d& z) {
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

// A moving segment's pose at q is Frame(Q, o) M(q) Frame(Q^T, -Q^T o) pose(0), with M(q) a
// rotation about (or a translation along) z and Q's z axis the joint axis through o. Returns
// {Frame(Q, o), Frame(Q^T, -Q^T o) pose(0)}.
std::pair<Constant, Constant> split_motion(const KDL::Segment& segment) {
  const KDL::Joint& joint = segment.getJoint();
  const KDL::Vector a = joint.JointAxis();
  const KDL::Vector o = joint.JointOrigin();
  const Eigen::Vector3d axis(a.x(), a.y(), a.z());
  const Eigen::Vector3d origin(o.x(), o.y(), o.z());
  const Eigen::Matrix3d Q = basis_with_z(axis);
  return {Constant{Q, origin}, compose(Constant{Q.transpose(), -(Q.transpose() * origin)},
                                       to_constant(segment.pose(0.0)))};
}

// Applies joint motion `value` to frame (R, p) whose z axis is the joint axis.
void move(bool prismatic, double value, Eigen::Matrix3d& R, Eigen::Vector3d& p) {
  if (prismatic) {
    p += value * R.col(2);
  } else {
    const double c = std::cos(value);
    const double sn = std::sin(value);
    const Eigen::Vector3d x = R.col(0);
    R.col(0) = c * x + sn * R.col(1);
    R.col(1) = c * R.col(1) - sn * x;
  }
}

}  // namespace

// The KDL solvers keep a reference to the chain or tree, so those live here, before them, and
// an Impl never moves (KdlRobot holds it by pointer).
struct KdlRobot::Impl {
  detail::RobotData data;
  Pose tool_offset;
  Eigen::Vector3d gravity_vector;
  KDL::Chain chain;  // base to tool
  KDL::Tree tree;    // every link, for the dynamics when the links are not one chain

  std::unique_ptr<KDL::ChainDynParam> chain_dynamics;
  // A tree that is chains hanging from the base (dual_lbr4): each chain's own solver, its block
  // of M. A part never moves (its solver keeps a reference to its chain).
  struct ChainPart {
    KDL::Chain chain;
    std::vector<int> joints;  // model joint of each chain joint
    std::unique_ptr<KDL::ChainDynParam> dynamics;
    KDL::JntArray q, qd, torque;
    KDL::JntSpaceInertiaMatrix mass;
  };
  std::vector<std::unique_ptr<ChainPart>> parts;
  std::unique_ptr<KDL::TreeIdSolver_RNE> tree_dynamics;  // with gravity
  std::unique_ptr<KDL::TreeIdSolver_RNE> tree_dynamics_no_gravity;

  // Workspaces, sized at construction.
  KDL::JntArray q;
  KDL::JntArray qd;
  KDL::JntArray qdd;
  KDL::JntArray torque;
  KDL::JntSpaceInertiaMatrix mass;
  KDL::WrenchMap no_wrenches;

  // The tool path: tool = C_0 M_0(q_c0) C_1 ... M_{k-1}(q_c(k-1)) C_k over its k joints c0 < c1
  // < ..., fixed segments folded into the C's. Per cycle this is one sincos, a rotation of two
  // columns and one constant frame product per joint.
  std::vector<Constant> constants;  // k + 1 frames
  std::vector<int> chain_joints;    // the tool path's joints, as model joint indices
  std::vector<char> chain_prismatic;
  bool chain_has_all_joints = false;
  Eigen::Matrix<double, 3, Eigen::Dynamic> axes;     // tool path: joint axes in base axes
  Eigen::Matrix<double, 3, Eigen::Dynamic> origins;  // tool path: points on the joint axes
  Pose scratch;

  // The whole tree in the tool path's form: joint j's frame before its motion is
  // F_anchor(j) joint_constants[j], with F_anchor the moved frame of the nearest moving ancestor
  // (the base for none), and a link's frame is F_anchor link_constants[s]. Per cycle this is one
  // product per joint, and one per frame asked for.
  std::vector<int> joint_anchors;  // per joint: the anchor joint, -1 for the base
  std::vector<Constant> joint_constants;
  std::vector<char> joint_prismatic;
  std::vector<int> link_anchors;  // per segment: the joint its link moves with, -1: none
  std::vector<Constant> link_constants;
  std::vector<std::vector<int>> frame_paths;  // per frame, its joints ascending
  std::vector<Constant> joint_frames;         // per cycle: each joint's frame after its motion
  Eigen::Matrix<double, 3, Eigen::Dynamic> tree_axes;
  Eigen::Matrix<double, 3, Eigen::Dynamic> tree_origins;

  Impl(detail::RobotData robot_data, const Pose& tool, const Eigen::Vector3d& gravity)
      : data(std::move(robot_data)),
        tool_offset(tool),
        gravity_vector(gravity),
        chain(data.chain()),
        tree(data.base_link) {
    const int n = static_cast<int>(data.joint_names.size());
    q.resize(n);
    qd.resize(n);
    qdd.resize(n);
    torque.resize(n);
    mass.resize(n);
    const KDL::Vector g(gravity.x(), gravity.y(), gravity.z());
    if (data.is_chain) {
      chain_dynamics = std::make_unique<KDL::ChainDynParam>(chain, g);
    } else if (!split_into_chains(g)) {
      const std::size_t links = data.segments.size() - (data.tool_segment ? 1 : 0);
      for (std::size_t i = 0; i < links; ++i) {  // the massless tool segment moves nothing
        const detail::TreeSegment& s = data.segments[i];
        const std::string parent =
            s.parent < 0 ? data.base_link
                         : data.segments[static_cast<std::size_t>(s.parent)].segment.getName();
        tree.addSegment(s.segment, parent);
      }
      tree_dynamics = std::make_unique<KDL::TreeIdSolver_RNE>(tree, g);
      tree_dynamics_no_gravity = std::make_unique<KDL::TreeIdSolver_RNE>(tree, KDL::Vector::Zero());
    }
    build_tool_path();
    build_tree();
  }

  // The parts, if every subtree of the base is a chain; false (and no parts) otherwise.
  bool split_into_chains(const KDL::Vector& g) {
    const std::size_t links = data.segments.size() - (data.tool_segment ? 1 : 0);
    std::vector<std::vector<int>> children(links);
    std::vector<int> roots;
    for (std::size_t i = 0; i < links; ++i) {
      const int parent = data.segments[i].parent;
      (parent < 0 ? roots : children[static_cast<std::size_t>(parent)])
          .push_back(static_cast<int>(i));
    }
    for (const std::vector<int>& c : children) {
      if (c.size() > 1)
        return false;
    }
    for (int root : roots) {
      auto part = std::make_unique<ChainPart>();
      for (int i = root;; i = children[static_cast<std::size_t>(i)].front()) {
        const detail::TreeSegment& s = data.segments[static_cast<std::size_t>(i)];
        part->chain.addSegment(s.segment);
        if (s.joint >= 0)
          part->joints.push_back(s.joint);
        if (children[static_cast<std::size_t>(i)].empty())
          break;
      }
      if (part->joints.empty())
        continue;  // fixed to the base: no joint torque depends on it
      const auto k = static_cast<unsigned int>(part->joints.size());
      part->dynamics = std::make_unique<KDL::ChainDynParam>(part->chain, g);
      part->q.resize(k);
      part->qd.resize(k);
      part->torque.resize(k);
      part->mass.resize(k);
      parts.push_back(std::move(part));
    }
    return true;
  }

  // `values` restricted to a part's joints.
  static void gather(const Eigen::Ref<const Eigen::VectorXd>& values, const ChainPart& part,
                     KDL::JntArray& target) {
    for (std::size_t i = 0; i < part.joints.size(); ++i)
      target.data(static_cast<Eigen::Index>(i)) = values(part.joints[i]);
  }
  template <class Out>
  static void scatter(const KDL::JntArray& torque, const ChainPart& part, Out& out) {
    for (std::size_t i = 0; i < part.joints.size(); ++i)
      out(part.joints[i]) = torque.data(static_cast<Eigen::Index>(i));
  }

  Impl(const Impl& other) : Impl(other.data, other.tool_offset, other.gravity_vector) {}
  Impl& operator=(const Impl&) = delete;

  void load(const Eigen::Ref<const Eigen::VectorXd>& values, KDL::JntArray& target) const {
    eigen_assert(values.size() == target.data.size());
    target.data = values;
  }

  void build_tool_path() {
    const int n = static_cast<int>(data.joint_names.size());
    constants.clear();
    Constant accumulated;
    for (int index : data.chain_segments) {
      const detail::TreeSegment& s = data.segments[static_cast<std::size_t>(index)];
      if (s.joint < 0) {
        accumulated = compose(accumulated, to_constant(s.segment.pose(0.0)));
        continue;
      }
      const auto [before, after] = split_motion(s.segment);
      constants.push_back(compose(accumulated, before));
      accumulated = after;
      chain_joints.push_back(s.joint);
      chain_prismatic.push_back(s.segment.getJoint().getType() == KDL::Joint::TransAxis);
    }
    constants.push_back(accumulated);
    chain_has_all_joints = static_cast<int>(chain_joints.size()) == n;
    axes.setZero(3, static_cast<Eigen::Index>(chain_joints.size()));
    origins.setZero(3, static_cast<Eigen::Index>(chain_joints.size()));
  }

  void build_tree() {
    const int n = static_cast<int>(data.joint_names.size());
    const std::size_t count = data.segments.size();
    joint_anchors.assign(static_cast<std::size_t>(n), -1);
    joint_constants.assign(static_cast<std::size_t>(n), Constant{});
    joint_prismatic.assign(static_cast<std::size_t>(n), 0);
    link_anchors.assign(count, -1);
    link_constants.assign(count, Constant{});
    for (std::size_t i = 0; i < count; ++i) {
      const detail::TreeSegment& s = data.segments[i];
      // From the anchor's moved frame to this segment's parent link frame.
      const int anchor = s.parent < 0 ? -1 : link_anchors[static_cast<std::size_t>(s.parent)];
      const Constant to_parent =
          s.parent < 0 ? Constant{} : link_constants[static_cast<std::size_t>(s.parent)];
      if (s.joint < 0) {
        link_anchors[i] = anchor;
        link_constants[i] = compose(to_parent, to_constant(s.segment.pose(0.0)));
        continue;
      }
      const auto [before, after] = split_motion(s.segment);
      const auto j = static_cast<std::size_t>(s.joint);
      joint_anchors[j] = anchor;
      joint_constants[j] = compose(to_parent, before);
      joint_prismatic[j] = s.segment.getJoint().getType() == KDL::Joint::TransAxis;
      link_anchors[i] = s.joint;
      link_constants[i] = after;
    }
    joint_frames.assign(static_cast<std::size_t>(n), Constant{});
    tree_axes.setZero(3, n);
    tree_origins.setZero(3, n);
    frame_paths.assign(data.frames.size() + 1, {});
    frame_paths[0] = chain_joints;
    for (std::size_t f = 0; f < data.frames.size(); ++f) {
      std::vector<int>& path = frame_paths[f + 1];
      for (int i = data.frames[f].segment; i >= 0;
           i = data.segments[static_cast<std::size_t>(i)].parent) {
        if (data.segments[static_cast<std::size_t>(i)].joint >= 0)
          path.insert(path.begin(), data.segments[static_cast<std::size_t>(i)].joint);
      }
    }
  }

  // The tool frame and, if `J` is given, its Jacobian (base axes, reference point at the tool
  // point). Column j is [a x (p_tool - o); a] for a revolute joint with axis a through o and
  // [a; 0] for a prismatic one. Equivalent to KDL's ChainJntToJacSolver (which the tests
  // cross-check through the DH reference) but without its per-column reference-point shifts.
  void tool_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& values, Pose& tool, Jacobian* J) {
    Eigen::Matrix3d R = constants[0].rotation;
    Eigen::Vector3d p = constants[0].position;
    const int k = static_cast<int>(constants.size()) - 1;
    for (int j = 0; j < k; ++j) {
      if (J != nullptr) {
        axes.col(j) = R.col(2);
        origins.col(j) = p;
      }
      move(chain_prismatic[static_cast<std::size_t>(j)] != 0,
           values(chain_joints[static_cast<std::size_t>(j)]), R, p);
      const Constant& next = constants[static_cast<std::size_t>(j) + 1];
      p.noalias() += R * next.position;
      R = (R * next.rotation).eval();
    }
    tool.position = p;
    tool.rotation = R;
    if (J == nullptr)
      return;
    if (!chain_has_all_joints)
      J->setZero();
    for (int c = 0; c < k; ++c) {
      const Eigen::Vector3d a = axes.col(c);
      const int column = chain_joints[static_cast<std::size_t>(c)];
      if (chain_prismatic[static_cast<std::size_t>(c)]) {
        J->col(column) << a, Eigen::Vector3d::Zero();
      } else {
        J->col(column) << a.cross(tool.position - origins.col(c)), a;
      }
    }
  }

  // One pass over the tree's joints (a parent before its children): every joint's axis, axis
  // point and moved frame.
  void tree_pass(const Eigen::Ref<const Eigen::VectorXd>& values) {
    static const Constant base;
    for (std::size_t j = 0; j < joint_frames.size(); ++j) {
      const int anchor = joint_anchors[j];
      Constant& frame = joint_frames[j];
      const Constant& from = anchor < 0 ? base : joint_frames[static_cast<std::size_t>(anchor)];
      frame.rotation.noalias() = from.rotation * joint_constants[j].rotation;
      frame.position.noalias() = from.rotation * joint_constants[j].position;
      frame.position += from.position;
      const auto column = static_cast<Eigen::Index>(j);
      tree_axes.col(column) = frame.rotation.col(2);
      tree_origins.col(column) = frame.position;
      move(joint_prismatic[j] != 0, values(column), frame.rotation, frame.position);
    }
  }

  // Segment `s`'s link frame from the last tree pass.
  void link_pose(int s, Pose& pose) const {
    const Constant& link = link_constants[static_cast<std::size_t>(s)];
    const int anchor = link_anchors[static_cast<std::size_t>(s)];
    if (anchor < 0) {
      pose.rotation = link.rotation;
      pose.position = link.position;
      return;
    }
    const Constant& from = joint_frames[static_cast<std::size_t>(anchor)];
    pose.rotation.noalias() = from.rotation * link.rotation;
    pose.position.noalias() = from.rotation * link.position;
    pose.position += from.position;
  }

  // Frame `frame` (>= 1) from the last tree pass.
  void named_frame(int frame, Pose& pose, Jacobian& J) const {
    const detail::NamedFrame& f = data.frames[static_cast<std::size_t>(frame) - 1];
    if (f.segment < 0)
      pose = Pose{};
    else
      link_pose(f.segment, pose);
    if (f.has_offset) {
      pose.position += pose.rotation * f.offset.position;
      pose.rotation = (pose.rotation * f.offset.rotation).eval();
    }
    J.setZero();
    for (int j : frame_paths[static_cast<std::size_t>(frame)]) {
      const Eigen::Vector3d a = tree_axes.col(j);
      if (data.joint_kinds[static_cast<std::size_t>(j)] == JointKind::prismatic) {
        J.col(j) << a, Eigen::Vector3d::Zero();
      } else {
        J.col(j) << a.cross(pose.position - tree_origins.col(j)), a;
      }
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
  return KdlRobot(std::make_unique<Impl>(detail::tree_from_urdf(urdf, options, source),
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

int KdlRobot::frame_count() const {
  return static_cast<int>(impl_->data.frames.size()) + 1;
}

const std::string& KdlRobot::frame_name(int frame) const {
  static const std::string tool = "tool";
  eigen_assert(frame >= 0 && frame < frame_count());
  return frame == 0 ? tool : impl_->data.frames[static_cast<std::size_t>(frame) - 1].name;
}

const std::string& KdlRobot::frame_link(int frame) const {
  eigen_assert(frame >= 0 && frame < frame_count());
  if (frame == 0)
    return impl_->data.tip_link;
  const detail::NamedFrame& f = impl_->data.frames[static_cast<std::size_t>(frame) - 1];
  return f.segment < 0
             ? impl_->data.base_link
             : impl_->data.segments[static_cast<std::size_t>(f.segment)].segment.getName();
}

bool KdlRobot::has_tool_frame() const {
  return !impl_->data.tip_link.empty();
}

std::vector<int> KdlRobot::frame_joints(int frame) const {
  eigen_assert(frame >= 0 && frame < frame_count());
  std::vector<int> joints = impl_->frame_paths[static_cast<std::size_t>(frame)];
  std::sort(joints.begin(), joints.end());
  return joints;
}

void KdlRobot::frames_pose_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q,
                                        const std::vector<int>& frames, std::vector<Pose>& poses,
                                        std::vector<Jacobian>& jacobians) const {
  Impl& w = *impl_;
  eigen_assert(poses.size() >= frames.size() && jacobians.size() >= frames.size());
  bool named = false;
  for (int f : frames)
    named = named || f != 0;
  if (named)
    w.tree_pass(q);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    eigen_assert(jacobians[i].cols() == dof());
    if (frames[i] == 0)
      w.tool_and_jacobian(q, poses[i], &jacobians[i]);
    else
      w.named_frame(frames[i], poses[i], jacobians[i]);
  }
}

bool KdlRobot::is_chain() const {
  return impl_->data.is_chain;
}

void KdlRobot::body_pose(const Eigen::Ref<const Eigen::VectorXd>& q, int index, Pose& pose) const {
  Impl& w = *impl_;
  eigen_assert(index >= 0 && index < static_cast<int>(w.data.bodies.size()));
  w.tree_pass(q);
  w.link_pose(index, pose);
}

void KdlRobot::mass_matrix(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::MatrixXd& M) const {
  Impl& w = *impl_;
  w.load(q, w.q);
  if (w.chain_dynamics) {
    w.chain_dynamics->JntToMass(w.q, w.mass);
    M = w.mass.data;
    return;
  }
  const int n = dof();
  M.resize(n, n);
  if (!w.parts.empty()) {
    M.setZero();
    for (const auto& part : w.parts) {
      Impl::gather(q, *part, part->q);
      part->dynamics->JntToMass(part->q, part->mass);
      for (std::size_t a = 0; a < part->joints.size(); ++a) {
        for (std::size_t b = 0; b < part->joints.size(); ++b) {
          M(part->joints[a], part->joints[b]) =
              part->mass(static_cast<unsigned int>(a), static_cast<unsigned int>(b));
        }
      }
    }
    return;
  }
  // Column i of M is the torque that accelerates joint i alone, at rest and without gravity.
  SetToZero(w.qd);
  for (int i = 0; i < n; ++i) {
    SetToZero(w.qdd);
    w.qdd(static_cast<unsigned int>(i)) = 1.0;
    w.tree_dynamics_no_gravity->CartToJnt(w.q, w.qd, w.qdd, w.no_wrenches, w.torque);
    M.col(i) = w.torque.data;
  }
  M = (0.5 * (M + M.transpose())).eval();
}

void KdlRobot::coriolis(const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd,
                        Eigen::Ref<Eigen::VectorXd> c) const {
  Impl& w = *impl_;
  w.load(q, w.q);
  w.load(qd, w.qd);
  if (w.chain_dynamics) {
    w.chain_dynamics->JntToCoriolis(w.q, w.qd, w.torque);
  } else if (!w.parts.empty()) {
    c.setZero();
    for (const auto& part : w.parts) {
      Impl::gather(q, *part, part->q);
      Impl::gather(qd, *part, part->qd);
      part->dynamics->JntToCoriolis(part->q, part->qd, part->torque);
      Impl::scatter(part->torque, *part, c);
    }
    return;
  } else {
    SetToZero(w.qdd);
    w.tree_dynamics_no_gravity->CartToJnt(w.q, w.qd, w.qdd, w.no_wrenches, w.torque);
  }
  c = w.torque.data;
}

void KdlRobot::gravity(const Eigen::Ref<const Eigen::VectorXd>& q,
                       Eigen::Ref<Eigen::VectorXd> g) const {
  Impl& w = *impl_;
  w.load(q, w.q);
  if (w.chain_dynamics) {
    w.chain_dynamics->JntToGravity(w.q, w.torque);
  } else if (!w.parts.empty()) {
    g.setZero();
    for (const auto& part : w.parts) {
      Impl::gather(q, *part, part->q);
      part->dynamics->JntToGravity(part->q, part->torque);
      Impl::scatter(part->torque, *part, g);
    }
    return;
  } else {
    SetToZero(w.qd);
    SetToZero(w.qdd);
    w.tree_dynamics->CartToJnt(w.q, w.qd, w.qdd, w.no_wrenches, w.torque);
  }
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
