#include "base/heap.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

namespace aex {
namespace {

// After KeepHeap, a large block comes from the heap (not a mapping of its own) and the heap
// keeps its size when the block is freed, so the next one is not faulted in afresh. (glibc's
// defaults map a block this large, and trim the heap when its top exceeds 128 KiB.)
TEST(HeapTest, ALargeBlockFreedStaysInTheHeap) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer has an allocator of its own";
#elif !defined(__GLIBC__)
  GTEST_SKIP() << "glibc's allocator only";
#else
  KeepHeap();
  constexpr size_t kBlock = 4 << 20;
  char* const before = static_cast<char*>(sbrk(0));
  void* block = std::malloc(kBlock);
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kBlock);
  char* const allocated = static_cast<char*>(sbrk(0));
  EXPECT_GE(allocated - before, static_cast<ptrdiff_t>(kBlock)) << "the block was mapped apart";
  std::free(block);
  EXPECT_EQ(static_cast<char*>(sbrk(0)), allocated) << "the heap was trimmed";
#endif
}

}  // namespace
}  // namespace aex
