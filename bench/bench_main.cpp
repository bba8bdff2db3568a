/// @file
/// hosmo_bench entry point (Google Benchmark).
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
