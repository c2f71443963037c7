// Copyright (c) hitask contributors. BSD-3-Clause.
#include "fuzz_check.hpp"

#include <cstdio>
#include <cstdlib>

namespace hitask::fuzz {

namespace {
bool throw_on_violation = false;
}

void set_throw_on_violation(bool on) {
  throw_on_violation = on;
}

void check(bool ok, const std::string& what) {
  if (ok)
    return;
  if (throw_on_violation)
    throw PropertyViolation(what);
  std::fprintf(stderr, "hitask fuzz property violated: %s\n", what.c_str());
  std::abort();
}

}  // namespace hitask::fuzz
