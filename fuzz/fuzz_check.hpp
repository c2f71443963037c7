// Copyright (c) hitask contributors. BSD-3-Clause.
// Shared by the fuzz targets: a byte reader that turns fuzzer input into sizes and numbers, and
// the property check that reports a violated invariant. The target bodies are plain functions so
// the same code runs under libFuzzer (fuzz/*_main.cpp) and over the committed corpora in the
// GoogleTest suite tests/robustness (without libFuzzer, in every CI build).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace hitask::fuzz {

/// Thrown by check() when the fuzz targets are built into the tests; under libFuzzer check()
/// prints and aborts instead, so the fuzzer records the input.
struct PropertyViolation : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Selects how a violated property is reported. Default: abort (what libFuzzer needs).
void set_throw_on_violation(bool on);
/// Aborts (or throws PropertyViolation) with `what` unless `ok`.
void check(bool ok, const std::string& what);

/// Consumes the input front to back; reads past the end return zeros.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::size_t remaining() const { return size_ - pos_; }
  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : std::uint8_t{0}; }
  /// An integer in [lo, hi].
  int range(int lo, int hi) {
    return lo + static_cast<int>(byte() % static_cast<unsigned>(hi - lo + 1));
  }
  double raw_double() {
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i)
      bits |= static_cast<std::uint64_t>(byte()) << (8 * i);
    double d;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  }
  /// A number that is mostly small and well scaled, sometimes an edge: 0, +-inf, NaN, a large or
  /// tiny magnitude, a denormal, or 8 raw bytes (any double).
  double number() {
    const std::uint8_t code = byte();
    if (code < 200)
      return (static_cast<double>(code) - 100.0) / 16.0;
    switch (code) {
      case 200:
        return 0.0;
      case 201:
        return std::numeric_limits<double>::infinity();
      case 202:
        return -std::numeric_limits<double>::infinity();
      case 203:
        return std::numeric_limits<double>::quiet_NaN();
      case 204:
        return 1e6;
      case 205:
        return -1e6;
      case 206:
        return 1e-9;
      case 207:
        return std::numeric_limits<double>::denorm_min();
      case 208:
        return 1e12;
      case 209:
        return -1e-12;
      default:
        return raw_double();
    }
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

// The target bodies (one per fuzz/<name>_main.cpp). Each returns 0 and checks its properties.
int qp_solver_one_input(const std::uint8_t* data, std::size_t size);
int task_stack_one_input(const std::uint8_t* data, std::size_t size);
int qp_replay_one_input(const std::uint8_t* data, std::size_t size);

}  // namespace hitask::fuzz
