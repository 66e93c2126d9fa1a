// huge_pages.hpp - an allocator that asks Linux for transparent huge pages for large arrays. Private
// to the collision engine (engine.cpp, event_calendar.hpp).
//
// A collision reads and writes records of its two bodies and their neighbours wherever they are in
// the engine's arrays: on a large bed, each of those accesses needs its own page translation, and
// the translations of a million particles' arrays (some 100 MiB) do not fit the TLB (2,048 entries
// of 4 KiB pages cover 8 MiB on the Zen 3 development host). 2 MiB pages cover them. Most
// distributions enable transparent huge pages only for memory that asks for them
// (/sys/kernel/mm/transparent_hugepage/enabled = madvise), so arrays of at least 2 MiB are
// allocated on a 2 MiB boundary and advised with MADV_HUGEPAGE. The advice can be refused (then the
// pages stay small and nothing else changes); smaller arrays come from the ordinary allocator.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <limits>
#include <memory>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace hsdpm::detail {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr size_t kHugePage = size_t{2} << 20;

  HugePageAllocator() noexcept = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}

  // From one huge page on (such an array takes less than twice its size in whole huge pages). With
  // 1 MiB instead, which gives huge pages to the largest arrays of a 40,000-particle bed, the
  // bubble bed's engine time was the same within the noise (paired runs, 2026-12-21).
  static bool large(size_t n) { return n >= kHugePage / sizeof(T); }

  T* allocate(size_t n) {
    if (!large(n)) return std::allocator<T>{}.allocate(n);
    if (n > (std::numeric_limits<size_t>::max() - kHugePage) / sizeof(T)) throw std::bad_alloc();  // rounding up overflows
    const size_t bytes = (n * sizeof(T) + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, bytes);
    if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, bytes, MADV_HUGEPAGE);  // advice: if refused, the pages stay small
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, size_t n) noexcept {
    if (!large(n)) std::allocator<T>{}.deallocate(p, n);
    else std::free(p);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept { return true; }
  template <class U>
  bool operator!=(const HugePageAllocator<U>&) const noexcept { return false; }
};

// The engine's per-particle and per-cell arrays.
template <class T>
using PagedVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace hsdpm::detail
