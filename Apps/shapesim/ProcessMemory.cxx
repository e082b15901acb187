#include "ProcessMemory.h"

#include <cstdint>
#include <cstdlib> // defines __GLIBC__ where glibc is the C library

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace shapesim
{
// Why: on the project's 2-core VM the first touch of a 4 KiB page costs about
// 13 us of kernel time (a paravirtualised guest), and reading and validating
// a 35k-triangle bone touched 3,650 fresh pages (half its CPU time): glibc
// returns every block above 128 KiB to the kernel on free, so the next block
// faults again, and heap pages are 4 KiB. With the blocks kept in the heap and
// 2 MiB pages on it, that step faults 1,200-1,300 times (Documentation/compare.md).
void UseLargeHeapPages()
{
#if defined(__linux__) && defined(__GLIBC__)
  constexpr size_t mib = size_t(1) << 20;
  // Served from the heap up to glibc's largest threshold (32 MiB on 64 bits).
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(32 * mib));
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(1024 * mib));
  mallopt(M_TOP_PAD, static_cast<int>(64 * mib));
  // Grow the heap once by the reserve (virtual only: no page is touched), then
  // advise huge pages on it.
  const auto before = reinterpret_cast<std::uintptr_t>(sbrk(0));
  // (volatile: a compiler may drop an unused malloc/free pair.)
  void* volatile grow = std::malloc(16 * mib);
  std::free(grow);
  const auto after = reinterpret_cast<std::uintptr_t>(sbrk(0));
  const std::uintptr_t huge = 2 * mib;
  const std::uintptr_t first = (before + huge - 1) & ~(huge - 1);
  const std::uintptr_t last = after & ~(huge - 1);
  if (last > first)
  {
    madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
  }
#endif
}
}
