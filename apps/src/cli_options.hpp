// Checks of numeric command-line values that CLI11's own validators do not make: NaN, inf and
// numbers beyond a double's range parse as doubles, and their range messages print the limits
// of a double instead of the rule.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "hitask/core/error.hpp"

namespace hitask::app {

/// The text the user gave to `option` ("" if none), for messages.
inline std::string given_text(const CLI::Option& option) {
  return option.results().empty() ? std::string() : option.results().front();
}

/// The checked value of a numeric option: nullopt if the option was not given. Throws
/// InvalidArgument "<option> must be <rule>, got <text>" if the value is empty, not finite (NaN,
/// inf, 1e400) or `ok(value)` is false. `rule` reads like "> 0 s" or ">= 0".
template <class T, class Ok>
std::optional<T> checked_option(const CLI::Option& option, const std::optional<T>& value,
                                std::string_view rule, Ok ok) {
  if (option.count() == 0)
    return std::nullopt;
  const std::string name = option.get_name();
  if (!value)
    throw InvalidArgument(name + " must be a number " + std::string(rule) + ", got ''");
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(*value)) {
      throw InvalidArgument(name + " must be a finite number " + std::string(rule) + ", got '" +
                            given_text(option) + "'");
    }
  }
  if (!ok(*value))
    throw InvalidArgument(name + " must be " + std::string(rule) + ", got " + given_text(option));
  return value;
}

/// Throws InvalidArgument "<option> must be finite numbers, got '<text>' (entry k)" unless every
/// value of a list option is finite.
inline void check_finite(const CLI::Option& option, const std::vector<double>& values) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i]))
      continue;
    const std::string text =
        i < option.results().size() ? option.results()[i] : std::to_string(values[i]);
    throw InvalidArgument(option.get_name() + " must be finite numbers, got '" + text +
                          "' (entry " + std::to_string(i + 1) + ")");
  }
}

}  // namespace hitask::app
