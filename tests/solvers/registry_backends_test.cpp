// The backend registry as seen by users: every name in every build, clear errors for unknown
// and for not compiled-in backends, and the `hitask solvers` listing.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>

#include "hitask/core/error.hpp"
#include "hitask/solvers/registry.hpp"

namespace hitask {
namespace {

TEST(Registry, EveryBackendNameExistsInEveryBuild) {
  std::string names;
  for (const BackendInfo& info : backends())
    names += std::string(info.name) + " ";
  for (const char* name : {"active_set", "ipopt", "nlopt_slsqp", "nlopt_auglag", "sparse_ldl_ip"}) {
    EXPECT_NE(names.find(name), std::string::npos) << name;
  }
  EXPECT_EQ(backends().front().name, default_backend_name());
}

TEST(Registry, UnknownNameListsTheKnownOnes) {
  try {
    make_backend("qpoases");
    FAIL() << "no exception";
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("qpoases"), std::string::npos) << what;
    for (const BackendInfo& info : backends()) {
      EXPECT_NE(what.find(info.name), std::string::npos) << what;
    }
  }
}

TEST(Registry, UnavailableBackendNamesItsCmakeOption) {
  int unavailable = 0;
  for (const BackendInfo& info : backends()) {
    if (info.available)
      continue;
    ++unavailable;
    try {
      make_backend(info.name);
      ADD_FAILURE() << info.name << ": no exception";
    } catch (const NotAvailable& e) {
      EXPECT_NE(std::string(e.what()).find(info.cmake_option), std::string::npos) << e.what();
    }
  }
  if (unavailable == 0)
    GTEST_SKIP() << "every backend is compiled into this build";
}

TEST(Registry, AvailableBackendsConstructUnderTheirName) {
  for (const BackendInfo& info : backends()) {
    if (!info.available)
      continue;
    const std::unique_ptr<QpBackend> backend = make_backend(info.name);
    ASSERT_NE(backend, nullptr);
    EXPECT_EQ(backend->name(), info.name);
  }
}

#ifdef HITASK_CLI_PATH
TEST(Registry, SolversCommandListsEveryBackend) {
  const std::string command = std::string(HITASK_CLI_PATH) + " solvers";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  std::array<char, 256> buffer{};
  while (fgets(buffer.data(), static_cast<int>(buffer.size()), pipe) != nullptr) {
    output += buffer.data();
  }
  EXPECT_EQ(pclose(pipe), 0) << output;
  for (const BackendInfo& info : backends()) {
    const auto at = output.find(std::string(info.name) + " ");
    ASSERT_NE(at, std::string::npos) << output;
    const std::string line = output.substr(at, output.find('\n', at) - at);
    EXPECT_NE(line.find(info.available ? "yes" : "no"), std::string::npos) << line;
    if (!info.available) {
      EXPECT_NE(line.find(info.cmake_option), std::string::npos) << line;
    }
  }
}
#endif

}  // namespace
}  // namespace hitask
