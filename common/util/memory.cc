#include "common/util/memory.h"

#include <malloc.h>
#include <sys/mman.h>

#include <cstdint>

namespace mndq {

bool AdviseHugePages(void* p, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end <= begin) return false;
  return madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE) == 0;
}

void KeepFreedBuffers() {
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(kKeptBlockBytes));
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(kKeptFreeBytes));
}

}  // namespace mndq
