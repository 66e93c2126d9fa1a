// gas_run.cpp - the time loop of a standalone gas run and its outputs (see gas_run.hpp).
//
// One step of a gas-only run is step 4 of ARCHITECTURE.md "One time step" (the gas solver advances
// pressure, density and velocity over dt; with no particles the void fraction stays 1 and the
// coupling arrays 0), then 7 (probes). Steps 1-3, 5 and 6 need particles.
#include "hsdpm/simulation/gas_run.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "hsdpm/error.hpp"
#include "hsdpm/gas/probes.hpp"
#include "hsdpm/io/atomic_file.hpp"
#include "hsdpm/io/probes_csv.hpp"
#include "hsdpm/io/progress.hpp"
#include "hsdpm/simulation/interrupt.hpp"
#include "hsdpm/version.h"
#include "run_common.hpp"

namespace hsdpm::simulation {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using detail::Clock;
using detail::number_text;
using detail::probe_values;
using detail::seconds_since;
using detail::write_summary;

bool all_finite(const std::vector<double>& a, size_t* where) {
  for (size_t k = 0; k < a.size(); ++k) {
    if (!std::isfinite(a[k])) {
      *where = k;
      return false;
    }
  }
  return true;
}

}  // namespace

GasStepper::GasStepper(plugin::GasSolver& solver, const gas::GasGrid& grid, gas::GasFields& fields,
                       gas::GasBoundary& boundary, int max_halvings)
    : solver_(solver), grid_(grid), fields_(fields), boundary_(boundary), max_halvings_(max_halvings),
      grid_abi_(grid.abi()) {}

void GasStepper::advance(double t, double dt) { attempt(t, dt, 0); }

void GasStepper::attempt(double t, double dt, int depth) {
  saved_p_ = fields_.p;
  saved_rho_ = fields_.rho_g;
  saved_u_ = fields_.u;
  saved_v_ = fields_.v;
  const hsdpm_gas_boundary& boundary = boundary_.at(t + dt);
  hsdpm_gas_fields fields = fields_.abi();
  const hsdpm_gas_coupling coupling = fields_.coupling_abi();
  hsdpm_gas_step_report report{};
  const auto start = Clock::now();
  hsdpm_status status = HSDPM_OK;
  try {
    ++stats_.solver_calls;
    status = solver_.advance(t, dt, grid_abi_, fields, coupling, boundary, report);
  } catch (...) {
    stats_.seconds += seconds_since(start);
    throw;
  }
  stats_.seconds += seconds_since(start);
  if (status == HSDPM_W_RETRY_SMALLER) {
    ++stats_.retries;
    fields_.p = saved_p_;
    fields_.rho_g = saved_rho_;
    fields_.u = saved_u_;
    fields_.v = saved_v_;
    if (depth >= max_halvings_) {
      throw RunError(solver_.instance().label() + ": did not converge over [" + number_text(t) + ", " +
                     number_text(t + dt) + "] s even with sub-steps of dt/" + std::to_string(1 << depth) +
                     " = " + number_text(dt) + " s (" + std::to_string(max_halvings_) +
                     " halvings of the step at most)");
    }
    attempt(t, 0.5 * dt, depth + 1);
    attempt(t + 0.5 * dt, 0.5 * dt, depth + 1);
    return;
  }
  ++stats_.sub_steps;
  stats_.outer_iterations += report.outer_iterations;
  stats_.linear_iterations += report.linear_iterations;
  if (std::isfinite(report.mass_residual)) {
    stats_.max_mass_residual = std::max(stats_.max_mass_residual, report.mass_residual);
  } else {
    stats_.max_mass_residual = report.mass_residual;  // reported as is (NaN/Inf shows up in summary)
  }
  size_t where = 0;
  const std::pair<const char*, const std::vector<double>*> arrays[] = {
      {"p", &fields_.p}, {"rho_g", &fields_.rho_g}, {"u", &fields_.u}, {"v", &fields_.v}};
  for (const auto& [name, a] : arrays) {
    if (!all_finite(*a, &where)) {
      throw RunError(solver_.instance().label() + ": advance over [" + number_text(t) + ", " +
                     number_text(t + dt) + "] s left a non-finite " + name + " (array index " +
                     std::to_string(where) + ")");
    }
  }
}

namespace {

struct RunState {
  uint64_t steps = 0;
  double time = 0.0;
  Clock::time_point started = Clock::now();
};

json summary_json(const std::string& status, const json& resolved, const gas::GasGrid& grid,
                  const GasStepStats& stats, const RunState& state) {
  json summary = {
      {"status", status},
      {"simulated_time", state.time},
      {"end_time", resolved["time"]["end"]},
      {"steps", state.steps},
      {"wall_seconds", seconds_since(state.started)},
      {"particles", 0},
      {"hsdpm_version", HSDPM_VERSION_STRING},
  };
  summary.update(detail::gas_summary(stats, grid));
  return summary;
}

std::string saved_text(const std::optional<io::ProbesCsv>& probes, const std::optional<detail::SnapshotOutput>& snapshots) {
  std::vector<std::string> files;
  if (probes) files.push_back(detail::saved_series("probes.csv", probes->last_time()));
  if (snapshots) files.push_back(snapshots->saved_text());
  return detail::saved_text(files);
}

}  // namespace

RunOutcome run_gas(const config::LoadedCase& loaded, plugin::Registry& registry, const RunOptions& options) {
  const json& resolved = loaded.resolved;
  if (!resolved.value("gas", json()).is_object()) throw InputError("gas: run_gas takes a case with a gas phase");
  if (resolved["particles"]["count"].get<uint64_t>() != 0)
    throw InputError("particles.count: run_gas takes a case without particles (count 0)");

  const InterruptGuard interrupts;
  RunState state;
  fs::create_directories(options.out_dir);
  fs::remove(options.out_dir / "summary.json");
  fs::remove(options.out_dir / "probes.csv");
  detail::SnapshotOutput::remove_stale(options.out_dir);

  const json& slot = resolved["gas"]["solver"];
  plugin::GasSolver solver(
      registry.resolve(HSDPM_KIND_GAS_SOLVER, slot.at("plugin").get<std::string>(), loaded.base_dir, "gas.solver.plugin"),
      slot.value("params", json::object()));

  const gas::GasGrid grid = gas::grid_from_case(resolved, 0.0);
  const gas::GasProperties props = gas::gas_properties_from_case(resolved);
  gas::GasFields fields(grid);
  gas::set_hydrostatic_at_rest(grid, props, fields);
  gas::GasBoundary boundary(grid, props, gas::Inlet::from_json(resolved["gas"]["inlet"]));
  try {
    solver.setup(grid.abi());
  } catch (const RunError& e) {
    throw InputError(std::string("gas.solver: ") + e.what() + " (grid " + std::to_string(grid.nx()) + " x " +
                     std::to_string(grid.ny()) + " cells)");
  }
  GasStepper stepper(solver, grid, fields, boundary);

  const double dt = resolved["time"]["step"].get<double>();
  const double end = resolved["time"]["end"].get<double>();
  const std::vector<gas::Probe> probes = gas::probes_from_case(resolved);
  std::optional<io::ProbesCsv> probe_csv;
  std::optional<detail::SnapshotOutput> snapshots;
  std::optional<io::Progress> progress;
  if (options.progress) progress.emplace(io::Progress::on_stderr(end));
  const auto values = [&] { return probe_values(grid, fields, probes, props.outlet_pressure); };
  try {
    if (detail::has_format(resolved, "csv") && !probes.empty()) {
      std::vector<std::string> names;
      for (const auto& p : probes) names.push_back(p.name);
      probe_csv.emplace(options.out_dir / "probes.csv", names, resolved["output"]["probe_interval"].get<double>(), dt);
      probe_csv->at_step_end(0.0, values());
    }
    if (detail::SnapshotOutput::wanted(resolved)) {
      detail::SnapshotOutput::Source source;
      source.grid = &grid;
      source.fields = &fields;
      source.outlet_pressure = props.outlet_pressure;
      snapshots.emplace(options.out_dir, resolved, dt, source);
      snapshots->at_step_end(0.0);
    }
    // Step k ends at exactly k dt (the last at time.end), as in the granular run.
    const auto n_steps = static_cast<uint64_t>(std::ceil(end / dt * (1 - 1e-12)));
    bool completed = true;
    for (uint64_t k = 1; k <= n_steps; ++k) {
      if (InterruptGuard::requested()) {
        completed = false;
        break;
      }
      const double t_end = k == n_steps ? end : static_cast<double>(k) * dt;
      stepper.advance(state.time, t_end - state.time);  // 4. the gas solver
      state.time = t_end;
      ++state.steps;
      if (probe_csv && probe_csv->due(state.time)) probe_csv->at_step_end(state.time, values());  // 7. probes
      if (snapshots) snapshots->at_step_end(state.time);  //    and snapshots
      if (progress) progress->update(state.time, state.steps, 0);
    }
    const int signal = InterruptGuard::signal_number();
    if (probe_csv) probe_csv->at_end(state.time, values());
    if (snapshots) snapshots->at_end(state.time);
    if (progress) progress->finish(state.time, state.steps, 0);

    RunOutcome outcome;
    outcome.status = completed ? "completed" : "interrupted";
    outcome.signal = completed ? 0 : signal;
    outcome.summary = summary_json(outcome.status, resolved, grid, stepper.stats(), state);
    if (!completed) {
      outcome.summary["message"] = InterruptGuard::interruption_message(signal, state.steps);
    }
    write_summary(options.out_dir, outcome.summary);
    return outcome;
  } catch (const RunError& e) {
    json summary = summary_json("failed", resolved, grid, stepper.stats(), state);
    summary["message"] = e.what();
    write_summary(options.out_dir, summary);
    throw RunError(std::string(e.what()) + " (in step " + std::to_string(state.steps + 1) + ", after t = " +
                   number_text(state.time) + " s; saved " + saved_text(probe_csv, snapshots) + " with status \"failed\" in " +
                   options.out_dir.string() + ")");
  } catch (const std::exception& e) {
    json summary = summary_json("failed", resolved, grid, stepper.stats(), state);
    summary["message"] = e.what();
    write_summary(options.out_dir, summary);
    throw;
  }
}

}  // namespace hsdpm::simulation
