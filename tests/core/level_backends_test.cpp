#include "hitask/core/level_backends.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

namespace hitask {
namespace {

// Records its setup; duplicable only while `copies_left` allows.
class FakeBackend : public QpBackend {
 public:
  explicit FakeBackend(int* copies_left) : copies_left_(copies_left) {}
  std::string_view name() const noexcept override { return "fake"; }
  void setup(QpDims capacity, const QpOptions&) override {
    capacity_ = capacity;
    ++setups;
  }
  QpStatus solve(const QpProblem&, QpSolution& solution, const ActiveSet*) noexcept override {
    return solution.status;
  }
  QpDims capacity() const noexcept override { return capacity_; }
  std::unique_ptr<QpBackend> fresh_instance() const override {
    if (*copies_left_ <= 0)
      return nullptr;
    --*copies_left_;
    return std::make_unique<FakeBackend>(copies_left_);
  }
  int setups = 0;

 private:
  int* copies_left_;
  QpDims capacity_{};
};

TEST(ResolverLevelBackends, EachLevelGetsItsOwnBackendSetUpForItsDims) {
  int copies = 10;
  FakeBackend first(&copies);
  LevelBackends backends(first, 3);
  EXPECT_TRUE(backends.per_level());
  EXPECT_EQ(backends.distinct(), 3u);
  EXPECT_EQ(&backends.backend(0), &first);
  EXPECT_NE(&backends.backend(1), &first);
  EXPECT_NE(&backends.backend(1), &backends.backend(2));
  EXPECT_EQ(backends.slot(2), 2u);
  const std::vector<QpDims> dims{{8, 1}, {9, 3}, {10, 5}};
  backends.setup(dims, QpDims{10, 5}, QpOptions{});
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_EQ(backends.backend(i).capacity(), dims[i]);
}

TEST(ResolverLevelBackends, AllLevelsShareTheFirstWhenAnyCopyFails) {
  int copies = 1;  // level 2 gets one, level 3 does not: all or nothing
  FakeBackend first(&copies);
  LevelBackends backends(first, 3);
  EXPECT_FALSE(backends.per_level());
  EXPECT_EQ(backends.distinct(), 1u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(&backends.backend(i), &first);
    EXPECT_EQ(backends.slot(i), 0u);
  }
  const std::vector<QpDims> dims{{8, 1}, {9, 3}, {10, 5}};
  backends.setup(dims, QpDims{10, 5}, QpOptions{});
  EXPECT_EQ(first.setups, 1);
  EXPECT_EQ(first.capacity(), (QpDims{10, 5}));
}

TEST(ResolverLevelBackends, OneCapacityForEveryDistinctBackend) {
  int copies = 10;
  FakeBackend first(&copies);
  LevelBackends backends(first, 2);
  backends.setup(QpDims{12, 7}, QpOptions{});
  EXPECT_EQ(backends.backend(0).capacity(), (QpDims{12, 7}));
  EXPECT_EQ(backends.backend(1).capacity(), (QpDims{12, 7}));
}

}  // namespace
}  // namespace hitask
