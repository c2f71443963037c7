// Copyright (c) hitask contributors. BSD-3-Clause.
// libFuzzer entry point of the qp_replay target (body: qp_replay_target.cpp).
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return hitask::fuzz::qp_replay_one_input(data, size);
}
