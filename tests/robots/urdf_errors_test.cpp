// Bad URDF input: every failure is an InvalidArgument naming the file, link or joint and what was
// expected.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "hitask/core/error.hpp"
#include "hitask/robots/kdl_robot.hpp"

namespace hitask {
namespace {

// A three-link URDF whose second joint is `joint2` (text spliced in).
std::string urdf_with(const std::string& joint2, const std::string& extra = "") {
  return R"(<?xml version="1.0"?>
<robot name="toy">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="10"/>
  </joint>
  )" + joint2 +
         extra + "\n</robot>\n";
}

const std::string kRevolute2 = R"(<joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="2" effort="0"/>
  </joint>)";

std::string message_of(const std::string& urdf, const ChainOptions& options = {}) {
  try {
    KdlRobot::from_urdf_string(urdf, options, "test.urdf");
  } catch (const InvalidArgument& e) {
    return e.what();
  }
  return "(no error)";
}

#define EXPECT_CONTAINS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)

TEST(UrdfLoading, ToyChainLoads) {
  const KdlRobot robot = KdlRobot::from_urdf_string(urdf_with(kRevolute2));
  EXPECT_EQ(robot.dof(), 2);
  EXPECT_EQ(robot.tip_link(), "l2");
  EXPECT_TRUE(std::isinf(robot.limits().torque_max(1)));  // effort="0": unknown
  EXPECT_DOUBLE_EQ(robot.limits().velocity_max(1), 2.0);
}

// `urdf` with `text` inserted right after the opening tag of link `link`.
std::string with_in_link(std::string urdf, const std::string& link, const std::string& text) {
  const std::string tag = "<link name=\"" + link + "\">";
  const std::size_t at = urdf.find(tag);
  if (at != std::string::npos)
    return urdf.insert(at + tag.size(), text);
  const std::string empty = "<link name=\"" + link + "\"/>";
  return urdf.replace(urdf.find(empty), empty.size(), tag + text + "</link>");
}

TEST(UrdfLoading, VisualPrimitivesAreReadAndMeshesSkipped) {
  std::string urdf = with_in_link(urdf_with(kRevolute2), "base",
                                  R"(<visual><origin xyz="0 0 0.05"/><geometry>
      <box size="0.3 0.2 0.1"/></geometry></visual>
    <visual><geometry><mesh filename="package://toy/base.stl"/></geometry></visual>)");
  urdf = with_in_link(urdf, "l2", R"(<visual><origin xyz="0 0 0.25" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.5"/></geometry></visual>
    <visual><geometry><sphere radius="0.06"/></geometry></visual>)");
  const KdlRobot robot = KdlRobot::from_urdf_string(urdf);
  const std::vector<VisualShape>& v = robot.visuals();
  ASSERT_EQ(v.size(), 3u);  // the mesh is not read
  EXPECT_EQ(v[0].kind, VisualShape::Kind::box);
  EXPECT_EQ(v[0].body, -1);  // the base link
  EXPECT_TRUE(v[0].size.isApprox(Eigen::Vector3d(0.3, 0.2, 0.1)));
  EXPECT_DOUBLE_EQ(v[0].origin.position.z(), 0.05);
  EXPECT_EQ(v[1].kind, VisualShape::Kind::cylinder);
  EXPECT_EQ(robot.bodies()[static_cast<std::size_t>(v[1].body)].name, "l2");
  EXPECT_TRUE(v[1].size.isApprox(Eigen::Vector3d(0.04, 0.5, 0.0)));
  // rpy (pi/2, 0, 0): the cylinder's axis z lies along the link's -y.
  EXPECT_TRUE(
      (v[1].origin.rotation * Eigen::Vector3d::UnitZ()).isApprox(-Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_EQ(v[2].kind, VisualShape::Kind::sphere);
  EXPECT_DOUBLE_EQ(v[2].size.x(), 0.06);
  EXPECT_TRUE(KdlRobot::builtin("lbr4").visuals().empty());
}

TEST(UrdfErrors, NegativeVisualSizeNamesTheLink) {
  const std::string urdf = with_in_link(urdf_with(kRevolute2), "l1",
                                        R"(<visual><geometry><sphere radius="-0.1"/></geometry>
    </visual>)");
  const std::string message = message_of(urdf);
  EXPECT_CONTAINS(message, "test.urdf: link 'l1': visual geometry sizes must be finite and >= 0");
}

TEST(UrdfLoading, PrismaticAndContinuousJoints) {
  const std::string joint2 = R"(<joint name="j2" type="prismatic">
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.5"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.3" velocity="0.5" effort="100"/>
  </joint>)";
  std::string urdf = urdf_with(joint2);
  urdf.replace(urdf.find("type=\"revolute\""), 15, "type=\"continuous\"");
  const KdlRobot robot = KdlRobot::from_urdf_string(urdf);
  EXPECT_EQ(robot.joint_kinds(),
            (std::vector<JointKind>{JointKind::continuous, JointKind::prismatic}));
  EXPECT_TRUE(std::isinf(robot.limits().position_max(0)));
  EXPECT_DOUBLE_EQ(robot.limits().position_max(1), 0.3);
  Pose p;
  Jacobian J(6, 2);
  Eigen::Vector2d q(0.5, 0.2);
  robot.pose_and_jacobian(q, p, J);
  // Slide 0.2 along l1's x (rotated by 0.5 about z), 0.6 up.
  EXPECT_NEAR(p.position.x(), 0.2 * std::cos(0.5), 1e-12);
  EXPECT_NEAR(p.position.y(), 0.2 * std::sin(0.5), 1e-12);
  EXPECT_NEAR(p.position.z(), 0.6, 1e-12);
  EXPECT_NEAR(J(0, 1), std::cos(0.5), 1e-12);
  EXPECT_NEAR(J(5, 1), 0.0, 1e-12);
  EXPECT_NEAR(J(5, 0), 1.0, 1e-12);
}

TEST(UrdfErrors, MissingFile) {
  try {
    KdlRobot::from_urdf_file("/nonexistent/dir/arm.urdf");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_CONTAINS(e.what(), "/nonexistent/dir/arm.urdf");
    EXPECT_CONTAINS(e.what(), "cannot be opened");
  }
  // load_robot treats unknown names as paths.
  try {
    load_robot("no_such_robot");
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_CONTAINS(e.what(),
                    "'no_such_robot' is neither a built-in robot (lbr4, iiwa14, dual_lbr4, "
                    "workcell_lbr4_1, ");
  }
}

TEST(UrdfErrors, MalformedFileNamesTheFile) {
  const std::string path = ::testing::TempDir() + "hitask_malformed.urdf";
  {
    std::ofstream out(path);
    out << "<robot name=\"broken\"><link name=\"a\"></robot";
  }
  try {
    KdlRobot::from_urdf_file(path);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_CONTAINS(e.what(), path);
    EXPECT_CONTAINS(e.what(), "not a valid URDF");
  }
  std::remove(path.c_str());
}

TEST(UrdfErrors, NotARobot) {
  EXPECT_CONTAINS(message_of("<?xml version=\"1.0\"?><nothing/>"), "not a valid URDF");
  EXPECT_CONTAINS(message_of(""), "test.urdf");
  // A joint referring to a link that does not exist: urdfdom's reason is passed on.
  const std::string bad = urdf_with(
      R"(<joint name="j2" type="fixed"><parent link="l1"/><child link="ghost"/></joint>)");
  const std::string msg = message_of(bad);
  EXPECT_CONTAINS(msg, "not a valid URDF");
  EXPECT_CONTAINS(msg, "ghost");
}

TEST(UrdfErrors, UnknownBaseOrTipLink) {
  ChainOptions options;
  options.base_link = "pedestal";
  std::string msg = message_of(urdf_with(kRevolute2), options);
  EXPECT_CONTAINS(msg, "base link 'pedestal' not found");
  EXPECT_CONTAINS(msg, "base, l1, l2");
  options = {};
  options.tip_link = "gripper";
  msg = message_of(urdf_with(kRevolute2), options);
  EXPECT_CONTAINS(msg, "tip link 'gripper' not found");
  EXPECT_CONTAINS(msg, "test.urdf");
}

TEST(UrdfErrors, TipNotBelowBase) {
  ChainOptions options;
  options.base_link = "l2";
  options.tip_link = "l1";
  EXPECT_CONTAINS(message_of(urdf_with(kRevolute2), options),
                  "tip link 'l1' is not below base link 'l2'");
  options.base_link = "l1";
  EXPECT_CONTAINS(message_of(urdf_with(kRevolute2), options), "is the base link");
}

// Two links that are each other's parent, apart from the root: walking up from either never
// ends, so the loop is refused at load, named, for any choice of tip (it used to hang).
TEST(UrdfErrors, ClosedLoopIsNamedNeverWalked) {
  const std::string joint = R"(<joint name="%s" type="revolute"><parent link="%s"/>
    <child link="%s"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/>
    </joint>)";
  const auto make = [&](const char* name, const char* parent, const char* child) {
    char buffer[512];
    std::snprintf(buffer, sizeof buffer, joint.c_str(), name, parent, child);
    return std::string(buffer);
  };
  const std::string urdf =
      std::string(R"(<robot name="loop"><link name="base"/><link name="a"/>)") +
      R"(<link name="b"/><link name="tool"/>)" + make("j0", "base", "tool") + make("j1", "a", "b") +
      make("j2", "b", "a") + "</robot>";
  for (const char* tip : {"tool", "a", ""}) {
    ChainOptions options;
    options.tip_link = tip;
    const std::string message = message_of(urdf, options);
    EXPECT_CONTAINS(message, "test.urdf: links ");
    EXPECT_CONTAINS(message, "form a closed kinematic loop, not connected to the root link 'base'");
    EXPECT_CONTAINS(message, "'a'");
    EXPECT_CONTAINS(message, "'b'");
  }
}

TEST(UrdfErrors, UnsupportedJointTypes) {
  for (const char* type : {"floating", "planar"}) {
    const std::string joint2 = std::string("<joint name=\"j2\" type=\"") + type +
                               R"("><parent link="l1"/><child link="l2"/></joint>)";
    const std::string msg = message_of(urdf_with(joint2));
    EXPECT_CONTAINS(msg, "joint 'j2' (from link 'l1' to link 'l2') is " + std::string(type));
    EXPECT_CONTAINS(msg, "revolute, continuous, prismatic and fixed");
  }
  // Every link below the base belongs to the model, so a floating joint anywhere below it is
  // refused whatever the tip; a base below it leaves it out.
  ChainOptions options;
  options.tip_link = "l1";
  const std::string joint2 =
      R"(<joint name="j2" type="floating"><parent link="l1"/><child link="l2"/></joint>)";
  EXPECT_CONTAINS(message_of(urdf_with(joint2), options), "is floating");
  options.base_link = "l2";
  options.tip_link = "";
  EXPECT_CONTAINS(message_of(urdf_with(joint2), options), "no moving joint below base link 'l2'");
}

TEST(UrdfErrors, MimicJoint) {
  const std::string joint2 = R"(<joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><axis xyz="0 1 0"/><mimic joint="j1"/>
    <limit lower="-2" upper="2" velocity="2" effort="1"/>
  </joint>)";
  EXPECT_CONTAINS(message_of(urdf_with(joint2)),
                  "joint 'j2' (from link 'l1' to link 'l2') mimics joint 'j1'");
}

// A tree that branches loads without a tool frame: its tasks name their frames.
TEST(UrdfLoading, BranchWithoutATipHasNoToolFrame) {
  const std::string extra = R"(
  <link name="camera"/>
  <joint name="cam" type="fixed"><parent link="l1"/><child link="camera"/></joint>)";
  const KdlRobot tree = KdlRobot::from_urdf_string(urdf_with(kRevolute2, extra), {}, "test.urdf");
  EXPECT_EQ(tree.dof(), 2);
  EXPECT_FALSE(tree.has_tool_frame());
  EXPECT_EQ(tree.tip_link(), "");
  EXPECT_EQ(tree.find_frame("tool"), -1);
  EXPECT_GT(tree.find_frame("camera"), 0);
  EXPECT_EQ(tree.frame_list(), "base, l1, camera, l2");
  ChainOptions options;
  options.tip_link = "l2";
  const KdlRobot tipped = KdlRobot::from_urdf_string(urdf_with(kRevolute2, extra), options);
  EXPECT_TRUE(tipped.has_tool_frame());
  EXPECT_EQ(tipped.dof(), 2);
  EXPECT_FALSE(tipped.is_chain());  // the camera hangs off the base-to-tip path
  options.tool_offset.position.x() = 0.1;
  options.tip_link = "";
  EXPECT_CONTAINS(message_of(urdf_with(kRevolute2, extra), options),
                  "a tool offset is given but the tree branches");
}

TEST(UrdfErrors, FrameDefinitions) {
  ChainOptions options;
  options.frames.push_back(FrameDefinition{"grasp", "nowhere", Pose{}});
  std::string msg = message_of(urdf_with(kRevolute2), options);
  EXPECT_CONTAINS(msg, "test.urdf: frame 'grasp': link 'nowhere' is not a link at or below base");
  EXPECT_CONTAINS(msg, "base, l1, l2");
  options.frames = {FrameDefinition{"l1", "l2", Pose{}}};
  EXPECT_CONTAINS(message_of(urdf_with(kRevolute2), options), "the name 'l1' is taken");
  options.frames = {FrameDefinition{"tool", "l2", Pose{}}};
  EXPECT_CONTAINS(message_of(urdf_with(kRevolute2), options), "the name 'tool' is taken");
  options.frames = {FrameDefinition{"a", "l2", Pose{}}, FrameDefinition{"a", "l1", Pose{}}};
  EXPECT_CONTAINS(message_of(urdf_with(kRevolute2), options), "the name 'a' is taken");
  options.frames = {FrameDefinition{"", "l2", Pose{}}};
  EXPECT_CONTAINS(message_of(urdf_with(kRevolute2), options), "has an empty name");
  Pose skew;
  skew.rotation(0, 1) = 0.5;
  options.frames = {FrameDefinition{"a", "l2", skew}};
  EXPECT_CONTAINS(message_of(urdf_with(kRevolute2), options),
                  "frame 'a' offset rotation is not a rotation matrix");
  skew = Pose{};
  skew.position.y() = NAN;
  options.frames = {FrameDefinition{"a", "l2", skew}};
  EXPECT_CONTAINS(message_of(urdf_with(kRevolute2), options), "frame 'a' offset has a non-finite");
}

TEST(UrdfErrors, BadLimitsAndInertia) {
  std::string joint2 = kRevolute2;
  joint2.replace(joint2.find("lower=\"-2\""), 10, "lower=\"3\"");
  EXPECT_CONTAINS(message_of(urdf_with(joint2)),
                  "joint 'j2' (from link 'l1' to link 'l2'): lower limit");
  std::string urdf = urdf_with(kRevolute2);
  urdf.replace(urdf.find("<mass value=\"1\"/>"), 18, "<mass value=\"-1\"/>");
  EXPECT_CONTAINS(message_of(urdf), "link 'l1': mass must be finite and >= 0");
  urdf = urdf_with(kRevolute2);
  urdf.replace(urdf.find("ixx=\"0.01\""), 10, "ixx=\"-0.5\"");
  EXPECT_CONTAINS(message_of(urdf), "link 'l1': inertia is not positive semi-definite");
}

TEST(UrdfErrors, OnlyFixedJoints) {
  ChainOptions options;
  options.base_link = "l1";
  options.tip_link = "l2";
  const std::string joint2 =
      R"(<joint name="j2" type="fixed"><parent link="l1"/><child link="l2"/></joint>)";
  EXPECT_CONTAINS(message_of(urdf_with(joint2), options), "no moving joint below base link 'l1'");
}

TEST(UrdfErrors, BadToolOffset) {
  ChainOptions options;
  options.tool_offset.rotation(0, 0) = 2.0;
  EXPECT_CONTAINS(message_of(urdf_with(kRevolute2), options), "tool offset rotation");
  options = {};
  options.tool_offset.position(1) = NAN;
  EXPECT_CONTAINS(message_of(urdf_with(kRevolute2), options), "tool offset");
}

// A massless moving link loads (URDFs carry massless helper links) but is never silent.
TEST(UrdfLoading, ZeroMassMovingLinkIsWarnedAbout) {
  const std::string massless =
      R"(<link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>)";
  std::string urdf = urdf_with(kRevolute2);
  urdf.replace(urdf.find(massless), massless.size(), R"(<link name="l2"/>)");
  const KdlRobot tip_massless = KdlRobot::from_urdf_string(urdf, {}, "test.urdf");
  ASSERT_EQ(tip_massless.load_warnings().size(), 1u);
  EXPECT_CONTAINS(tip_massless.load_warnings()[0],
                  "test.urdf: joint 'j2' moves link 'l2' with zero mass (no <inertial>, or mass "
                  "0); nothing after it has mass or inertia");

  // A massive link fixed to the massless one moves with it: the joint moves mass, no warning.
  const std::string hand =
      R"(<link name="hand"><inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="flange" type="fixed"><parent link="l2"/><child link="hand"/></joint>)";
  std::string with_hand = urdf;
  with_hand.insert(with_hand.rfind("</robot>"), hand);
  EXPECT_TRUE(KdlRobot::from_urdf_string(with_hand, {}, "test.urdf").load_warnings().empty());

  // A massless link between massive ones: warned, without the singular-matrix clause.
  std::string middle = urdf_with(kRevolute2);
  const std::string l1 =
      R"(<link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>)";
  middle.replace(
      middle.find(l1), l1.size(),
      R"(<link name="l1"><inertial><mass value="0"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>)");
  const KdlRobot r = KdlRobot::from_urdf_string(middle, {}, "test.urdf");
  ASSERT_EQ(r.load_warnings().size(), 1u);
  EXPECT_CONTAINS(r.load_warnings()[0], "joint 'j1' moves link 'l1' with zero mass");
  EXPECT_EQ(r.load_warnings()[0].find("singular"), std::string::npos);

  for (const std::string& name : builtin_robot_names())
    EXPECT_TRUE(KdlRobot::builtin(name).load_warnings().empty()) << name;
}

}  // namespace
}  // namespace hitask
