// KeepHeap: for a long-running process that builds and frees large strings at every step (the
// scheduler's explanation of each decision is tens to hundreds of kilobytes): keep freed
// memory in the heap instead of handing it back to the kernel and faulting it in again. With
// glibc's defaults a 100-activation decision took 1.5 ms, with this 0.85 ms
// (build/bin/scheduler_bench). Call once, at start.
#pragma once

namespace aex {

void KeepHeap();

}  // namespace aex
