// particle_records.hpp - the collision engine's own copy of the particle state
// (docs/engine.md, "One step", step 5). Private to the engine; included only by engine.cpp
// (and, for position_at, by the invariant checker).
//
// Owns the packed records the hot loops read (Hot: a straight line per particle within the step;
// Cold: what only a collision reads), their loading from Particles at the start of a step and
// their writing back at its end. They are apart from Particles because the engine's order
// (sorted by cell) and layout (two records per cache line) are what make its loops fast, while
// Particles keeps the index order the rest of the code relies on; nothing else may see the
// records mid-step, which is what lets a collision change a line rather than move a particle.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>

#include "engine_impl.hpp"

namespace hsdpm {

// Reads the particles' flights, spins and clocks into the packed records, in slot order. The
// loop runs over Particles in its own order (sequential reads, one scattered write into each
// record per particle), and finds on the way what the list test of ensure_lists needs, the
// fastest speed and the largest displacement since the last build (build_x, build_y are in the
// same order), instead of a second pass over all the records.
inline void CollisionEngine::Impl::load_hot() {
  const uint32_t n = static_cast<uint32_t>(p.size());
  hot.resize(n);
  const double *x = p.r[0].data(), *y = p.r[1].data(), *vx = p.v[0].data(), *vy = p.v[1].data();
  const double *w = p.w[0].data(), *t_last = p.t_last_collision.data();
  const double *bx = build_x.data(), *by = build_y.data();
  cold.resize(n);
  Hot* h = hot.data();
  Cold* c = cold.data();
  const uint32_t* slot = slot_of.data();
  double max_v2 = 0.0, max_d2 = 0.0;
  for (uint32_t i = 0; i < n; ++i) {
    h[slot[i]] = {x[i], y[i], vx[i], vy[i]};
    c[slot[i]].w = w[i];
    c[slot[i]].t_last = t_last[i];
    const double v2 = vx[i] * vx[i] + vy[i] * vy[i];
    double dr[2] = {x[i] - bx[i], y[i] - by[i]};
    image.wrap(dr);
    const double d2 = dr[0] * dr[0] + dr[1] * dr[1];
    max_v2 = v2 > max_v2 ? v2 : max_v2;
    max_d2 = d2 > max_d2 ? d2 : max_d2;
  }
  loaded_max_v2 = max_v2;
  loaded_max_d2 = max_d2;
}

// Returns the time it took [s] from `start`, the end of the collisions.
inline double CollisionEngine::Impl::finish_step(double dt, Clock::time_point start) {
  const bool trial = finish_trial < 2 * kFinishTrials;
  const bool one_pass = trial ? (finish_trial & 1u) == 0 : finish_one_pass;
  if (one_pass) finish_in_one_pass(dt);
  else finish_in_three_passes(dt);
  const double seconds = seconds_between(start, Clock::now());
  if (trial) {
    finish_seconds[one_pass ? 0 : 1] += seconds;
    if (++finish_trial == 2 * kFinishTrials) finish_one_pass = finish_seconds[0] < finish_seconds[1];
  }
  if (++finish_steps % kFinishRetune == 0) {
    finish_trial = 0;
    finish_seconds[0] = finish_seconds[1] = 0.0;
  }
  return seconds;
}

// One pass in Particles' order: the records read scattered (independent loads, which overlap
// while they are cached) and Particles written in sequence, spins, clocks and counts of every
// particle included (those of a particle that did not collide are the values load_hot read).
// The records themselves are not moved: the next load_hot overwrites them.
inline void CollisionEngine::Impl::finish_in_one_pass(double dt) {
  const uint32_t n = static_cast<uint32_t>(p.size());
  const bool wrap_x = s.periodic[0], wrap_y = s.periodic[1];
  const double box_x = s.box[0], box_y = s.box[1];
  double *x = p.r[0].data(), *y = p.r[1].data(), *vx = p.v[0].data(), *vy = p.v[1].data();
  double *w = p.w[0].data(), *t_last = p.t_last_collision.data();
  auto* collisions = p.collisions.data();
  const uint32_t* slot = slot_of.data();
  const Hot* h = hot.data();
  const Cold* c = cold.data();
  const uint32_t* count = step_collisions.data();
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t m = slot[i];
    double x_end = h[m].x + h[m].vx * dt, y_end = h[m].y + h[m].vy * dt;
    if (wrap_x) x_end = into_box(x_end, box_x);
    if (wrap_y) y_end = into_box(y_end, box_y);
    x[i] = x_end;
    y[i] = y_end;
    vx[i] = h[m].vx;
    vy[i] = h[m].vy;
    w[i] = c[m].w;
    t_last[i] = c[m].t_last;
    collisions[i] += count[m];
  }
  std::fill(p.t_local.begin(), p.t_local.end(), 0.0);
}

// One pass over the records in slot order (moved in place), then positions and velocities
// gathered in Particles' order, then the spins, clocks and counts of the particles that
// collided.
inline void CollisionEngine::Impl::finish_in_three_passes(double dt) {
  const uint32_t n = static_cast<uint32_t>(p.size());
  for (uint32_t k = 0; k < n; ++k) {
    Hot& h = hot[k];
    h.x += h.vx * dt;
    h.y += h.vy * dt;
  }
  if (s.periodic[0])
    for (uint32_t k = 0; k < n; ++k) hot[k].x = into_box(hot[k].x, s.box[0]);
  if (s.periodic[1])
    for (uint32_t k = 0; k < n; ++k) hot[k].y = into_box(hot[k].y, s.box[1]);
  double *x = p.r[0].data(), *y = p.r[1].data(), *vx = p.v[0].data(), *vy = p.v[1].data();
  for (uint32_t i = 0; i < n; ++i) {
    const Hot& h = hot[slot_of[i]];
    x[i] = h.x;
    y[i] = h.y;
    vx[i] = h.vx;
    vy[i] = h.vy;
  }
  std::fill(p.t_local.begin(), p.t_local.end(), 0.0);
  for (uint32_t i : touched) {
    const uint32_t o = order[i];
    p.w[0][o] = cold[i].w;
    p.t_last_collision[o] = cold[i].t_last;
    p.collisions[o] += step_collisions[i];
  }
}

// Coordinate q of slot i's position at step time t.
inline double CollisionEngine::Impl::position_at(uint32_t i, int q, double t) const {
  const Hot& h = hot[i];
  return q == 0 ? h.x + h.vx * t : h.y + h.vy * t;
}

// Slot i's velocity component q becomes u at step time t: the line's origin moves so that the
// position at t stays where it is.
inline void CollisionEngine::Impl::set_velocity(uint32_t i, int q, double u, double t) {
  Hot& h = hot[i];
  double& x = q == 0 ? h.x : h.y;
  double& v = q == 0 ? h.vx : h.vy;
  x += (v - u) * t;
  v = u;
}

}  // namespace hsdpm
