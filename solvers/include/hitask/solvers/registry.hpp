// The table of QP backends, keyed by name. Every name exists in every build; `available` says
// whether the backend was compiled in.
#pragma once

#include <memory>
#include <span>
#include <string_view>

#include "hitask/core/qp_backend.hpp"

namespace hitask {

struct BackendInfo {
  std::string_view name;          ///< e.g. "active_set"
  std::string_view description;   ///< one line for `hitask solvers`
  std::string_view cmake_option;  ///< the option that compiles it in ("" if always built)
  bool available;                 ///< compiled into this build
};

/// All backends, the default ("active_set") first.
std::span<const BackendInfo> backends();

/// The default backend's name.
constexpr std::string_view default_backend_name() {
  return "active_set";
}

/// A new, not yet set up backend. Throws InvalidArgument for an unknown name (listing the known
/// ones) and NotAvailable for a known one that was not compiled in (naming its CMake option).
std::unique_ptr<QpBackend> make_backend(std::string_view name);

}  // namespace hitask
