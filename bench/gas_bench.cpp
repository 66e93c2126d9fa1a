// bench/gas_bench.cpp - cost of one gas step (dt = 1e-4 s) of each gas solver plugin, loaded
// through the registry as the core loads it, on a bubbling-bed-like void fraction field, for the
// grids of issue 4: 15 x 25 and 39 x 60 (the paper's), 100 x 200 and 400 x 800. Counters per step:
// outer (pressure-correction or Newton) iterations and linear iterations (BiCGSTAB / Krylov
// iterations; 1 per direct solve). The state advances from step to step (after a warm-up) so the
// figures are those of a developing flow, not of a repeated first step. Results:
// docs/performance.md, gas section.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "../tests/physics/gas_harness.hpp"  // the ABI arrays of a gas case (header only)
#include "hsdpm/plugin/models.hpp"
#include "hsdpm/plugin/registry.hpp"

namespace {

hsdpm::plugin::Registry& registry() {
  static hsdpm::plugin::Registry r({HSDPM_BENCH_PLUGIN_DIR});
  return r;
}

constexpr double kD = 1e-3, kMu = 1.8e-5;

// Ergun coefficient at void fraction eps with a fixed slip of 0.5 m/s in the inertial term.
double ergun_k(double eps) {
  const double phi = 1.0 - eps;
  return 150.0 * phi * phi * kMu / (eps * kD * kD) + 1.75 * phi * 1.2 * 0.5 / kD;
}

// A bed of eps 0.42 filling 60% of the height, two bubbles (eps 0.9, radius W/6 and W/8), the
// freeboard at eps 1; background inflow 0.5 m/s and a central jet of 2.5 m/s over W/10.
std::unique_ptr<hsdpm::test::GasCase> bubbling_bed(unsigned nx, unsigned ny) {
  const double width = 0.2, height = 0.3;
  auto gc = std::make_unique<hsdpm::test::GasCase>(nx, ny, width, height);
  for (int j = -1; j <= gc->ny(); ++j)
    for (int i = -1; i <= gc->nx(); ++i) {
      const double x = gc->x_centre(i), y = gc->y_centre(j);
      double e = y < 0.6 * height ? 0.42 : 1.0;
      const double r1 = std::hypot(x - 0.5 * width, y - 0.3 * height);
      const double r2 = std::hypot(x - 0.3 * width, y - 0.5 * height);
      if (r1 < width / 6.0 || r2 < width / 8.0) e = 0.9;
      gc->eps[gc->c(i, j)] = e;
    }
  gc->eps_old = gc->eps;
  gc->set_face_drag_from_eps(ergun_k);
  gc->set_inlet(0.5);
  for (int i = 0; i < gc->nx(); ++i)
    if (std::fabs(gc->x_centre(i) - 0.5 * width) < 0.05 * width) gc->inlet_v[i] = 2.5;
  return gc;
}

void gas_step(benchmark::State& state, const char* solver_name, nlohmann::json overrides) {
  const unsigned nx = static_cast<unsigned>(state.range(0)), ny = static_cast<unsigned>(state.range(1));
  const auto* entry = registry().find(HSDPM_KIND_GAS_SOLVER, solver_name);
  if (entry == nullptr) {
    state.SkipWithError((std::string("no gas solver ") + solver_name + " in the build").c_str());
    return;
  }
  hsdpm::plugin::GasSolver solver(*entry, hsdpm::test::params_with(entry->model, overrides));
  auto gc = bubbling_bed(nx, ny);
  solver.setup(gc->grid);
  const double dt = 1e-4;
  double t = 0.0;
  hsdpm_gas_step_report report{};
  report.hdr = HSDPM_HEADER_INIT(hsdpm_gas_step_report, HSDPM_TYPE_GAS_STEP_REPORT);
  auto step = [&]() {
    hsdpm_gas_fields f = gc->fields();
    const hsdpm_gas_coupling c = gc->coupling();
    const hsdpm_gas_boundary b = gc->bound();
    const hsdpm_status s = solver.advance(t, dt, gc->grid, f, c, b, report);
    t += dt;
    return s;
  };
  // Warm-up: the start-up transient of the first steps (the jet switching on) is not typical.
  const int warm_up = nx * ny > 50000 ? 3 : 20;
  for (int k = 0; k < warm_up; ++k)
    if (step() != HSDPM_OK) {
      state.SkipWithError("a warm-up step did not converge");
      return;
    }
  double outer = 0.0, linear = 0.0;
  for (auto _ : state) {
    if (step() != HSDPM_OK) {
      state.SkipWithError("a step did not converge");
      return;
    }
    outer += report.outer_iterations;
    linear += report.linear_iterations;
  }
  state.counters["outer_iterations"] = benchmark::Counter(outer, benchmark::Counter::kAvgIterations);
  state.counters["linear_iterations"] = benchmark::Counter(linear, benchmark::Counter::kAvgIterations);
  state.counters["cells"] = static_cast<double>(nx) * ny;
}

void grids(benchmark::internal::Benchmark* b) {
  b->Args({15, 25})->Args({39, 60})->Args({100, 200})->Args({400, 800});
  b->Unit(benchmark::kMillisecond);
}

// The defaults of each solver, then the alternatives compared in docs/performance.md.
BENCHMARK_CAPTURE(gas_step, implicit_pressure, "implicit_pressure", nlohmann::json::object())
    ->Apply(grids);
BENCHMARK_CAPTURE(gas_step, kinsol, "kinsol", nlohmann::json::object())->Apply(grids);
BENCHMARK_CAPTURE(gas_step, implicit_pressure_sparse_lu, "implicit_pressure",
                  nlohmann::json{{"linear_solver", "sparse_lu"}})
    ->Apply(grids);
BENCHMARK_CAPTURE(gas_step, implicit_pressure_ilu0, "implicit_pressure",
                  nlohmann::json{{"linear_solver", "bicgstab_ilu0"},
                                 {"momentum_solver", "bicgstab_ilu0"}})
    ->Apply(grids);
BENCHMARK_CAPTURE(gas_step, kinsol_spbcgs, "kinsol", nlohmann::json{{"krylov", "spbcgs"}})
    ->Apply(grids);

}  // namespace
