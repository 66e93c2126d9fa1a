// The event-driven hard-sphere collision engine (docs/engine.md).
//
// Within one step every particle flies in a straight line; collisions are processed one at a time
// in time order. The structure follows what the step costs:
//  - the external-force kick before each step changes every velocity, so no prediction survives
//    from one step to the next; each step starts with one sweep over the neighbour list that
//    schedules only the pairs (and walls) that meet within this step. A square-root-free bound on
//    how far a gap can close within the step rejects almost every pair before the root is taken;
//  - the calendar is Hoomans' collision list: each particle stores only its earliest event (time
//    and partner) within the step, and a calendar queue over the step holds the particles that
//    have one, ordered by those times. After a collision the two partners, and every neighbour
//    whose stored partner was one of them, predict their earliest event again, except for a
//    neighbour that one of the two has just chosen as its next partner: it keeps its entry, and
//    predicts again when it collides or when that entry comes due (predict_after_collision);
//  - particle states are delayed: a particle's flight within the step is stored as a straight
//    line (the point it passes at step time 0 and its velocity), so that nothing is moved until
//    the step ends; a collision changes a line, not a position;
//  - the engine works on its own copy of the particle state, sorted by cell (cells along a Morton
//    curve) whenever the Verlet neighbour list (built from a cell list, with a skin) is rebuilt,
//    so that neighbours are close in memory; Particles keeps its index order, is read at the
//    start of every step and written back at its end.
//    The list is rebuilt only when the displacement since the last build could let an unlisted
//    pair meet within this step.
//
// The engine in files, one concept each (docs/architecture.md, "Inside the collision engine"):
//   engine_impl.hpp       the state, and which file defines each member function
//   engine_primitives.hpp the pair arithmetic all loops share (gap bound, minimum image, V2)
//   cell_list.hpp         the cell grid and the vector kernel of the list build
//   neighbour_lists.hpp   the Verlet lists, the slot order, when to rebuild
//   predictions.hpp       the sweep at the start of a step, the predictions after a collision
//   event_loop.hpp        the step's stages, the collisions in order, one collision
//   boundaries.hpp        walls and periodic images
//   jams.hpp              jammed rows from wall to wall
//   particle_records.hpp  the packed copy of the particle state, loaded and written back
//   counters.hpp          per-step counts, rewinding a step's counters
//   event_calendar.hpp    the calendar queue of the step's events
//   guards.hpp            the contact test of each collision, the per-step guard's message
//   invariants.cpp        the invariant checker of a whole step (its own translation unit)
// This file is the public class and the one translation unit of the hot path: every file above
// but invariants.cpp is included here, so that the inner functions inline into the event loop
// (the release build has no link-time optimisation).
#include "hsdpm/collisions/engine.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "engine_impl.hpp"
#include "event_loop.hpp"
#include "neighbour_lists.hpp"
#include "hsdpm/error.hpp"

namespace hsdpm {

CollisionEngine::Impl::Impl(Particles& particles, const EngineSettings& settings, EngineCounters& c,
                            const plugin::CollisionModel& pp, const plugin::CollisionModel& pw)
    : p(particles), s(settings), counters(c), pp_model(pp), pw_model(pw) {
  const uint32_t n = static_cast<uint32_t>(p.size());
  d_max = n > 0 ? p.largest_diameter() : 0.0;
  // Half a diameter: on the coupled slugging bed (2026-12-14) it took 11% less engine time than
  // a quarter (613 instead of 1,350 rebuilds in 0.5 s), and three quarters no less; on the
  // poured bed and the 40,000-particle bubble bed all were equal (there the speed term of
  // rebuild_neighbor_lists sets the skin). The skin never changes the results, only the cost.
  skin = s.skin > 0.0 ? s.skin : 0.5 * d_max;
  for (int k = 0; k < kDim; ++k) half_box[k] = 0.5 * s.box[k];
  periodic = s.periodic[0] || s.periodic[1];
  for (int k = 0; k < kDim; ++k)
    if (s.periodic[k]) {
      image.box[k] = s.box[k];
      image.half[k] = half_box[k];
    }
  order.resize(n);
  slot_of.resize(n);
  for (uint32_t i = 0; i < n; ++i) order[i] = slot_of[i] = i;
  build_x.assign(n, 0.0);
  build_y.assign(n, 0.0);
  step_collisions.assign(n, 0);
  sweep_time.assign(n, kInf);
  event_partner.assign(n, kNoPartner);
  partner_count.assign(n, 0);
  calendar.reset(n);
  for (int k = 0; k < kDim; ++k)
    if (s.periodic[k] && s.box[k] <= 2.0 * (d_max + skin))
      throw InputError("domain: a periodic direction must be longer than twice the largest diameter plus "
                       "the neighbour skin (" + std::to_string(2.0 * (d_max + skin)) + " m)");
}


CollisionEngine::CollisionEngine(Particles& particles, const EngineSettings& settings,
                                 const plugin::CollisionModel& particle_particle,
                                 const plugin::CollisionModel& particle_wall)
    : particles_(particles), settings_(settings) {
  for (int k = 0; k < kDim; ++k)
    if (!(settings_.box[k] > 0.0)) throw InputError("collision engine: the box must have a positive size");
  impl_ = std::make_unique<Impl>(particles_, settings_, counters_, particle_particle, particle_wall);
#ifndef NDEBUG
  settings_.check_invariants = true;
#endif
}

CollisionEngine::~CollisionEngine() = default;

void CollisionEngine::advance(double dt) {
  step_abandoned_ = true;  // until the collisions are done
  if (!settings_.check_invariants) {
    impl_->advance(dt, time_);
    step_abandoned_ = false;
    time_ += dt;
    return;
  }
  const StepBooks books = StepBooks::open(particles_, counters_);
  impl_->advance(dt, time_);
  step_abandoned_ = false;
  time_ += dt;
  check_invariants();
  books.close(particles_, counters_, time_);
}

namespace {
template <class V>
std::vector<uint32_t> plain(const V& v) {
  return std::vector<uint32_t>(v.begin(), v.end());
}
template <class V>
void assign(V& to, const std::vector<uint32_t>& from) {
  to.assign(from.begin(), from.end());
}
}  // namespace

EngineState CollisionEngine::state() const {
  const Impl& m = *impl_;
  EngineState s;
  s.order = plain(m.order);
  s.nbr_start = plain(m.nbr_start);
  s.nbr = plain(m.nbr);
  s.half_start = plain(m.half_start);
  s.half_nbr = plain(m.half_nbr);
  s.half_owner = plain(m.half_owner);
  s.build_x = m.build_x;
  s.build_y = m.build_y;
  s.list_skin = m.list_skin;
  s.lists_valid = m.lists_valid;
  return s;
}

void CollisionEngine::restore(const EngineState& s) {
  Impl& m = *impl_;
  const size_t n = particles_.size();
  if (s.order.size() != n || s.build_x.size() != n || s.build_y.size() != n ||
      (s.lists_valid && (s.nbr_start.size() != n + 1 || s.half_start.size() != n + 1)))
    throw RunError("collision engine: a saved state of " + std::to_string(s.order.size()) +
                   " particles does not fit " + std::to_string(n));
  assign(m.order, s.order);
  for (uint32_t slot = 0; slot < n; ++slot) {
    if (s.order[slot] >= n) throw RunError("collision engine: the saved order of the particles is damaged");
    m.slot_of[s.order[slot]] = slot;
  }
  assign(m.nbr_start, s.nbr_start);
  assign(m.nbr, s.nbr);
  assign(m.half_start, s.half_start);
  assign(m.half_nbr, s.half_nbr);
  assign(m.half_owner, s.half_owner);
  m.build_x = s.build_x;
  m.build_y = s.build_y;
  m.list_skin = s.list_skin;
  m.lists_valid = s.lists_valid;
  m.gather_constants();
  m.size_stale_list();
}

}  // namespace hsdpm

