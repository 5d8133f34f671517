// common/util/memory.h: huge pages are asked for exactly the whole 2 MiB pages inside an array,
// arrays come back zeroed whatever the kernel says, and the malloc settings take.
#include "common/util/memory.h"

#include <malloc.h>

#include <cstdint>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "gtest/gtest.h"

namespace mndq {
namespace {

constexpr size_t kHuge = size_t{2} << 20;

// Whether this kernel offers transparent huge pages to madvise (sysfs says "[always]" or
// "[madvise]", not "[never]", or has no such file).
bool KernelOffersHugePages() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::stringstream s;
  s << in.rdbuf();
  return in.good() && s.str().find("[never]") == std::string::npos;
}

TEST(MemoryTest, AsksOnlyForWholeHugePagesInside) {
  // 8 MiB aligned to 2 MiB, plus room to start off the boundary.
  auto block = std::make_unique<char[]>(8 * kHuge);
  char* aligned = reinterpret_cast<char*>((reinterpret_cast<uintptr_t>(block.get()) + kHuge - 1) &
                                          ~uintptr_t{kHuge - 1});
  // Less than one whole 2 MiB page inside: nothing to ask for.
  EXPECT_FALSE(AdviseHugePages(aligned + 1, kHuge));
  EXPECT_FALSE(AdviseHugePages(aligned, kHuge - 1));
  EXPECT_FALSE(AdviseHugePages(aligned + 4096, kHuge + 4096));
  if (!KernelOffersHugePages()) GTEST_SKIP() << "no transparent huge pages on this kernel";
  EXPECT_TRUE(AdviseHugePages(aligned, kHuge));
  EXPECT_TRUE(AdviseHugePages(aligned + 1, 3 * kHuge));
}

TEST(MemoryTest, HugePageZerosAreZerosOfTheSizeAsked) {
  for (size_t n : {size_t{0}, size_t{1}, size_t{1000}, kHugePageMinBytes / 8 - 1,
                   kHugePageMinBytes / 8 + 12345}) {
    const std::vector<double> v = HugePageZeros(n);
    ASSERT_EQ(v.size(), n);
    for (double x : v) ASSERT_EQ(x, 0.0);
  }
}

// Sanitizers bring their own malloc, which has no such thresholds.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define MNDQ_SANITIZED_MALLOC 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define MNDQ_SANITIZED_MALLOC 1
#endif
#endif

TEST(MemoryTest, KeepFreedBuffersSetsMallocsThresholds) {
#ifdef MNDQ_SANITIZED_MALLOC
  GTEST_SKIP() << "a sanitizer's malloc";
#endif
  KeepFreedBuffers();
  // A block below the mapping threshold comes from the heap: malloc_usable_size works for
  // both, but mallinfo2's hblkhd (bytes in mappings) stays as it was.
  const size_t mapped_before = mallinfo2().hblkhd;
  void* p = malloc(kKeptBlockBytes / 2);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(mallinfo2().hblkhd, mapped_before);
  free(p);
  void* q = malloc(kKeptBlockBytes * 2);
  ASSERT_NE(q, nullptr);
  EXPECT_GT(mallinfo2().hblkhd, mapped_before);
  free(q);
}

}  // namespace
}  // namespace mndq
