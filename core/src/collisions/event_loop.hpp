// event_loop.hpp - one step of the collision engine: the attempts at it, the collisions in time
// order, and the processing of one collision (docs/engine.md, "One step"). Private to the
// engine; included only by engine.cpp.
//
// Owns the order of a step's stages (load the records, check the lists, sweep, collide in time
// order, write back) and what one collision does: the collision model's impulse applied to the
// two lines, the energy and wall impulse booked, the partners' and their neighbours' events
// predicted again. A new collision rule belongs in a collision-model plugin, not here: the engine
// gives the plugin the two bodies and the normal, and applies the impulse it returns
// (docs/architecture.md, "Inside the collision engine").
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>

#include "boundaries.hpp"
#include "counters.hpp"
#include "engine_impl.hpp"
#include "guards.hpp"
#include "jams.hpp"
#include "neighbour_lists.hpp"
#include "particle_records.hpp"
#include "predictions.hpp"
#include "hsdpm/error.hpp"
#include "hsdpm/control/interrupt.hpp"

namespace hsdpm {

// A collision reads slot i's records from three arrays; asking for all of them at once lets the
// cache misses of a large system overlap instead of queueing.
inline void CollisionEngine::Impl::prefetch_collision(uint32_t i) const {
#if defined(__GNUC__)
  __builtin_prefetch(&hot[i], 1);
  __builtin_prefetch(&cold[i], 1);
  __builtin_prefetch(nbr.data() + nbr_start[i]);  // the list may be empty: no operator[]
#else
  (void)i;
#endif
}

// Slot i's body, written over the components a 2D body has (the others stay 0).
inline void CollisionEngine::Impl::write_body(uint32_t i, double t_abs, hsdpm_collision_body& b) const {
  b.inv_m = cold[i].inv_m;
  b.inv_i = cold[i].inv_i;
  b.radius = radius_of[i];
  b.v[0] = hot[i].vx;
  b.v[1] = hot[i].vy;
  b.w[2] = cold[i].w;
  b.since_last = t_abs - cold[i].t_last;
}

// Applies impulse J (on a; -J on b) at step time t at the contact with normal n (from b to a).
// Returns the kinetic energy the body gained, in closed form: v.J' + inv_m J'^2 / 2 for the
// impulse J' = sign J and w L + inv_I L^2 / 2 for the angular impulse L, without the division by
// inv_I and the cancellation of the energies before and after.
inline double CollisionEngine::Impl::apply_impulse(uint32_t i, double sign, const double* n, const double* J,
                                                   double t) {
  Cold& c = cold[i];
  const double jx = sign * J[0], jy = sign * J[1];
  const double vx = hot[i].vx, vy = hot[i].vy;
  // L = (-R n) x (sign J), z component; the same for both bodies since n and J flip together.
  const double L = -radius_of[i] * (n[0] * J[1] - n[1] * J[0]);
  const double gained = vx * jx + vy * jy + 0.5 * c.inv_m * (jx * jx + jy * jy) + c.w * L + 0.5 * c.inv_i * L * L;
  set_velocity(i, 0, vx + c.inv_m * jx, t);
  set_velocity(i, 1, vy + c.inv_m * jy, t);
  c.w += c.inv_i * L;
  return gained;
}

inline void CollisionEngine::Impl::collide(uint32_t a, int32_t partner, double t, double t_abs) {
  hsdpm_collision_input& in = collision_in;
  hsdpm_collision_output& out = collision_out;
  write_body(a, t_abs, in.a);
  const bool wall = partner < 0;
  uint32_t b = 0;
  double norm = 0.0;  // distance of the centres (pairs)
  in.flags = 0;
  if (wall) {
    const int w = -partner - 1, k = w / 2;
    in.flags = HSDPM_COLLISION_WALL;
    for (int q = 0; q < kDim; ++q) in.n[q] = q != k ? 0.0 : (w % 2 == 0) ? 1.0 : -1.0;
    in.b = hsdpm_collision_body{0.0, 0.0, 0.0, {0, 0, 0}, {0, 0, 0}, kInf};
  } else {
    b = static_cast<uint32_t>(partner);
    double dr[kDim] = {position_at(a, 0, t) - position_at(b, 0, t), position_at(a, 1, t) - position_at(b, 1, t)};
    wrap_separation(dr);
    for (int k = 0; k < kDim; ++k) norm += dr[k] * dr[k];
    norm = std::sqrt(norm);
    for (int k = 0; k < kDim; ++k) in.n[k] = dr[k] / norm;
    write_body(b, t_abs, in.b);
  }
  if (s.check_invariants) check_contact(a, partner, t, t_abs, norm, in.n);
  const bool tc = s.contact_duration > 0.0 &&
                  (in.a.since_last < s.contact_duration || (!wall && in.b.since_last < s.contact_duration));
  if (tc) {
    in.flags |= HSDPM_COLLISION_DISSIPATION_OFF;
    ++counters.tc_elastic;
  }
  (wall ? pw_model : pp_model).resolve(in, out);
  double gained = apply_impulse(a, 1.0, in.n, out.impulse, t);
  count_collision(a, t, t_abs);
  if (wall) {
    for (int k = 0; k < kDim; ++k) counters.wall_impulse[k] += out.impulse[k];
    ++counters.collisions_particle_wall;
  } else {
    gained += apply_impulse(b, -1.0, in.n, out.impulse, t);
    count_collision(b, t, t_abs);
    ++counters.collisions_particle_particle;
  }
  counters.energy_dissipated -= gained;
}

// Processes this step's collisions in time order. Returns 0, or the speed of a particle that
// a collision made faster than the flight allowance (the step must then be done again).
inline double CollisionEngine::Impl::collisions_in_order(double dt, double t0) {
  const double limit2 = speed_limit * speed_limit;
  const auto speed2 = [&](uint32_t i) { return hot[i].vx * hot[i].vx + hot[i].vy * hot[i].vy; };
  uint64_t events = 0;  // for the watch over the step: a signal, a step that runs long
  while (!calendar.empty()) {
    if ((++events & (control::StepWatch::kPollEvents - 1)) == 0) poll_watch();
    const double t = calendar.top_time();
    if (t > dt) break;
    const uint32_t a = calendar.top();
    const int32_t b = event_partner[a];
    if (b >= 0 && step_collisions[b] != partner_count[a]) {
      // The partner has collided since a predicted (predict_after_collision): predict again.
      ++counters.events_stale;
      predict(a, t, dt, kNoPartner);
      continue;
    }
    prefetch_collision(a);
    if (b >= 0) prefetch_collision(static_cast<uint32_t>(b));
    // Most often the next collision is the runner-up's: its records are asked for a whole
    // collision ahead (the partner's address needs event_partner, which is small and cached).
    const uint32_t next = calendar.runner_up();
    if (next != detail::EventCalendar::kNone) {
      prefetch_collision(next);
      const int32_t next_partner = event_partner[next];
      if (next_partner >= 0) prefetch_collision(static_cast<uint32_t>(next_partner));
    }
    collide(a, b, t, t0 + t);
    const double fastest = std::max(speed2(a), b >= 0 ? speed2(static_cast<uint32_t>(b)) : 0.0);
    if (fastest > limit2) return std::sqrt(fastest);
    predict_after_collision(a, b, t, dt);
    // Every kJamCheck-th collision of a particle in this step: a jammed row? (rare: a test of
    // two counts per collision otherwise)
    if ((step_collisions[a] & (kJamCheck - 1)) == 0) resolve_jam(a, t, dt);
    if (b >= 0 && (step_collisions[b] & (kJamCheck - 1)) == 0) resolve_jam(static_cast<uint32_t>(b), t, dt);
  }
  return 0.0;
}

inline void CollisionEngine::Impl::advance(double dt, double t0) {
  if (p.size() != order.size())
    throw RunError("collision engine: the number of particles changed from " + std::to_string(order.size()) +
                   " to " + std::to_string(p.size()) + " after the engine was created");
  if (p.size() == 0) {  // nothing to move (and no largest diameter to size the cells by)
    ++counters.steps;
    return;
  }
  const EngineCounters at_start = counters;
  step_start_collisions = counters.collisions_particle_particle + counters.collisions_particle_wall;
  double speed_floor = 0.0;
  Clock::time_point collided;  // the end of the last attempt's collisions
  try {
    attempts(dt, t0, at_start, speed_floor, collided);
  } catch (...) {
    abandon_step(at_start);
    throw;
  }
  counters.seconds.load_store += finish_step(dt, collided);
  uint64_t most = 0;
  for (uint32_t i : touched) {
    most = std::max<uint64_t>(most, step_collisions[i]);
    step_collisions[i] = 0;
  }
  touched.clear();
  counters.max_collisions_per_particle_step = std::max(counters.max_collisions_per_particle_step, most);
  ++counters.steps;
}

// The attempts at a step until one keeps every particle within the flight allowance.
inline void CollisionEngine::Impl::attempts(double dt, double t0, const EngineCounters& at_start, double& speed_floor,
                                            Clock::time_point& collided) {
  for (;;) {
    // An abandoned attempt (or a step the guard stopped) leaves its counts behind; Particles
    // never saw them.
    for (uint32_t i : touched) step_collisions[i] = 0;
    touched.clear();
    const Clock::time_point start = Clock::now();
    load_hot();
    const Clock::time_point loaded = Clock::now();
    ensure_lists(dt, speed_floor);
    const Clock::time_point listed = Clock::now();
    sweep(dt);
    const Clock::time_point swept = Clock::now();
    const double too_fast = collisions_in_order(dt, t0);
    collided = Clock::now();
    EngineCounters::StageSeconds& spent = counters.seconds;
    spent.load_store += seconds_between(start, loaded);
    spent.lists += seconds_between(loaded, listed);
    spent.sweep += seconds_between(listed, swept);
    spent.collisions += seconds_between(swept, collided);
    if (too_fast == 0.0) break;
    rewind_counters(at_start);  // keeps the time the abandoned attempt cost
    ++counters.steps_repeated;
    speed_floor = too_fast;
  }
}

}  // namespace hsdpm
