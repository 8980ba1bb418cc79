// Allocator settings for programs that allocate and free frame-sized buffers per frame.
//
// Frames are a few MB each, allocated and freed per frame and per thread. glibc would map and unmap each
// such block (its default threshold is 128 kB, raised only as blocks are freed), paying every page fault
// again per frame. KeepFrameBuffersOnHeap() keeps blocks up to 64 MB on the heap and does not trim it.
// Called first thing by bin/sgcal (pipeline/main.cc) and by the benchmarks, so that a benchmark times
// what the program does. No effect under AddressSanitizer (it has its own allocator) or without glibc.
#pragma once

#if defined(__has_include)
#if __has_include(<malloc.h>)
#include <malloc.h>
#endif
#endif

namespace sgcal {

inline void KeepFrameBuffersOnHeap() {
#if defined(M_MMAP_THRESHOLD) && defined(M_TRIM_THRESHOLD) && !defined(__SANITIZE_ADDRESS__)
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

}  // namespace sgcal
