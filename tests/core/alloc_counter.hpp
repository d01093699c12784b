#pragma once
/// @file alloc_counter.hpp
/// Counts the global operator new calls of this thread while a CountAllocations is alive (the
/// replacement operators are in alloc_counter.cpp), for "no allocation per sample" tests.

#include <cstdint>

namespace dualpose::test {

struct AllocationCounter {
  static thread_local bool counting;
  static thread_local std::uint64_t count;
};

/// Counts this thread's allocations for its lifetime: allocations().
class CountAllocations {
 public:
  CountAllocations() noexcept {
    AllocationCounter::count = 0;
    AllocationCounter::counting = true;
  }
  ~CountAllocations() { AllocationCounter::counting = false; }
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;
  std::uint64_t allocations() const noexcept { return AllocationCounter::count; }
};

}  // namespace dualpose::test
