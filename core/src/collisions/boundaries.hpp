// boundaries.hpp - walls and periodic images in the collision engine (docs/engine.md, "Walls
// and periodic sides"). Private to the engine; included only by engine.cpp (and, for
// wrap_separation, by the invariant checker).
//
// Owns what the box's sides mean to a particle: which wall is ahead and when it is reached (at
// the sweep, for every particle at once, and in a prediction), which particles are near enough
// to a wall to need the test at all, and the minimum image across a periodic side. A new kind of
// side (an inlet plate, a moving wall) changes these functions, the wall partner ids of
// wall_ahead and the wall's normal in collide (event_loop.hpp), and nothing in the pair code.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "engine_impl.hpp"

namespace hsdpm {

// Minimum-image separation r_a - r_b in periodic directions. Positions are wrapped into the box
// at the end of every step and move less than the neighbour range within one, so a separation
// is never off by more than one box length.
inline void CollisionEngine::Impl::wrap_separation(double* dr) const {
  for (int k = 0; k < kDim; ++k)
    if (s.periodic[k]) {
      if (dr[k] > half_box[k]) dr[k] -= s.box[k];
      else if (dr[k] < -half_box[k]) dr[k] += s.box[k];
    }
}

// A periodic coordinate back in [0, box): a particle moves less than a box length in a step, so
// one shift is enough, but one placed far outside by the caller needs the floor.
inline double CollisionEngine::Impl::into_box(double x, double box) {
  x += (x < 0.0 ? box : 0.0) - (x >= box ? box : 0.0);
  if (x < 0.0 || x >= box) x -= box * std::floor(x / box);
  return x;
}

inline CollisionEngine::Impl::WallAhead CollisionEngine::Impl::wall_ahead(int k, double x, double v, double r,
                                                                         double box) {
  const bool down = v < 0.0;
  return {down ? x - r : box - x - r, down ? -(1 + 2 * k) : -(2 + 2 * k)};
}

// Earliest wall contact of particle i after step time t, if before *best and within the step
// (which ends at dt); skips the wall `skip` (an event partner id: a particle's, or kNoPartner,
// skips none). The wall ahead is chosen without branching on the sign of the velocity (random in
// a bed); the division only for a wall the particle can reach
// before min(*best, dt), which in a bed few can: the test gap <= |v| (limit - t) is a branch
// that is nearly always predicted, and the margin on it leaves the decision to the exact time.
// (The divisions were 5% of the slugging bed's time.)
inline void CollisionEngine::Impl::earliest_wall(uint32_t i, double t, double dt, int32_t skip, double* best,
                                                 int32_t* partner) const {
  if (!near_wall[i]) return;
  const Hot& h = hot[i];
  const double r = radius_of[i];
  for (int k = 0; k < kDim; ++k) {
    if (s.periodic[k]) continue;
    const double v = k == 0 ? h.vx : h.vy;
    const auto [gap, wall] = wall_ahead(k, (k == 0 ? h.x : h.y) + v * t, v, r, s.box[k]);
    const double speed = std::abs(v);
    // v = 0 gives 0 * (limit - t) = 0 or NaN: never taken with gap > 0, and never below.
    const double reach = speed * ((*best < dt ? *best : dt) - t) * (1.0 + 1e-9);
    if (!(gap <= reach) || v == 0.0 || wall == skip) continue;
    const double when = t + (gap <= 0.0 ? 0.0 : gap / speed);
    if (when < *best) {
      *best = when;
      *partner = wall;
    }
  }
}

// The walls of the sweep for every particle, after all the pairs (each particle's pairs come
// before its wall in earliest_wall's order too), in one loop without branches that vectorizes:
// the times and choices of earliest_wall(i, 0, dt, kNoPartner, ...). A wall whose reach test fails
// there is one whose time is not earlier than the best here, so the division for every
// particle changes nothing but the cost.
//
// It also finds which particles can reach a wall at all within the step: none flies faster than
// speed_limit in a step that completes, so one farther than speed_limit dt from every wall at
// its start cannot, whatever its collisions do (the margin covers round-off many times over).
// earliest_wall returns at once for the others: in a bed only the particles at the walls are
// near one.
inline void CollisionEngine::Impl::sweep_walls(double dt) {
  const uint32_t n = static_cast<uint32_t>(p.size());
  const Hot* h = hot.data();
  const double* radius = radius_of.data();
  double* when_i = sweep_time.data();
  int32_t* who = event_partner.data();
  near_wall.resize(n);
  uint8_t* near = near_wall.data();
  const bool wall_x = !s.periodic[0], wall_y = !s.periodic[1];
  const double box_x = s.box[0], box_y = s.box[1];
  const double within = speed_limit * dt * (1.0 + 1e-6);
#pragma GCC ivdep
  for (uint32_t i = 0; i < n; ++i) {
    const double r = radius[i];
    const double x = h[i].x, y = h[i].y;
    const double gap_x = std::min(x - r, box_x - x - r), gap_y = std::min(y - r, box_y - y - r);
    near[i] = ((wall_x & (gap_x <= within)) | (wall_y & (gap_y <= within))) ? 1 : 0;
    double best = when_i[i];
    int32_t partner = who[i];
    const double vx = h[i].vx, vy = h[i].vy;
    const WallAhead ahead_x = wall_ahead(0, x, vx, r, box_x);
    const double when_x = ahead_x.gap <= 0.0 ? 0.0 : ahead_x.gap / std::abs(vx);
    const bool take_x = wall_x & (vx != 0.0) & (when_x < best);
    best = take_x ? when_x : best;
    partner = take_x ? ahead_x.partner : partner;
    const WallAhead ahead_y = wall_ahead(1, y, vy, r, box_y);
    const double when_y = ahead_y.gap <= 0.0 ? 0.0 : ahead_y.gap / std::abs(vy);
    const bool take_y = wall_y & (vy != 0.0) & (when_y < best);
    best = take_y ? when_y : best;
    partner = take_y ? ahead_y.partner : partner;
    when_i[i] = best;
    who[i] = partner;
  }
}

}  // namespace hsdpm
