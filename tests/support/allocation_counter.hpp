// Counts heap allocations made by the current thread while a scope is armed, to prove that
// real-time paths do not allocate. Linked into every test executable: it replaces the global
// operator new, and (outside sanitizer builds) interposes malloc/calloc/realloc so Eigen's
// allocations are counted too. With EIGEN_RUNTIME_NO_MALLOC defined, the scope also makes any
// Eigen allocation assert.
#pragma once

#include <cstddef>

namespace hitask::test {

/// Allocations seen by this thread since the counter started counting.
std::size_t allocation_count();

/// True if malloc-level allocations (Eigen's) are counted in this build, not only operator new.
bool counts_malloc();

/// While alive, counts allocations of this thread; `count()` reports them.
class AllocationScope {
 public:
  AllocationScope();
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;

  std::size_t count() const;

 private:
  std::size_t start_;
  bool eigen_was_allowed_;
};

}  // namespace hitask::test
