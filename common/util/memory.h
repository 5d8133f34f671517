// Memory for the large arrays a big map makes (the Q-tables: 34 MB of doubles on 256x256, and
// deltas and keyframes of megabytes, parsed and freed every broadcast).
//
// - Transparent huge pages: read at random, an array of 4 KiB pages costs a TLB miss and a
//   page walk per access beside the cache miss; with 2 MiB pages the walks mostly go.
// - Freed buffers kept: glibc returns a large freed block to the kernel (munmap, or a trim of
//   the heap's top), and the next one of its size page-faults its megabytes in again, zeroed.
//
// docs/performance.md "Memory" has what each saves (BM_TableDeltaApply: an actor's decode and
// apply of a 256x256 delta).
#ifndef MNDQ_COMMON_UTIL_MEMORY_H_
#define MNDQ_COMMON_UTIL_MEMORY_H_

#include <cstddef>
#include <vector>

namespace mndq {

// Arrays smaller than this stay on small pages (a huge page would be mostly empty).
inline constexpr size_t kHugePageMinBytes = size_t{4} << 20;

// Asks the kernel for huge pages on the 2 MiB pages that lie wholly inside [p, p + bytes)
// (madvise MADV_HUGEPAGE), for the memory first touched after the call. Best effort: where the
// kernel has no transparent huge pages, or refuses, nothing changes. Returns whether it asked.
bool AdviseHugePages(void* p, size_t bytes);

// `n` zeros, their memory advised before it is first touched (when n doubles take at least
// kHugePageMinBytes).
inline std::vector<double> HugePageZeros(size_t n) {
  std::vector<double> v;
  v.reserve(n);
  if (n * sizeof(double) >= kHugePageMinBytes) AdviseHugePages(v.data(), n * sizeof(double));
  v.resize(n, 0.0);
  return v;
}

// For a process that allocates and frees blocks of megabytes over and over (the learner, an
// actor): blocks below kKeptBlockBytes come from the heap, not their own mappings, and up to
// kKeptFreeBytes of free memory at the heap's top stay with the process, so a block freed and
// allocated again costs no page faults. Past that, free memory at the top goes back to the
// kernel as before; blocks of kKeptBlockBytes or more keep their own mappings (a 256x256 map's
// 34 MB tables). Call once, at start.
inline constexpr size_t kKeptBlockBytes = size_t{32} << 20;
inline constexpr size_t kKeptFreeBytes = size_t{128} << 20;
void KeepFreedBuffers();

}  // namespace mndq

#endif  // MNDQ_COMMON_UTIL_MEMORY_H_
