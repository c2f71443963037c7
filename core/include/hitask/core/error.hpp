// Errors raised at setup time. The real-time path reports through status values instead.
#pragma once

#include <stdexcept>
#include <string>

namespace hitask {

/// Misuse detected outside the real-time path: bad options, bad dimensions, unreadable files,
/// unknown names. The message names the offending field, argument or file and what was expected.
class InvalidArgument : public std::invalid_argument {
 public:
  explicit InvalidArgument(const std::string& what) : std::invalid_argument(what) {}
};

/// A requested feature exists by name but was not compiled into this build.
class NotAvailable : public std::runtime_error {
 public:
  explicit NotAvailable(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace hitask
