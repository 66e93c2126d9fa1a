// invariants.cpp - the collision engine's invariant checker of a whole step (docs/engine.md,
// "Guards and the invariant checker"). Private to the engine.
//
// Owns the checks that a step did what the model says: no overlaps, everything in the box and
// finite, the energy lost equal to the energy dissipated and the momentum gained equal to the
// walls' impulse (the test of each collision, called from inside the step, is in guards.hpp). It
// runs between steps, with collisions.check_invariants or in debug builds, so it is a translation
// unit of its own; its cell list is built here on Particles, independent of the engine's lists
// and order, which is what makes it a check of them.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "boundaries.hpp"
#include "cell_list.hpp"
#include "engine_impl.hpp"
#include "hsdpm/error.hpp"

namespace hsdpm {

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
