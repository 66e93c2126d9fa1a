// hsdpm/simulation/coupled_run.hpp - the two-way coupled gas-particle run (gas given and particles).
//
// CoupledSystem holds everything one coupled case needs - closures, particles, collision engine,
// gas grid, fields, solver and the coupling - and its step() is the time step of docs/model.md
// ("The step"), in this order:
//   1. void fraction of every cell from the particle positions (coupling/void_fraction.hpp);
//   2. gas quantities interpolated to the particles, one batched drag call, K_p;
//   3. K_p and K_p v_p scattered to the gas faces with the same weights (the source terms);
//   4. the gas solver advances p, rho_g, u over dt (GasStepper: a step the solver rejects with
//      HSDPM_W_RETRY_SMALLER is redone as two half steps, down to dt / 2^kMaxStepHalvings);
//   5. the particle velocities get drag, pressure gradient and gravity (explicit or semi-implicit);
//   6. the collision engine moves the particles in free flight over dt with their collisions;
//   7. outputs (probes.csv, energy.csv, snapshots) at their intervals: the run driver's.
// run_coupled() runs a case: the optional settling stage (initialization.settle: gas at the settle
// velocity for its duration, the settled bed written to settled.csv, then the clock restarts at 0
// with the case's inflow), then the run proper to time.end, with probes.csv, energy.csv and
// summary.json (time split between void fraction, drag, gas and collisions), a progress line and
// a clean stop on SIGINT/SIGTERM. docs/running.md describes the files.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "hsdpm/collisions/engine.hpp"
#include "hsdpm/config/case.hpp"
#include "hsdpm/coupling/coupling.hpp"
#include "hsdpm/coupling/void_fraction.hpp"
#include "hsdpm/gas/boundary.hpp"
#include "hsdpm/gas/fields.hpp"
#include "hsdpm/gas/grid.hpp"
#include "hsdpm/io/checkpoint.hpp"
#include "hsdpm/particles/particles.hpp"
#include "hsdpm/plugin/models.hpp"
#include "hsdpm/plugin/registry.hpp"
#include "hsdpm/simulation/gas_run.hpp"
#include "hsdpm/simulation/granular_run.hpp"

namespace hsdpm::simulation {

// Wall time per part of the step [s].
struct StepTimes {
  double void_fraction = 0.0;  // step 1
  double drag = 0.0;           // steps 2, 3 and 5: interpolation, drag law, sources, kick
  double gas = 0.0;            // step 4 (inside the gas solver)
  double collisions = 0.0;     // step 6 (inside the collision engine)
};

class CoupledSystem {
 public:
  // Creates the closures of a resolved case with gas and particles, places the particles, builds
  // the grid (depth: case_depth with the largest diameter) and the fields (gas at rest with a
  // hydrostatic pressure, eps from the particles), and sets the inflow to the case's gas.inlet.
  // Throws InputError for a case it cannot take.
  // With `resume` (a checkpoint of the same case), the particles are the checkpoint's instead of
  // placed; restore() then takes the rest of it.
  CoupledSystem(const config::LoadedCase& loaded, plugin::Registry& registry,
                const io::CheckpointData* resume = nullptr);
  ~CoupledSystem();
  CoupledSystem(const CoupledSystem&) = delete;  // the engine and the stepper hold references
  CoupledSystem& operator=(const CoupledSystem&) = delete;

  // One time step from time() to time() + dt (the list above). Throws RunError when the gas
  // solver or the collision engine fails.
  void step(double dt);

  // The stages of step() (1, 2 + 3, 4, 5, 6), for tests that leave some out (a fixed bed: no kick,
  // no collisions).
  void update_void_fraction();
  void drag_and_sources();
  void advance_gas(double dt);
  void kick(double dt);
  void collide(double dt);

  // Replaces the inflow (the settling stage blows at a uniform velocity); resets the gas stats.
  void set_inlet(gas::Inlet inlet);
  // The collision engine's TC contact duration from the next step on [s].
  void set_contact_duration(double t_c) { engine_->set_contact_duration(t_c); }
  // Restarts the clock at t = 0 (after settling): time, step count, times, the engine's counters
  // and the coupling's counters start afresh; particles and gas keep their state.
  void restart_clock();

  // What a checkpoint holds of the system (checkpoint_state.hpp), and taking it back. The inflow
  // is not in it (the run sets it: the settle velocity or the case's); set it before restore(),
  // which restores the gas solver's counters that set_inlet resets.
  void save(io::CheckpointData& data) const;
  void restore(const io::CheckpointData& data);
  // After step() threw: back to the state at the start of that step when the failure came before
  // the particles moved (a drag law or a gas solver that failed, a collision model's fault, the
  // collision guard or a signal inside the collisions: the gas and the velocities the step had
  // changed are put back from copies made during the step); returns whether it could (not after an
  // invariant failed at the step's end).
  bool rewind_failed_step();

  double time() const { return time_; }
  uint64_t steps() const { return steps_; }
  const StepTimes& times() const { return times_; }
  Particles& particles() { return particles_; }
  const Particles& particles() const { return particles_; }
  gas::GasFields& fields() { return *fields_; }
  const gas::GasFields& fields() const { return *fields_; }
  const gas::GasGrid& grid() const { return *grid_; }
  const gas::GasProperties& gas_properties() const { return props_; }
  const coupling::ParticleCoupling& coupling() const { return *coupling_; }
  const coupling::VoidFraction& void_fraction() const { return *void_fraction_; }
  const CollisionEngine& engine() const { return *engine_; }
  const GasStepStats& gas_stats() const { return stepper_->stats(); }
  const plugin::GasSolver& gas_solver() const { return *solver_; }

 private:
  struct Closures;
  std::string drag_note() const;
  std::unique_ptr<Closures> closures_;
  Particles particles_;
  EngineSettings engine_settings_;
  std::unique_ptr<CollisionEngine> engine_;
  std::unique_ptr<plugin::GasSolver> solver_;
  std::unique_ptr<gas::GasGrid> grid_;
  gas::GasProperties props_;
  std::unique_ptr<gas::GasFields> fields_;
  std::unique_ptr<gas::GasBoundary> boundary_;
  std::unique_ptr<GasStepper> stepper_;
  coupling::CouplingSettings coupling_settings_;
  std::unique_ptr<coupling::VoidFraction> void_fraction_;
  std::unique_ptr<coupling::ParticleCoupling> coupling_;
  std::array<double, 2> gravity_{};
  double time_ = 0.0;
  uint64_t steps_ = 0;
  StepTimes times_;
  int part_ = 0;  // the part of step() running (1 to 6), 0 between steps
  // Of the step in progress, for rewind_failed_step: the velocities before the kick, the coupling's
  // counters at the start.
  std::array<std::vector<double>, 2> v_start_;
  coupling::CouplingStats coupling_stats_start_;
};

// Runs a resolved case with a gas phase and particles into options.out_dir. Throws InputError for
// a case it cannot take before anything runs, and RunError (after writing summary.json with status
// "failed") when the run fails; the message says what was saved.
RunOutcome run_coupled(const config::LoadedCase& loaded, plugin::Registry& registry, const RunOptions& options);

}  // namespace hsdpm::simulation
