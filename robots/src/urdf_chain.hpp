// URDF (urdfdom) to KDL chain conversion. Private to hitask::robots.
#pragma once

#include <kdl/chain.hpp>
#include <string>
#include <vector>

#include "hitask/robots/kdl_robot.hpp"

namespace hitask::detail {

struct ChainData {
  KDL::Chain chain;
  std::string robot_name;
  std::string source;
  std::string base_link;
  std::string tip_link;
  std::vector<std::string> joint_names;
  std::vector<JointKind> joint_kinds;
  JointLimits limits;
  std::vector<BodyInertial> bodies;
  std::vector<VisualShape> visuals;
  std::vector<std::string> warnings;  ///< KdlRobot::load_warnings()
};

/// Parses URDF text and extracts the chain. `source` names the text in error messages.
ChainData chain_from_urdf(const std::string& urdf, const ChainOptions& options,
                          const std::string& source);

}  // namespace hitask::detail
