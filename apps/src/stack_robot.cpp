#include "stack_robot.hpp"

#include <string>

#include "hitask/core/error.hpp"

namespace hitask {

KdlRobot load_stack_robot(const TaskStackFile& file) {
  ChainOptions options;
  options.base_link = file.robot_base.value;
  options.tip_link = file.robot_tip.value;
  for (const TaskStackFile::Frame& frame : file.robot_frames)
    options.frames.push_back(FrameDefinition{frame.name.value, frame.link, frame.offset});
  try {
    return load_robot(file.robot.value, options);
  } catch (const InvalidArgument& e) {
    // Point at the field the message is about, where one is named.
    const std::string message = e.what();
    SourceLocation where = file.robot.location;
    std::string field = "robot";
    const auto names = [&](const std::string& what) {
      return message.find(what) != std::string::npos;
    };
    if (file.robot_base.given() && names("base link '" + file.robot_base.value + "'")) {
      where = file.robot_base.location;
      field = "robot.base";
    } else if (file.robot_tip.given() && names("tip link '" + file.robot_tip.value + "'")) {
      where = file.robot_tip.location;
      field = "robot.tip";
    } else {
      for (const TaskStackFile::Frame& frame : file.robot_frames) {
        if (names("frame '" + frame.name.value + "'")) {
          where = frame.name.location;
          field = "robot.frames." + frame.name.value;
          break;
        }
      }
    }
    throw FileError(where, field + ": " + message);
  }
}

}  // namespace hitask
