// jams.hpp - jammed rows in the collision engine (docs/engine.md, "Jammed rows"). Private to the
// engine; included only by engine.cpp.
//
// Owns the one case where the engine departs from binary collisions: a row of particles from
// wall to wall with no slack, which binary collisions cannot bring to rest, is resolved as the
// single plastic impact it is. It is apart from the event loop because it is rare (checked
// every kJamCheck collisions of a particle in a step) and because it is a model decision with
// limits of its own, which a reader should find in one place.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "boundaries.hpp"
#include "engine_impl.hpp"
#include "particle_records.hpp"
#include "predictions.hpp"

namespace hsdpm {

// Gathers, from slot i along direction k, the particles touching each other in a line from the
// wall at 0 to the wall at box[k] (normals along the axis to within 1e-3 rad, total slack below
// kJamSlack of the box length); false if there is no such row.
inline bool CollisionEngine::Impl::jammed_row(uint32_t i, int k, double t) {
  const double tol = kJamSlack * s.box[k];
  const uint32_t n = static_cast<uint32_t>(p.size());
  const auto at = [&](uint32_t j, int q) { return position_at(j, q, t); };
  double slack = 0.0;
  jam_members.assign(1, i);
  for (int dir = -1; dir <= 1; dir += 2) {
    if (dir == 1) std::reverse(jam_members.begin(), jam_members.end());
    uint32_t cur = i;
    for (;;) {
      const double x = at(cur, k);
      const double wall_gap = dir < 0 ? x - radius_of[cur] : s.box[k] - x - radius_of[cur];
      if (wall_gap <= tol) {
        slack += std::max(wall_gap, 0.0);
        break;
      }
      int64_t next = -1;
      double next_gap = kInf;
      const double cx = at(cur, 0), cy = at(cur, 1);
      for (uint32_t a = nbr_start[cur]; a < nbr_start[cur + 1]; ++a) {
        const uint32_t j = nbr[a];
        double dr[kDim] = {at(j, 0) - cx, at(j, 1) - cy};
        wrap_separation(dr);
        const double dist = std::sqrt(dr[0] * dr[0] + dr[1] * dr[1]);
        const double gap = dist - radius_of[cur] - radius_of[j];
        if (gap <= tol && dir * dr[k] >= (1.0 - 5e-7) * dist && gap < next_gap) {
          next = j;
          next_gap = gap;
        }
      }
      if (next < 0 || jam_members.size() >= n) return false;
      slack += std::max(next_gap, 0.0);
      cur = static_cast<uint32_t>(next);
      jam_members.push_back(cur);
    }
  }
  return slack <= tol;
}

// The plastic impact of the row in jam_members along k: with no slack, the only velocities
// along k that let no contact of the row (walls included) approach are zero for every member
// (from the wall at 0: 0 <= u_0 <= u_1 <= ... <= u_last <= 0), so the impact sets them to zero,
// whatever the order in which binary collisions would have tried. The walls take the momentum
// along k; the other components and the spins do not change (frictionless: the normals are
// along k to within 1e-3 rad, see jammed_row).
// Returns false (and changes nothing) if the row was at rest along k already.
inline bool CollisionEngine::Impl::resolve_row(int k, double t) {
  double momentum = 0.0, energy = 0.0;
  bool moving = false;
  for (uint32_t j : jam_members) moving = moving || (k == 0 ? hot[j].vx : hot[j].vy) != 0.0;
  if (!moving) return false;
  for (uint32_t j : jam_members) {
    const double u = k == 0 ? hot[j].vx : hot[j].vy;
    const double mass = p.mass[order[j]];
    momentum -= mass * u;
    energy += 0.5 * mass * u * u;
    set_velocity(j, k, 0.0, t);
  }
  counters.energy_dissipated += energy;
  counters.wall_impulse[k] += momentum;
  ++counters.jams_resolved;
  return true;
}

// A particle has collided kJamCheck times in this step: is it part of a jammed row? Binary
// collisions cannot bring to rest a row of particles that touches a wall at each end with no
// slack (a row of equal disks filling a box whose width is a multiple of their diameter): the
// time between collisions is the slack over the speed, and round-off leaves no slack at all, so
// the collisions never end (docs/engine.md, "Jammed rows"). The row is then resolved as the one
// multi-body plastic impact it is (resolve_row): the walls take its momentum along the row, the
// kinetic energy lost is counted as dissipated. Checked every kJamCheck collisions of a particle
// in a step (a walk along the row that ends at the first gap where there is none: a resting
// bed makes hundreds of collisions per particle in a step, the poured bed up to 375).
//
// kJamSlack, the largest slack (sum of the gaps of the row, walls included) of a jammed row,
// relative to the box length: 1e-6 (40 nm in the 40 mm tiny bed), far below any physical
// roughness, where a particle at 1 mm/s would collide 2,500 times in a step of 1e-4 s.
//
// After slot i's kJamCheck-th, 2 kJamCheck-th, ... collision in this step at step time t.
inline void CollisionEngine::Impl::resolve_jam(uint32_t i, double t, double dt) {
  for (int k = 0; k < kDim; ++k) {
    if (s.periodic[k] || !jammed_row(i, k, t)) continue;
    if (!resolve_row(k, t)) return;
    for (uint32_t j : jam_members) predict(j, t, dt, kNoPartner);
    const auto is_member = [&](uint32_t q) {
      return std::find(jam_members.begin(), jam_members.end(), q) != jam_members.end();
    };
    for (uint32_t j : jam_members) repredict_partners_of(j, t, dt, is_member);
    return;
  }
}

}  // namespace hsdpm
