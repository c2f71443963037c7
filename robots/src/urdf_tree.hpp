// URDF (urdfdom) to the model's tree of KDL segments. Private to hitask::robots.
#pragma once

#include <kdl/chain.hpp>
#include <kdl/segment.hpp>
#include <string>
#include <vector>

#include "hitask/robots/kdl_robot.hpp"

namespace hitask::detail {

/// One link below the base with the joint that carries it.
struct TreeSegment {
  int parent = -1;       ///< index in RobotData::segments, -1: the base link
  int joint = -1;        ///< index of the moving joint, -1: a fixed joint
  KDL::Segment segment;  ///< joint and link frame relative to the parent link frame
};

/// A named frame: a link's frame (segment, or -1 for the base) composed with an offset.
struct NamedFrame {
  std::string name;
  int segment = -1;
  Pose offset;
  bool has_offset = false;
};

struct RobotData {
  std::string robot_name;
  std::string source;
  std::string base_link;
  std::string tip_link;  ///< empty: no tool frame
  /// Depth-first from the base, a parent before its children; the tool segment (if the tool
  /// offset is not the identity) is last.
  std::vector<TreeSegment> segments;
  /// The segments from the base to the tool frame, in order (the tool segment included).
  std::vector<int> chain_segments;
  bool is_chain = false;      ///< every link lies on the base-to-tip path
  bool tool_segment = false;  ///< the last segment is the tool offset's
  /// Frames 1, 2, ...: the base link, each link, then the user's frames (frame 0 is the tool).
  std::vector<NamedFrame> frames;
  std::vector<std::string> joint_names;
  std::vector<JointKind> joint_kinds;
  JointLimits limits;
  std::vector<BodyInertial> bodies;  ///< one per segment
  std::vector<VisualShape> visuals;
  std::vector<std::string> warnings;  ///< KdlRobot::load_warnings()

  /// The chain of `chain_segments` as a KDL chain.
  KDL::Chain chain() const;
};

/// Parses URDF text and builds the tree. `source` names the text in error messages.
RobotData tree_from_urdf(const std::string& urdf, const ChainOptions& options,
                         const std::string& source);

}  // namespace hitask::detail
