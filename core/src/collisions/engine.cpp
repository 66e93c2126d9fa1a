// The event-driven hard-sphere collision engine (docs/engine.md).
//
// Within one step every particle flies in a straight line; collisions are processed one at a time
// in time order. The structure follows what the step costs:
//  - the external-force kick before each step changes every velocity, so no prediction survives
//    from one step to the next; each step starts with one sweep over the neighbour list that
//    schedules only the pairs (and walls) that meet within this step;
//  - the calendar is Hoomans' collision list: each particle stores only its earliest event (time
//    and partner) within the step, and an indexed binary heap over the particles, ordered by those
//    times, gives the next collision. After a collision the two partners, and every neighbour whose
//    stored partner was one of them, predict their earliest event again; the heap holds N entries
//    and no stale ones;
//  - particle states are delayed: a particle's position is stored at its own local time within
//    the step and only brought forward when it collides or the step ends;
//  - the Verlet neighbour list (built from a cell list, with a skin) is rebuilt only when the
//    displacement since the last build could let an unlisted pair meet within this step.
#include "hsdpm/collisions/engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "hsdpm/collisions/kinematics.hpp"
#include "hsdpm/error.hpp"

namespace hsdpm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kNoWall = -1;

// Relative overlap tolerated by the invariant checker (ARCHITECTURE/issue: 1e-9 of the sum of radii).
constexpr double kOverlapTolerance = 1e-9;

constexpr int32_t kNoPartner = std::numeric_limits<int32_t>::min();

// A binary min-heap of particle indices ordered by key[i], with each particle's place in the heap
// known, so that changing one particle's key costs O(log N) (Rapaport 1980).
class IndexedHeap {
 public:
  void build(const std::vector<double>& key) {
    const uint32_t n = static_cast<uint32_t>(key.size());
    heap_.resize(n);
    place_.resize(n);
    for (uint32_t i = 0; i < n; ++i) heap_[i] = place_[i] = i;
    for (uint32_t h = n / 2; h-- > 0;) down(key, h);
  }
  bool empty() const { return heap_.empty(); }
  uint32_t top() const { return heap_.front(); }
  // Restores the order after key[i] changed.
  void update(const std::vector<double>& key, uint32_t i) {
    const uint32_t h = place_[i];
    if (h > 0 && key[heap_[(h - 1) / 2]] > key[i]) up(key, h);
    else down(key, h);
  }

 private:
  void swap_places(uint32_t a, uint32_t b) {
    std::swap(heap_[a], heap_[b]);
    place_[heap_[a]] = a;
    place_[heap_[b]] = b;
  }
  void up(const std::vector<double>& key, uint32_t h) {
    while (h > 0) {
      const uint32_t parent = (h - 1) / 2;
      if (!(key[heap_[h]] < key[heap_[parent]])) break;
      swap_places(h, parent);
      h = parent;
    }
  }
  void down(const std::vector<double>& key, uint32_t h) {
    const uint32_t n = static_cast<uint32_t>(heap_.size());
    for (;;) {
      const uint32_t l = 2 * h + 1, r = l + 1;
      uint32_t m = h;
      if (l < n && key[heap_[l]] < key[heap_[m]]) m = l;
      if (r < n && key[heap_[r]] < key[heap_[m]]) m = r;
      if (m == h) return;
      swap_places(h, m);
      h = m;
    }
  }
  std::vector<uint32_t> heap_;
  std::vector<uint32_t> place_;
};

// Particles bucketed into a uniform grid of cells at least `range` on a side; visits every pair in
// the same or adjacent cells once (periodic directions wrap).
struct CellList {
  std::array<int, kDim> n_cells{};
  std::array<double, kDim> cell_size{};
  std::vector<uint32_t> cell_start;
  std::vector<uint32_t> cell_items;
  std::vector<uint32_t> cell_of;

  int cell_coord(double x, int k, const EngineSettings& s) const {
    int c = static_cast<int>(std::floor(x / cell_size[k]));
    if (s.periodic[k]) {
      c %= n_cells[k];
      if (c < 0) c += n_cells[k];
    } else {
      c = std::clamp(c, 0, n_cells[k] - 1);
    }
    return c;
  }

  void build(const Particles& p, const EngineSettings& s, double range) {
    size_t total = 1;
    for (int k = 0; k < kDim; ++k) {
      n_cells[k] = std::max(1, static_cast<int>(std::floor(s.box[k] / std::max(range, 1e-300))));
      n_cells[k] = std::min(n_cells[k], 1 << 20);
      cell_size[k] = s.box[k] / n_cells[k];
      total *= static_cast<size_t>(n_cells[k]);
    }
    cell_start.assign(total + 1, 0);
    cell_of.resize(p.size());
    for (uint32_t i = 0; i < p.size(); ++i) {
      size_t c = 0;
      for (int k = kDim - 1; k >= 0; --k) c = c * n_cells[k] + cell_coord(p.r[k][i], k, s);
      cell_of[i] = static_cast<uint32_t>(c);
      ++cell_start[c + 1];
    }
    for (size_t c = 0; c < total; ++c) cell_start[c + 1] += cell_start[c];
    cell_items.resize(p.size());
    std::vector<uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
    for (uint32_t i = 0; i < p.size(); ++i) cell_items[fill[cell_of[i]]++] = i;
  }

  template <class Visit>
  void for_each_close_pair(const EngineSettings& s, Visit&& visit) const {
    static_assert(kDim == 2, "the cell sweep below is written for 2D");
    std::array<int, 3> xs{}, ys{};
    for (int cy = 0; cy < n_cells[1]; ++cy)
      for (int cx = 0; cx < n_cells[0]; ++cx) {
        const size_t c = static_cast<size_t>(cy) * n_cells[0] + cx;
        // Distinct neighbouring cells (a periodic direction with fewer than 3 cells wraps onto
        // itself; each neighbour must be visited once).
        int nx = 0, ny = 0;
        for (int d = -1; d <= 1; ++d) {
          int x = cx + d;
          if (s.periodic[0]) x = (x % n_cells[0] + n_cells[0]) % n_cells[0];
          if (x >= 0 && x < n_cells[0] && std::find(xs.begin(), xs.begin() + nx, x) == xs.begin() + nx) xs[nx++] = x;
          int y = cy + d;
          if (s.periodic[1]) y = (y % n_cells[1] + n_cells[1]) % n_cells[1];
          if (y >= 0 && y < n_cells[1] && std::find(ys.begin(), ys.begin() + ny, y) == ys.begin() + ny) ys[ny++] = y;
        }
        for (int iy = 0; iy < ny; ++iy)
          for (int ix = 0; ix < nx; ++ix) {
            const size_t o = static_cast<size_t>(ys[iy]) * n_cells[0] + xs[ix];
            if (o < c) continue;  // each pair of cells once
            for (uint32_t a = cell_start[c]; a < cell_start[c + 1]; ++a) {
              const uint32_t i = cell_items[a];
              for (uint32_t b = (o == c ? a + 1 : cell_start[o]); b < cell_start[o + 1]; ++b)
                visit(i, cell_items[b]);
            }
          }
      }
  }
};

}  // namespace

struct CollisionEngine::Impl {
  Particles& p;
  const EngineSettings& s;
  EngineCounters& counters;
  const plugin::CollisionModel& pp_model;
  const plugin::CollisionModel& pw_model;

  std::array<double, kDim> half_box{};
  double skin = 0.0;       // configured skin
  double list_skin = 0.0;  // skin of the current lists (>= skin)
  double d_max = 0.0;
  // Verlet lists, CSR: neighbours of i are nbr[nbr_start[i] .. nbr_start[i + 1]), both directions.
  std::vector<uint32_t> nbr_start;
  std::vector<uint32_t> nbr;
  // The same pairs once each (j > i), for the sweep at the start of a step.
  std::vector<uint32_t> half_start;
  std::vector<uint32_t> half_nbr;
  std::array<std::vector<double>, kDim> r_at_build;
  bool lists_valid = false;

  // The collision list: earliest event of each particle within the step (time, partner: a
  // particle >= 0, a wall -(1 + wall index), kNoPartner with time +inf).
  std::vector<double> event_time;
  std::vector<int32_t> event_partner;
  IndexedHeap calendar;
  std::vector<uint32_t> step_collisions;  // per particle, this step
  std::vector<uint32_t> touched;          // particles with step_collisions > 0

  CellList cells;

  Impl(Particles& particles, const EngineSettings& settings, EngineCounters& c,
       const plugin::CollisionModel& pp, const plugin::CollisionModel& pw)
      : p(particles), s(settings), counters(c), pp_model(pp), pw_model(pw) {
    d_max = p.size() > 0 ? p.largest_diameter() : 0.0;
    skin = s.skin > 0.0 ? s.skin : 0.25 * d_max;
    for (int k = 0; k < kDim; ++k) half_box[k] = 0.5 * s.box[k];
    event_time.assign(p.size(), kInf);
    event_partner.assign(p.size(), kNoPartner);
    step_collisions.assign(p.size(), 0);
    for (int k = 0; k < kDim; ++k)
      if (s.periodic[k] && s.box[k] <= 2.0 * (d_max + skin))
        throw InputError("domain: a periodic direction must be longer than twice the largest diameter plus "
                         "the neighbour skin (" + std::to_string(2.0 * (d_max + skin)) + " m)");
  }

  // Minimum-image separation r_a - r_b in periodic directions. Positions are wrapped into the box
  // at the end of every step and move less than the neighbour range within one, so a separation
  // is never off by more than one box length.
  inline void wrap_separation(double* dr) const {
    for (int k = 0; k < kDim; ++k)
      if (s.periodic[k]) {
        if (dr[k] > half_box[k]) dr[k] -= s.box[k];
        else if (dr[k] < -half_box[k]) dr[k] += s.box[k];
      }
  }

  // During a step the engine works on a packed copy of what every prediction reads (position,
  // velocity, local time, radius: one 48-byte record per particle), so that visiting a neighbour
  // touches one cache line instead of six arrays; Particles is written back at the end of the step.
  struct Hot {
    double x, y, vx, vy, t, radius;
  };
  static_assert(kDim == 2, "the packed step state is written out for 2D");
  std::vector<Hot> hot;

  void load_hot() {
    hot.resize(p.size());
    for (uint32_t i = 0; i < p.size(); ++i)
      hot[i] = {p.r[0][i], p.r[1][i], p.v[0][i], p.v[1][i], 0.0, p.radius[i]};
  }

  void store_hot() {
    for (uint32_t i = 0; i < p.size(); ++i) {
      p.r[0][i] = hot[i].x;
      p.r[1][i] = hot[i].y;
      p.v[0][i] = hot[i].vx;
      p.v[1][i] = hot[i].vy;
      p.t_local[i] = 0.0;
    }
  }

  // Brings particle i's delayed state forward to step time t.
  void move_to(uint32_t i, double t) {
    Hot& h = hot[i];
    const double lag = t - h.t;
    if (lag != 0.0) {
      h.x += h.vx * lag;
      h.y += h.vy * lag;
    }
    h.t = t;
  }

  // ---- neighbour lists ----

  // Builds the lists with the configured skin, widened so that they hold for about two steps when
  // particles are fast (measured on the elastic gas test: rebuilding every step, or holding lists
  // for many steps with a wide skin, are both slower).
  void rebuild_neighbor_lists(double dt) {
    const uint32_t n = static_cast<uint32_t>(p.size());
    list_skin = std::max(skin, 8.0 * max_speed() * dt);
    for (int k = 0; k < kDim; ++k)
      if (s.periodic[k] && s.box[k] <= 2.0 * (d_max + list_skin))
        throw RunError("a particle at " + std::to_string(max_speed()) + " m/s flies too far in one step of " +
                       std::to_string(dt) + " s for the periodic box: reduce time.step");
    cells.build(p, s, d_max + list_skin);
    std::vector<std::pair<uint32_t, uint32_t>> pairs;
    pairs.reserve(static_cast<size_t>(n) * 4);
    cells.for_each_close_pair(s, [&](uint32_t i, uint32_t j) {
      double dr[kDim];
      for (int k = 0; k < kDim; ++k) dr[k] = p.r[k][i] - p.r[k][j];
      wrap_separation(dr);
      const double range = p.radius[i] + p.radius[j] + list_skin;
      double rr = 0.0;
      for (int k = 0; k < kDim; ++k) rr += dr[k] * dr[k];
      if (rr < range * range) pairs.emplace_back(i, j);
    });
    nbr_start.assign(n + 1, 0);
    half_start.assign(n + 1, 0);
    for (const auto& [i, j] : pairs) {
      ++nbr_start[i + 1];
      ++nbr_start[j + 1];
      ++half_start[std::min(i, j) + 1];
    }
    for (uint32_t i = 0; i < n; ++i) {
      nbr_start[i + 1] += nbr_start[i];
      half_start[i + 1] += half_start[i];
    }
    nbr.resize(nbr_start[n]);
    half_nbr.resize(half_start[n]);
    std::vector<uint32_t> fill(nbr_start.begin(), nbr_start.end() - 1);
    std::vector<uint32_t> half_fill(half_start.begin(), half_start.end() - 1);
    for (const auto& [i, j] : pairs) {
      nbr[fill[i]++] = j;
      nbr[fill[j]++] = i;
      half_nbr[half_fill[std::min(i, j)]++] = std::max(i, j);
    }
    for (int k = 0; k < kDim; ++k) r_at_build[k] = p.r[k];
    lists_valid = true;
    ++counters.neighbor_rebuilds;
  }

  // The lists stay valid for this step if no particle can have moved more than skin / 2 since the
  // build by the end of it. Speeds can grow in a collision, hence the factor 2 on the flight bound.
  bool lists_hold_for(double dt) const {
    if (!lists_valid) return false;
    return max_displacement() + 2.0 * max_speed() * dt < 0.5 * list_skin;
  }

  double max_speed() const {
    double max_v2 = 0.0;
    for (uint32_t i = 0; i < p.size(); ++i) {
      double v2 = 0.0;
      for (int k = 0; k < kDim; ++k) v2 += p.v[k][i] * p.v[k][i];
      max_v2 = std::max(max_v2, v2);
    }
    return std::sqrt(max_v2);
  }

  double max_displacement() const {
    double max_disp2 = 0.0;
    for (uint32_t i = 0; i < p.size(); ++i) {
      double dr[kDim], d2 = 0.0;
      for (int k = 0; k < kDim; ++k) dr[k] = p.r[k][i] - r_at_build[k][i];
      wrap_separation(dr);
      for (int k = 0; k < kDim; ++k) d2 += dr[k] * dr[k];
      max_disp2 = std::max(max_disp2, d2);
    }
    return std::sqrt(max_disp2);
  }

  // ---- event prediction ----

  // Earliest wall contact of particle i after step time t, if before *best; skips wall `except`.
  void earliest_wall(uint32_t i, double t, int except, double* best, int32_t* partner) const {
    for (int k = 0; k < kDim; ++k) {
      if (s.periodic[k]) continue;
      const Hot& h = hot[i];
      const double v = k == 0 ? h.vx : h.vy;
      if (v == 0.0) continue;
      const int wall = v < 0.0 ? 2 * k : 2 * k + 1;
      if (wall == except) continue;
      const double x = (k == 0 ? h.x : h.y) + v * (t - h.t);
      const double gap = v < 0.0 ? x - h.radius : s.box[k] - x - h.radius;
      const double when = t + (gap <= 0.0 ? 0.0 : gap / std::abs(v));
      if (when < *best) {
        *best = when;
        *partner = -(1 + wall);
      }
    }
  }

  // Predicts particle i's earliest event from step time t within dt against every neighbour and
  // wall, except `skip`: the partner it has just left (the pair separates; without the exception,
  // round-off in a collision with e = 0 could schedule the same pair again at the same instant).
  void predict(uint32_t i, double t, double dt, int32_t skip) {
    static_assert(kDim == 2, "predict is written out for 2D");
    double best = kInf;
    int32_t partner = kNoPartner;
    const Hot& hi = hot[i];
    const double xi = hi.x + hi.vx * (t - hi.t), yi = hi.y + hi.vy * (t - hi.t);
    const double vxi = hi.vx, vyi = hi.vy, ri = hi.radius;
    const bool periodic = s.periodic[0] || s.periodic[1];
    for (uint32_t a = nbr_start[i]; a < nbr_start[i + 1]; ++a) {
      const uint32_t j = nbr[a];
      const Hot& hj = hot[j];
      const double dv[2] = {vxi - hj.vx, vyi - hj.vy};
      const double lag = t - hj.t;
      double dr[2] = {xi - (hj.x + hj.vx * lag), yi - (hj.y + hj.vy * lag)};
      if (periodic) wrap_separation(dr);
      if (dr[0] * dv[0] + dr[1] * dv[1] >= 0.0 || static_cast<int32_t>(j) == skip) continue;
      const double when = t + pair_collision_time(dr, dv, ri + hj.radius);
      if (when < best) {
        best = when;
        partner = static_cast<int32_t>(j);
      }
    }
    earliest_wall(i, t, skip < 0 && skip != kNoPartner ? -skip - 1 : kNoWall, &best, &partner);
    if (best > dt) {
      best = kInf;
      partner = kNoPartner;
    }
    event_time[i] = best;
    event_partner[i] = partner;
    calendar.update(event_time, i);
    ++counters.events_scheduled;
  }

  // After the collision of a with b (a particle, or a wall if b < 0) at step time t: the two
  // partners predict again, and so does every neighbour whose stored event was with one of them.
  void predict_after_collision(uint32_t a, int32_t b, double t, double dt) {
    predict(a, t, dt, b);
    if (b >= 0) predict(static_cast<uint32_t>(b), t, dt, static_cast<int32_t>(a));
    const auto invalidated_by = [&](uint32_t changed) {
      for (uint32_t n = nbr_start[changed]; n < nbr_start[changed + 1]; ++n) {
        const uint32_t k = nbr[n];
        if (event_partner[k] == static_cast<int32_t>(changed) && static_cast<int32_t>(k) != b && k != a) {
          ++counters.events_stale;
          predict(k, t, dt, kNoPartner);
        }
      }
    };
    invalidated_by(a);
    if (b >= 0) invalidated_by(static_cast<uint32_t>(b));
  }

  // ---- collisions ----

  hsdpm_collision_body body(uint32_t i, double t_abs) const {
    hsdpm_collision_body b{};
    b.inv_m = p.inv_mass[i];
    b.inv_i = p.inv_inertia[i];
    b.radius = hot[i].radius;
    b.v[0] = hot[i].vx;
    b.v[1] = hot[i].vy;
    if (kSpin == 1) {
      b.w[2] = p.w[0][i];
    } else {
      for (int k = 0; k < kSpin; ++k) b.w[k] = p.w[k][i];
    }
    b.since_last = t_abs - p.t_last_collision[i];
    return b;
  }

  double kinetic_energy(uint32_t i) const {
    double v2 = 0.0, w2 = 0.0;
    v2 = hot[i].vx * hot[i].vx + hot[i].vy * hot[i].vy;
    for (int k = 0; k < kSpin; ++k) w2 += p.w[k][i] * p.w[k][i];
    return 0.5 * p.mass[i] * v2 + 0.5 * w2 / p.inv_inertia[i];
  }

  // Applies impulse J (on a; -J on b) at the contact with normal n (from b to a).
  void apply_impulse(uint32_t i, double sign, const double* n, const double* J) {
    const double inv_m = p.inv_mass[i], scale = -p.inv_inertia[i] * hot[i].radius;
    hot[i].vx += sign * inv_m * J[0];
    hot[i].vy += sign * inv_m * J[1];
    // dw = inv_I (-R n) x (sign J); the same sign for both bodies since n and J flip together.
    const double cross[3] = {n[1] * J[2] - n[2] * J[1], n[2] * J[0] - n[0] * J[2], n[0] * J[1] - n[1] * J[0]};
    if (kSpin == 1) {
      p.w[0][i] += scale * cross[2];
    } else {
      for (int k = 0; k < kSpin; ++k) p.w[k][i] += scale * cross[k];
    }
  }

  void count_collision(uint32_t i, double t_abs) {
    p.t_last_collision[i] = t_abs;
    ++p.collisions[i];
    if (step_collisions[i]++ == 0) touched.push_back(i);
    if (step_collisions[i] > s.max_collisions_per_particle_step) {
      std::ostringstream msg;
      msg << "particle " << i << " collided more than " << s.max_collisions_per_particle_step
          << " times in the step ending at t = " << t_abs
          << " s (collisions.max_collisions_per_particle_step); this is inelastic collapse or a "
             "particle trapped by round-off: raise collisions.contact_duration (TC model) or the limit";
      throw RunError(msg.str());
    }
  }

  void collide(uint32_t a, int32_t partner, double t, double t_abs) {
    move_to(a, t);
    hsdpm_collision_input in{};
    in.hdr = HSDPM_HEADER_INIT(hsdpm_collision_input, HSDPM_TYPE_COLLISION_INPUT);
    hsdpm_collision_output out{};
    out.hdr = HSDPM_HEADER_INIT(hsdpm_collision_output, HSDPM_TYPE_COLLISION_OUTPUT);
    in.a = body(a, t_abs);
    const bool wall = partner < 0;
    uint32_t b = 0;
    double energy_before = kinetic_energy(a);
    if (wall) {
      const int w = -partner - 1, k = w / 2;
      in.flags = HSDPM_COLLISION_WALL;
      in.n[k] = (w % 2 == 0) ? 1.0 : -1.0;
      in.b = hsdpm_collision_body{0.0, 0.0, 0.0, {0, 0, 0}, {0, 0, 0}, kInf};
    } else {
      b = static_cast<uint32_t>(partner);
      move_to(b, t);
      energy_before += kinetic_energy(b);
      double dr[kDim] = {hot[a].x - hot[b].x, hot[a].y - hot[b].y}, norm = 0.0;
      wrap_separation(dr);
      for (int k = 0; k < kDim; ++k) norm += dr[k] * dr[k];
      norm = std::sqrt(norm);
      for (int k = 0; k < kDim; ++k) in.n[k] = dr[k] / norm;
      in.b = body(b, t_abs);
    }
    const bool tc = s.contact_duration > 0.0 &&
                    (in.a.since_last < s.contact_duration || (!wall && in.b.since_last < s.contact_duration));
    if (tc) {
      in.flags |= HSDPM_COLLISION_DISSIPATION_OFF;
      ++counters.tc_elastic;
    }
    (wall ? pw_model : pp_model).resolve(in, out);
    apply_impulse(a, 1.0, in.n, out.impulse);
    double energy_after = kinetic_energy(a);
    count_collision(a, t_abs);
    if (wall) {
      for (int k = 0; k < kDim; ++k) counters.wall_impulse[k] += out.impulse[k];
      ++counters.collisions_particle_wall;
    } else {
      apply_impulse(b, -1.0, in.n, out.impulse);
      energy_after += kinetic_energy(b);
      count_collision(b, t_abs);
      ++counters.collisions_particle_particle;
    }
    counters.energy_dissipated += energy_before - energy_after;
  }

  // The start of a step: each particle's earliest event within dt over its listed pairs and the
  // walls. All particles are at step time 0 here, so positions are read directly, each pair is
  // computed once for both partners, and most pairs are rejected by the sign of r.v before the
  // square root.
  void sweep(double dt) {
    static_assert(kDim == 2, "the sweep is written out for 2D");
    const uint32_t n = static_cast<uint32_t>(p.size());
    const Hot* h = hot.data();
    double* when_i = event_time.data();
    int32_t* who = event_partner.data();
    std::fill(event_time.begin(), event_time.end(), dt);  // "nothing until dt"
    std::fill(event_partner.begin(), event_partner.end(), kNoPartner);
    const bool periodic = s.periodic[0] || s.periodic[1];
    for (uint32_t i = 0; i < n; ++i) {
      const double xi = h[i].x, yi = h[i].y, vxi = h[i].vx, vyi = h[i].vy, ri = h[i].radius;
      for (uint32_t a = half_start[i]; a < half_start[i + 1]; ++a) {
        const uint32_t j = half_nbr[a];
        double dr[2] = {xi - h[j].x, yi - h[j].y};
        if (periodic) wrap_separation(dr);
        const double dv[2] = {vxi - h[j].vx, vyi - h[j].vy};
        if (dr[0] * dv[0] + dr[1] * dv[1] >= 0.0) continue;
        const double when = pair_collision_time(dr, dv, ri + h[j].radius);
        if (when <= when_i[i]) {
          when_i[i] = when;
          who[i] = static_cast<int32_t>(j);
        }
        if (when <= when_i[j]) {
          when_i[j] = when;
          who[j] = static_cast<int32_t>(i);
        }
      }
      earliest_wall(i, 0.0, kNoWall, &when_i[i], &who[i]);
    }
    for (uint32_t i = 0; i < n; ++i)
      if (who[i] == kNoPartner) when_i[i] = kInf;
    calendar.build(event_time);
    counters.events_scheduled += n;
  }

  void advance(double dt, double t0) {
    const uint32_t n = static_cast<uint32_t>(p.size());
    if (!lists_hold_for(dt)) rebuild_neighbor_lists(dt);
    load_hot();
    sweep(dt);
    while (!calendar.empty()) {
      const uint32_t a = calendar.top();
      const double t = event_time[a];
      if (t > dt) break;
      const int32_t b = event_partner[a];
      collide(a, b, t, t0 + t);
      predict_after_collision(a, b, t, dt);
    }
    for (uint32_t i = 0; i < n; ++i) move_to(i, dt);
    store_hot();
    for (int k = 0; k < kDim; ++k)
      if (s.periodic[k])
        for (uint32_t i = 0; i < n; ++i) p.r[k][i] -= s.box[k] * std::floor(p.r[k][i] / s.box[k]);
    uint64_t most = 0;
    for (uint32_t i : touched) {
      most = std::max<uint64_t>(most, step_collisions[i]);
      step_collisions[i] = 0;
    }
    touched.clear();
    counters.max_collisions_per_particle_step = std::max(counters.max_collisions_per_particle_step, most);
    ++counters.steps;
  }

  void check_invariants(double t) const {
    const uint32_t n = static_cast<uint32_t>(p.size());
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
    // A fresh cell list, independent of the neighbour lists the engine used.
    CellList fresh;
    fresh.build(p, s, d_max);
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
        msg << "invariant: particles " << i << " and " << j << " overlap by " << (sigma - std::sqrt(rr)) / sigma
            << " of the sum of their radii at t = " << t << " s";
        violation = msg.str();
      }
    });
    if (!violation.empty()) throw RunError(violation);
  }
};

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
  if (!settings_.check_invariants) {
    impl_->advance(dt, time_);
    time_ += dt;
    return;
  }
  // The books of the step: nothing but collisions changes velocities inside it, so the kinetic
  // energy lost equals what the collisions dissipated and the momentum gained equals the walls'
  // impulse. Tolerances: round-off of the sums over all particles (1e-9 of the totals).
  const double energy_before = particles_.kinetic_energy_translational() + particles_.kinetic_energy_rotational();
  const auto momentum_before = particles_.momentum();
  const EngineCounters counters_before = counters_;
  impl_->advance(dt, time_);
  time_ += dt;
  check_invariants();
  const double energy_after = particles_.kinetic_energy_translational() + particles_.kinetic_energy_rotational();
  const double dissipated = counters_.energy_dissipated - counters_before.energy_dissipated;
  if (std::abs(energy_before - energy_after - dissipated) > 1e-9 * std::max(energy_before, 1e-300)) {
    std::ostringstream msg;
    msg << "invariant: the kinetic energy changed by " << energy_after - energy_before << " J in the step ending at t = "
        << time_ << " s, but the collisions dissipated " << dissipated << " J";
    throw RunError(msg.str());
  }
  const auto momentum_after = particles_.momentum();
  double scale = 0.0;
  for (size_t i = 0; i < particles_.size(); ++i)
    for (int k = 0; k < kDim; ++k) scale += particles_.mass[i] * std::abs(particles_.v[k][i]);
  for (int k = 0; k < kDim; ++k) {
    const double gained = momentum_after[k] - momentum_before[k];
    const double from_walls = counters_.wall_impulse[k] - counters_before.wall_impulse[k];
    if (std::abs(gained - from_walls) > 1e-9 * std::max(scale, 1e-300)) {
      std::ostringstream msg;
      msg << "invariant: the momentum changed by " << gained << " kg m/s in direction " << k
          << " in the step ending at t = " << time_ << " s, but the walls gave " << from_walls;
      throw RunError(msg.str());
    }
  }
}

void CollisionEngine::check_invariants() const { impl_->check_invariants(time_); }

}  // namespace hsdpm
