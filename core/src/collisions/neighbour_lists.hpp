// neighbour_lists.hpp - the collision engine's Verlet neighbour lists (docs/engine.md, "One step",
// steps 1 and 2). Private to the engine; included only by engine.cpp.
//
// Owns which pairs the engine ever tests, and the order of the slots: at every build the
// particles are sorted by cell along a Morton curve so that neighbours are close in memory. The
// test of when the lists must be rebuilt (ensure_lists) is what makes a skipped pair impossible:
// every pair that can meet within the step must be listed, for any speed a collision can give
// within the flight allowance. The lists are built from the cell list of cell_list.hpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "engine_impl.hpp"
#include "hsdpm/error.hpp"

namespace hsdpm {

// The half lists (half_start, half_nbr) from the cell list just built, for rebuild_neighbor_lists;
// kPeriodic and kUniform as in predict_impl (a wall-bounded box needs no minimum image).
//
// A cell holds three or four particles on a dense bed, so a loop per adjacent cell and particle
// ran three or four times and mispredicted its exit at almost every cell (a third of the list
// build on the dense-disk benchmark). Instead the candidates of a cell, its own particles and
// those of the adjacent cells after it in the traversal, are copied side by side once
// (coordinates, radii, slots), and each particle of the cell tests all of them in one loop,
// four at a time where there is AVX2 (close_candidates). The pairs come out in the order of
// the loop per cell it replaces: the cells in forward order, within the own cell only those
// after the particle.
template <bool kPeriodic, bool kUniform>
inline void CollisionEngine::Impl::find_half_pairs() {
  const Hot* h = hot.data();
  const double* radius = radius_of.data();
  const double skin_now = list_skin;
  const double uniform_range = (radius_of[0] + skin_now) + radius_of[0];  // as reach + radius[j] below
  CloseTest test;
  test.uniform_range2 = uniform_range * uniform_range;
  for (int k = 0; k < 2; ++k) {
    test.half[k] = image.half[k];
    test.box[k] = image.box[k];
  }
  size_t len = 0;
  const uint32_t n = static_cast<uint32_t>(hot.size());
  const uint32_t* start = cells.cell_start.data();
  for (uint32_t q = 0; q < cells.total(); ++q) {
    const uint32_t first = start[q], last = start[q + 1];
    if (first == last) continue;  // empty: nothing to pair
    const uint32_t* around = cells.forward.data() + cells.forward_start[q];
    const int count = static_cast<int>(cells.forward_start[q + 1] - cells.forward_start[q]);
    size_t candidates = 0;
    for (int m = 0; m < count; ++m) candidates += start[around[m] + 1] - start[around[m]];
    // Room for the candidates and for the reads and copies past the last one.
    if (near_.slot.size() < candidates + kCloseLanes) near_.resize(2 * candidates + kCloseLanes);
    double *near_x = near_.x.data(), *near_y = near_.y.data(), *near_r = near_.radius.data();
    uint32_t* near_slot = near_.slot.data();
    uint32_t total = 0, own = 0;
    for (int m = 0; m < count; ++m) {
      const uint32_t from = start[around[m]], to = start[around[m] + 1];
      if (around[m] == q) own = total;
      // Four at a time, the last four running on into the next cell's slots (the next cell's
      // copy overwrites them): a cell holds about four particles, and a loop of one per particle
      // mispredicted its exit at almost every cell. Exactly at the end of the slots.
      const uint32_t in_cell = to - from;
      const auto copy = [&](uint32_t k) {
        const uint32_t j = from + k;
        near_x[total + k] = h[j].x;
        near_y[total + k] = h[j].y;
        if constexpr (!kUniform) near_r[total + k] = radius[j];
        near_slot[total + k] = j;
      };
      if (to + kCloseLanes <= n) {
        for (uint32_t k = 0; k < in_cell; k += kCloseLanes)
          for (uint32_t l = 0; l < kCloseLanes; ++l) copy(k + l);
      } else {
        for (uint32_t k = 0; k < in_cell; ++k) copy(k);
      }
      total += in_cell;
    }
    // Every candidate is written and kept only if it is in range (no branch to mispredict), so
    // room for all the candidates of this cell comes first, and for one vector's store past them.
    const size_t need = len + candidates * (last - first) + kListPad;
    if (half_nbr.size() < need || half_owner.size() < need) {
      half_nbr.resize(std::max(need, 2 * half_nbr.size()));
      half_owner.resize(half_nbr.size());
    }
    uint32_t *out = half_nbr.data(), *owner = half_owner.data();
    for (uint32_t i = first; i < last; ++i) {
      const uint32_t skip_to = own + (i - first) + 1;  // the own cell's particles up to i
      const size_t before = len;
      len = detail::close_candidates<kPeriodic, kUniform>(near_, total, own, skip_to, h[i].x, h[i].y,
                                                          radius[i] + skin_now, test, out, len);
      half_start[i + 1] = static_cast<uint32_t>(len);
      for (size_t a = before; a < len; a += kListPad)  // whole groups: one pass for up to kListPad pairs
        for (uint32_t l = 0; l < kListPad; ++l) owner[a + l] = i;
    }
  }
}

// Builds the lists with the configured skin, widened so that they hold for a step or two when
// particles are fast (measured on the elastic gas test: rebuilding every step, or holding lists
// for many steps with a wide skin, are both slower; re-measured on the dense-disk benchmark
// after the gap test made distant neighbours cheap: 6 and 8 x v_max dt equal, 4 and 12 x slower;
// on the 40,000-particle bubble bed, whose jet sets v_max, 6 x took 7% less engine time than
// 8 x, 4 x and 5 x more, 2026-12-15: kSkinSpeedFactor). Sorts the slots by cell first.
inline void CollisionEngine::Impl::rebuild_neighbor_lists(double dt, double v_max) {
  const uint32_t n = static_cast<uint32_t>(p.size());
  list_skin = std::max(skin, kSkinSpeedFactor * v_max * dt);
  for (int k = 0; k < kDim; ++k)
    if (s.periodic[k] && s.box[k] <= 2.0 * (d_max + list_skin))
      throw RunError("a particle at " + std::to_string(v_max) + " m/s flies too far in one step of " +
                     std::to_string(dt) + " s for the periodic box: reduce time.step");
  cells.build(n, [&](uint32_t i, int k) { return k == 0 ? hot[i].x : hot[i].y; }, s, d_max + list_skin, true);
  // New slot m is old slot cells.cell_items[m]: the particles of one cell are contiguous, and
  // cells follow each other along a Morton curve, so that the cells around any cell, and the
  // particles in them, are close in memory.
  hot_scratch.resize(n);
  cold_scratch.resize(n);
  detail::PagedVector<uint32_t>& new_order = order_scratch;
  new_order.resize(n);
  for (uint32_t m = 0; m < n; ++m) {
    const uint32_t old = cells.cell_items[m];
    hot_scratch[m] = hot[old];
    cold_scratch[m] = cold[old];
    new_order[m] = order[old];
  }
  hot.swap(hot_scratch);
  cold.swap(cold_scratch);
  order.swap(new_order);
  for (uint32_t m = 0; m < n; ++m) slot_of[order[m]] = m;
  gather_constants();

  // Each pair once, from its lower slot: cells earlier in the traversal hold only lower slots,
  // so only the adjacent cells from the current one on are scanned (a pair across a periodic
  // side is found from the earlier of its two cells). The half list comes out in slot order;
  // the full list is scattered from it.
  half_start.assign(n + 1, 0);
  cells.ensure_forward(s);
  specialised([&](auto kPeriodic, auto kUniform) {
    find_half_pairs<decltype(kPeriodic)::value, decltype(kUniform)::value>();
  });
  // half_nbr keeps its size (at least len): the next build writes into it without clearing.
  //
  // The full list of i is its lower neighbours (the k < i that list i), in increasing k, then
  // its own half list. Every loop below runs over all pairs or all slots at once, or copies
  // whole groups: a loop per slot over its four or five pairs mispredicted its exit at almost
  // every slot.
  const uint32_t pairs = half_start[n];
  nbr_start.assign(n + 1, 0);
  uint32_t* degree = nbr_start.data() + 1;
  for (uint32_t i = 0; i < n; ++i) degree[i] = half_start[i + 1] - half_start[i];
  const uint32_t* half = half_nbr.data();
  for (uint32_t a = 0; a < pairs; ++a) ++degree[half[a]];
  for (uint32_t i = 0; i < n; ++i) nbr_start[i + 1] += nbr_start[i];
  nbr.resize(nbr_start[n] + kListPad);
  uint32_t* full = nbr.data();
  // The half lists into place, in increasing i, kListPad at a time: a group that runs on into
  // the next slot's part is overwritten there later (by the next copy or by the lower
  // neighbours below); the last runs into the padding.
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t from = half_start[i], count = half_start[i + 1] - from, to = nbr_start[i + 1] - count;
    for (uint32_t k = 0; k < count; k += kListPad)
      for (uint32_t l = 0; l < kListPad; ++l) full[to + k + l] = half[from + k + l];
  }
  detail::PagedVector<uint32_t>& fill = fill_scratch;
  fill.assign(nbr_start.begin(), nbr_start.end() - 1);
  uint32_t* next = fill.data();
  const uint32_t* owner = half_owner.data();
  for (uint32_t a = 0; a < pairs; ++a) full[next[half[a]]++] = owner[a];
  size_stale_list();
  // The lists are built at step time 0, where every position is the one just loaded.
  build_x.assign(p.r[0].begin(), p.r[0].end());
  build_y.assign(p.r[1].begin(), p.r[1].end());
  lists_valid = true;
  ++counters.neighbor_rebuilds;
}

// What the slots hold of Particles' constants (radius, inverse mass and inertia), after the
// order changed.
inline void CollisionEngine::Impl::gather_constants() {
  const uint32_t n = static_cast<uint32_t>(p.size());
  radius_of.resize(n);
  cold.resize(n);
  bool uniform = true;
  for (uint32_t m = 0; m < n; ++m) {
    const uint32_t o = order[m];
    radius_of[m] = p.radius[o];
    uniform &= radius_of[m] == radius_of[0];
    cold[m].inv_m = p.inv_mass[o];
    cold[m].inv_i = p.inv_inertia[o];
  }
  uniform_radius = uniform;
}

// The predictions' stale list has room for the two longest lists.
inline void CollisionEngine::Impl::size_stale_list() {
  uint32_t longest = 0;
  for (size_t i = 0; i + 1 < nbr_start.size(); ++i) longest = std::max(longest, nbr_start[i + 1] - nbr_start[i]);
  stale_.resize(2 * static_cast<size_t>(longest) + 1);
}

// Rebuilds the lists unless they hold for this step: no particle may have moved more than
// skin / 2 since the build by the end of it, flying at most speed_limit.
inline void CollisionEngine::Impl::ensure_lists(double dt, double speed_floor) {
  const double v_max = std::max(std::sqrt(loaded_max_v2), speed_floor);
  speed_limit = kSpeedMargin * v_max;
  if (!lists_valid || std::sqrt(loaded_max_d2) + speed_limit * dt >= 0.5 * list_skin)
    rebuild_neighbor_lists(dt, v_max);
}

}  // namespace hsdpm
