// coupled_run.cpp - the two-way coupled run: the time step and the run's stages and outputs (see
// coupled_run.hpp; docs/model.md describes the step, docs/running.md the run directory).
#include "hsdpm/simulation/coupled_run.hpp"

#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hsdpm/error.hpp"
#include "hsdpm/particles/placement.hpp"
#include "hsdpm/version.h"
#include "checkpoint_state.hpp"
#include "run_driver.hpp"

namespace hsdpm::simulation {

namespace fs = std::filesystem;
using json = nlohmann::json;
using detail::Clock;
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

CoupledSystem::CoupledSystem(const config::LoadedCase& loaded, plugin::Registry& registry,
                             const io::CheckpointData* resume) {
  const json& resolved = loaded.resolved;
  check_coupled_case(resolved);
  closures_.reset(new Closures{
      detail::make_closure<plugin::SizeDistribution>(loaded, registry, HSDPM_KIND_SIZE_DISTRIBUTION,
                                                     "particles.size_distribution"),
      detail::make_closure<plugin::CollisionModel>(loaded, registry, HSDPM_KIND_COLLISION, "collisions.particle_particle"),
      detail::make_closure<plugin::CollisionModel>(loaded, registry, HSDPM_KIND_COLLISION, "collisions.particle_wall"),
      detail::make_closure<plugin::DragLaw>(loaded, registry, HSDPM_KIND_DRAG, "drag")});
  if (resume != nullptr) detail::restore_particles(*resume, particles_);
  else place_particles(resolved, closures_->sizes, particles_);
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

void CoupledSystem::save(io::CheckpointData& data) const {
  detail::save_particles(data, particles_);
  detail::save_engine(data, *engine_);
  detail::save_fields(data, *fields_);
  detail::save_gas_solver(data, *solver_);
  const coupling::CouplingStats& c = coupling_->stats();
  data.state["coupled"] = {
      {"time", io::exact(time_)},
      {"steps", steps_},
      {"times", {io::exact(times_.void_fraction), io::exact(times_.drag), io::exact(times_.gas), io::exact(times_.collisions)}},
      {"gas_stats", detail::gas_stats_state(stepper_->stats())},
      {"drag_calls", c.drag_calls},
      {"drag_clamped", c.drag_clamped},
      {"drag_impulse", {io::exact(c.drag_impulse[0]), io::exact(c.drag_impulse[1])}},
      {"void_fraction_clipped_cells", void_fraction_->clipped_cells()}};
}

bool CoupledSystem::rewind_failed_step() {
  const bool before_moving = part_ >= 1 && part_ <= 5 && (part_ != 5 || engine_->step_abandoned());
  if (!before_moving) return false;
  // The particles have not moved; the velocities the kick changed and the gas the solver advanced
  // come back from their copies; eps_old holds the void fraction at t (the coupling arrays and
  // eps_old are recomputed by the next step before they are read).
  if (part_ == 5)
    for (int k = 0; k < 2; ++k) particles_.v[k] = v_start_[k];
  // The counters too: a run stopped by a signal inside the collisions resumes from here bit for
  // bit, summary.json included.
  if (part_ >= 4) stepper_->restore_step_start(true);
  fields_->eps = fields_->eps_old;
  coupling_->set_stats(coupling_stats_start_);
  part_ = 0;
  return true;
}

void CoupledSystem::restore(const io::CheckpointData& data) {
  const json& j = data.state.at("coupled");
  detail::restore_engine(data, *engine_);
  detail::restore_fields(data, *fields_);
  detail::restore_gas_solver(data, *solver_);
  time_ = io::exact(j.at("time"));
  steps_ = j.at("steps").get<uint64_t>();
  const json& t = j.at("times");
  times_ = {io::exact(t.at(0)), io::exact(t.at(1)), io::exact(t.at(2)), io::exact(t.at(3))};
  stepper_->set_stats(detail::gas_stats_from(j.at("gas_stats")));
  coupling::CouplingStats c;
  c.drag_calls = j.at("drag_calls").get<uint64_t>();
  c.drag_clamped = j.at("drag_clamped").get<uint64_t>();
  for (int k = 0; k < 2; ++k) c.drag_impulse[k] = io::exact(j.at("drag_impulse").at(k));
  coupling_->set_stats(c);
  void_fraction_->set_clipped_cells(j.at("void_fraction_clipped_cells").get<uint64_t>());
}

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
  // v_start_ takes the velocities before the kick, for rewind_failed_step.
  timed(times_.drag, [&] { coupling_->kick(particles_, *fields_, gravity_, dt, &v_start_); });
}

void CoupledSystem::collide(double dt) {
  try {
    timed(times_.collisions, [&] { engine_->advance(dt); });
  } catch (const plugin::PluginFault&) {
    throw;  // the collision model's own fault
  } catch (const CollisionGuardError& e) {
    throw CollisionGuardError(e.what() + drag_note());
  } catch (const RunError& e) {
    throw RunError(e.what() + drag_note());
  }
}

// For the collision guard's message: a drag law whose forces in this step's kick were far beyond
// the particles' weight (1000 times: in a fluidized bed drag balances the weight, within a factor
// of ten) is the likely cause of a step with unending collisions: it drives the particles into
// each other faster than they can separate.
std::string CoupledSystem::drag_note() const {
  const double g = std::hypot(gravity_[0], gravity_[1]);
  if (!(g > 0.0)) return {};
  const auto& f = coupling_->drag_force();
  double most = 0.0;
  for (size_t a = 0; a < particles_.size(); ++a) {
    const double ratio = std::hypot(f[0][a], f[1][a]) * particles_.inv_mass[a] / g;
    if (!(ratio <= most)) most = ratio;  // NaN too: a drag that is no number is the cause
  }
  if (most <= 1000.0) return {};
  return "; but the likely cause is the drag law: " + closures_->drag.instance().identity() +
         " gave drag forces up to " + detail::number_text(most) +
         " times a particle's weight in this step (in a fluidized bed they balance it within a factor of ten; "
         "docs/plugin-faults.md)";
}

// The time step: docs/model.md "The step", in its order.
void CoupledSystem::step(double dt) {
  coupling_stats_start_ = coupling_->stats();
  part_ = 1;
  update_void_fraction();                               // 1. void fraction from the particle positions
  part_ = 2;
  drag_and_sources();                                   // 2. batched drag at the particles, 3. gas sources
  part_ = 4;
  advance_gas(dt);                                      // 4. the gas solver over dt
  part_ = 5;
  kick(dt);                                             // 5. drag, pressure gradient and gravity on the particles
  collide(dt);                                          // 6. free flight with collisions
  part_ = 0;
  time_ += dt;
  ++steps_;                                             // 7. outputs: the run driver's
}

namespace {

json time_split(const StepTimes& t, double wall) {
  const double parts = t.void_fraction + t.drag + t.gas + t.collisions;
  return {{"void_fraction", t.void_fraction}, {"drag", t.drag}, {"gas", t.gas},
          {"collisions", t.collisions}, {"other", std::max(wall - parts, 0.0)}};
}

uint64_t collisions_of(const CoupledSystem& system) {
  const EngineCounters& c = system.engine().counters();
  return c.collisions_particle_particle + c.collisions_particle_wall;
}

// The rest criterion of the settling stage (initialization.settle.rest; docs/model.md "Preparing
// the bed"): the bed is at rest once its kinetic energy per particle, translation and spin, has
// stayed below `kinetic_energy` x <m |g| d> (the mean over the particles) at the end of every step
// for `window` seconds. A checkpoint keeps when the current stretch below the threshold began.
class RestCriterion {
 public:
  RestCriterion(const json& rest, const Particles& p, const json& gravity) {
    if (!rest.is_object()) return;
    active_ = true;
    window_ = rest.value("window", 0.0);
    const double g = std::hypot(gravity[0].get<double>(), gravity[1].get<double>());
    double mgd = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) mgd += p.mass[i] * g * p.d[i];
    // Without gravity the scale is 0 and no bed comes to rest: the stage runs its duration.
    threshold_ = rest.value("kinetic_energy", 0.0) * mgd;  // [J], over all particles
  }
  // After every step of the stage, at simulated time t.
  void after_step(const Particles& p, double t, double dt) {
    if (!active_) return;
    const double energy = p.kinetic_energy_translational() + p.kinetic_energy_rotational();
    if (!(energy < threshold_)) {
      below_since_.reset();
      return;
    }
    if (!below_since_) below_since_ = t;
    // Steps end at k dt: a window that is a multiple of dt is reached at its step, not one later.
    at_rest_ = t - *below_since_ >= window_ - 1e-9 * dt;
  }
  bool at_rest() const { return active_ && at_rest_; }
  json state() const {
    return {{"below_since", below_since_ ? io::exact(*below_since_) : json(nullptr)}, {"at_rest", at_rest_}};
  }
  void restore(const json& state) {
    if (!state.is_object()) return;
    const json& since = state.at("below_since");
    below_since_.reset();
    if (!since.is_null()) below_since_ = io::exact(since);
    at_rest_ = state.at("at_rest").get<bool>();
  }

 private:
  bool active_ = false;
  double window_ = 0.0;     // [s]
  double threshold_ = 0.0;  // [J]
  std::optional<double> below_since_;
  bool at_rest_ = false;
};

// A coupled run for the driver: the system, and the settling stage (initialization.settle: the
// gas blows at the settle velocity through the whole bottom, with the settle's time step, until
// the bed is at rest or for the duration, then the bed is written to settled.csv, the case's
// inflow takes over and the clock restarts at 0).
class CoupledRun final : public detail::RunSystem {
 public:
  CoupledRun(const config::LoadedCase& loaded, plugin::Registry& registry, const io::CheckpointData* resume)
      : resolved_(loaded.resolved),
        system_(loaded, registry, resume),
        settling_(resolved_["initialization"].contains("settle") &&
                  (resume == nullptr || resume->state.at("stage") == "settle")),
        rest_(settling_ ? settle().value("rest", json()) : json(), system_.particles(), resolved_["gravity"]) {
    if (settling_) {
      gas::Inlet inlet;
      inlet.background = gas::TimeTable(settle().value("gas_velocity", 0.0));
      system_.set_inlet(std::move(inlet));
    }
    if (resume != nullptr) {
      system_.restore(*resume);
      settle_summary_ = resume->state.value("settle_summary", json());
      if (settling_) rest_.restore(resume->state.value("settle_rest", json()));
      // Settling resumed: its wall time goes on from the checkpoint's, as the run's does.
      if (settling_)
        settle_started_ -= std::chrono::duration_cast<detail::Clock::duration>(
            std::chrono::duration<double>(io::exact(resume->state.at("wall_seconds"))));
    }
  }

  double time() const override { return system_.time(); }
  uint64_t steps() const override { return system_.steps(); }
  uint64_t collisions() const override { return collisions_of(system_); }
  void step(double t_end) override {
    const double dt = t_end - system_.time();
    if (settling_) set_settling_contact_duration(t_end, dt);
    system_.step(dt);
    if (!settling_) return;
    damp_settling(dt);
    rest_.after_step(system_.particles(), system_.time(), dt);
  }
  detail::RunView view() const override {
    detail::RunView v;
    v.particles = &system_.particles();
    v.counters = &system_.engine().counters();
    v.grid = &system_.grid();
    v.fields = &system_.fields();
    v.outlet_pressure = system_.gas_properties().outlet_pressure;
    return v;
  }

  bool settling() const override { return settling_; }
  double settle_duration() const override { return settle()["duration"].get<double>(); }
  // initialization.settle.time_step, or time.step when it is null.
  double settle_step() const override {
    const json& step = settle().value("time_step", json());
    return step.is_number() ? step.get<double>() : resolved_["time"]["step"].get<double>();
  }
  bool settled_at_rest() const override { return settling_ && rest_.at_rest(); }
  void end_settling(bool completed, const fs::path& out_dir) override {
    const double wall = seconds_since(settle_started_);
    settle_summary_ = {{"duration", settle_duration()},
                       {"gas_velocity", settle().value("gas_velocity", 0.0)},
                       {"time_step", settle_step()},
                       {"at_rest", rest_.at_rest()},
                       {"simulated_time", system_.time()},
                       {"steps", system_.steps()},
                       {"collisions", collisions_of(system_)},
                       {"wall_seconds", wall},
                       {"time_split", time_split(system_.times(), wall)},
                       {"completed", completed}};
    if (!completed) return;
    write_placement_csv(system_.particles(), out_dir / "settled.csv");
    settle_summary_["file"] = "settled.csv";
    system_.set_inlet(gas::Inlet::from_json(resolved_["gas"]["inlet"]));
    system_.set_contact_duration(case_contact_duration());
    system_.restart_clock();
    settling_ = false;
  }
  // The bed as it is at the end (completed or interrupted), in the placement-file format: the
  // snapshot of the paper's bubble case, and the start of a follow-up case.
  void at_run_end(const fs::path& out_dir) override {
    write_placement_csv(system_.particles(), out_dir / "particles_final.csv");
    particles_file_ = true;
  }

  json summary(const std::string& status, detail::Clock::time_point started) const override {
    const double wall = seconds_since(started);
    const StepTimes& t = system_.times();
    const coupling::CouplingStats& c = system_.coupling().stats();
    json summary = {
        {"status", status},
        {"simulated_time", system_.time()},
        {"end_time", resolved_["time"]["end"]},
        {"steps", system_.steps()},
        {"wall_seconds", wall},
        {"void_fraction_seconds", t.void_fraction},
        {"drag_seconds", t.drag},
        // The step times restart with the clock after settling, so the split is of the run proper's
        // wall time (the settle stage has its own under "settle"), not of the settle stage as "other".
        {"time_split",
         time_split(t, wall - (settle_summary_.is_null() ? 0.0 : settle_summary_["wall_seconds"].get<double>()))},
        {"drag_calls", c.drag_calls},
        {"drag_clamped", c.drag_clamped},
        {"drag_impulse", json::array({c.drag_impulse[0], c.drag_impulse[1]})},
        {"void_fraction_clipped_cells", system_.void_fraction().clipped_cells()},
        {"particles", system_.particles().size()},
        {"hsdpm_version", HSDPM_VERSION_STRING},
    };
    summary.update(detail::engine_summary(system_.engine(), t.collisions));
    summary.update(detail::gas_summary(system_.gas_stats(), system_.grid()));
    if (!settle_summary_.is_null()) summary["settle"] = settle_summary_;
    if (particles_file_) summary["particles_file"] = "particles_final.csv";
    return summary;
  }

  bool rewind_failed_step() override { return system_.rewind_failed_step(); }
  void save(io::CheckpointData& data) const override {
    system_.save(data);
    data.state["settle_summary"] = settle_summary_;
    if (settling_) data.state["settle_rest"] = rest_.state();
  }

 private:
  const json& settle() const { return resolved_["initialization"]["settle"]; }
  // Whether the step that ends at t_end is one of the damped steps: the step that ends at duration
  // - release (within round-off of k dt) is the last one damped.
  bool damped_step(double t_end, double dt) const {
    const json& damping = settle().value("damping", json());
    if (!damping.is_object()) return false;
    return t_end <= settle_duration() - damping.value("release", 0.0) + 1e-9 * dt;
  }
  // initialization.settle.damping: between the steps of the settling stage, but for its last
  // `release` seconds, every velocity and spin relaxes towards 0 with `time`, as in a viscous
  // liquid: the pour reaches the bed at about |g| x time, so the bed forms with fewer collisions,
  // and the undamped end lets the gas bring it to its state at the settle velocity (docs/model.md
  // "Preparing the bed"). The engine's contract lets the caller change velocities between steps.
  void damp_settling(double dt) {
    if (!damped_step(system_.time(), dt)) return;
    const json& damping = settle()["damping"];
    const double factor = std::exp(-dt / damping["time"].get<double>());
    Particles& p = system_.particles();
    for (auto& v : p.v)
      for (double& x : v) x *= factor;
    for (auto& w : p.w)
      for (double& x : w) x *= factor;
  }
  // initialization.settle.damping.contact_duration: the TC model's contact duration in the damped
  // steps (a longer one makes more of the pour's collisions in quick succession elastic: the pour
  // collapses with fewer collisions); the undamped end and the run proper have the case's.
  void set_settling_contact_duration(double t_end, double dt) {
    const json& damping = settle().value("damping", json());
    if (!damping.is_object() || !damping.contains("contact_duration")) return;
    system_.set_contact_duration(damped_step(t_end, dt) ? damping["contact_duration"].get<double>()
                                                        : case_contact_duration());
  }
  double case_contact_duration() const { return case_contact_duration_; }
  const json& resolved_;
  CoupledSystem system_;
  // collisions.contact_duration, as the engine was made with it (the settle may change the engine's).
  const double case_contact_duration_ = system_.engine().settings().contact_duration;
  bool settling_;
  RestCriterion rest_;
  detail::Clock::time_point settle_started_ = detail::Clock::now();
  json settle_summary_;
  bool particles_file_ = false;
};

}  // namespace

RunOutcome run_coupled(const config::LoadedCase& loaded, plugin::Registry& registry, const RunOptions& options) {
  check_coupled_case(loaded.resolved);
  // A settled bed is a checkpoint of the run proper's start: the system starts from it as a resumed
  // one would, while the driver starts the outputs afresh.
  const io::CheckpointData* start = options.resume != nullptr ? options.resume : options.settled;
  return detail::drive(loaded, options, [&] { return std::make_unique<CoupledRun>(loaded, registry, start); });
}

}  // namespace hsdpm::simulation
