// The URDF text of the built-in robots, compiled into the library (see robots/CMakeLists.txt).
#pragma once

#include <string_view>
#include <vector>

namespace hitask::detail {

struct BuiltinUrdf {
  std::string_view name;
  std::string_view urdf;
};

const std::vector<BuiltinUrdf>& builtin_urdfs();

}  // namespace hitask::detail
