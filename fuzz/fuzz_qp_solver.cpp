// Copyright (c) hitask contributors. BSD-3-Clause.
// libFuzzer entry point of the qp_solver target (body: qp_solver_target.cpp).
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return hitask::fuzz::qp_solver_one_input(data, size);
}
