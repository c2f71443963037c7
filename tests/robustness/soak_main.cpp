// Copyright (c) hitask contributors. BSD-3-Clause.
// hitask_soak [--cycles N] [--seed S]: the full soak run (docs/robustness.md). Prints the report;
// exits 1 if a hard limit was broken, a command was not finite, resolve() allocated, or a level
// status outside the documented set appeared.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "soak.hpp"

int main(int argc, char** argv) {
  hitask::test::SoakOptions options;
  options.cycles = 1000000;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--cycles" && i + 1 < argc) {
      options.cycles = std::atol(argv[++i]);
    } else if (arg == "--seed" && i + 1 < argc) {
      options.seed = std::strtoull(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: hitask_soak [--cycles N] [--seed S]\n");
      return 2;
    }
  }
  options.progress_every = options.cycles >= 100000 ? options.cycles / 10 : 0;
  const hitask::test::SoakResult r = hitask::test::run_soak(options);
  std::printf("%s", r.report().c_str());
  const bool ok =
      r.allocations == 0 && r.limits.limits_held() && hitask::test::soak_statuses_documented(r);
  std::printf("%s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
