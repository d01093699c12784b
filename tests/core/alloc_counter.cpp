/// @file alloc_counter.cpp
/// Replacement global operator new / delete (all of the test binary's) that count the calls of a
/// thread while it counts (alloc_counter.hpp); otherwise plain malloc and free.

#include "alloc_counter.hpp"

#include <cstdlib>
#include <new>

namespace dualpose::test {
thread_local bool AllocationCounter::counting = false;
thread_local std::uint64_t AllocationCounter::count = 0;
}  // namespace dualpose::test

namespace {
void* counted(std::size_t size) {
  if (dualpose::test::AllocationCounter::counting) ++dualpose::test::AllocationCounter::count;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* counted_aligned(std::size_t size, std::align_val_t align) {
  if (dualpose::test::AllocationCounter::counting) ++dualpose::test::AllocationCounter::count;
  const std::size_t a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) { return counted(size); }
void* operator new[](std::size_t size) { return counted(size); }
void* operator new(std::size_t size, std::align_val_t align) { return counted_aligned(size, align); }
void* operator new[](std::size_t size, std::align_val_t align) { return counted_aligned(size, align); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
