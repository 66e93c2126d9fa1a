// counters.hpp - the collision engine's counters within a step (docs/engine.md, "Counters").
// Private to the engine; included only by engine.cpp.
//
// Owns the bookkeeping that must stay consistent when a step is abandoned or repeated: each
// particle's collisions in the step (for the guard and the write-back), the polling of the step
// watch, and the rewinding of EngineCounters to the step's start. It is one place so that an
// abandoned step (a signal, a plugin fault, the guard) and a repeated one (a collision beyond the
// flight allowance) rewind the same way: the run's counters then count only completed steps.
#pragma once

#include <cstdint>

#include "engine_impl.hpp"
#include "hsdpm/control/interrupt.hpp"

namespace hsdpm {

inline void CollisionEngine::Impl::count_collision(uint32_t i, double t, double t_abs) {
  cold[i].t_last = t_abs;
  if (step_collisions[i]++ == 0) touched.push_back(i);
  if (step_collisions[i] > s.max_collisions_per_particle_step) guard_tripped(i, t, t_abs);
}

// A step abandoned from inside (a signal, a plugin fault, the guard): its counts of collisions
// per particle cleared, the counters rewound (a resumed run finds the lists, built for the
// positions at the step's start, valid); Particles were not written.
inline void CollisionEngine::Impl::abandon_step(const EngineCounters& at_start) {
  for (uint32_t i : touched) step_collisions[i] = 0;
  touched.clear();
  rewind_counters(at_start);
}

// The counters back to `at_start` but for the list rebuilds (the lists stay, built for the
// positions at the step's start) and the time spent, which the abandoned work did cost.
inline void CollisionEngine::Impl::rewind_counters(const EngineCounters& at_start) {
  const uint64_t rebuilds = counters.neighbor_rebuilds;
  const EngineCounters::StageSeconds spent = counters.seconds;
  counters = at_start;
  counters.neighbor_rebuilds = rebuilds;
  counters.seconds = spent;
}

}  // namespace hsdpm
