// granular_run.cpp - the time loop of a granular-only run and its outputs (see granular_run.hpp).
//
// The order of one step is fixed in step() and nowhere else: 5. external forces (gravity kicks the
// velocities, explicit first order as in the paper), 6. free flight with binary collisions (the
// engine), 7. outputs at their intervals. Steps 1 to 4 of ARCHITECTURE.md need a gas phase.
#include "hsdpm/simulation/granular_run.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "hsdpm/error.hpp"
#include "hsdpm/io/atomic_file.hpp"
#include "hsdpm/io/csv_writer.hpp"
#include "hsdpm/io/progress.hpp"
#include "hsdpm/particles/particles.hpp"
#include "hsdpm/particles/placement.hpp"
#include "hsdpm/plugin/models.hpp"
#include "hsdpm/simulation/interrupt.hpp"
#include "hsdpm/version.h"
#include "run_common.hpp"

namespace hsdpm::simulation {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using detail::Clock;
using detail::EnergyOutput;
using detail::make_closure;
using detail::SnapshotOutput;
using detail::seconds_since;
using detail::write_summary;
using Vec = std::array<double, kDim>;

// The closures of a granular run.
struct Closures {
  plugin::SizeDistribution sizes;
  plugin::CollisionModel particle_particle;
  plugin::CollisionModel particle_wall;
};

// What the loop needs from the case.
struct LoopSettings {
  double dt = 0.0;     // time.step [s]
  double end = 0.0;    // time.end [s]
  Vec gravity{};       // [m s^-2]
};

// The state of a run that summary.json reports.
struct RunState {
  uint64_t steps = 0;
  double engine_seconds = 0.0;  // wall time inside CollisionEngine::advance [s]
  Clock::time_point started = Clock::now();
};

// energy.csv and the snapshots (step 7), each if the case asks for it.
struct Outputs {
  std::optional<EnergyOutput> energy;
  std::optional<SnapshotOutput> snapshots;
  void at_step_end(double t, const Particles& particles, const EngineCounters& counters) {
    if (energy) energy->at_step_end(t, particles, counters);
    if (snapshots) snapshots->at_step_end(t);
  }
  void at_end(double t, const Particles& particles, const EngineCounters& counters) {
    if (energy) energy->at_end(t, particles, counters);
    if (snapshots) snapshots->at_end(t);
  }
  // "energy.csv (t = 0 to 0.0123 s), particles.pvd (...) and summary.json" for messages.
  std::string saved_text() const {
    std::vector<std::string> files;
    if (energy) files.push_back(detail::saved_series("energy.csv", energy->last_time()));
    if (snapshots) files.push_back(snapshots->saved_text());
    return detail::saved_text(files);
  }
};

// 5. External forces: v += g dt for every particle (explicit first order; PHYSICS.md 1.5).
void kick(Particles& particles, const Vec& gravity, double dt) {
  for (int k = 0; k < kDim; ++k) {
    const double dv = gravity[k] * dt;
    for (double& v : particles.v[k]) v += dv;
  }
}

// One time step of a granular-only run, in the order of ARCHITECTURE.md "One time step".
void step(Particles& particles, CollisionEngine& engine, const Vec& gravity, double dt, Outputs& outputs,
          RunState& state) {
  kick(particles, gravity, dt);                           // 5. external forces (gravity)
  const auto engine_start = Clock::now();
  engine.advance(dt);                                     // 6. free flight with collisions
  state.engine_seconds += seconds_since(engine_start);
  ++state.steps;
  outputs.at_step_end(engine.time(), particles, engine.counters());  // 7. outputs
}

// Steps from t = 0 to settings.end; step k ends at exactly k dt (the last one at end, shorter if
// end is no multiple of dt), so times do not drift by summing dt. Returns false when a signal
// stopped the loop (at the end of the step in progress; before the first step if it came earlier).
bool time_loop(Particles& particles, CollisionEngine& engine, const LoopSettings& settings, Outputs& outputs,
               io::Progress* progress, RunState& state) {
  const auto n_steps = static_cast<uint64_t>(std::ceil(settings.end / settings.dt * (1 - 1e-12)));
  for (uint64_t k = state.steps + 1; k <= n_steps; ++k) {
    if (InterruptGuard::requested()) return false;
    const double t_end = k == n_steps ? settings.end : static_cast<double>(k) * settings.dt;
    step(particles, engine, settings.gravity, t_end - engine.time(), outputs, state);
    const EngineCounters& c = engine.counters();
    if (progress != nullptr)
      progress->update(engine.time(), state.steps, c.collisions_particle_particle + c.collisions_particle_wall);
  }
  return true;
}

json summary_json(const std::string& status, const json& resolved, const Particles& particles,
                  const CollisionEngine& engine, const RunState& state) {
  json summary = {
      {"status", status},
      {"simulated_time", engine.time()},
      {"end_time", resolved["time"]["end"]},
      {"steps", state.steps},
      {"wall_seconds", seconds_since(state.started)},
  };
  summary.update(detail::engine_summary(engine, state.engine_seconds));
  summary["particles"] = particles.size();
  summary["hsdpm_version"] = HSDPM_VERSION_STRING;
  return summary;
}

}  // namespace

EngineSettings engine_settings(const json& resolved_case) {
  const json& domain = resolved_case.at("domain");
  const json& collisions = resolved_case.at("collisions");
  EngineSettings s;
  s.box = {domain.at("width").get<double>(), domain.at("height").get<double>()};
  const json periodic = domain.value("periodic", json::array({false, false}));
  for (int k = 0; k < kDim; ++k) s.periodic[k] = periodic.at(k).get<bool>();
  const json skin = collisions.value("neighbor_skin", json());
  s.skin = skin.is_number() ? skin.get<double>() : -1.0;
  s.contact_duration = collisions.value("contact_duration", 1e-5);
  s.max_collisions_per_particle_step = collisions.value("max_collisions_per_particle_step", uint64_t{10000});
  s.check_invariants = collisions.value("check_invariants", false);
#ifndef NDEBUG
  s.check_invariants = true;  // debug builds always check
#endif
  return s;
}

RunOutcome run_granular(const config::LoadedCase& loaded, plugin::Registry& registry,
                        const RunOptions& options) {
  const json& resolved = loaded.resolved;
  if (!resolved.value("gas", json()).is_null())
    throw InputError("gas: run_granular takes a case with \"gas\": null");
  // From here on a signal only sets a flag (also during placement): the loop sees it before its
  // next step, and the run ends with summary.json "interrupted".
  const InterruptGuard interrupts;
  RunState state;
  fs::create_directories(options.out_dir);
  fs::remove(options.out_dir / "summary.json");  // a stale summary must not outlive a new run
  SnapshotOutput::remove_stale(options.out_dir);

  Closures closures{
      make_closure<plugin::SizeDistribution>(loaded, registry, HSDPM_KIND_SIZE_DISTRIBUTION,
                                             "particles.size_distribution"),
      make_closure<plugin::CollisionModel>(loaded, registry, HSDPM_KIND_COLLISION,
                                           "collisions.particle_particle"),
      make_closure<plugin::CollisionModel>(loaded, registry, HSDPM_KIND_COLLISION,
                                           "collisions.particle_wall")};
  Particles particles;
  place_particles(resolved, closures.sizes, particles);

  LoopSettings settings;
  settings.dt = resolved["time"]["step"].get<double>();
  settings.end = resolved["time"]["end"].get<double>();
  for (int k = 0; k < kDim; ++k) settings.gravity[k] = resolved["gravity"][k].get<double>();

  CollisionEngine engine(particles, engine_settings(resolved), closures.particle_particle,
                         closures.particle_wall);
  Outputs outputs;
  std::optional<io::Progress> progress;
  if (options.progress) progress.emplace(io::Progress::on_stderr(settings.end));
  try {
    if (detail::has_format(resolved, "csv"))
      outputs.energy.emplace(options.out_dir / "energy.csv", resolved["output"]["energy_interval"].get<double>(),
                             settings.dt);
    if (SnapshotOutput::wanted(resolved)) {
      SnapshotOutput::Source source;
      source.particles = &particles;
      outputs.snapshots.emplace(options.out_dir, resolved, settings.dt, source);
    }
    outputs.at_step_end(0.0, particles, engine.counters());
    const bool completed = time_loop(particles, engine, settings, outputs, progress ? &*progress : nullptr, state);
    const int signal = InterruptGuard::signal_number();
    outputs.at_end(engine.time(), particles, engine.counters());
    const EngineCounters& c = engine.counters();
    if (progress) progress->finish(engine.time(), state.steps, c.collisions_particle_particle + c.collisions_particle_wall);

    RunOutcome outcome;
    outcome.status = completed ? "completed" : "interrupted";
    outcome.signal = completed ? 0 : signal;
    outcome.summary = summary_json(outcome.status, resolved, particles, engine, state);
    if (!completed) {
      outcome.summary["message"] = InterruptGuard::interruption_message(signal, state.steps);
    }
    write_summary(options.out_dir, outcome.summary);
    return outcome;
  } catch (const RunError& e) {
    json summary = summary_json("failed", resolved, particles, engine, state);
    summary["message"] = e.what();
    write_summary(options.out_dir, summary);
    char where[64];
    std::snprintf(where, sizeof(where), "%.6g", engine.time());
    throw RunError(std::string(e.what()) + " (in step " + std::to_string(state.steps + 1) + ", after t = " +
                   where + " s; saved " + outputs.saved_text() + " with status \"failed\" in " +
                   options.out_dir.string() + ")");
  } catch (const std::exception& e) {
    json summary = summary_json("failed", resolved, particles, engine, state);
    summary["message"] = e.what();
    write_summary(options.out_dir, summary);
    throw;
  }
}

}  // namespace hsdpm::simulation
