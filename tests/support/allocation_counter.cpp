#include "allocation_counter.hpp"

#include <Eigen/Core>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define HITASK_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HITASK_SANITIZED 1
#endif
#endif

namespace {
// Constant-initialised so counting works before main and in any thread.
thread_local std::size_t t_allocations = 0;
thread_local int t_armed = 0;

inline void note_allocation() {
  if (t_armed > 0)
    ++t_allocations;
}
}  // namespace

#if !defined(HITASK_SANITIZED)
// Interpose the C allocator so Eigen's std::malloc calls are seen. glibc exports the real
// implementations under these names.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);

void* malloc(std::size_t size) {
  note_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  note_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* ptr, std::size_t size) {
  note_allocation();
  return __libc_realloc(ptr, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  note_allocation();
  *out = __libc_memalign(alignment, size);
  return *out != nullptr ? 0 : 12;  // ENOMEM
}
}
#endif

// operator new goes through malloc; count it here only where malloc is not interposed.
void* operator new(std::size_t size) {
#if defined(HITASK_SANITIZED)
  note_allocation();
#endif
  if (void* p = std::malloc(size == 0 ? 1 : size))
    return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return ::operator new(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
#if defined(HITASK_SANITIZED)
  note_allocation();
#endif
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return ::operator new(size, tag);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace hitask::test {

std::size_t allocation_count() {
  return t_allocations;
}

bool counts_malloc() {
#if defined(HITASK_SANITIZED)
  return false;
#else
  return true;
#endif
}

AllocationScope::AllocationScope() : start_(t_allocations), eigen_was_allowed_(true) {
#ifdef EIGEN_RUNTIME_NO_MALLOC
  eigen_was_allowed_ = Eigen::internal::is_malloc_allowed();
  Eigen::internal::set_is_malloc_allowed(false);
#endif
  ++t_armed;
}

AllocationScope::~AllocationScope() {
  --t_armed;
#ifdef EIGEN_RUNTIME_NO_MALLOC
  Eigen::internal::set_is_malloc_allowed(eigen_was_allowed_);
#endif
}

std::size_t AllocationScope::count() const {
  return t_allocations - start_;
}

}  // namespace hitask::test
