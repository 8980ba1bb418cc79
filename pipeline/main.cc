#include "pipeline/cli.h"
#include "scenes/allocator.h"

int main(int argc, char** argv) {
  sgcal::KeepFrameBuffersOnHeap();
  return sgcal::RunCli(argc, argv);
}
