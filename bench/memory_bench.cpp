// What one memory access costs on this machine, by working-set size: the figures that explain why
// a collision costs more on a large bed than on a small one (issue 3's scaling, docs/performance.md).
// A collision of the engine reads and writes the records of its two bodies and their neighbours
// wherever the time order puts them, so on a large bed each is a random access into arrays of
// hundreds of MiB (the million-disk benchmark peaks at about 490 MiB).
//   - BM_DependentLoads: a chain of loads, each address read from the previous line (a random
//     cyclic permutation of the lines): the full latency of one access;
//   - BM_IndependentLoads: loads of random lines whose addresses do not depend on each other: the
//     best case, every miss overlapped with the others the core can keep in flight;
//   - BM_PrefetchedLoads: the chain of BM_DependentLoads with each line asked for (a software
//     prefetch) 16 loads ahead, its address taken from a copy of the cycle: what asking early
//     does for a chain whose addresses are known.
// Arguments: the working set [MiB], and 1 to allocate it as the engine allocates its arrays (2 MiB
// aligned, advised for transparent huge pages) or 0 for ordinary memory. The counter
// huge_page_share is the share of the process's anonymous memory that the kernel backs with huge
// pages after the buffer is touched (/proc/self/smaps_rollup), which says whether the advice was
// taken. Figures, not pass/fail: record them in docs/performance.md.
//   build/release/bin/bench_memory [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdint>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "collisions/huge_pages.hpp"
#include "hsdpm/sdk/random.hpp"

namespace {

constexpr size_t kLine = 64;
constexpr size_t kWordsPerLine = kLine / sizeof(uint64_t);

// Anonymous memory backed by huge pages, as a share of all the process's anonymous memory (-1 where
// /proc does not say).
double huge_page_share() {
  std::ifstream rollup("/proc/self/smaps_rollup");
  double anonymous = 0.0, huge = 0.0;
  std::string key;
  double kib;
  std::string unit;
  while (rollup >> key) {
    if (key == "Anonymous:" && rollup >> kib >> unit) anonymous = kib;
    else if (key == "AnonHugePages:" && rollup >> kib >> unit) huge = kib;
  }
  return anonymous > 0.0 ? huge / anonymous : -1.0;
}

// ns_per_load from the wall time of the timed loops (a plain counter: Google Benchmark's inverted
// rates print with a unit of seconds).
struct LoadTimer {
  std::chrono::steady_clock::duration spent{};
  size_t loads = 0;
  void report(benchmark::State& state) const {
    state.counters["ns_per_load"] = std::chrono::duration<double, std::nano>(spent).count() / static_cast<double>(loads);
  }
};

// The buffer as the engine would allocate it (PagedVector) or from the ordinary allocator.
struct Buffer {
  hsdpm::detail::PagedVector<uint64_t> paged;
  std::vector<uint64_t> plain;
  uint64_t* data = nullptr;
  size_t lines = 0;
  Buffer(size_t mib, bool huge) {
    const size_t words = (mib << 20) / sizeof(uint64_t);
    if (huge) {
      paged.assign(words, 0);
      data = paged.data();
    } else {
      plain.assign(words, 0);
      data = plain.data();
    }
    lines = words / kWordsPerLine;
  }
};

// One random cycle through all the lines of the buffer (Sattolo's shuffle): each line's first word
// holds the index of the next line's first word, so the hardware prefetchers cannot guess the
// next address. Returns the cycle's lines in order.
std::vector<uint32_t> link_cycle(Buffer& buffer) {
  std::vector<uint32_t> cycle(buffer.lines);
  for (size_t i = 0; i < cycle.size(); ++i) cycle[i] = static_cast<uint32_t>(i);
  hsdpm::sdk::CounterRng rng(7, 0, 0);
  for (size_t i = cycle.size() - 1; i > 0; --i) std::swap(cycle[i], cycle[static_cast<size_t>(rng.uniform() * i)]);
  for (size_t i = 0; i < cycle.size(); ++i)
    buffer.data[cycle[i] * kWordsPerLine] = cycle[(i + 1) % cycle.size()] * kWordsPerLine;
  return cycle;
}

// The chain along the cycle; with `ahead` > 0, the line `ahead` loads on is asked for first.
void chase(benchmark::State& state, size_t ahead) {
  Buffer buffer(static_cast<size_t>(state.range(0)), state.range(1) != 0);
  const std::vector<uint32_t> cycle = link_cycle(buffer);
  const double share = huge_page_share();
  constexpr size_t kLoads = 1 << 22;
  uint64_t at = cycle[0] * kWordsPerLine;
  size_t step = 0;
  LoadTimer timer;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    for (size_t k = 0; k < kLoads; ++k, ++step) {
      if (ahead > 0) __builtin_prefetch(buffer.data + cycle[(step + ahead) % cycle.size()] * kWordsPerLine);
      at = buffer.data[at];
    }
    benchmark::DoNotOptimize(at);
    timer.spent += std::chrono::steady_clock::now() - start;
    timer.loads += kLoads;
  }
  timer.report(state);
  state.counters["huge_page_share"] = share;
}

void BM_DependentLoads(benchmark::State& state) { chase(state, 0); }
void BM_PrefetchedLoads(benchmark::State& state) { chase(state, 16); }

void BM_IndependentLoads(benchmark::State& state) {
  Buffer buffer(static_cast<size_t>(state.range(0)), state.range(1) != 0);
  for (size_t i = 0; i < buffer.lines; ++i) buffer.data[i * kWordsPerLine] = i;
  const double share = huge_page_share();
  constexpr size_t kLoads = 1 << 23;
  // xorshift64: a few instructions per address, none waiting on a load.
  uint64_t x = 88172645463325252ull, sum = 0;
  LoadTimer timer;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    for (size_t k = 0; k < kLoads; ++k) {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      sum += buffer.data[(x % buffer.lines) * kWordsPerLine];
    }
    benchmark::DoNotOptimize(sum);
    timer.spent += std::chrono::steady_clock::now() - start;
    timer.loads += kLoads;
  }
  timer.report(state);
  state.counters["huge_page_share"] = share;
}

// From within the L2 to past the million-disk engine's 490 MiB.
void sizes(benchmark::internal::Benchmark* b) {
  for (int huge : {1, 0})
    for (int mib : {1, 4, 16, 32, 64, 256, 512}) b->Args({mib, huge});
}
BENCHMARK(BM_DependentLoads)->Apply(sizes)->ArgNames({"MiB", "huge"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IndependentLoads)->Apply(sizes)->ArgNames({"MiB", "huge"})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PrefetchedLoads)->Apply(sizes)->ArgNames({"MiB", "huge"})->Unit(benchmark::kMillisecond);

}  // namespace
