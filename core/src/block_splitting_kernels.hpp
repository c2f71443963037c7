// The zero test of BlockSplittingBackend's pass over H and C. Measured: docs/resolver.md,
// "Independent blocks".
#pragma once

#include <cstdint>
#include <cstring>

namespace hitask::detail {

/// Entries per run that the pass over a column tests at once.
inline constexpr int kZeroRun = 16;

/// True if v[0..count) holds an entry other than +0 or -0. The bits are OR-ed with the sign
/// shifted out, a loop without branches that the compiler vectorizes: a column of a level's QP
/// is mostly zeros, and a branch per entry was the pass's cost.
inline bool any_nonzero(const double* v, int count) {
  std::uint64_t bits = 0;
  for (int i = 0; i < count; ++i) {
    std::uint64_t b;
    std::memcpy(&b, v + i, sizeof b);
    bits |= b << 1;
  }
  return bits != 0;
}

}  // namespace hitask::detail
