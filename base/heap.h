// KeepHeap: for a long-running process that builds and frees large blocks at every step (an
// image's working copies, the scheduler's explanation of each decision): keep freed memory in
// the heap instead of handing it back to the kernel and faulting it in again. With glibc's
// defaults the vision's localization of scene 6's frame gave back and faulted in 436 KiB on
// every call, 2.77 ms a call; with this 1.10 ms (build/bin/knowledge_sources_bench,
// BM_DynamicThresholdAndLabel). Call once, at start.
#pragma once

namespace aex {

void KeepHeap();

}  // namespace aex
