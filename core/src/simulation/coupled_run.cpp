// coupled_run.cpp - the two-way coupled run: the time step and the run's stages and outputs (see
// coupled_run.hpp; docs/model.md describes the step, docs/running.md the run directory).
#include "hsdpm/simulation/coupled_run.hpp"

#include <cmath>
#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hsdpm/error.hpp"
#include "hsdpm/gas/probes.hpp"
#include "hsdpm/io/probes_csv.hpp"
#include "hsdpm/io/progress.hpp"
#include "hsdpm/particles/placement.hpp"
#include "hsdpm/simulation/interrupt.hpp"
#include "hsdpm/version.h"
#include "run_common.hpp"

namespace hsdpm::simulation {

namespace fs = std::filesystem;
using json = nlohmann::json;
using detail::Clock;
using detail::number_text;
using detail::seconds_since;

struct CoupledSystem::Closures {
  plugin::SizeDistribution sizes;
  plugin::CollisionModel particle_particle;
  plugin::CollisionModel particle_wall;
  plugin::DragLaw drag;
};

namespace {

// Adds the wall time of f() to `seconds`.
template <class F>
void timed(double& seconds, F&& f) {
  const auto start = Clock::now();
  f();
  seconds += seconds_since(start);
}

void check_coupled_case(const json& resolved) {
  if (!resolved.value("gas", json()).is_object())
    throw InputError("gas: a coupled run needs a gas phase (gas is null: a granular-only run)");
  if (resolved["particles"]["count"].get<uint64_t>() == 0)
    throw InputError("particles.count: a coupled run needs particles (count 0: a gas-only run)");
  const json periodic = resolved["domain"].value("periodic", json::array({false, false}));
  for (int k = 0; k < 2; ++k)
    if (periodic.at(k).get<bool>())
      throw InputError(std::string("domain.periodic: the gas phase has walls at the sides and an inlet and outlet, "
                                   "so a coupled run cannot be periodic; got [") +
                       (periodic[0].get<bool>() ? "true" : "false") + ", " + (periodic[1].get<bool>() ? "true" : "false") +
                       "], expected [false, false]");
}

}  // namespace

CoupledSystem::CoupledSystem(const config::LoadedCase& loaded, plugin::Registry& registry) {
  const json& resolved = loaded.resolved;
  check_coupled_case(resolved);
  closures_.reset(new Closures{
      detail::make_closure<plugin::SizeDistribution>(loaded, registry, HSDPM_KIND_SIZE_DISTRIBUTION,
                                                     "particles.size_distribution"),
      detail::make_closure<plugin::CollisionModel>(loaded, registry, HSDPM_KIND_COLLISION, "collisions.particle_particle"),
      detail::make_closure<plugin::CollisionModel>(loaded, registry, HSDPM_KIND_COLLISION, "collisions.particle_wall"),
      detail::make_closure<plugin::DragLaw>(loaded, registry, HSDPM_KIND_DRAG, "drag")});
  place_particles(resolved, closures_->sizes, particles_);
  engine_settings_ = engine_settings(resolved);
  engine_ = std::make_unique<CollisionEngine>(particles_, engine_settings_, closures_->particle_particle,
                                              closures_->particle_wall);
  for (int k = 0; k < 2; ++k) gravity_[k] = resolved["gravity"][k].get<double>();

  solver_ = std::make_unique<plugin::GasSolver>(detail::make_closure<plugin::GasSolver>(
      loaded, registry, HSDPM_KIND_GAS_SOLVER, "gas.solver"));
  grid_ = std::make_unique<gas::GasGrid>(gas::grid_from_case(resolved, particles_.largest_diameter()));
  props_ = gas::gas_properties_from_case(resolved);
  fields_ = std::make_unique<gas::GasFields>(*grid_);
  gas::set_hydrostatic_at_rest(*grid_, props_, *fields_);
  try {
    solver_->setup(grid_->abi());
  } catch (const RunError& e) {
    throw InputError(std::string("gas.solver: ") + e.what() + " (grid " + std::to_string(grid_->nx()) + " x " +
                     std::to_string(grid_->ny()) + " cells)");
  }
  coupling_settings_ = coupling::CouplingSettings::from_case(resolved);
  void_fraction_ = std::make_unique<coupling::VoidFraction>(*grid_, coupling_settings_.void_fraction,
                                                            coupling_settings_.min_void_fraction);
  coupling_ = std::make_unique<coupling::ParticleCoupling>(*grid_, coupling_settings_, closures_->drag,
                                                           props_.viscosity, particles_.size());
  // eps at the start: the first step's eps_old equals its eps (the particles have not moved yet).
  void_fraction_->compute(particles_, fields_->eps);
  fields_->eps_old = fields_->eps;
  set_inlet(gas::Inlet::from_json(resolved["gas"]["inlet"]));
}

CoupledSystem::~CoupledSystem() = default;

void CoupledSystem::set_inlet(gas::Inlet inlet) {
  stepper_.reset();
  boundary_ = std::make_unique<gas::GasBoundary>(*grid_, props_, std::move(inlet));
  stepper_ = std::make_unique<GasStepper>(*solver_, *grid_, *fields_, *boundary_);
}

void CoupledSystem::restart_clock() {
  time_ = 0.0;
  steps_ = 0;
  times_ = StepTimes{};
  engine_ = std::make_unique<CollisionEngine>(particles_, engine_settings_, closures_->particle_particle,
                                              closures_->particle_wall);
  coupling_ = std::make_unique<coupling::ParticleCoupling>(*grid_, coupling_settings_, closures_->drag,
                                                           props_.viscosity, particles_.size());
}

void CoupledSystem::update_void_fraction() {
  timed(times_.void_fraction, [&] {
    fields_->eps_old = fields_->eps;  // same length: a copy, no allocation
    void_fraction_->compute(particles_, fields_->eps);
  });
}

void CoupledSystem::drag_and_sources() {
  timed(times_.drag, [&] { coupling_->drag_and_sources(particles_, *void_fraction_, *fields_); });
}

void CoupledSystem::advance_gas(double dt) {
  timed(times_.gas, [&] { stepper_->advance(time_, dt); });
}

void CoupledSystem::kick(double dt) {
  timed(times_.drag, [&] { coupling_->kick(particles_, *fields_, gravity_, dt); });
}

void CoupledSystem::collide(double dt) {
  timed(times_.collisions, [&] { engine_->advance(dt); });
}

// The time step: ARCHITECTURE.md "One time step", in its order.
void CoupledSystem::step(double dt, StepOutputs* outputs) {
  update_void_fraction();                               // 1. void fraction from the particle positions
  drag_and_sources();                                   // 2. batched drag at the particles, 3. gas sources
  advance_gas(dt);                                      // 4. the gas solver over dt
  kick(dt);                                             // 5. drag, pressure gradient and gravity on the particles
  collide(dt);                                          // 6. free flight with collisions
  time_ += dt;
  ++steps_;
  if (outputs != nullptr) outputs->at_step_end(time_);  // 7. probes, energy
}

namespace {

// probes.csv, energy.csv and the snapshots of the run proper (step 7).
class RunWriters final : public StepOutputs {
 public:
  RunWriters(const CoupledSystem& system, const json& resolved, const fs::path& out_dir, double dt)
      : system_(system), probes_(gas::probes_from_case(resolved)) {
    if (detail::SnapshotOutput::wanted(resolved)) {
      detail::SnapshotOutput::Source source;
      source.particles = &system.particles();
      source.grid = &system.grid();
      source.fields = &system.fields();
      source.outlet_pressure = system.gas_properties().outlet_pressure;
      snapshots_.emplace(out_dir, resolved, dt, source);
    }
    if (detail::has_format(resolved, "csv")) open_csv(resolved, out_dir, dt);
    at_step_end(0.0);
  }
  void at_step_end(double t) override {
    if (probe_csv_ && probe_csv_->due(t)) probe_csv_->at_step_end(t, probe_values());
    if (energy_) energy_->at_step_end(t, system_.particles(), system_.engine().counters());
    if (snapshots_) snapshots_->at_step_end(t);
  }
  void at_end(double t) {
    if (probe_csv_) probe_csv_->at_end(t, probe_values());
    if (energy_) energy_->at_end(t, system_.particles(), system_.engine().counters());
    if (snapshots_) snapshots_->at_end(t);
  }
  // "probes.csv (t = 0 to 0.5 s), energy.csv (t = 0 to 0.5 s), particles.pvd and gas.pvd (11
  // snapshots, t = 0 to 0.5 s) and summary.json".
  std::string saved_text() const {
    std::vector<std::string> files;
    if (probe_csv_) files.push_back(detail::saved_series("probes.csv", probe_csv_->last_time()));
    if (energy_) files.push_back(detail::saved_series("energy.csv", energy_->last_time()));
    if (snapshots_) files.push_back(snapshots_->saved_text());
    return detail::saved_text(files);
  }

 private:
  void open_csv(const json& resolved, const fs::path& out_dir, double dt) {
    if (!probes_.empty()) {
      std::vector<std::string> names;
      for (const auto& p : probes_) names.push_back(p.name);
      probe_csv_.emplace(out_dir / "probes.csv", names, resolved["output"]["probe_interval"].get<double>(), dt);
      values_.reserve(probes_.size());
    }
    energy_.emplace(out_dir / "energy.csv", resolved["output"]["energy_interval"].get<double>(), dt);
  }
  const std::vector<double>& probe_values() {
    values_.clear();
    for (const auto& p : probes_)
      values_.push_back(gas::sample(system_.grid(), system_.fields(), p, system_.gas_properties().outlet_pressure));
    return values_;
  }
  const CoupledSystem& system_;
  std::vector<gas::Probe> probes_;
  std::vector<double> values_;
  std::optional<io::ProbesCsv> probe_csv_;
  std::optional<detail::EnergyOutput> energy_;
  std::optional<detail::SnapshotOutput> snapshots_;
};

uint64_t collisions_of(const CoupledSystem& system) {
  const EngineCounters& c = system.engine().counters();
  return c.collisions_particle_particle + c.collisions_particle_wall;
}

// Steps from system.time() to `end` (step k ends at exactly k dt, the last at end); false when a
// signal stopped it (at the end of the step in progress).
bool time_loop(CoupledSystem& system, double dt, double end, StepOutputs* outputs, io::Progress* progress) {
  const auto n_steps = static_cast<uint64_t>(std::ceil(end / dt * (1 - 1e-12)));
  for (uint64_t k = system.steps() + 1; k <= n_steps; ++k) {
    if (InterruptGuard::requested()) return false;
    const double t_end = k == n_steps ? end : static_cast<double>(k) * dt;
    system.step(t_end - system.time(), outputs);
    if (progress != nullptr) progress->update(system.time(), system.steps(), collisions_of(system));
  }
  return true;
}

json time_split(const StepTimes& t, double wall) {
  const double parts = t.void_fraction + t.drag + t.gas + t.collisions;
  return {{"void_fraction", t.void_fraction}, {"drag", t.drag}, {"gas", t.gas},
          {"collisions", t.collisions}, {"other", std::max(wall - parts, 0.0)}};
}

// initialization.settle: the gas blows at the settle velocity through the whole bottom for the
// duration, then the bed is written to settled.csv, the case's inflow takes over and the clock
// restarts at 0. Returns false when a signal stopped it; `summary` gets the stage's numbers.
bool settle(CoupledSystem& system, const json& resolved, const fs::path& out_dir, json& summary, bool show_progress) {
  const json& s = resolved["initialization"]["settle"];
  const double duration = s["duration"].get<double>();
  const double velocity = s.value("gas_velocity", 0.0);
  const double dt = resolved["time"]["step"].get<double>();
  const auto started = Clock::now();
  gas::Inlet inlet;
  inlet.background = gas::TimeTable(velocity);
  system.set_inlet(std::move(inlet));
  std::optional<io::Progress> progress;
  if (show_progress) progress.emplace(io::Progress::on_stderr(duration));
  const bool completed = time_loop(system, dt, duration, nullptr, progress ? &*progress : nullptr);
  if (progress) progress->finish(system.time(), system.steps(), collisions_of(system));
  summary = {{"duration", duration},
             {"gas_velocity", velocity},
             {"simulated_time", system.time()},
             {"steps", system.steps()},
             {"collisions", collisions_of(system)},
             {"wall_seconds", seconds_since(started)},
             {"time_split", time_split(system.times(), seconds_since(started))},
             {"completed", completed}};
  if (!completed) return false;
  write_placement_csv(system.particles(), out_dir / "settled.csv");
  summary["file"] = "settled.csv";
  system.set_inlet(gas::Inlet::from_json(resolved["gas"]["inlet"]));
  system.restart_clock();
  return true;
}

json summary_json(const std::string& status, const json& resolved, const CoupledSystem& system,
                  Clock::time_point started, const json& settle_summary) {
  const double wall = seconds_since(started);
  const StepTimes& t = system.times();
  const coupling::CouplingStats& c = system.coupling().stats();
  json summary = {
      {"status", status},
      {"simulated_time", system.time()},
      {"end_time", resolved["time"]["end"]},
      {"steps", system.steps()},
      {"wall_seconds", wall},
      {"void_fraction_seconds", t.void_fraction},
      {"drag_seconds", t.drag},
      // The step times restart with the clock after settling, so the split is of the run proper's
      // wall time (the settle stage has its own under "settle"), not of the settle stage as "other".
      {"time_split", time_split(t, wall - (settle_summary.is_null() ? 0.0 : settle_summary["wall_seconds"].get<double>()))},
      {"drag_calls", c.drag_calls},
      {"drag_clamped", c.drag_clamped},
      {"drag_impulse", json::array({c.drag_impulse[0], c.drag_impulse[1]})},
      {"void_fraction_clipped_cells", system.void_fraction().clipped_cells()},
      {"particles", system.particles().size()},
      {"hsdpm_version", HSDPM_VERSION_STRING},
  };
  summary.update(detail::engine_summary(system.engine(), t.collisions));
  summary.update(detail::gas_summary(system.gas_stats(), system.grid()));
  if (!settle_summary.is_null()) summary["settle"] = settle_summary;
  return summary;
}

}  // namespace

RunOutcome run_coupled(const config::LoadedCase& loaded, plugin::Registry& registry, const RunOptions& options) {
  const json& resolved = loaded.resolved;
  check_coupled_case(resolved);
  const auto started = Clock::now();
  // From here on a signal only sets a flag: the loop sees it before its next step.
  const InterruptGuard interrupts;
  fs::create_directories(options.out_dir);
  for (const char* stale : {"summary.json", "probes.csv", "energy.csv", "settled.csv", "particles_final.csv"})
    fs::remove(options.out_dir / stale);
  detail::SnapshotOutput::remove_stale(options.out_dir);

  CoupledSystem system(loaded, registry);
  const double dt = resolved["time"]["step"].get<double>();
  const double end = resolved["time"]["end"].get<double>();
  std::optional<RunWriters> writers;
  json settle_summary;
  const std::string stage_settle = "while settling (initialization.settle)";
  bool settling = false;
  const auto saved = [&] { return writers ? writers->saved_text() : std::string("summary.json"); };
  const auto fail = [&](const std::string& what) {
    json summary = summary_json("failed", resolved, system, started, settle_summary);
    summary["message"] = what;
    detail::write_summary(options.out_dir, summary);
  };
  try {
    bool completed = true;
    if (resolved["initialization"].contains("settle")) {
      settling = true;
      completed = settle(system, resolved, options.out_dir, settle_summary, options.progress);
      settling = false;
    }
    if (completed) {
      writers.emplace(system, resolved, options.out_dir, dt);
      std::optional<io::Progress> progress;
      if (options.progress) progress.emplace(io::Progress::on_stderr(end));
      completed = time_loop(system, dt, end, &*writers, progress ? &*progress : nullptr);
      writers->at_end(system.time());
      if (progress) progress->finish(system.time(), system.steps(), collisions_of(system));
    }
    // The bed as it is at the end (completed or interrupted), in the placement-file format: the
    // snapshot of the paper's bubble case, and the start of a follow-up case.
    write_placement_csv(system.particles(), options.out_dir / "particles_final.csv");
    const int signal = InterruptGuard::signal_number();
    RunOutcome outcome;
    outcome.status = completed ? "completed" : "interrupted";
    outcome.signal = completed ? 0 : signal;
    outcome.summary = summary_json(outcome.status, resolved, system, started, settle_summary);
    if (!completed) {
      outcome.summary["message"] = InterruptGuard::interruption_message(signal, system.steps()) +
                                   (writers ? std::string() : " " + stage_settle);
    }
    outcome.summary["particles_file"] = "particles_final.csv";
    detail::write_summary(options.out_dir, outcome.summary);
    return outcome;
  } catch (const RunError& e) {
    fail(e.what());
    throw RunError(std::string(e.what()) + " (in step " + std::to_string(system.steps() + 1) +
                   (settling ? " " + stage_settle : std::string()) + ", after t = " + number_text(system.time()) +
                   " s; saved " + saved() + " with status \"failed\" in " + options.out_dir.string() + ")");
  } catch (const std::exception& e) {
    fail(e.what());
    throw;
  }
}

}  // namespace hsdpm::simulation
