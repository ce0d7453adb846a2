// Core micro-benchmarks. Run: build/tests/bench/bench_core --benchmark_min_time=0.05
#include "adit/core/checksum.hpp"

#include <benchmark/benchmark.h>

#include <cstring>
#include <vector>

namespace {

// A 20 MB map's checksum, the cost paid on every transfer and store.
void BM_Checksum20MB(benchmark::State& state) {
  std::vector<std::uint8_t> blob(20u << 20u, 0x5a);
  for (auto _ : state) benchmark::DoNotOptimize(adit::core::checksum64(blob));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(blob.size()));
}
BENCHMARK(BM_Checksum20MB)->Unit(benchmark::kMillisecond);

// Baseline: copying the same 20 MB.
void BM_Memcpy20MB(benchmark::State& state) {
  std::vector<std::uint8_t> blob(20u << 20u, 0x5a);
  std::vector<std::uint8_t> out(blob.size());
  for (auto _ : state) {
    std::memcpy(out.data(), blob.data(), blob.size());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) *
                          static_cast<int64_t>(blob.size()));
}
BENCHMARK(BM_Memcpy20MB)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
