// gas_run.cpp - the system of a standalone gas run (see gas_run.hpp), which the driver
// (run_driver.hpp) runs, and the retry rule of a gas step (GasStepper).
//
// One step of a gas-only run is step 4 of docs/model.md "The step" (the gas solver advances
// pressure, density and velocity over dt; with no particles the void fraction stays 1 and the
// coupling arrays 0), then 7 (probes). Steps 1-3, 5 and 6 need particles.
#include "hsdpm/simulation/gas_run.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "hsdpm/error.hpp"
#include "hsdpm/version.h"
#include "checkpoint_state.hpp"
#include "run_driver.hpp"

namespace hsdpm::simulation {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using detail::Clock;
using detail::number_text;
using detail::seconds_since;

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

void GasStepper::save(Saved& to) const {
  to.p = fields_.p;  // same lengths every time: copies, no allocation
  to.rho_g = fields_.rho_g;
  to.u = fields_.u;
  to.v = fields_.v;
}

void GasStepper::restore(const Saved& from) {
  fields_.p = from.p;
  fields_.rho_g = from.rho_g;
  fields_.u = from.u;
  fields_.v = from.v;
}

void GasStepper::restore_step_start(bool counters) {
  restore(step_start_);
  if (solver_state_saved_) solver_.restore_state(solver_state_at_start_);
  if (!counters) return;
  stats_.solver_calls = stats_at_start_.solver_calls;
  stats_.sub_steps = stats_at_start_.sub_steps;
  stats_.retries = stats_at_start_.retries;
  stats_.outer_iterations = stats_at_start_.outer_iterations;
  stats_.linear_iterations = stats_at_start_.linear_iterations;
  stats_.max_mass_residual = stats_at_start_.max_mass_residual;
}

void GasStepper::advance(double t, double dt) {
  const uint64_t accepted = stats_.sub_steps;
  stats_at_start_ = stats_;
  failed_at_step_start_ = false;
  // For kinsol a copy of its preconditioner's matrices: 0.35 MB and 0.04 ms on the bubble bed's
  // 39 x 60 cells, against about 11 ms of its step (docs/performance.md, "Checkpoints").
  if (solver_.has_state()) {
    solver_.save_state(solver_state_at_start_);
    solver_state_saved_ = true;
  }
  try {
    attempt(t, dt, 0);
  } catch (...) {
    failed_at_step_start_ = stats_.sub_steps == accepted;
    throw;
  }
}

void GasStepper::attempt(double t, double dt, int depth) {
  Saved& saved = depth == 0 ? step_start_ : sub_step_;
  save(saved);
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
    // The fields as they were before the call: with no sub-step of this step accepted, the state
    // at the start of the step, consistent enough for a checkpoint.
    stats_.seconds += seconds_since(start);
    restore(saved);
    throw;
  }
  stats_.seconds += seconds_since(start);
  if (status == HSDPM_W_RETRY_SMALLER) {
    ++stats_.retries;
    restore(saved);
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
      solver_.instance().fault("advance", std::string("left a non-finite ") + name,
                               {{"t", t}, {"dt", dt}, {"array_index", where}, {"=> " + std::string(name), std::to_string((*a)[where])}});
    }
  }
  // Density and pressure are absolute (Pa, kg/m^3): a negative value in a cell is no state of a gas.
  for (int j = 0; j < static_cast<int>(grid_.ny()); ++j)
    for (int i = 0; i < static_cast<int>(grid_.nx()); ++i) {
      const size_t c = grid_.c(i, j);
      if (fields_.p[c] >= 0.0 && fields_.rho_g[c] >= 0.0) continue;
      solver_.instance().fault("advance", fields_.p[c] < 0.0 ? "left a negative pressure" : "left a negative density",
                               {{"t", t}, {"dt", dt}, {"cell_i", i}, {"cell_j", j}, {"=> p", fields_.p[c]},
                                {"=> rho_g", fields_.rho_g[c]}});
    }
}

namespace {

class GasSystem final : public detail::RunSystem {
 public:
  GasSystem(const config::LoadedCase& loaded, plugin::Registry& registry, const io::CheckpointData* resume)
      : resolved_(loaded.resolved),
        solver_(detail::make_closure<plugin::GasSolver>(loaded, registry, HSDPM_KIND_GAS_SOLVER, "gas.solver")),
        grid_(gas::grid_from_case(resolved_, 0.0)),
        props_(gas::gas_properties_from_case(resolved_)),
        fields_(grid_),
        boundary_(grid_, props_, gas::Inlet::from_json(resolved_["gas"]["inlet"])) {
    gas::set_hydrostatic_at_rest(grid_, props_, fields_);
    try {
      solver_.setup(grid_.abi());
    } catch (const RunError& e) {
      throw InputError(std::string("gas.solver: ") + e.what() + " (grid " + std::to_string(grid_.nx()) + " x " +
                       std::to_string(grid_.ny()) + " cells)");
    }
    stepper_ = std::make_unique<GasStepper>(solver_, grid_, fields_, boundary_);
    if (resume != nullptr) {
      detail::restore_fields(*resume, fields_);
      detail::restore_gas_solver(*resume, solver_);
      const json& j = resume->state.at("gas_run");
      time_ = io::exact(j.at("time"));
      steps_ = j.at("steps").get<uint64_t>();
      stepper_->set_stats(detail::gas_stats_from(j.at("gas_stats")));
    }
  }

  double time() const override { return time_; }
  uint64_t steps() const override { return steps_; }
  void step(double t_end) override {
    stepper_->advance(time_, t_end - time_);  // 4. the gas solver
    time_ = t_end;
    ++steps_;
  }
  detail::RunView view() const override {
    detail::RunView v;
    v.grid = &grid_;
    v.fields = &fields_;
    v.outlet_pressure = props_.outlet_pressure;
    return v;
  }
  json summary(const std::string& status, detail::Clock::time_point started) const override {
    json summary = {
        {"status", status},
        {"simulated_time", time_},
        {"end_time", resolved_["time"]["end"]},
        {"steps", steps_},
        {"wall_seconds", seconds_since(started)},
        {"particles", 0},
        {"hsdpm_version", HSDPM_VERSION_STRING},
    };
    summary.update(detail::gas_summary(stepper_->stats(), grid_));
    return summary;
  }

  // Whatever failed in the step (the solver, or a check of the fields it left), the step's start
  // is the stepper's copy. The solver's counters keep the failed step's calls and retries: they
  // are what summary.json reports of the failure (a resumed run with a fixed solver differs anyway).
  bool rewind_failed_step() override {
    stepper_->restore_step_start(false);
    return true;
  }
  void save(io::CheckpointData& data) const override {
    detail::save_fields(data, fields_);
    detail::save_gas_solver(data, solver_);
    data.state["gas_run"] = {
        {"time", io::exact(time_)}, {"steps", steps_}, {"gas_stats", detail::gas_stats_state(stepper_->stats())}};
  }

 private:
  const json& resolved_;
  plugin::GasSolver solver_;
  const gas::GasGrid grid_;
  const gas::GasProperties props_;
  gas::GasFields fields_;
  gas::GasBoundary boundary_;
  std::unique_ptr<GasStepper> stepper_;
  double time_ = 0.0;
  uint64_t steps_ = 0;
};

}  // namespace

RunOutcome run_gas(const config::LoadedCase& loaded, plugin::Registry& registry, const RunOptions& options) {
  const json& resolved = loaded.resolved;
  if (!resolved.value("gas", json()).is_object()) throw InputError("gas: run_gas takes a case with a gas phase");
  if (resolved["particles"]["count"].get<uint64_t>() != 0)
    throw InputError("particles.count: run_gas takes a case without particles (count 0)");
  return detail::drive(loaded, options, [&] { return std::make_unique<GasSystem>(loaded, registry, options.resume); });
}

}  // namespace hsdpm::simulation
