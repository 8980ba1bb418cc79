#include <malloc.h>

#include "pipeline/cli.h"

int main(int argc, char** argv) {
#if defined(M_MMAP_THRESHOLD) && !defined(__SANITIZE_ADDRESS__)  // (the sanitizer has its own allocator)
  // Frames are a few MB each, allocated and freed per frame and per thread. glibc would map and unmap each
  // such block (its default threshold is 128 kB, raised only as blocks are freed), paying every page fault
  // again per frame; keep blocks up to 64 MB on the heap and do not trim it.
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  return sgcal::RunCli(argc, argv);
}
