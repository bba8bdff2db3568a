/// @file
/// hosmo: command-line entry point (the verbs are in the hosmo_cli library).
#include <malloc.h>

#include "commands.hpp"

int main(int argc, char** argv) {
#if defined(__GLIBC__) && defined(M_MMAP_THRESHOLD)
  // Buffers of up to 32 MB (a long log's columns, a replay's records) from
  // the heap, kept there when freed: the verbs allocate and free several of
  // them in turn, and every fresh page is a page fault, which costs more
  // than the parsing on a virtual machine (observe on a 300 s log:
  // docs/benchmarks.md).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
  return hosmo::cli::run_main(argc, argv);
}
