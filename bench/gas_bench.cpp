// bench/gas_bench.cpp - cost of one gas step (dt = 1e-4 s) of each gas solver plugin, loaded
// through the registry as the core loads it, on a bubbling-bed-like void fraction field, for the
// grids of issue 4: 15 x 25 and 39 x 60 (the paper's), 100 x 200 and 400 x 800. Counters per step:
// outer (pressure-correction or Newton) iterations and linear iterations (BiCGSTAB / Krylov
// iterations; 1 per direct solve) and sub-steps (a step refused with HSDPM_W_RETRY_SMALLER is
// redone in halves, as the host does). The state advances from step to step (after a warm-up) and
// the void fraction moves, so the figures are those of a developing flow, not of a repeated first
// step. Time: thread CPU time of the solver calls alone. Results: docs/performance.md, gas
// section.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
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

// A bed of eps 0.42 filling 60% of the height, two bubbles (eps 0.9, radius W/6 and W/8) moving
// up and down through it (amplitudes 15 and 9 mm, period 0.4 s, up to 0.8 m/s), the freeboard
// at eps 1; background inflow 0.5 m/s and a central jet of 2.5 m/s over W/10. The void
// fraction changes every step, as in a coupled run, so that every step has work to do (a frozen
// field lets the flow become steady and the steps cheaper the longer the benchmark runs).
void set_bed(hsdpm::test::GasCase& gc, double t) {
  const double width = 0.2, height = 0.3, bed = 0.6 * height, omega = 2.0 * M_PI / 0.4;
  const double y1 = 0.3 * height + 0.05 * std::sin(omega * t);
  const double y2 = 0.4 * height - 0.03 * std::sin(omega * t);
  for (int j = -1; j <= gc.ny(); ++j)
    for (int i = -1; i <= gc.nx(); ++i) {
      const double x = gc.x_centre(i), y = gc.y_centre(j);
      // Smooth edges (tanh over 4 mm), as the particle void fraction of a coupled run is: a
      // step edge jumping from cell to cell would be a 100% change of a cell's gas mass.
      auto inside = [](double r, double radius) { return 0.5 * (1.0 - std::tanh((r - radius) / 0.004)); };
      const double bubble = std::max(inside(std::hypot(x - 0.5 * width, y - y1), width / 6.0),
                                     inside(std::hypot(x - 0.3 * width, y - y2), width / 8.0));
      const double bed_eps = 0.42 + (1.0 - 0.42) * 0.5 * (1.0 + std::tanh((y - bed) / 0.004));
      gc.eps[gc.c(i, j)] = bed_eps + (0.9 - bed_eps) * bubble * (y < bed ? 1.0 : 0.0);
    }
  gc.set_face_drag_from_eps(ergun_k);
}

std::unique_ptr<hsdpm::test::GasCase> bubbling_bed(unsigned nx, unsigned ny) {
  const double width = 0.2, height = 0.3;
  auto gc = std::make_unique<hsdpm::test::GasCase>(nx, ny, width, height);
  set_bed(*gc, 0.0);
  gc->eps_old = gc->eps;
  gc->set_inlet(0.5);
  for (int i = 0; i < gc->nx(); ++i)
    if (std::fabs(gc->x_centre(i) - 0.5 * width) < 0.05 * width) gc->inlet_v[i] = 2.5;
  return gc;
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void gas_step(benchmark::State& state, const char* solver_name, nlohmann::json overrides) {
  const unsigned nx = static_cast<unsigned>(state.range(0)), ny = static_cast<unsigned>(state.range(1));
  const auto* entry = registry().find(HSDPM_KIND_GAS_SOLVER, solver_name);
  if (entry == nullptr) {
    state.SkipWithError((std::string("no gas solver ") + solver_name + " in the build").c_str());
    return;
  }
  // HSDPM_BENCH_GAS_PARAMS: a JSON object of further parameters for every solver benchmarked,
  // e.g. '{"tolerance": 1e-8}', to measure a setting without a new benchmark.
  if (const char* extra = std::getenv("HSDPM_BENCH_GAS_PARAMS"))
    overrides.update(nlohmann::json::parse(extra));
  hsdpm::plugin::GasSolver solver(*entry, hsdpm::test::params_with(entry->model, overrides));
  auto gc = bubbling_bed(nx, ny);
  solver.setup(gc->grid);
  const double dt = 1e-4;
  double t = 0.0;
  hsdpm_gas_step_report report{};
  report.hdr = HSDPM_HEADER_INIT(hsdpm_gas_step_report, HSDPM_TYPE_GAS_STEP_REPORT);
  // The host's part of a step (moving the bubbles, new drag coefficients) is not timed: the
  // iteration time is the thread CPU time of advance() alone (UseManualTime). A step refused with
  // HSDPM_W_RETRY_SMALLER is redone as two half steps, as the host does (docs/model.md), down to
  // dt / 16; the refused attempt's time counts.
  double solver_seconds = 0.0, outer = 0.0, linear = 0.0, sub_steps = 0.0;
  auto interval = [&](auto& self, double t0, double h, int depth) -> hsdpm_status {
    const std::vector<double> eps_t = gc->eps;
    gc->eps_old = eps_t;
    set_bed(*gc, t0 + h);
    hsdpm_gas_fields f = gc->fields();
    const hsdpm_gas_coupling c = gc->coupling();
    const hsdpm_gas_boundary b = gc->bound();
    const double start = thread_cpu_seconds();
    const hsdpm_status s = solver.advance(t0, h, gc->grid, f, c, b, report);
    solver_seconds += thread_cpu_seconds() - start;
    outer += report.outer_iterations;
    linear += report.linear_iterations;
    if (s != HSDPM_W_RETRY_SMALLER || depth == 4) {
      sub_steps += 1.0;
      return s;
    }
    gc->eps = eps_t;
    set_bed(*gc, t0);
    const hsdpm_status first = self(self, t0, 0.5 * h, depth + 1);
    return first != HSDPM_OK ? first : self(self, t0 + 0.5 * h, 0.5 * h, depth + 1);
  };
  auto step = [&]() {
    solver_seconds = 0.0;
    const hsdpm_status s = interval(interval, t, dt, 0);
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
  outer = linear = sub_steps = 0.0;
  for (auto _ : state) {
    if (step() != HSDPM_OK) {
      state.SkipWithError("a step did not converge");
      return;
    }
    state.SetIterationTime(solver_seconds);
  }
  state.counters["outer_iterations"] = benchmark::Counter(outer, benchmark::Counter::kAvgIterations);
  state.counters["linear_iterations"] = benchmark::Counter(linear, benchmark::Counter::kAvgIterations);
  state.counters["sub_steps"] = benchmark::Counter(sub_steps, benchmark::Counter::kAvgIterations);
  state.counters["cells"] = static_cast<double>(nx) * ny;
}

void grids(benchmark::internal::Benchmark* b) {
  b->Args({15, 25})->Args({39, 60})->Args({100, 200})->Args({400, 800});
  b->Unit(benchmark::kMillisecond)->UseManualTime();
}

// The defaults of each solver, then the alternatives compared in docs/performance.md.
BENCHMARK_CAPTURE(gas_step, implicit_pressure, "implicit_pressure", nlohmann::json::object())
    ->Apply(grids);
BENCHMARK_CAPTURE(gas_step, kinsol, "kinsol", nlohmann::json::object())->Apply(grids);
BENCHMARK_CAPTURE(gas_step, implicit_pressure_tol_1e-8, "implicit_pressure",
                  nlohmann::json{{"tolerance", 1e-8}})
    ->Apply(grids);
// The previous default: backward Euler for all momentum terms, tolerance 1e-8.
BENCHMARK_CAPTURE(gas_step, implicit_pressure_implicit, "implicit_pressure",
                  nlohmann::json{{"momentum_scheme", "implicit"}, {"tolerance", 1e-8}})
    ->Apply(grids);
BENCHMARK_CAPTURE(gas_step, implicit_pressure_sparse_lu, "implicit_pressure",
                  nlohmann::json{{"linear_solver", "sparse_lu"}})
    ->Apply(grids);
BENCHMARK_CAPTURE(gas_step, kinsol_spbcgs, "kinsol", nlohmann::json{{"krylov", "spbcgs"}})
    ->Apply(grids);

}  // namespace
