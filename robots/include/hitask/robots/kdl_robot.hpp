// A fixed-base robot tree loaded from URDF: kinematics of its named frames (RobotModel) and
// rigid-body dynamics for simulation. URDF parsing uses urdfdom and the computations use Orocos
// KDL; neither appears in this header.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "hitask/core/robot_model.hpp"
#include "hitask/robots/arm_dynamics.hpp"

namespace hitask {

/// A named frame fixed to a link: its pose is the link frame's composed with `offset`.
struct FrameDefinition {
  std::string name;  ///< unique among the frames (links, "tool" and the other definitions)
  std::string link;  ///< the URDF link it is fixed to
  Pose offset;       ///< m; frame axes in link axes (URDF origin xyz + rpy)
};

/// Which part of a URDF tree becomes the model, its tool frame and its extra frames.
struct ChainOptions {
  /// Root of the model (its frame is the base frame); every link below it belongs to the model.
  /// Empty: the URDF root link.
  std::string base_link;
  /// The link that carries the tool frame. Empty: follow the tree from the base link while each
  /// link has exactly one child; if the tree branches the model has no tool frame
  /// (`has_tool_frame()` is false) and tasks must name their frames.
  std::string tip_link;
  /// Fixed tool frame in the tip link's frame (m; tool axes in tip-link axes). The pose and the
  /// Jacobian refer to this frame's origin. Identity: the tip link frame itself.
  Pose tool_offset;
  /// Frames fixed to links by an offset, in addition to the tool frame and one frame per link.
  std::vector<FrameDefinition> frames;
  /// Gravitational acceleration in base axes, m/s^2, used by `gravity()`.
  Eigen::Vector3d gravity_vector{0.0, 0.0, -9.81};
};

/// Kind of a moving joint. Fixed URDF joints join their links into one body and are not counted
/// in `dof()`.
enum class JointKind { revolute, continuous, prismatic };

/// Mass properties of one body of the tree (one per link below the base, including links attached
/// by fixed joints, and the massless tool segment), in that body's frame.
struct BodyInertial {
  std::string name;                                   ///< URDF link name ("tool" for the offset)
  int parent = -1;                                    ///< index in `bodies()`, -1: the base link
  double mass = 0.0;                                  ///< kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< centre of mass, m, body frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the COM, kg m^2, body axes
};

/// A primitive shape of a link's URDF `<visual>`, for drawing only (no computation uses it).
/// Meshes are not read: a link whose visuals are all meshes has no entry.
struct VisualShape {
  enum class Kind { box, cylinder, sphere };
  Kind kind = Kind::box;
  /// The link that carries it: -1 for the base link, otherwise the index into `bodies()`.
  int body = -1;
  /// m. box: edge lengths along x, y, z; cylinder: radius, length (along its z axis), 0;
  /// sphere: radius, 0, 0.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Pose origin;  ///< in the link frame
};

/// Robot model built from a URDF tree. Joints are numbered depth-first from the base link,
/// the children of a link in the order of their joints' names (a chain: from base to tip). Frames:
/// 0 is the tool, then one per link below the base (named as the link), then
/// `ChainOptions::frames`. Kinematics calls (`forward_kinematics`, `jacobian`,
/// `pose_and_jacobian`, `frames_pose_and_jacobian`, `body_pose`) use preallocated workspaces and
/// do not allocate or throw; they expect q of size dof() with finite entries (use
/// `check_configuration` off the hot path). The dynamics calls are meant for simulation; see
/// docs/robots.md for their allocation behaviour. One instance must not be used from two threads
/// at once; copies are independent.
class KdlRobot final : public RobotModel, public ArmDynamics {
 public:
  /// Loads a URDF file. Throws InvalidArgument naming the file, link or joint on a missing or
  /// malformed file, unknown base/tip links, unsupported joints or bad limits/inertias.
  static KdlRobot from_urdf_file(const std::string& path, const ChainOptions& options = {});
  /// Loads URDF text; `source` names it in error messages.
  static KdlRobot from_urdf_string(const std::string& urdf, const ChainOptions& options = {},
                                   const std::string& source = "URDF text");
  /// Loads a built-in robot ("lbr4", "iiwa14"); see `builtin_robot_names()`.
  static KdlRobot builtin(const std::string& name, const ChainOptions& options = {});

  KdlRobot(const KdlRobot& other);
  KdlRobot& operator=(const KdlRobot& other);
  KdlRobot(KdlRobot&& other) noexcept;
  KdlRobot& operator=(KdlRobot&& other) noexcept;
  ~KdlRobot() override;

  // RobotModel
  int dof() const override;
  const std::vector<std::string>& joint_names() const override;
  const JointLimits& limits() const override;
  void forward_kinematics(const Eigen::Ref<const Eigen::VectorXd>& q, Pose& tool) const override;
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Jacobian& jacobian) const override;
  void pose_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q, Pose& tool,
                         Jacobian& jacobian) const override;

  int frame_count() const override;
  const std::string& frame_name(int frame) const override;
  bool has_tool_frame() const override;
  std::vector<int> frame_joints(int frame) const override;
  void frames_pose_and_jacobian(const Eigen::Ref<const Eigen::VectorXd>& q,
                                const std::vector<int>& frames, std::vector<Pose>& poses,
                                std::vector<Jacobian>& jacobians) const override;

  /// The link frame `frame` is fixed to (the tip link for the tool frame, "" without one).
  const std::string& frame_link(int frame) const;

  /// Replaces the limits (e.g. to add acceleration limits, which URDF cannot express). Validated.
  void set_limits(const JointLimits& limits);

  /// The URDF's robot name, where it came from (file path, "built-in lbr4", ...), the base link
  /// and the tool frame's link (empty without a tool frame).
  const std::string& robot_name() const;
  const std::string& source() const;
  const std::string& base_link() const;
  const std::string& tip_link() const;
  const Pose& tool_offset() const;
  const Eigen::Vector3d& gravity_vector() const;
  /// True when the model's links form one chain from the base to the tip link (the dynamics
  /// then use KDL's chain solvers, otherwise its tree solver; docs/robots.md).
  bool is_chain() const;
  /// Kind of each moving joint, in joint order.
  const std::vector<JointKind>& joint_kinds() const;
  /// What loaded but looks wrong, one message each naming the source and the joint: a moving
  /// joint whose link (with the links fixed to it) has zero mass. Empty for the built-in robots.
  const std::vector<std::string>& load_warnings() const;

  /// The bodies of the tree, base excluded, depth-first (a parent before its children).
  const std::vector<BodyInertial>& bodies() const;
  /// The box, cylinder and sphere visuals of the base link and of the bodies.
  const std::vector<VisualShape>& visuals() const;
  /// Pose of body `index` (0 <= index < bodies().size()) in the base frame. No allocation.
  void body_pose(const Eigen::Ref<const Eigen::VectorXd>& q, int index, Pose& pose) const;

  // ArmDynamics (for simulation): M(q) qdd + c(q, qd) + g(q) = tau.
  const RobotModel& kinematics() const override { return *this; }
  /// Joint-space mass matrix M(q), symmetric positive definite; `M` is resized to n x n if needed
  /// (no allocation when it already is).
  void mass_matrix(const Eigen::Ref<const Eigen::VectorXd>& q, Eigen::MatrixXd& M) const override;
  /// Coriolis and centrifugal torques c(q, qd) = C(q, qd) qd; `c` must have size n.
  void coriolis(const Eigen::Ref<const Eigen::VectorXd>& q,
                const Eigen::Ref<const Eigen::VectorXd>& qd,
                Eigen::Ref<Eigen::VectorXd> c) const override;
  /// Gravity torques g(q) = dV/dq (the torques that hold the arm still); `g` must have size n.
  void gravity(const Eigen::Ref<const Eigen::VectorXd>& q,
               Eigen::Ref<Eigen::VectorXd> g) const override;

  /// Throws InvalidArgument (prefixed by `what`) unless q has dof() entries, all finite. For use
  /// off the real-time path, e.g. on user input.
  void check_configuration(const Eigen::Ref<const Eigen::VectorXd>& q,
                           const std::string& what = "q") const;

 private:
  struct Impl;
  explicit KdlRobot(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Names accepted by `KdlRobot::builtin` and `load_robot`.
std::vector<std::string> builtin_robot_names();
/// True if `name` is a built-in robot name.
bool is_builtin_robot(const std::string& name);
/// The URDF text of a built-in robot; throws InvalidArgument listing the names if unknown.
std::string builtin_robot_urdf(const std::string& name);
/// A built-in name if `name_or_path` is one, otherwise a URDF file path.
KdlRobot load_robot(const std::string& name_or_path, const ChainOptions& options = {});

}  // namespace hitask
