// engine_impl.hpp - the collision engine's state and the map of where each part of it is
// computed (docs/engine.md; docs/architecture.md, "Inside the collision engine"). Private to
// the engine.
//
// The engine is one object, because every part of a step reads the same packed records and
// lists: splitting the state into objects per concept would put an indirection or a copy in the
// hot loops. So the state is declared here once, and the member functions are defined by
// concept, one file each (named in the groups below). The functions of a step's inner loops
// (predictions, the processing of a collision, the list build) are inline and every file that
// defines them is included into the one translation unit engine.cpp, as they were when the
// engine was one file: the release build has no link-time optimisation, and these must inline
// into the event loop for the engine's speed. Only the checks of a whole step, which run between
// steps, live in a translation unit of their own (invariants.cpp); the cold code called from
// inside a step (guards.hpp) stays in engine.cpp's, where the compiler sees what it touches.
//
// The engine's order of the particles ("slots") is not Particles' order: everything indexed by
// slot is sorted by cell at every neighbour-list build; order[slot] is the index in Particles.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "cell_list.hpp"
#include "engine_primitives.hpp"
#include "event_calendar.hpp"
#include "huge_pages.hpp"
#include "hsdpm/collisions/engine.hpp"
#include "hsdpm/control/interrupt.hpp"

namespace hsdpm {

// The step's books for the invariant checker (invariants.cpp): the kinetic energy, momentum and
// counters before a step, to compare with the step's dissipation and wall impulse after it.
struct StepBooks {
  double energy = 0.0;
  std::array<double, kDim> momentum{};
  double momentum_scale = 0.0;
  EngineCounters counters;
  static StepBooks open(const Particles& p, const EngineCounters& counters);
  // Throws RunError if the step that ended at `time` [s] broke the books.
  void close(const Particles& p, const EngineCounters& counters, double time) const;
};

struct CollisionEngine::Impl {
  // The shared primitives by their short names (engine_primitives.hpp, cell_list.hpp).
  using Image = detail::Image;
  using V2 = detail::V2;
  using CellList = detail::CellList;
  using Candidates = detail::Candidates;
  using CloseTest = detail::CloseTest;
  static constexpr double kInf = detail::kInf;
  static constexpr int32_t kNoPartner = detail::kNoPartner;
  static constexpr double kGapBound = detail::kGapBound;
  static constexpr double kOverlapTolerance = detail::kOverlapTolerance;
  static constexpr uint32_t kCloseLanes = detail::kCloseLanes;
  static constexpr uint32_t kListPad = detail::kListPad;

  Particles& p;
  const EngineSettings& s;
  EngineCounters& counters;
  const plugin::CollisionModel& pp_model;
  const plugin::CollisionModel& pw_model;

  std::array<double, kDim> half_box{};
  double skin = 0.0;       // configured skin
  double list_skin = 0.0;  // skin of the current lists (>= skin)
  double d_max = 0.0;
  bool periodic = false;   // periodic in any direction
  Image image;

  // Everything below is indexed by slot: the engine's own order of the particles, sorted by cell
  // at every neighbour-list build. order[slot] is the particle's index in Particles.
  detail::PagedVector<uint32_t> order;
  detail::PagedVector<uint32_t> slot_of;

  // What every prediction reads of a neighbour, packed: its flight within the step as the position
  // it would have had at step time 0 on its current straight line, and its velocity, so that its
  // position at step time t is x + vx t. There is no local clock to store: a collision at t that
  // changes the velocity by dv moves the line's origin by -dv t instead. 32 bytes, two records
  // per cache line: on the 40,000-particle bubble bed the neighbours' records were the largest
  // source of L2 misses when they were 64-byte records holding a clock, the radius, the spin and
  // the last collision time as well. Loaded from Particles at the start of a step; positions and
  // velocities are written back at its end.
  struct alignas(32) Hot {
    double x, y, vx, vy;
  };
  static_assert(sizeof(Hot) == 32 && kDim == 2 && kSpin == 1, "the packed record is written out for 2D");
  detail::PagedVector<Hot> hot;
  detail::PagedVector<Hot> hot_scratch;
  detail::PagedVector<double> radius_of;  // by slot, gathered at every list build
  bool uniform_radius = false;  // all of radius_of equal (exactly), found at every list build
  detail::PagedVector<uint8_t> near_wall;  // by slot: can reach a wall within this step (sweep_walls)
  // What a collision reads besides Hot: the inverse mass and moment of inertia (constants,
  // gathered from Particles at every list build), the spin and the time of the last collision
  // (loaded at the start of every step: the caller may set spins between steps; written back for
  // the particles that collided).
  struct Cold {
    double inv_m, inv_i, w, t_last;
  };
  detail::PagedVector<Cold> cold;
  detail::PagedVector<Cold> cold_scratch;
  // The rebuild's workspaces, kept so that a rebuild allocates nothing once the sizes settle.
  detail::PagedVector<uint32_t> order_scratch, fill_scratch;
  detail::PagedVector<uint32_t> step_collisions;  // by slot: collisions in this step

  // Verlet lists, CSR: neighbours of i are nbr[nbr_start[i] .. nbr_start[i + 1]), both directions.
  detail::PagedVector<uint32_t> nbr_start;
  detail::PagedVector<uint32_t> nbr;
  // The same pairs once each (j > i), for the sweep at the start of a step.
  detail::PagedVector<uint32_t> half_start;
  detail::PagedVector<uint32_t> half_nbr;
  detail::PagedVector<uint32_t> half_owner;  // by entry of half_nbr: the slot whose list holds it
  Candidates near_;  // find_half_pairs' workspace
  std::vector<double> build_x, build_y;  // positions at the last build, in Particles' order
  bool lists_valid = false;

  // The collision list: earliest event of each particle within the step, its partner here (a
  // particle's slot >= 0, a wall -(1 + wall index), kNoPartner if none) and its time in the
  // calendar. sweep_time is the sweep's scratch, from which the calendar is built.
  detail::PagedVector<double> sweep_time;
  detail::PagedVector<int32_t> event_partner;
  // By slot: the partner's collisions in this step (step_collisions) when the event was
  // predicted; if the partner's count has moved on when the event comes due, the event is void.
  detail::PagedVector<uint32_t> partner_count;
  detail::EventCalendar calendar;
  detail::PagedVector<uint32_t> touched;  // slots with step_collisions > 0

  CellList cells;

  // Defined in engine.cpp.
  Impl(Particles& particles, const EngineSettings& settings, EngineCounters& c,
       const plugin::CollisionModel& pp, const plugin::CollisionModel& pw);

  // Calls f(kPeriodic, kUniform), both std::bool_constant: the pair loops (list build, sweep,
  // prediction) are compiled for a box with or without periodic sides and for a bed of one size
  // or several, and this is where the run's case is chosen.
  template <class F>
  void specialised(F&& f) const {
    const auto for_sizes = [&](auto kPeriodic) {
      if (uniform_radius) f(kPeriodic, std::true_type{});
      else f(kPeriodic, std::false_type{});
    };
    if (periodic) for_sizes(std::true_type{});
    else for_sizes(std::false_type{});
  }

  // ---- the step: the event loop and the processing of one collision (event_loop.hpp) ----
  void advance(double dt, double t0);
  void attempts(double dt, double t0, const EngineCounters& at_start, double& speed_floor,
                std::chrono::steady_clock::time_point& collided);
  double collisions_in_order(double dt, double t0);
  void collide(uint32_t a, int32_t partner, double t, double t_abs);
  double apply_impulse(uint32_t i, double sign, const double* n, const double* J, double t);
  void write_body(uint32_t i, double t_abs, hsdpm_collision_body& b) const;
  void prefetch_collision(uint32_t i) const;
  // collision_in, collision_out: below, after jam_members (the members keep the order they had
  // when the engine was one file, so that the object's layout, and the code, stay the same).

  // ---- the engine's copy of the particle state (particle_records.hpp) ----
  void load_hot();
  // Of the last load_hot: the largest squared speed [m^2 s^-2] and squared displacement since the
  // last list build [m^2] (meaningless while !lists_valid).
  double loaded_max_v2 = 0.0, loaded_max_d2 = 0.0;
  double position_at(uint32_t i, int q, double t) const;
  void set_velocity(uint32_t i, int q, double u, double t);
  using Clock = std::chrono::steady_clock;
  double finish_step(double dt, Clock::time_point start);
  void finish_in_one_pass(double dt);
  void finish_in_three_passes(double dt);
  // The end of a step: every particle moved to the end of the step, periodic positions wrapped,
  // the packed state written back to Particles. Two ways with the same results, and which is
  // faster depends on whether the records are still cached at the end of the step: with the
  // engine alone they are, and one pass in Particles' order (finish_in_one_pass) was faster (the
  // 39,990-disk benchmark 9%); in a coupled run the coupling has pushed them out, and three
  // passes (finish_in_three_passes), whose first brings the records back in order, took half as
  // long on the paper's beds (timers, 2026-12-21). So the engine times both over a few steps,
  // uses the faster, and times them again every kFinishRetune steps.
  static constexpr uint32_t kFinishTrials = 4;      // steps of each way per trial
  static constexpr uint64_t kFinishRetune = 1000;   // steps between trials
  uint32_t finish_trial = 0;                        // steps of the current trial so far
  uint64_t finish_steps = 0;
  double finish_seconds[2] = {0.0, 0.0};            // of the current trial: one pass, three passes
  bool finish_one_pass = false;                     // the faster in the last trial

  // ---- neighbour lists (neighbour_lists.hpp) ----
  void ensure_lists(double dt, double speed_floor);
  void rebuild_neighbor_lists(double dt, double v_max);
  template <bool kPeriodic, bool kUniform>
  void find_half_pairs();
  void gather_constants();
  void size_stale_list();
  // The list's width: the configured skin, or kSkinSpeedFactor x v_max dt if wider
  // (rebuild_neighbor_lists says how it was measured).
  static constexpr double kSkinSpeedFactor = 6.0;
  // The flight allowance of the list test: within a step no particle may fly faster than
  // kSpeedMargin x the fastest speed at its start (or than `speed_floor`). A collision can raise a
  // speed (an elastic collision of equal spheres up to sqrt(2) x the faster one, which 1.5
  // covers); when one does beyond the allowance, the step is abandoned and done again from its
  // start with the allowance raised (Particles is written only when a step completes, so its
  // start is still there). So the lists hold every pair that can meet within the step, where the
  // old test (2 x the fastest speed, no check) only assumed it. No step was repeated in the
  // benchmarks or the poured bed; 1.25 repeated 0.8 % of the steps of the 2,438 dense disks.
  static constexpr double kSpeedMargin = 1.5;
  double speed_limit = 0.0;  // of the current attempt at the step [m/s]

  // ---- the per-step sweep and the predictions (predictions.hpp) ----
  void sweep(double dt);
  template <bool kPeriodic, bool kUniform>
  void sweep_impl(double dt);
  // Predicts particle i's earliest event from step time t within dt against every neighbour and
  // wall, except `skip`: the partner it has just left (the pair separates; without the exception,
  // round-off in a collision with e = 0 could schedule the same pair again at the same instant).
  void predict(uint32_t i, double t, double dt, int32_t skip) { dispatch_predict<false>(i, t, dt, skip); }
  // predict() for a particle that has just collided, which also appends to stale_ the neighbours
  // whose stored event was with it (its partner among them, most often): they must predict again,
  // since the line they were to meet has changed. Found in the prediction's own pass over the list.
  void predict_collided(uint32_t i, double t, double dt, int32_t skip) { dispatch_predict<true>(i, t, dt, skip); }
  template <bool kCollect>
  void dispatch_predict(uint32_t i, double t, double dt, int32_t skip);
  template <bool kPeriodic, bool kUniform, bool kCollect>
  void predict_impl(uint32_t i, double t, double dt, int32_t skip);
  void predict_after_collision(uint32_t a, int32_t b, double t, double dt);
  template <class Done>
  void repredict_partners_of(uint32_t changed, double t, double dt, Done&& done);
  // predict_collided's finds: room for the two longest lists (sized at every list build).
  std::vector<uint32_t> stale_;
  uint32_t stale_count_ = 0;

  // ---- walls and periodic images (boundaries.hpp) ----
  void wrap_separation(double* dr) const;
  static double into_box(double x, double box);
  // The wall ahead along direction k of a sphere of radius r at coordinate x flying at v (the
  // lower wall of k if v < 0, else the upper), as an event partner -(1 + w) with w = 0: x = 0,
  // 1: x = width, 2: y = 0, 3: y = height, and the gap to it. Selects only (of constants for the
  // partner), for sweep_walls' vector loop.
  struct WallAhead {
    double gap;
    int32_t partner;
  };
  static WallAhead wall_ahead(int k, double x, double v, double r, double box);
  void earliest_wall(uint32_t i, double t, double dt, int32_t skip, double* best, int32_t* partner) const;
  void sweep_walls(double dt);

  // ---- jammed rows (jams.hpp) ----
  void resolve_jam(uint32_t i, double t, double dt);
  bool jammed_row(uint32_t i, int k, double t);
  bool resolve_row(int k, double t);
  // How often a particle's collisions in a step are checked for a jammed row, and the largest
  // slack of one (jams.hpp says why these values).
  static constexpr uint32_t kJamCheck = 64;
  static constexpr double kJamSlack = 1e-6;
  std::vector<uint32_t> jam_members;

  // (event_loop.hpp) The collision model's input and output, kept from one collision to the
  // next: each collision writes only what changes (zero-filling the 200-byte input every time was
  // a tenth of collide's instructions). The z components stay 0.
  hsdpm_collision_input collision_in = [] {
    hsdpm_collision_input in{};
    in.hdr = HSDPM_HEADER_INIT(hsdpm_collision_input, HSDPM_TYPE_COLLISION_INPUT);
    return in;
  }();
  hsdpm_collision_output collision_out = [] {
    hsdpm_collision_output out{};
    out.hdr = HSDPM_HEADER_INIT(hsdpm_collision_output, HSDPM_TYPE_COLLISION_OUTPUT);
    return out;
  }();

  // ---- counters (counters.hpp) ----
  void count_collision(uint32_t i, double t, double t_abs);
  // The step watch's poll (a signal, a step that runs long), out of line: it is rare and must not
  // grow the event loop. (Defined here: an out-of-class definition could not be both inline, as
  // a header's must, and noinline.)
  [[gnu::noinline]] void poll_watch() const {
    control::StepWatch::poll(counters.collisions_particle_particle + counters.collisions_particle_wall -
                                step_start_collisions);
  }
  uint64_t step_start_collisions = 0;
  void abandon_step(const EngineCounters& at_start);
  void rewind_counters(const EngineCounters& at_start);
  static double seconds_between(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  }

  // ---- the checks inside a step (guards.hpp: out of line and cold, in the event loop's unit) ----
  // The invariant checker's tolerance for a collision's contact (check_contact says what it tests).
  static constexpr double kContactTolerance = 1e-6;
  void check_contact(uint32_t a, int32_t partner, double t, double t_abs, double distance,
                     const double* normal) const;
  // Out of line, so that count_collision (twice in every collision) stays small enough to inline.
  [[noreturn]] void guard_tripped(uint32_t i, double t, double t_abs) const;
  std::string jam_note(uint32_t i, double t) const;

  // ---- the checks of a whole step (invariants.cpp: off the hot path) ----
  void check_invariants(double t) const;
};

}  // namespace hsdpm
