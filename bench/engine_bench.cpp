// Collision-engine throughput (issue 3's benchmark): collisions per second and nanoseconds per
// collision, single core, for dense disks (area fraction 0.6, periodic, no gravity; elastic and
// e = 0.9), for N = 1e3 .. 1e6 (scaling), and for the 2400-particle bed poured under gravity
// (dt = 1e-4 s). Figures, not pass/fail: record them in docs/performance.md.
//   build/release/bin/bench_engine [--benchmark_filter=...]
// HSDPM_BENCH_COLLISIONS_PER_PARTICLE (a positive number) times that many collisions per particle
// in the dense-disk cases instead of the default (20 per particle, at least 2e5 in all), for runs
// under valgrind (bench/instructions_per_collision.py); unset, nothing changes.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>

#include "hsdpm/collisions/engine.hpp"
#include "hsdpm/plugin/registry.hpp"
#include "hsdpm/sdk/random.hpp"

namespace {

hsdpm::plugin::Registry& registry() {
  static hsdpm::plugin::Registry r({HSDPM_BENCH_PLUGIN_DIR});
  return r;
}

std::unique_ptr<hsdpm::plugin::CollisionModel> model(const char* name, const nlohmann::json& params) {
  return std::make_unique<hsdpm::plugin::CollisionModel>(*registry().find(HSDPM_KIND_COLLISION, name), params);
}

// How many collisions per particle the dense-disk cases time: HSDPM_BENCH_COLLISIONS_PER_PARTICLE
// if set, else 0 (the default rule).
double collisions_per_particle_from_env() {
  const char* value = std::getenv("HSDPM_BENCH_COLLISIONS_PER_PARTICLE");
  if (value == nullptr) return 0.0;
  char* end = nullptr;
  const double per_particle = std::strtod(value, &end);
  if (end == value || *end != '\0' || !(per_particle > 0.0)) {
    std::fprintf(stderr, "bench_engine: HSDPM_BENCH_COLLISIONS_PER_PARTICLE = '%s': expected a positive number\n", value);
    std::exit(2);
  }
  return per_particle;
}

// Process CPU time [s]: on a shared machine wall time also counts the other processes.
double cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

void report(benchmark::State& state, const hsdpm::EngineCounters& before, const hsdpm::EngineCounters& after,
            double seconds, double cpu, size_t n) {
  const double collisions = static_cast<double>(after.collisions_particle_particle + after.collisions_particle_wall -
                                                before.collisions_particle_particle - before.collisions_particle_wall);
  const double steps = static_cast<double>(after.steps - before.steps);
  state.counters["collisions"] = collisions;
  state.counters["collisions_per_s"] = collisions / seconds;
  state.counters["ns_per_collision"] = 1e9 * seconds / collisions;
  state.counters["collisions_per_particle_step"] = collisions / (steps * n);
  state.counters["us_per_step"] = 1e6 * seconds / steps;
  state.counters["cpu_collisions_per_s"] = collisions / cpu;
  state.counters["cpu_ns_per_collision"] = 1e9 * cpu / collisions;
  state.counters["rebuilds_per_step"] = static_cast<double>(after.neighbor_rebuilds - before.neighbor_rebuilds) / steps;
  state.counters["repeats_per_step"] = static_cast<double>(after.steps_repeated - before.steps_repeated) / steps;
  state.counters["predictions_per_collision"] =
      static_cast<double>(after.events_scheduled - before.events_scheduled) / std::max(collisions, 1.0);
  // Where the time went (EngineCounters::seconds), as fractions of the measured time.
  const auto share = [&](double hsdpm::EngineCounters::StageSeconds::*stage) {
    return (after.seconds.*stage - before.seconds.*stage) / seconds;
  };
  state.counters["share_lists"] = share(&hsdpm::EngineCounters::StageSeconds::lists);
  state.counters["share_sweep"] = share(&hsdpm::EngineCounters::StageSeconds::sweep);
  state.counters["share_collisions"] = share(&hsdpm::EngineCounters::StageSeconds::collisions);
  state.counters["share_load_store"] = share(&hsdpm::EngineCounters::StageSeconds::load_store);
  state.counters["tc_fraction"] =
      static_cast<double>(after.tc_elastic - before.tc_elastic) / std::max(collisions, 1.0);
}

// Disks of 1 mm on a hexagonal lattice at area fraction 0.6 in a periodic square, unit speeds in
// random directions (zero net momentum); the lattice melts within the warm-up.
void BM_DenseDisks(benchmark::State& state) {
  const size_t n_target = static_cast<size_t>(state.range(0));
  const double restitution = state.range(1) / 100.0;
  const double d = 1e-3, phi = 0.6;
  const int cols = static_cast<int>(std::round(std::sqrt(n_target / 0.866)));
  const int rows = static_cast<int>(std::round(n_target / double(cols) / 2)) * 2;  // even: periodic hex
  const size_t n = static_cast<size_t>(rows) * cols;
  const double spacing = std::sqrt(M_PI * d * d / 4 / (phi * 0.8660254037844386));
  hsdpm::Particles p;
  p.resize(n);
  hsdpm::sdk::CounterRng rng(11, 0, 0);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const size_t i = static_cast<size_t>(r) * cols + c;
      p.set_size(i, d, 2500.0);
      p.r[0][i] = (c + 0.5 * (r % 2) + 0.25) * spacing;
      p.r[1][i] = (r + 0.5) * spacing * 0.8660254037844386;
      const double angle = 2 * M_PI * rng.uniform();
      p.v[0][i] = std::cos(angle);
      p.v[1][i] = std::sin(angle);
    }
  const auto momentum = p.momentum();
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 2; ++k) p.v[k][i] -= momentum[k] / (p.mass[i] * n);
  hsdpm::EngineSettings settings;
  settings.box = {cols * spacing, rows * spacing * 0.8660254037844386};
  settings.periodic = {true, true};
  auto pp = model("frictionless", {{"restitution", restitution}});
  auto pw = model("frictionless", {{"restitution", restitution}});
  hsdpm::CollisionEngine engine(p, settings, *pp, *pw);
  const double dt = 5e-5;  // 0.05 d per step at 1 m/s
  for (int i = 0; i < 20; ++i) engine.advance(dt);
  const double per_particle = collisions_per_particle_from_env();
  const double target = per_particle > 0.0 ? per_particle * n : std::max(2e5, 20.0 * n);
  for (auto _ : state) {
    const auto before = engine.counters();
    const double cpu_start = cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    while (static_cast<double>(engine.counters().collisions_particle_particle - before.collisions_particle_particle) < target)
      engine.advance(dt);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.SetIterationTime(seconds);
    report(state, before, engine.counters(), seconds, cpu_seconds() - cpu_start, n);
  }
  state.counters["particles"] = static_cast<double>(n);
}
BENCHMARK(BM_DenseDisks)->Args({2400, 100})->Args({2400, 90})->Args({40000, 100})->Args({40000, 90})
    ->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
BENCHMARK(BM_DenseDisks)->Args({1000, 100})->Args({10000, 100})->Args({100000, 100})->Args({1000000, 100})
    ->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond)->Name("BM_DenseDisks_scaling");

// The slugging bed's particles poured into the 0.15 m box under gravity (kick g dt per step,
// dt = 1e-4 s, e = 0.9, mu = 0.3, TC t_c = 1e-5 s): the first 0.4 s (falling, then at rest).
void BM_PouredBed(benchmark::State& state) {
  for (auto _ : state) {
    hsdpm::Particles p;
    p.resize(2400);
    const double d = 0.004, spacing = 0.0045;
    const int per_row = static_cast<int>(0.15 / spacing);
    hsdpm::sdk::CounterRng rng(3, 0, 0);
    for (size_t i = 0; i < 2400; ++i) {
      p.set_size(i, d, 2700.0);
      p.r[0][i] = (i % per_row + 0.5) * spacing;
      p.r[1][i] = 0.01 + (i / per_row) * spacing;
      p.v[0][i] = 0.1 * (rng.uniform() - 0.5);
    }
    hsdpm::EngineSettings settings;
    settings.box = {0.15, 0.5};
    settings.contact_duration = 1e-5;
    auto pp = model("wang_mason", {{"restitution", 0.9}, {"friction", 0.3}});
    auto pw = model("wang_mason", {{"restitution", 0.9}, {"friction", 0.3}});
    hsdpm::CollisionEngine engine(p, settings, *pp, *pw);
    const double cpu_start = cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    hsdpm::EngineCounters at_rest{};
    double rest_start = 0.0, rest_cpu_start = 0.0;
    for (int step = 0; step < 4000; ++step) {
      for (size_t i = 0; i < p.size(); ++i) p.v[1][i] -= 9.81 * 1e-4;
      engine.advance(1e-4);
      if (step == 2999) {
        at_rest = engine.counters();
        rest_start = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        rest_cpu_start = cpu_seconds();
      }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state.SetIterationTime(seconds);
    const double cpu_end = cpu_seconds();
    report(state, hsdpm::EngineCounters{}, engine.counters(), seconds, cpu_end - cpu_start, p.size());
    // The last 0.1 s, with the bed at rest.
    const auto& end = engine.counters();
    const double rest_collisions = static_cast<double>(end.collisions_particle_particle + end.collisions_particle_wall -
                                                       at_rest.collisions_particle_particle - at_rest.collisions_particle_wall);
    state.counters["at_rest_collisions_per_s"] = rest_collisions / (seconds - rest_start);
    state.counters["at_rest_cpu_collisions_per_s"] = rest_collisions / (cpu_end - rest_cpu_start);
    state.counters["at_rest_collisions_per_particle_step"] = rest_collisions / (1000.0 * p.size());
    state.counters["max_collisions_per_particle_step"] = static_cast<double>(end.max_collisions_per_particle_step);
  }
}
BENCHMARK(BM_PouredBed)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

}  // namespace
