#pragma once
// Allocation counting for the alloc_check_* programs (one executable each): malloc, calloc and
// realloc are interposed (glibc forwards to __libc_*), so that allocations inside C libraries such
// as CHOLMOD are counted too.  Set `counting` around the code under test and read `allocations`;
// every program that includes this also runs the sanity check below.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void __libc_free(void*);
}

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

// A place for a debugger breakpoint ("break allocation_seen") when a check fails.
extern "C" __attribute__((noinline)) void allocation_seen() { allocations.fetch_add(1, std::memory_order_relaxed); }

extern "C" void* malloc(size_t n) {
  if (counting.load(std::memory_order_relaxed)) allocation_seen();
  return __libc_malloc(n);
}
extern "C" void* calloc(size_t a, size_t b) {
  if (counting.load(std::memory_order_relaxed)) allocation_seen();
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, size_t n) {
  if (counting.load(std::memory_order_relaxed)) allocation_seen();
  return __libc_realloc(p, n);
}
extern "C" void free(void* p) { __libc_free(p); }

// Sanity check that the counter sees allocations at all (otherwise no check could fail).
TEST(AllocationCounter, SeesAllocations) {
  counting = true;
  void* p = std::malloc(64);
  counting = false;
  std::free(p);
  EXPECT_GE(allocations.exchange(0), 1);
}
