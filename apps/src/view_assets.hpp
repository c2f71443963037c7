// The files of the run viewer (apps/view/ and three.js), compiled into the program by
// apps/view/embed_assets.cmake so that view.html needs nothing at view time.
#pragma once

#include <cstddef>
#include <string_view>

namespace hitask::app::view_assets {

/// False when the build found no three.js (HITASK_WITH_VIEW): the arrays below are then empty.
extern const bool available;

extern const char page[];  ///< apps/view/view.html, the template
extern const std::size_t page_size;
extern const char style[];  ///< apps/view/view.css
extern const std::size_t style_size;
extern const char script[];  ///< apps/view/view.js
extern const std::size_t script_size;
extern const char three[];  ///< three.min.js
extern const std::size_t three_size;
extern const char orbit_controls[];  ///< examples/js/controls/OrbitControls.js
extern const std::size_t orbit_controls_size;

inline std::string_view view(const char* data, std::size_t size) {
  return {data, size};
}

}  // namespace hitask::app::view_assets
