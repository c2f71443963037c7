// Copyright (c) hitask contributors. BSD-3-Clause.
// libFuzzer entry point of the task_stack target (body: task_stack_target.cpp).
#include "fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return hitask::fuzz::task_stack_one_input(data, size);
}
