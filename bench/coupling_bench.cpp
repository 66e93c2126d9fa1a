// Per-particle work of the coupled step (issue 5): the void fraction, the drag step (stencils,
// interpolation, one batched gidaspow call, the sources) and the kick, on the paper's two beds:
// the slugging bed (2400 disks of 4 mm, 0.15 x 0.5 m, 15 x 25 cells) and the bubble bed (40,000
// disks of 0.85 mm, 0.2 x 0.3 m, 39 x 60 cells). The disks sit on a jittered hexagonal lattice at
// a 2D area fraction of about 0.8 (a settled bed), so as many straddle grid lines as in a run, in
// a shuffled order (as a random placement leaves them), so the branches on straddling are as
// unpredictable as in a run.
// Figures: nanoseconds per particle (CPU time), in docs/performance.md.
//   build/release/bin/bench_coupling [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include "hsdpm/coupling/coupling.hpp"
#include "hsdpm/coupling/void_fraction.hpp"
#include "hsdpm/gas/fields.hpp"
#include "hsdpm/gas/grid.hpp"
#include "hsdpm/plugin/registry.hpp"
#include "hsdpm/sdk/random.hpp"

namespace {

hsdpm::plugin::Registry& registry() {
  static hsdpm::plugin::Registry r({HSDPM_BENCH_PLUGIN_DIR});
  return r;
}

struct Bed {
  hsdpm::Particles particles;
  std::unique_ptr<hsdpm::gas::GasGrid> grid;
  std::unique_ptr<hsdpm::gas::GasFields> fields;
};

// n disks of diameter d in a box of the given width, rows from the bottom; a gas with a uniform
// upward superficial velocity and a linear pressure profile.
Bed make_bed(size_t n, double d, double width, double height, uint32_t nx, uint32_t ny) {
  Bed bed;
  bed.particles.resize(n);
  const double spacing = 1.05 * d;
  const int per_row = static_cast<int>(width / spacing - 0.5);
  hsdpm::sdk::CounterRng rng(7, 0, 0);
  std::vector<size_t> slot(n);
  for (size_t i = 0; i < n; ++i) slot[i] = i;
  for (size_t i = n - 1; i > 0; --i) std::swap(slot[i], slot[static_cast<size_t>(rng.uniform() * (i + 1))]);
  for (size_t i = 0; i < n; ++i) {
    const int row = static_cast<int>(slot[i] / per_row), col = static_cast<int>(slot[i] % per_row);
    bed.particles.set_size(i, d, 2700.0);
    bed.particles.r[0][i] = (col + 0.5 + 0.5 * (row % 2)) * spacing + 0.02 * d * (rng.uniform() - 0.5);
    bed.particles.r[1][i] = (row + 0.5) * spacing * 0.8660254037844386 + 0.02 * d * (rng.uniform() - 0.5);
    bed.particles.v[0][i] = 0.1 * (rng.uniform() - 0.5);
    bed.particles.v[1][i] = 0.1 * (rng.uniform() - 0.5);
  }
  bed.grid = std::make_unique<hsdpm::gas::GasGrid>(nx, ny, width, height, d);
  bed.fields = std::make_unique<hsdpm::gas::GasFields>(*bed.grid);
  std::fill(bed.fields->v.begin(), bed.fields->v.end(), 1.0);
  std::fill(bed.fields->rho_g.begin(), bed.fields->rho_g.end(), 1.2);
  for (int j = -1; j <= static_cast<int>(ny); ++j)
    for (int i = -1; i <= static_cast<int>(nx); ++i)
      bed.fields->p[bed.grid->c(i, j)] = 101325.0 + 8000.0 * (1.0 - (j + 0.5) / ny);
  return bed;
}

Bed slugging() { return make_bed(2400, 0.004, 0.15, 0.5, 15, 25); }
Bed bubble() { return make_bed(40000, 0.00085, 0.2, 0.3, 39, 60); }

void per_particle(benchmark::State& state, size_t n) {
  state.counters["ns_per_particle"] = benchmark::Counter(static_cast<double>(state.iterations() * n),
                                                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_VoidFraction(benchmark::State& state, Bed (*make)()) {
  Bed bed = make();
  hsdpm::coupling::VoidFraction vf(*bed.grid, hsdpm::coupling::VoidFractionModel::hoomans, 0.2);
  for (auto _ : state) {
    vf.compute(bed.particles, bed.fields->eps);
    benchmark::DoNotOptimize(bed.fields->eps.data());
  }
  per_particle(state, bed.particles.size());
}

// drag_and_sources, then kick (dt 0; the velocities stay as they are, so every repetition sees the
// same bed) measured apart through the benchmark's argument: 0 drag step, 1 kick.
void BM_DragKick(benchmark::State& state, Bed (*make)()) {
  Bed bed = make();
  hsdpm::coupling::VoidFraction vf(*bed.grid, hsdpm::coupling::VoidFractionModel::hoomans, 0.2);
  vf.compute(bed.particles, bed.fields->eps);
  hsdpm::plugin::DragLaw drag(*registry().find(HSDPM_KIND_DRAG, "gidaspow"), nlohmann::json::object());
  hsdpm::coupling::ParticleCoupling coupling(*bed.grid, hsdpm::coupling::CouplingSettings{}, drag, 1.8e-5,
                                             bed.particles.size());
  coupling.drag_and_sources(bed.particles, vf, *bed.fields);
  const bool kick = state.range(0) == 1;
  for (auto _ : state) {
    if (kick) coupling.kick(bed.particles, *bed.fields, {0.0, -9.81}, 0.0);
    else coupling.drag_and_sources(bed.particles, vf, *bed.fields);
    benchmark::DoNotOptimize(bed.fields->k_y.data());
    benchmark::DoNotOptimize(bed.particles.v[1].data());
  }
  per_particle(state, bed.particles.size());
}

}  // namespace

BENCHMARK_CAPTURE(BM_VoidFraction, slugging, slugging)->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_VoidFraction, bubble, bubble)->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_DragKick, slugging, slugging)->ArgName("kick")->Arg(0)->Arg(1)->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_DragKick, bubble, bubble)->ArgName("kick")->Arg(0)->Arg(1)->MeasureProcessCPUTime();
