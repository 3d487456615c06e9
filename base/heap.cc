#include "base/heap.h"

// <cstddef> brings in <features.h> on glibc, which defines __GLIBC__: tested before any system
// header was included, the test was false and KeepHeap did nothing.
#include <cstddef>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace aex {

void KeepHeap() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 16 << 20);  // large blocks from the heap, not fresh mappings
  mallopt(M_TRIM_THRESHOLD, 64 << 20);  // and no trimming of what is freed
#endif
}

}  // namespace aex
