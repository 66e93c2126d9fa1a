// guards.hpp - the collision engine's checks inside a step: the contact test of every collision
// (with collisions.check_invariants) and the message of the per-step guard (docs/engine.md,
// "Guards and the invariant checker"). Private to the engine; included only by engine.cpp.
//
// Owns what the engine says when a collision is not at contact or a particle collides without
// end. Both are off the hot path (out of line and cold: they run when checking, or once, when the
// guard trips), but they are called from inside it, so they are compiled in the event loop's
// translation unit: there the compiler sees that they change nothing the loop keeps in
// registers. The checks of a whole step (overlaps, the books of energy and momentum) are in
// invariants.cpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "boundaries.hpp"
#include "engine_impl.hpp"
#include "particle_records.hpp"
#include "hsdpm/error.hpp"

namespace hsdpm {

// The invariant checker's test of every collision: the two bodies touch (the distance of the
// centres is the sum of the radii, or the gap to the wall is 0, to kContactTolerance of the sum
// of radii) and two particles do not recede (their normal relative speed is not above
// kContactTolerance of their relative speed: a grazing pair meets with none, to round-off). An
// event processed after one of its partners had changed course would fail it.
// distance and normal (from the partner to a) are those collide() computed for a pair.
[[gnu::noinline, gnu::cold]] inline void CollisionEngine::Impl::check_contact(uint32_t a, int32_t partner, double t,
                                                                            double t_abs, double distance,
                                                                            const double* normal) const {
  double gap, sigma;
  std::string with;
  if (partner >= 0) {
    const uint32_t b = static_cast<uint32_t>(partner);
    sigma = radius_of[a] + radius_of[b];
    gap = distance - sigma;
    with = "particle " + std::to_string(order[b]);
  } else {
    const int w = -partner - 1, k = w / 2;
    const double x = position_at(a, k, t);
    sigma = 2.0 * radius_of[a];
    gap = (w % 2 == 0 ? x : s.box[k] - x) - radius_of[a];
    with = "wall " + std::to_string(w);
  }
  double receding = 0.0, speed = 0.0;  // normal and whole relative speed [m/s]
  if (partner >= 0) {
    const uint32_t b = static_cast<uint32_t>(partner);
    const double dvx = hot[a].vx - hot[b].vx, dvy = hot[a].vy - hot[b].vy;
    receding = normal[0] * dvx + normal[1] * dvy;
    speed = std::sqrt(dvx * dvx + dvy * dvy);
  }
  if (std::abs(gap) <= kContactTolerance * sigma && receding <= kContactTolerance * speed) return;
  std::ostringstream msg;
  msg.precision(17);
  msg << "invariant: particle " << order[a] << " collided with " << with << " at t = " << t_abs
      << " s with a gap of " << gap << " m between them (sum of radii " << sigma
      << " m) and a normal relative speed of " << receding << " m/s (positive: receding)";
  throw RunError(msg.str());
}

// For the guard's message: whether slot i (colliding at step time t) is pinned between
// two bodies on opposite sides that it touches without slack (gaps below kOverlapTolerance of
// the sum of radii), a jam that binary collisions cannot bring to rest and resolve_jam did not
// (one that is not a straight row from wall to wall, or the guard below kJamCheck), and whether
// the box is an exact multiple of the largest diameter in that direction. Empty if not pinned.
inline std::string CollisionEngine::Impl::jam_note(uint32_t i, double t) const {
  struct Contact {
    double n[kDim];
    std::string name;
  };
  std::vector<Contact> contacts;
  const double xi = position_at(i, 0, t), yi = position_at(i, 1, t), ri = radius_of[i];
  for (uint32_t a = nbr_start[i]; a < nbr_start[i + 1]; ++a) {
    const uint32_t j = nbr[a];
    double dr[kDim] = {xi - position_at(j, 0, t), yi - position_at(j, 1, t)};
    wrap_separation(dr);
    const double dist = std::sqrt(dr[0] * dr[0] + dr[1] * dr[1]), sigma = ri + radius_of[j];
    if (std::abs(dist - sigma) <= kOverlapTolerance * sigma)
      contacts.push_back({{dr[0] / dist, dr[1] / dist}, "particle " + std::to_string(order[j])});
  }
  const char* const wall_names[2 * kDim] = {"the wall x = 0", "the wall x = width", "the wall y = 0",
                                            "the wall y = height"};
  for (int k = 0; k < kDim; ++k) {
    if (s.periodic[k]) continue;
    const double x = k == 0 ? xi : yi;
    for (int side = 0; side < 2; ++side) {
      const double gap = side == 0 ? x - ri : s.box[k] - x - ri;
      if (std::abs(gap) > kOverlapTolerance * 2.0 * ri) continue;
      Contact c{{0.0, 0.0}, wall_names[2 * k + side]};
      c.n[k] = side == 0 ? 1.0 : -1.0;
      contacts.push_back(c);
    }
  }
  std::ostringstream note;
  // Opposite sides: normals more than 172 degrees apart, so that neither contact can open
  // without the other closing.
  for (size_t a = 0; a < contacts.size(); ++a)
    for (size_t b = a + 1; b < contacts.size(); ++b) {
      const double* na = contacts[a].n;
      if (na[0] * contacts[b].n[0] + na[1] * contacts[b].n[1] >= -0.99) continue;
      note << "; it is pinned with no slack between " << contacts[a].name << " and " << contacts[b].name
           << " (gaps below " << kOverlapTolerance << " of the sum of radii, on opposite sides): a jam, "
           << "which binary collisions cannot bring to rest (docs/engine.md, \"Jammed rows\")";
      const int k = std::abs(na[0]) > std::abs(na[1]) ? 0 : 1;
      const double rows = s.box[k] / d_max;
      if (!s.periodic[k] && std::abs(rows - std::round(rows)) <= 1e-9 * rows)
        note << "; the box " << (k == 0 ? "width " : "height ") << s.box[k] << " m is an exact multiple ("
             << std::round(rows) << ") of the largest particle diameter " << d_max
             << " m: a row of such particles can fill it with no slack";
      return note.str();
    }
  return note.str();
}

// Out of line, so that count_collision (twice in every collision) stays small enough to inline.
[[gnu::noinline, gnu::cold]] inline void CollisionEngine::Impl::guard_tripped(uint32_t i, double t, double t_abs) const {
  std::ostringstream msg;
  msg << "particle " << order[i] << " collided more than " << s.max_collisions_per_particle_step
      << " times in the step ending at t = " << t_abs
      << " s (collisions.max_collisions_per_particle_step); this is inelastic collapse or a "
         "particle trapped by round-off: raise collisions.contact_duration (TC model) or the limit"
      << jam_note(i, t);
  throw CollisionGuardError(msg.str());
}

}  // namespace hsdpm
