// predictions.hpp - the collision engine's sweep at the start of a step and its predictions
// after each collision (docs/engine.md, "One step", steps 3 and 4). Private to the engine;
// included only by engine.cpp.
//
// Owns when each particle's next event is: the sweep finds every particle's earliest event in
// the step over its listed pairs and the walls, and after a collision the partners, and the
// neighbours whose event was with them, predict again. These are the engine's hottest loops
// (with collide), inline in the one translation unit of the event loop; their pair test is the
// shared gap bound of engine_primitives.hpp, so that the sweep and a prediction never disagree
// about a pair.
#pragma once

#include <algorithm>
#include <cstdint>

#include "boundaries.hpp"
#include "engine_impl.hpp"
#include "hsdpm/collisions/kinematics.hpp"

namespace hsdpm {

template <bool kCollect>
inline void CollisionEngine::Impl::dispatch_predict(uint32_t i, double t, double dt, int32_t skip) {
  specialised([&](auto kPeriodic, auto kUniform) {
    predict_impl<decltype(kPeriodic)::value, decltype(kUniform)::value, kCollect>(i, t, dt, skip);
  });
}

// kUniform: every particle has the radius radius_of[0], so the sum of radii is a constant and
// the neighbours' radii are not read (one cache line fewer per prediction on a large bed).
template <bool kPeriodic, bool kUniform, bool kCollect>
inline void CollisionEngine::Impl::predict_impl(uint32_t i, double t, double dt, int32_t skip) {
  static_assert(kDim == 2, "predict is written out for 2D");
  double best = kInf;
  int32_t partner = kNoPartner;
  const Hot& hi = hot[i];
  const V2 vi = V2::load(&hi.vx), at_t = V2::splat(t);
  const V2 ri_pos = V2::load(&hi.x) + vi * at_t;
  const double ri = radius_of[i];
  const double* radius = radius_of.data();
  const double uniform_sigma = ri + ri;
  const V2 half = V2::make(image.half[0], image.half[1]), neg_half = V2::splat(0.0) - half;
  const V2 box = V2::make(image.box[0], image.box[1]);
  // The horizon stays the rest of the step. Shrinking it to the earliest event found so far
  // rejects a few more pairs, but makes every test wait for the previous pair's square root
  // and division; in a bed at rest almost every neighbour passes anyway (measured with
  // callgrind on the dense-disk benchmark: fewer instructions and mispredictions without it).
  const double bound = kGapBound * (dt - t);
  const Hot* h = hot.data();
  const int32_t self = static_cast<int32_t>(i);
  uint32_t* stale = stale_.data();
  uint32_t n_stale = stale_count_;
  for (uint32_t a = nbr_start[i]; a < nbr_start[i + 1]; ++a) {
    const uint32_t j = nbr[a];
    if constexpr (kCollect) {
      // Written always, kept if stale: no branch to mispredict (stale_ has room for two lists).
      stale[n_stale] = j;
      n_stale += event_partner[j] == self;
    }
    const Hot& hj = h[j];
    const V2 vj = V2::load(&hj.vx);
    V2 dr = ri_pos - (V2::load(&hj.x) + vj * at_t);
    if constexpr (kPeriodic) dr = dr.wrapped(half, neg_half, box);
    const V2 dv = vi - vj;
    const double b = (dr * dv).sum();
    const double sigma = kUniform ? uniform_sigma : ri + radius[j];
    const double gap = (dr * dr).sum() - sigma * sigma;
    // Close enough to meet within the horizon (see kGapBound); one comparison, which also
    // rejects every receding pair that does not overlap (b >= 0 and gap > 0); the root rejects
    // the rest.
    if (!(gap <= -bound * b) || static_cast<int32_t>(j) == skip) continue;
    const double s_meet = pair_collision_time(b, gap, (dv * dv).sum());
    const double when = t + s_meet;
    if (when < best) {
      best = when;
      partner = static_cast<int32_t>(j);
    }
  }
  if constexpr (kCollect) stale_count_ = n_stale;
  earliest_wall(i, t, dt, skip, &best, &partner);
  if (best > dt) {
    best = kInf;
    partner = kNoPartner;
  }
  event_partner[i] = partner;
  partner_count[i] = partner >= 0 ? step_collisions[partner] : 0;
  calendar.set(i, best);
  ++counters.events_scheduled;
}

// After the collision of a with b (a particle, or a wall if b < 0) at step time t: the two
// partners predict again, and so does every neighbour whose stored event was with one of them.
inline void CollisionEngine::Impl::predict_after_collision(uint32_t a, int32_t b, double t, double dt) {
  stale_count_ = 0;
  predict_collided(a, t, dt, b);
  if (b >= 0) predict_collided(static_cast<uint32_t>(b), t, dt, static_cast<int32_t>(a));
  // Each neighbour found once: its stored partner was a or b, not both. (Scanning b's list after
  // a's stale neighbours had predicted again would also find one whose new partner is b, and
  // predict it again to the same result.) b itself is found in a's list when its event was
  // with a, which is why it collided; it has just predicted.
  //
  // A stale neighbour that a or b has just chosen as its next partner may keep its calendar
  // entry instead. The entry's time is still no later than any event it can have (its other
  // partners' lines are those it predicted against, or they have predicted again since, and a
  // and b have just predicted against it), so the calendar stays right; the neighbour predicts
  // again when it collides with a or b, as in a bed it most often does first, or when the entry
  // comes to the top, where collisions_in_order sees that its partner has collided since. Any
  // other stale neighbour predicts now, while its neighbourhood is in cache: in a gas its entry
  // would come to the top anyway. One without an entry (the second of a pair the sweep filed
  // once) must predict now.
  const int32_t next_a = event_partner[a], next_b = b >= 0 ? event_partner[b] : kNoPartner;
  for (uint32_t q = 0; q < stale_count_; ++q) {
    const uint32_t k = stale_[q];
    if (static_cast<int32_t>(k) == b) continue;
    const bool met_again = static_cast<int32_t>(k) == next_a || static_cast<int32_t>(k) == next_b;
    if (met_again && calendar.filed(k)) continue;
    ++counters.events_stale;
    predict(k, t, dt, kNoPartner);
  }
}

// Slot `changed` has a new velocity: every neighbour whose stored event was with it predicts
// again, except those `done(k)` says have just predicted anyway.
template <class Done>
inline void CollisionEngine::Impl::repredict_partners_of(uint32_t changed, double t, double dt, Done&& done) {
  for (uint32_t n = nbr_start[changed]; n < nbr_start[changed + 1]; ++n) {
    const uint32_t k = nbr[n];
    if (event_partner[k] == static_cast<int32_t>(changed) && !done(k)) {
      ++counters.events_stale;
      predict(k, t, dt, kNoPartner);
    }
  }
}

// The start of a step: each particle's earliest event within dt over its listed pairs and the
// walls. All particles are at step time 0 here, so positions are read directly and each pair is
// computed once for both partners; the gap bound rejects almost every pair before the root.
inline void CollisionEngine::Impl::sweep(double dt) {
  specialised([&](auto kPeriodic, auto kUniform) {
    sweep_impl<decltype(kPeriodic)::value, decltype(kUniform)::value>(dt);
  });
}

template <bool kPeriodic, bool kUniform>  // as in predict_impl
inline void CollisionEngine::Impl::sweep_impl(double dt) {
  static_assert(kDim == 2, "the sweep is written out for 2D");
  const uint32_t n = static_cast<uint32_t>(p.size());
  const Hot* h = hot.data();
  const double* radius = radius_of.data();
  double* when_i = sweep_time.data();
  int32_t* who = event_partner.data();
  std::fill(sweep_time.begin(), sweep_time.end(), dt);  // "nothing until dt"
  std::fill(event_partner.begin(), event_partner.end(), kNoPartner);
  std::fill(partner_count.begin(), partner_count.end(), 0u);  // no one has collided yet
  const double bound = kGapBound * dt;
  const V2 half = V2::make(image.half[0], image.half[1]), neg_half = V2::splat(0.0) - half;
  const V2 box = V2::make(image.box[0], image.box[1]);
  // One loop over all the pairs, not one per particle over its four or five: that loop's exit
  // was mispredicted at almost every particle. The pairs come in the same order.
  const uint32_t pairs = half_start[n];
  const uint32_t *half_j = half_nbr.data(), *half_i = half_owner.data();
  const double uniform_sigma = radius[0] + radius[0];
  for (uint32_t a = 0; a < pairs; ++a) {
    const uint32_t i = half_i[a], j = half_j[a];
    V2 dr = V2::load(&h[i].x) - V2::load(&h[j].x);
    if constexpr (kPeriodic) dr = dr.wrapped(half, neg_half, box);
    const V2 dv = V2::load(&h[i].vx) - V2::load(&h[j].vx);
    const double b = (dr * dv).sum();
    const double sigma = kUniform ? uniform_sigma : radius[i] + radius[j];
    const double gap = (dr * dr).sum() - sigma * sigma;
    if (!(gap <= -bound * b)) continue;  // as in predict_impl
    const double when = pair_collision_time(b, gap, (dv * dv).sum());
    if (when <= when_i[i]) {
      when_i[i] = when;
      who[i] = static_cast<int32_t>(j);
    }
    if (when <= when_i[j]) {
      when_i[j] = when;
      who[j] = static_cast<int32_t>(i);
    }
  }
  sweep_walls(dt);
  // A pair that is each other's earliest event is filed once, by its lower slot: the other
  // keeps the partner (so that it is predicted again with it) but no calendar entry, which
  // halves the calendar's work for such pairs and makes its runner-up the next collision rather
  // than the other half of the current one. Only the sweep does this: a later prediction always
  // files its event, so every event someone holds is filed by at least one of its partners (a
  // particle predicts again only when it or its partner collides, and then both do). The lower
  // slot is never the one dropped, so the test below reads its time unchanged.
  for (uint32_t i = 0; i < n; ++i) {
    const int32_t j = who[i];
    if (j == kNoPartner) when_i[i] = kInf;
    else if (j >= 0 && static_cast<uint32_t>(j) < i && who[j] == static_cast<int32_t>(i) && when_i[j] == when_i[i])
      when_i[i] = kInf;
  }
  calendar.build(sweep_time, dt);
  counters.events_scheduled += n;
}

}  // namespace hsdpm
