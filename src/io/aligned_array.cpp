#include "hjzones/aligned_array.hpp"

#include <linux/mman.h>  // MADV_COLLAPSE, which glibc 2.36's <sys/mman.h> lacks
#include <sys/mman.h>

#include <cstdint>

namespace hjzones {

void advise_huge_pages(const void* data, std::size_t bytes) {
  constexpr std::uintptr_t huge = std::uintptr_t(1) << 21;
  const auto first = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t begin = (first + huge - 1) & ~(huge - 1),
                       end = (first + bytes) & ~(huge - 1);
  if (end <= begin) return;
  void* const p = reinterpret_cast<void*>(begin);
  ::madvise(p, end - begin, MADV_HUGEPAGE);
  ::madvise(p, end - begin, MADV_COLLAPSE);
}

}  // namespace hjzones
