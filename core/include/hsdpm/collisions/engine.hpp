// hsdpm/collisions/engine.hpp - the event-driven hard-sphere collision engine.
//
// advance(dt) moves every particle in free flight over dt and processes the binary collisions
// (particle-particle and particle-wall) one at a time in time order, each with the impulse of a
// collision-model plugin. External forces are not its business: the caller kicks the velocities
// before each step (docs/model.md, "The step"), so within a step every trajectory is a straight line.
// docs/engine.md describes the algorithm, its parameters and its counters.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hsdpm/particles/particles.hpp"
#include "hsdpm/plugin/models.hpp"

namespace hsdpm {

// The per-step guard tripped (collisions.max_collisions_per_particle_step): a RunError the run can
// add the likely cause to (a drag law far too strong, docs/plugin-faults.md).
class CollisionGuardError : public RunError {
 public:
  using RunError::RunError;
};

struct EngineSettings {
  std::array<double, kDim> box{};                 // domain size; walls at 0 and box[k]   [m]
  std::array<bool, kDim> periodic{};              // no walls in a periodic direction
  double skin = -1.0;                             // neighbour-list skin; <= 0: 0.5 d_max [m]
  double contact_duration = 0.0;                  // TC model t_c; 0: off                 [s]
  uint64_t max_collisions_per_particle_step = 10000;  // guard: RunError beyond this
  bool check_invariants = false;                  // after every step (always on in debug builds)
};

// Cumulative counters since the engine was created.
struct EngineCounters {
  uint64_t collisions_particle_particle = 0;
  uint64_t collisions_particle_wall = 0;
  uint64_t tc_elastic = 0;               // collisions made elastic by the TC model
  uint64_t events_scheduled = 0;         // event predictions (one per particle per sweep, plus
                                         // one per re-prediction after a collision)
  uint64_t events_stale = 0;             // predictions voided because the partner collided first
  uint64_t neighbor_rebuilds = 0;
  uint64_t steps = 0;
  uint64_t jams_resolved = 0;            // jammed rows stopped by one multi-body plastic impact
                                         // (docs/engine.md, "Jammed rows")
  uint64_t steps_repeated = 0;           // steps done again because a collision made a particle
                                         // faster than the neighbour lists allowed for

  // Wall-clock seconds [s] in the stages of advance() (docs/engine.md), steps done again included:
  // neighbour-list builds; the sweep at the start of each step (pairs, walls, the calendar's
  // build); the collisions in time order; reading Particles at the start of a step and writing
  // it back at the end. What limits a case is read off these.
  struct StageSeconds {
    double lists = 0.0, sweep = 0.0, collisions = 0.0, load_store = 0.0;
  } seconds;

  uint64_t max_collisions_per_particle_step = 0;  // the largest seen in any one step
  double energy_dissipated = 0.0;        // kinetic energy lost in collisions [J]
  std::array<double, kDim> wall_impulse{};  // momentum the walls gave the particles [kg m s^-1]
};

// What the engine carries from one step to the next besides Particles, for a checkpoint
// (docs/running.md, "Checkpoints"): its order of the particles (slots), the neighbour lists and
// the positions and skin they were built with. Restoring it makes the next steps bit for bit
// those of the engine it was taken from; the rest of the engine's state is rebuilt at every step
// or, like its timed choice between two ways of ending a step (same results, different speed),
// does not change results.
struct EngineState {
  std::vector<uint32_t> order;                           // order[slot] = index in Particles
  std::vector<uint32_t> nbr_start, nbr;                  // full Verlet lists (CSR, by slot)
  std::vector<uint32_t> half_start, half_nbr, half_owner;  // each pair once
  std::vector<double> build_x, build_y;                  // positions at the last build
  double list_skin = 0.0;
  bool lists_valid = false;
};

class CollisionEngine {
 public:
  CollisionEngine(Particles& particles, const EngineSettings& settings,
                  const plugin::CollisionModel& particle_particle,
                  const plugin::CollisionModel& particle_wall);
  ~CollisionEngine();
  CollisionEngine(const CollisionEngine&) = delete;
  CollisionEngine& operator=(const CollisionEngine&) = delete;

  // Free flight with collisions from the current time t to t + dt. Throws RunError when the
  // per-step guard trips (CollisionGuardError) or (with check_invariants) an invariant fails,
  // PluginFault for a collision model's impulse the core refuses, and control::StepInterrupted
  // when a signal arrived (polled every control::StepWatch::kPollEvents collisions). When one of these
  // comes out of the collisions, the step is abandoned: the particles, the time and the counters
  // are as before the call (step_abandoned() says so), the neighbour lists possibly rebuilt for the
  // same positions.
  void advance(double dt);
  // Whether the last advance() threw with the particles untouched (see advance).
  bool step_abandoned() const { return step_abandoned_; }

  double time() const { return time_; }
  void set_time(double t) { time_ = t; }
  const EngineCounters& counters() const { return counters_; }
  void set_counters(const EngineCounters& counters) { counters_ = counters; }
  EngineState state() const;
  // Takes the state of an engine of the same particles and settings (a checkpoint's). Throws
  // RunError when its sizes do not fit the particles.
  void restore(const EngineState& state);
  const EngineSettings& settings() const { return settings_; }
  // The TC model's contact duration from the next step on (the settling stage's damped part has
  // its own: initialization.settle.damping.contact_duration).
  void set_contact_duration(double t_c) { settings_.contact_duration = t_c; }

  // Throws RunError naming the first violation: a pair overlapping by more than 1e-9 of the sum of
  // radii, a particle outside the box, a non-finite state. With check_invariants, advance() also
  // checks that the step's kinetic-energy loss equals the energy its collisions dissipated and its
  // momentum change equals the walls' impulse.
  void check_invariants() const;

 private:
  struct Impl;
  bool step_abandoned_ = false;
  std::unique_ptr<Impl> impl_;
  Particles& particles_;
  EngineSettings settings_;
  EngineCounters counters_;
  double time_ = 0.0;
};

}  // namespace hsdpm
