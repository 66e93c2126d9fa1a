// invariants.cpp - the collision engine's invariant checker and the guard's diagnosis
// (docs/engine.md, "Guards and the invariant checker"). Private to the engine.
//
// Owns the checks that a step did what the model says: no overlaps, everything in the box and
// finite, every collision at contact, the energy lost equal to the energy dissipated and the
// momentum gained equal to the walls' impulse; and the message of the per-step guard. None of it
// runs on the hot path (the checks run with collisions.check_invariants or in debug builds, the
// guard once, when it trips), so it is a translation unit of its own: an independent cell list on
// Particles, built here, does not share the engine's lists or order, which is what makes it a check.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "boundaries.hpp"
#include "cell_list.hpp"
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
void CollisionEngine::Impl::check_contact(uint32_t a, int32_t partner, double t, double t_abs,
                                         double distance, const double* normal) const {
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
std::string CollisionEngine::Impl::jam_note(uint32_t i, double t) const {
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
void CollisionEngine::Impl::guard_tripped(uint32_t i, double t, double t_abs) const {
  std::ostringstream msg;
  msg << "particle " << order[i] << " collided more than " << s.max_collisions_per_particle_step
      << " times in the step ending at t = " << t_abs
      << " s (collisions.max_collisions_per_particle_step); this is inelastic collapse or a "
         "particle trapped by round-off: raise collisions.contact_duration (TC model) or the limit"
      << jam_note(i, t);
  throw CollisionGuardError(msg.str());
}

void CollisionEngine::Impl::check_invariants(double t) const {
  const uint32_t n = static_cast<uint32_t>(p.size());
  if (n == 0) return;
  for (uint32_t i = 0; i < n; ++i) {
    for (int k = 0; k < kDim; ++k) {
      if (!std::isfinite(p.r[k][i]) || !std::isfinite(p.v[k][i])) {
        throw RunError("invariant: particle " + std::to_string(i) + " has a non-finite state at t = " +
                       std::to_string(t) + " s");
      }
      if (s.periodic[k]) continue;
      const double tol = kOverlapTolerance * p.d[i];
      if (p.r[k][i] - p.radius[i] < -tol || p.r[k][i] + p.radius[i] > s.box[k] + tol) {
        std::ostringstream msg;
        msg.precision(17);
        msg << "invariant: particle " << i << " is outside the box in direction " << k << " at t = " << t
            << " s (centre " << p.r[k][i] << ", radius " << p.radius[i] << ", box " << s.box[k] << ")";
        throw RunError(msg.str());
      }
    }
  }
  // A fresh cell list on Particles, independent of the neighbour lists and the order the engine
  // used.
  CellList fresh;
  fresh.build(n, [&](uint32_t i, int k) { return p.r[k][i]; }, s, d_max, false);
  std::string violation;
  fresh.for_each_close_pair(s, [&](uint32_t i, uint32_t j) {
    if (!violation.empty()) return;
    double dr[kDim], rr = 0.0;
    for (int k = 0; k < kDim; ++k) dr[k] = p.r[k][i] - p.r[k][j];
    wrap_separation(dr);
    for (int k = 0; k < kDim; ++k) rr += dr[k] * dr[k];
    const double sigma = p.radius[i] + p.radius[j];
    if (sigma - std::sqrt(rr) > kOverlapTolerance * sigma) {
      std::ostringstream msg;
      msg << "invariant: particles " << std::min(i, j) << " and " << std::max(i, j) << " overlap by "
          << (sigma - std::sqrt(rr)) / sigma << " of the sum of their radii at t = " << t << " s";
      violation = msg.str();
    }
  });
  if (!violation.empty()) throw RunError(violation);
}

// The books of a step: nothing but collisions changes velocities inside it, so the kinetic
// energy lost equals what the collisions dissipated and the momentum gained equals the walls'
// impulse. Tolerances: round-off of the sums over all particles (1e-9 of the totals).
namespace {
// The momentum tolerance scales with the momenta before and after the step (a step can end
// with everything at rest, e.g. a jammed row stopped).
double abs_momentum_sum(const Particles& p) {
  double sum = 0.0;
  for (size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < kDim; ++k) sum += p.mass[i] * std::abs(p.v[k][i]);
  return sum;
}
}  // namespace

StepBooks StepBooks::open(const Particles& p, const EngineCounters& counters) {
  StepBooks books;
  books.energy = p.kinetic_energy_translational() + p.kinetic_energy_rotational();
  books.momentum = p.momentum();
  books.momentum_scale = abs_momentum_sum(p);
  books.counters = counters;
  return books;
}

void StepBooks::close(const Particles& p, const EngineCounters& counters_now, double time) const {
  const EngineCounters& counters_before = counters;
  const double energy_before = energy;
  const double energy_after = p.kinetic_energy_translational() + p.kinetic_energy_rotational();
  const double dissipated = counters_now.energy_dissipated - counters_before.energy_dissipated;
  // The step's dissipation is the difference of a running total, to which every collision of the
  // step added its share: each addition rounds by up to half an ulp of the total, which late in a
  // run, with a bed nearly at rest, can exceed 1e-9 of the bed's energy (a jammed row stopped in
  // the settling tiny bed, tests/cli/test_coupled_run.cpp). So the tolerance also carries that
  // rounding.
  const double additions = static_cast<double>(
      counters_now.collisions_particle_particle + counters_now.collisions_particle_wall + counters_now.jams_resolved -
      counters_before.collisions_particle_particle - counters_before.collisions_particle_wall -
      counters_before.jams_resolved);
  const double bookkeeping =
      (additions + 1.0) * std::numeric_limits<double>::epsilon() * std::abs(counters_now.energy_dissipated);
  if (std::abs(energy_before - energy_after - dissipated) > 1e-9 * std::max(energy_before, 1e-300) + bookkeeping) {
    std::ostringstream msg;
    msg << "invariant: the kinetic energy changed by " << energy_after - energy_before
        << " J in the step ending at t = " << time << " s, but the collisions dissipated " << dissipated << " J";
    throw RunError(msg.str());
  }
  const auto momentum_after = p.momentum();
  const double scale = momentum_scale + abs_momentum_sum(p);
  for (int k = 0; k < kDim; ++k) {
    const double gained = momentum_after[k] - momentum[k];
    const double from_walls = counters_now.wall_impulse[k] - counters_before.wall_impulse[k];
    // As for the energy: the walls' impulse is the difference of a running total (which in a bed
    // at rest grows by the bed's weight times dt every step).
    const double rounding =
        (additions + 1.0) * std::numeric_limits<double>::epsilon() * std::abs(counters_now.wall_impulse[k]);
    if (std::abs(gained - from_walls) > 1e-9 * std::max(scale, 1e-300) + rounding) {
      std::ostringstream msg;
      msg << "invariant: the momentum changed by " << gained << " kg m/s in direction " << k
          << " in the step ending at t = " << time << " s, but the walls gave " << from_walls;
      throw RunError(msg.str());
    }
  }
}

void CollisionEngine::check_invariants() const { impl_->check_invariants(time_); }

}  // namespace hsdpm
