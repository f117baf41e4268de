// Counts heap allocations: replaces the global operator new/delete of the test binary
// that includes this header (include it from exactly one source file of that binary),
// as Eigen's test/nomalloc.cpp does. Wrap the code under test in a CountAllocations.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace trajrt::testing {

inline std::atomic<bool> g_counting{false};
inline std::atomic<long> g_allocations{0};

inline std::atomic<long> g_fail_at{-1};  // FailAllocation: the counted allocation that throws

inline void* counted_alloc(std::size_t n, std::size_t align = 0) {
  if (g_counting.load(std::memory_order_relaxed) &&
      g_allocations.fetch_add(1, std::memory_order_relaxed) + 1 == g_fail_at.load(std::memory_order_relaxed))
    throw std::bad_alloc();
  void* p = align ? std::aligned_alloc(align, (n + align - 1) / align * align) : std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}

// Counts operator new calls from construction to destruction.
class CountAllocations {
 public:
  CountAllocations() {
    g_allocations = 0;
    g_counting = true;
  }
  ~CountAllocations() { g_counting = false; }
  long count() const { return g_allocations.load(); }
};

// Makes the n-th operator new (n >= 1, counted from construction, on any thread) throw
// std::bad_alloc, as an exhausted heap would; fired() says whether the code reached it.
class FailAllocation {
 public:
  explicit FailAllocation(long n) {
    g_allocations = 0;
    g_fail_at = n;
    g_counting = true;
  }
  ~FailAllocation() {
    g_counting = false;
    g_fail_at = -1;
  }
  bool fired() const { return g_allocations.load() >= g_fail_at.load(); }
};

}  // namespace trajrt::testing

void* operator new(std::size_t n) { return trajrt::testing::counted_alloc(n); }
void* operator new[](std::size_t n) { return trajrt::testing::counted_alloc(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  return trajrt::testing::counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return trajrt::testing::counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return trajrt::testing::counted_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t& tag) noexcept { return operator new(n, tag); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return trajrt::testing::counted_alloc(n, static_cast<std::size_t>(a));
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t& tag) noexcept {
  return operator new(n, a, tag);
}
// Every delete the replaced news can meet, the nothrow ones included (a constructor that
// throws inside `new (std::nothrow) T` frees through operator delete(void*, nothrow_t)).
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
