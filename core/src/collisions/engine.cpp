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
#include "hsdpm/collisions/engine.hpp"

#include "hsdpm/control/interrupt.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <type_traits>

#include "event_calendar.hpp"
#include "huge_pages.hpp"
#include "hsdpm/collisions/kinematics.hpp"
#include "hsdpm/error.hpp"

#if defined(__AVX2__)
#include <immintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace hsdpm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Relative overlap tolerated by the invariant checker: 1e-9 of the sum of radii (docs/engine.md,
// "Guards and the invariant checker").
constexpr double kOverlapTolerance = 1e-9;

constexpr int32_t kNoPartner = std::numeric_limits<int32_t>::min();

// The gap test of the sweep and of every prediction. Along straight lines the distance |r + v s|
// is convex in s, so it never falls faster than its initial rate r.v / |r|; a pair at distance
// |r| >= sigma can therefore reach sigma within the horizon h only if
//   r^2 - sigma^2 <= -(r.v) h (|r| + sigma) / |r| <= -2 (r.v) h.
// The factor is slightly above 2 so that round-off never rejects a pair the root would keep
// (the root itself decides; this only skips pairs that cannot meet). Overlapping approaching
// pairs (r^2 < sigma^2) always pass. The test gap <= -kGapBound h (r.v) alone also rejects every
// receding pair that does not overlap, so the hot loops need one well-predicted branch per pair
// instead of an unpredictable sign test.
constexpr double kGapBound = 2.0 * (1.0 + 1e-9);

// The minimum image in the hot loops, without branches: box length and half of it per direction
// (0 and +inf in a wall-bounded direction, where nothing changes). Positions are wrapped into the
// box at the end of every step and move less than the neighbour range within one, so a separation
// is never off by more than one box length.
struct Image {
  double box[2] = {0.0, 0.0};
  double half[2] = {kInf, kInf};
  inline void wrap(double* dr) const {
    for (int k = 0; k < 2; ++k) dr[k] += (dr[k] < -half[k] ? box[k] : 0.0) - (dr[k] > half[k] ? box[k] : 0.0);
  }
};

// Two doubles (x and y) in one SSE2 register where there is one (every x86-64), so that the pair
// loops do both components in one instruction; the same operations in the same order as the
// scalar code, hence the same results bit for bit.
#if defined(__SSE2__)
struct V2 {
  __m128d v;
  static V2 load(const double* p) { return {_mm_loadu_pd(p)}; }
  static V2 make(double x, double y) { return {_mm_set_pd(y, x)}; }
  static V2 splat(double a) { return {_mm_set1_pd(a)}; }
  friend V2 operator+(V2 a, V2 b) { return {_mm_add_pd(a.v, b.v)}; }
  friend V2 operator-(V2 a, V2 b) { return {_mm_sub_pd(a.v, b.v)}; }
  friend V2 operator*(V2 a, V2 b) { return {_mm_mul_pd(a.v, b.v)}; }
  // x + y
  double sum() const { return _mm_cvtsd_f64(_mm_add_sd(v, _mm_unpackhi_pd(v, v))); }
  // Image::wrap on both components.
  V2 wrapped(V2 half, V2 neg_half, V2 box) const {
    const __m128d up = _mm_and_pd(_mm_cmplt_pd(v, neg_half.v), box.v);
    const __m128d down = _mm_and_pd(_mm_cmpgt_pd(v, half.v), box.v);
    return {_mm_add_pd(v, _mm_sub_pd(up, down))};
  }
};
#else
struct V2 {
  double x, y;
  static V2 load(const double* p) { return {p[0], p[1]}; }
  static V2 make(double x, double y) { return {x, y}; }
  static V2 splat(double a) { return {a, a}; }
  friend V2 operator+(V2 a, V2 b) { return {a.x + b.x, a.y + b.y}; }
  friend V2 operator-(V2 a, V2 b) { return {a.x - b.x, a.y - b.y}; }
  friend V2 operator*(V2 a, V2 b) { return {a.x * b.x, a.y * b.y}; }
  double sum() const { return x + y; }
  V2 wrapped(V2 half, V2 neg_half, V2 box) const {
    return {x + ((x < neg_half.x ? box.x : 0.0) - (x > half.x ? box.x : 0.0)),
            y + ((y < neg_half.y ? box.y : 0.0) - (y > half.y ? box.y : 0.0))};
  }
};
#endif

// The candidates of one cell's pair search (find_half_pairs), side by side; kCloseLanes entries
// past the last may be read (and ignored).
constexpr uint32_t kCloseLanes = 4;
// The lists' copies go by groups of this many entries and may run this far past the last.
constexpr uint32_t kListPad = 8;
struct Candidates {
  detail::PagedVector<double> x, y, radius;
  detail::PagedVector<uint32_t> slot;
  void resize(size_t n) {
    x.resize(n);
    y.resize(n);
    radius.resize(n);
    slot.resize(n);
  }
};
// What the pair search keeps a candidate by: the minimum image (Image's box and half per
// direction) and, for equal radii, the square of the listed range.
struct CloseTest {
  double half[2], box[2];
  double uniform_range2;
};

// The bits of lanes [from, to) of a group of four starting at lane 0 (from and to in any range).
inline unsigned lane_bits(int64_t from, int64_t to) {
  const auto below = [](int64_t k) { return k <= 0 ? 0u : k >= 4 ? 15u : (1u << k) - 1u; };
  return below(to) & ~below(from);
}

// Appends to out[len ..] the slot of every candidate m in [0, total) except [skip_from, skip_to)
// that is closer to (xi, yi) than the range (reach + its radius, or uniform_range2 squared), in
// candidate order, and returns the new length. out has room for kCloseLanes entries past the
// last candidate it could keep. The same operations as the scalar test of the lists (V2), so
// the same pairs.
template <bool kPeriodic, bool kUniform>
inline size_t close_candidates(const Candidates& near, uint32_t total, uint32_t skip_from, uint32_t skip_to, double xi,
                               double yi, double reach, const CloseTest& test, uint32_t* out, size_t len) {
  const double *cx = near.x.data(), *cy = near.y.data(), *cr = near.radius.data();
  const uint32_t* slot = near.slot.data();
#if defined(__AVX2__)
  // Per mask of kept lanes, the byte shuffle that packs their slots to the front.
  static constexpr auto kPack = [] {
    struct Table {
      alignas(16) uint8_t byte[16][16];
    } t{};
    for (unsigned m = 0; m < 16; ++m) {
      unsigned at = 0;
      for (unsigned lane = 0; lane < 4; ++lane)
        if (m & (1u << lane)) {
          for (unsigned b = 0; b < 4; ++b) t.byte[m][4 * at + b] = static_cast<uint8_t>(4 * lane + b);
          ++at;
        }
      for (unsigned k = 4 * at; k < 16; ++k) t.byte[m][k] = 0x80;  // zero
    }
    return t;
  }();
  const __m256d x = _mm256_set1_pd(xi), y = _mm256_set1_pd(yi), reach4 = _mm256_set1_pd(reach);
  const __m256d range2_uniform = _mm256_set1_pd(test.uniform_range2);
  const __m256d half_x = _mm256_set1_pd(test.half[0]), half_y = _mm256_set1_pd(test.half[1]);
  const __m256d neg_half_x = _mm256_sub_pd(_mm256_setzero_pd(), half_x);
  const __m256d neg_half_y = _mm256_sub_pd(_mm256_setzero_pd(), half_y);
  const __m256d box_x = _mm256_set1_pd(test.box[0]), box_y = _mm256_set1_pd(test.box[1]);
  for (uint32_t m = 0; m < total; m += kCloseLanes) {
    __m256d dx = _mm256_sub_pd(x, _mm256_loadu_pd(cx + m));
    __m256d dy = _mm256_sub_pd(y, _mm256_loadu_pd(cy + m));
    if constexpr (kPeriodic) {
      dx = _mm256_add_pd(dx, _mm256_sub_pd(_mm256_and_pd(_mm256_cmp_pd(dx, neg_half_x, _CMP_LT_OQ), box_x),
                                           _mm256_and_pd(_mm256_cmp_pd(dx, half_x, _CMP_GT_OQ), box_x)));
      dy = _mm256_add_pd(dy, _mm256_sub_pd(_mm256_and_pd(_mm256_cmp_pd(dy, neg_half_y, _CMP_LT_OQ), box_y),
                                           _mm256_and_pd(_mm256_cmp_pd(dy, half_y, _CMP_GT_OQ), box_y)));
    }
    // C++ lets GCC fuse a product into the sum (-ffp-contract=fast is its default outside ISO C);
    // the scalar test sums two rounded squares, so these must stay two rounded squares too.
    __m256d dx2 = _mm256_mul_pd(dx, dx), dy2 = _mm256_mul_pd(dy, dy);
    __asm__("" : "+x"(dx2), "+x"(dy2));
    const __m256d d2 = _mm256_add_pd(dx2, dy2);
    __m256d range2 = range2_uniform;
    if constexpr (!kUniform) {
      const __m256d range = _mm256_add_pd(reach4, _mm256_loadu_pd(cr + m));
      range2 = _mm256_mul_pd(range, range);
    }
    const unsigned kept = static_cast<unsigned>(_mm256_movemask_pd(_mm256_cmp_pd(d2, range2, _CMP_LT_OQ))) &
                          lane_bits(0, int64_t{total} - m) &
                          ~lane_bits(int64_t{skip_from} - m, int64_t{skip_to} - m);
    const __m128i slots = _mm_loadu_si128(reinterpret_cast<const __m128i*>(slot + m));
    const __m128i packed = _mm_shuffle_epi8(slots, _mm_load_si128(reinterpret_cast<const __m128i*>(kPack.byte[kept])));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + len), packed);
    len += static_cast<size_t>(__builtin_popcount(kept));
  }
#else
  const V2 pos = V2::make(xi, yi);
  const V2 half = V2::make(test.half[0], test.half[1]), neg_half = V2::splat(0.0) - half;
  const V2 box = V2::make(test.box[0], test.box[1]);
  for (uint32_t m = 0; m < total; ++m) {
    V2 dr = pos - V2::make(cx[m], cy[m]);
    if constexpr (kPeriodic) dr = dr.wrapped(half, neg_half, box);
    double range2 = test.uniform_range2;
    if constexpr (!kUniform) {
      const double range = reach + cr[m];
      range2 = range * range;
    }
    out[len] = slot[m];
    len += ((dr * dr).sum() < range2) & (m < skip_from || m >= skip_to);
  }
#endif
  return len;
}

// Particles bucketed into a uniform grid of cells at least `range` on a side (row-major cells,
// items of a cell contiguous). Periodic directions wrap.
struct CellList {
  std::array<int, kDim> n_cells{};
  std::array<double, kDim> cell_size{};
  // Cells are traversed in the order of rank (cell -> position): row by row, or along a Morton
  // (Z-order) curve, which keeps the cells around any cell close together in that order.
  detail::PagedVector<uint32_t> rank;
  detail::PagedVector<uint32_t> by_rank;  // position -> cell
  bool morton = false;
  detail::PagedVector<uint32_t> cell_start;  // by position: items of the cell at position q are
  detail::PagedVector<uint32_t> cell_items;  // cell_items[cell_start[q] .. cell_start[q + 1])
  detail::PagedVector<uint32_t> cell_of;
  detail::PagedVector<uint32_t> fill;  // build's workspace, kept so that a rebuild allocates nothing

  int cell_coord(double x, int k, const EngineSettings& s) const {
    int c = static_cast<int>(std::floor(x / cell_size[k]));
    if (s.periodic[k]) {
      // The engine wraps positions into the box at every step, so one shift is the usual case
      // (x = box rounds to n_cells); the division of the remainder costs more than the rest.
      c += (c < 0 ? n_cells[k] : 0) - (c >= n_cells[k] ? n_cells[k] : 0);
      if (c < 0 || c >= n_cells[k]) {
        c %= n_cells[k];
        if (c < 0) c += n_cells[k];
      }
    } else {
      c = std::clamp(c, 0, n_cells[k] - 1);
    }
    return c;
  }

  size_t total() const { return cell_start.size() - 1; }
  uint32_t begin(size_t c) const { return cell_start[rank[c]]; }
  uint32_t end(size_t c) const { return cell_start[rank[c] + 1]; }

  static uint64_t spread_bits(uint64_t x) {  // bit k of x to bit 2k
    x &= 0xFFFFFFFFull;
    x = (x | (x << 16)) & 0x0000FFFF0000FFFFull;
    x = (x | (x << 8)) & 0x00FF00FF00FF00FFull;
    x = (x | (x << 4)) & 0x0F0F0F0F0F0F0F0Full;
    x = (x | (x << 2)) & 0x3333333333333333ull;
    x = (x | (x << 1)) & 0x5555555555555555ull;
    return x;
  }

  void set_order(size_t cells, bool z_order) {
    if (rank.size() == cells && z_order == morton) return;  // the grid is unchanged
    morton = z_order;
    by_rank.resize(cells);
    for (size_t c = 0; c < cells; ++c) by_rank[c] = static_cast<uint32_t>(c);
    if (z_order) {
      std::vector<uint64_t> key(cells);
      for (size_t c = 0; c < cells; ++c)
        key[c] = spread_bits(c % n_cells[0]) | (spread_bits(c / n_cells[0]) << 1);
      std::sort(by_rank.begin(), by_rank.end(), [&](uint32_t a, uint32_t b) { return key[a] < key[b]; });
    }
    rank.resize(cells);
    for (size_t q = 0; q < cells; ++q) rank[by_rank[q]] = static_cast<uint32_t>(q);
    forward_start.clear();
  }

  // By position q: the positions of the cells adjacent to the cell at q (itself included) that
  // come at q or later in the traversal, in the order adjacent() gives them; CSR, computed once
  // per grid, since a list build visits every cell and most cells hold one or two particles.
  detail::PagedVector<uint32_t> forward_start;
  detail::PagedVector<uint32_t> forward;
  void ensure_forward(const EngineSettings& s) {
    if (!forward_start.empty()) return;
    const size_t cells = total();
    forward_start.assign(cells + 1, 0);
    forward.clear();
    size_t around[9];
    for (size_t q = 0; q < cells; ++q) {
      const int count = adjacent(by_rank[q], s, around);
      for (int m = 0; m < count; ++m)
        if (rank[around[m]] >= q) forward.push_back(rank[around[m]]);
      forward_start[q + 1] = static_cast<uint32_t>(forward.size());
    }
  }

  // pos(i, k): coordinate k of item i.
  template <class Pos>
  void build(uint32_t n, Pos&& pos, const EngineSettings& s, double range, bool z_order) {
    size_t cells = 1;
    std::array<int, kDim> before = n_cells;
    for (int k = 0; k < kDim; ++k) {
      int fit = std::max(1, static_cast<int>(std::floor(s.box[k] / std::max(range, 1e-300))));
      fit = std::min(fit, 1 << 20);
      // The grid is kept while its cells are at least `range` and at most a tenth more than the
      // finest grid that fits: the neighbour range follows the fastest speed, and a grid changed
      // at every build would re-sort its cells along the Morton curve each time (on the
      // 40,000-particle bubble bed it changed at almost half the builds).
      const bool keep = n_cells[k] > 0 && n_cells[k] <= fit && 10 * n_cells[k] >= 9 * fit;
      n_cells[k] = keep ? n_cells[k] : fit;
      cell_size[k] = s.box[k] / n_cells[k];
      cells *= static_cast<size_t>(n_cells[k]);
    }
    if (before != n_cells) rank.clear();
    set_order(cells, z_order);
    cell_start.assign(cells + 1, 0);
    cell_of.resize(n);
    for (uint32_t i = 0; i < n; ++i) {
      size_t c = 0;
      for (int k = kDim - 1; k >= 0; --k) c = c * n_cells[k] + cell_coord(pos(i, k), k, s);
      cell_of[i] = static_cast<uint32_t>(c);
      ++cell_start[rank[c] + 1];
    }
    for (size_t q = 0; q < cells; ++q) cell_start[q + 1] += cell_start[q];
    cell_items.resize(n);
    fill.assign(cell_start.begin(), cell_start.end() - 1);
    for (uint32_t i = 0; i < n; ++i) cell_items[fill[rank[cell_of[i]]]++] = i;
  }

  // The distinct cells adjacent to cell c, c included (a periodic direction with fewer than 3
  // cells wraps onto itself; each neighbour must be visited once). Returns how many.
  int adjacent(size_t c, const EngineSettings& s, size_t* out) const {
    static_assert(kDim == 2, "the cell neighbourhood below is written for 2D");
    const int cx = static_cast<int>(c % n_cells[0]), cy = static_cast<int>(c / n_cells[0]);
    std::array<int, 3> xs{}, ys{};
    int nx = 0, ny = 0;
    for (int d = -1; d <= 1; ++d) {
      int x = cx + d;
      if (s.periodic[0]) x = (x % n_cells[0] + n_cells[0]) % n_cells[0];
      if (x >= 0 && x < n_cells[0] && std::find(xs.begin(), xs.begin() + nx, x) == xs.begin() + nx) xs[nx++] = x;
      int y = cy + d;
      if (s.periodic[1]) y = (y % n_cells[1] + n_cells[1]) % n_cells[1];
      if (y >= 0 && y < n_cells[1] && std::find(ys.begin(), ys.begin() + ny, y) == ys.begin() + ny) ys[ny++] = y;
    }
    int count = 0;
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix) out[count++] = static_cast<size_t>(ys[iy]) * n_cells[0] + xs[ix];
    return count;
  }

  // Visits every pair of items in the same or adjacent cells once.
  template <class Visit>
  void for_each_close_pair(const EngineSettings& s, Visit&& visit) const {
    size_t around[9];
    for (size_t c = 0; c < total(); ++c) {
      const int count = adjacent(c, s, around);
      for (int m = 0; m < count; ++m) {
        const size_t o = around[m];
        if (o < c) continue;  // each pair of cells once
        for (uint32_t a = begin(c); a < end(c); ++a) {
          const uint32_t i = cell_items[a];
          for (uint32_t b = (o == c ? a + 1 : begin(o)); b < end(o); ++b) visit(i, cell_items[b]);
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

  Impl(Particles& particles, const EngineSettings& settings, EngineCounters& c,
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

  // Reads the particles' flights, spins and clocks into the packed records, in slot order. The
  // loop runs over Particles in its own order (sequential reads, one scattered write into each
  // record per particle), and finds on the way what the list test of ensure_lists needs, the
  // fastest speed and the largest displacement since the last build (build_x, build_y are in the
  // same order), instead of a second pass over all the records.
  void load_hot() {
    const uint32_t n = static_cast<uint32_t>(p.size());
    hot.resize(n);
    const double *x = p.r[0].data(), *y = p.r[1].data(), *vx = p.v[0].data(), *vy = p.v[1].data();
    const double *w = p.w[0].data(), *t_last = p.t_last_collision.data();
    const double *bx = build_x.data(), *by = build_y.data();
    cold.resize(n);
    Hot* h = hot.data();
    Cold* c = cold.data();
    const uint32_t* slot = slot_of.data();
    double max_v2 = 0.0, max_d2 = 0.0;
    for (uint32_t i = 0; i < n; ++i) {
      h[slot[i]] = {x[i], y[i], vx[i], vy[i]};
      c[slot[i]].w = w[i];
      c[slot[i]].t_last = t_last[i];
      const double v2 = vx[i] * vx[i] + vy[i] * vy[i];
      double dr[2] = {x[i] - bx[i], y[i] - by[i]};
      image.wrap(dr);
      const double d2 = dr[0] * dr[0] + dr[1] * dr[1];
      max_v2 = v2 > max_v2 ? v2 : max_v2;
      max_d2 = d2 > max_d2 ? d2 : max_d2;
    }
    loaded_max_v2 = max_v2;
    loaded_max_d2 = max_d2;
  }
  // Of the last load_hot: the largest squared speed [m^2 s^-2] and squared displacement since the
  // last list build [m^2] (meaningless while !lists_valid).
  double loaded_max_v2 = 0.0, loaded_max_d2 = 0.0;

  using Clock = std::chrono::steady_clock;
  static double seconds_between(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  }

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

  // A periodic coordinate back in [0, box): a particle moves less than a box length in a step, so
  // one shift is enough, but one placed far outside by the caller needs the floor.
  static double into_box(double x, double box) {
    x += (x < 0.0 ? box : 0.0) - (x >= box ? box : 0.0);
    if (x < 0.0 || x >= box) x -= box * std::floor(x / box);
    return x;
  }

  // Returns the time it took [s] from `start`, the end of the collisions.
  double finish_step(double dt, Clock::time_point start) {
    const bool trial = finish_trial < 2 * kFinishTrials;
    const bool one_pass = trial ? (finish_trial & 1u) == 0 : finish_one_pass;
    if (one_pass) finish_in_one_pass(dt);
    else finish_in_three_passes(dt);
    const double seconds = seconds_between(start, Clock::now());
    if (trial) {
      finish_seconds[one_pass ? 0 : 1] += seconds;
      if (++finish_trial == 2 * kFinishTrials) finish_one_pass = finish_seconds[0] < finish_seconds[1];
    }
    if (++finish_steps % kFinishRetune == 0) {
      finish_trial = 0;
      finish_seconds[0] = finish_seconds[1] = 0.0;
    }
    return seconds;
  }

  // One pass in Particles' order: the records read scattered (independent loads, which overlap
  // while they are cached) and Particles written in sequence, spins, clocks and counts of every
  // particle included (those of a particle that did not collide are the values load_hot read).
  // The records themselves are not moved: the next load_hot overwrites them.
  void finish_in_one_pass(double dt) {
    const uint32_t n = static_cast<uint32_t>(p.size());
    const bool wrap_x = s.periodic[0], wrap_y = s.periodic[1];
    const double box_x = s.box[0], box_y = s.box[1];
    double *x = p.r[0].data(), *y = p.r[1].data(), *vx = p.v[0].data(), *vy = p.v[1].data();
    double *w = p.w[0].data(), *t_last = p.t_last_collision.data();
    auto* collisions = p.collisions.data();
    const uint32_t* slot = slot_of.data();
    const Hot* h = hot.data();
    const Cold* c = cold.data();
    const uint32_t* count = step_collisions.data();
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t m = slot[i];
      double x_end = h[m].x + h[m].vx * dt, y_end = h[m].y + h[m].vy * dt;
      if (wrap_x) x_end = into_box(x_end, box_x);
      if (wrap_y) y_end = into_box(y_end, box_y);
      x[i] = x_end;
      y[i] = y_end;
      vx[i] = h[m].vx;
      vy[i] = h[m].vy;
      w[i] = c[m].w;
      t_last[i] = c[m].t_last;
      collisions[i] += count[m];
    }
    std::fill(p.t_local.begin(), p.t_local.end(), 0.0);
  }

  // One pass over the records in slot order (moved in place), then positions and velocities
  // gathered in Particles' order, then the spins, clocks and counts of the particles that
  // collided.
  void finish_in_three_passes(double dt) {
    const uint32_t n = static_cast<uint32_t>(p.size());
    for (uint32_t k = 0; k < n; ++k) {
      Hot& h = hot[k];
      h.x += h.vx * dt;
      h.y += h.vy * dt;
    }
    if (s.periodic[0])
      for (uint32_t k = 0; k < n; ++k) hot[k].x = into_box(hot[k].x, s.box[0]);
    if (s.periodic[1])
      for (uint32_t k = 0; k < n; ++k) hot[k].y = into_box(hot[k].y, s.box[1]);
    double *x = p.r[0].data(), *y = p.r[1].data(), *vx = p.v[0].data(), *vy = p.v[1].data();
    for (uint32_t i = 0; i < n; ++i) {
      const Hot& h = hot[slot_of[i]];
      x[i] = h.x;
      y[i] = h.y;
      vx[i] = h.vx;
      vy[i] = h.vy;
    }
    std::fill(p.t_local.begin(), p.t_local.end(), 0.0);
    for (uint32_t i : touched) {
      const uint32_t o = order[i];
      p.w[0][o] = cold[i].w;
      p.t_last_collision[o] = cold[i].t_last;
      p.collisions[o] += step_collisions[i];
    }
  }

  // Coordinate q of slot i's position at step time t.
  double position_at(uint32_t i, int q, double t) const {
    const Hot& h = hot[i];
    return q == 0 ? h.x + h.vx * t : h.y + h.vy * t;
  }
  // Slot i's velocity component q becomes u at step time t: the line's origin moves so that the
  // position at t stays where it is.
  void set_velocity(uint32_t i, int q, double u, double t) {
    Hot& h = hot[i];
    double& x = q == 0 ? h.x : h.y;
    double& v = q == 0 ? h.vx : h.vy;
    x += (v - u) * t;
    v = u;
  }

  // ---- neighbour lists ----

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
  void find_half_pairs() {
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
        len = close_candidates<kPeriodic, kUniform>(near_, total, own, skip_to, h[i].x, h[i].y, radius[i] + skin_now,
                                                    test, out, len);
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
  // 8 x, 4 x and 5 x more, 2026-12-15). Sorts the slots by cell first.
  static constexpr double kSkinSpeedFactor = 6.0;
  void rebuild_neighbor_lists(double dt, double v_max) {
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
  void gather_constants() {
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
  void size_stale_list() {
    uint32_t longest = 0;
    for (size_t i = 0; i + 1 < nbr_start.size(); ++i) longest = std::max(longest, nbr_start[i + 1] - nbr_start[i]);
    stale_.resize(2 * static_cast<size_t>(longest) + 1);
  }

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

  // Rebuilds the lists unless they hold for this step: no particle may have moved more than
  // skin / 2 since the build by the end of it, flying at most speed_limit.
  void ensure_lists(double dt, double speed_floor) {
    const double v_max = std::max(std::sqrt(loaded_max_v2), speed_floor);
    speed_limit = kSpeedMargin * v_max;
    if (!lists_valid || std::sqrt(loaded_max_d2) + speed_limit * dt >= 0.5 * list_skin)
      rebuild_neighbor_lists(dt, v_max);
  }

  // ---- event prediction ----

  // The wall ahead along direction k of a sphere of radius r at coordinate x flying at v (the
  // lower wall of k if v < 0, else the upper), as an event partner -(1 + w) with w = 0: x = 0,
  // 1: x = width, 2: y = 0, 3: y = height, and the gap to it. Selects only (of constants for the
  // partner), for sweep_walls' vector loop.
  struct WallAhead {
    double gap;
    int32_t partner;
  };
  static WallAhead wall_ahead(int k, double x, double v, double r, double box) {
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
  void earliest_wall(uint32_t i, double t, double dt, int32_t skip, double* best, int32_t* partner) const {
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

  // Predicts particle i's earliest event from step time t within dt against every neighbour and
  // wall, except `skip`: the partner it has just left (the pair separates; without the exception,
  // round-off in a collision with e = 0 could schedule the same pair again at the same instant).
  void predict(uint32_t i, double t, double dt, int32_t skip) { dispatch_predict<false>(i, t, dt, skip); }

  // predict() for a particle that has just collided, which also appends to stale_ the neighbours
  // whose stored event was with it (its partner among them, most often): they must predict again,
  // since the line they were to meet has changed. Found in the prediction's own pass over the list.
  void predict_collided(uint32_t i, double t, double dt, int32_t skip) { dispatch_predict<true>(i, t, dt, skip); }

  template <bool kCollect>
  void dispatch_predict(uint32_t i, double t, double dt, int32_t skip) {
    specialised([&](auto kPeriodic, auto kUniform) {
      predict_impl<decltype(kPeriodic)::value, decltype(kUniform)::value, kCollect>(i, t, dt, skip);
    });
  }

  // kUniform: every particle has the radius radius_of[0], so the sum of radii is a constant and
  // the neighbours' radii are not read (one cache line fewer per prediction on a large bed).
  template <bool kPeriodic, bool kUniform, bool kCollect>
  void predict_impl(uint32_t i, double t, double dt, int32_t skip) {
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
  void predict_after_collision(uint32_t a, int32_t b, double t, double dt) {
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
  // predict_collided's finds: room for the two longest lists (sized at every list build).
  std::vector<uint32_t> stale_;
  uint32_t stale_count_ = 0;

  // Slot `changed` has a new velocity: every neighbour whose stored event was with it predicts
  // again, except those `done(k)` says have just predicted anyway.
  template <class Done>
  void repredict_partners_of(uint32_t changed, double t, double dt, Done&& done) {
    for (uint32_t n = nbr_start[changed]; n < nbr_start[changed + 1]; ++n) {
      const uint32_t k = nbr[n];
      if (event_partner[k] == static_cast<int32_t>(changed) && !done(k)) {
        ++counters.events_stale;
        predict(k, t, dt, kNoPartner);
      }
    }
  }

  // ---- jammed rows ----

  // A particle has collided kJamCheck times in this step: is it part of a jammed row? Binary
  // collisions cannot bring to rest a row of particles that touches a wall at each end with no
  // slack (a row of equal disks filling a box whose width is a multiple of their diameter): the
  // time between collisions is the slack over the speed, and round-off leaves no slack at all, so
  // the collisions never end (docs/engine.md, "Jammed rows"). The row is then resolved as the one
  // multi-body plastic impact it is (resolve_row): the walls take its momentum along the row, the
  // kinetic energy lost is counted as dissipated. Checked every kJamCheck collisions of a particle
  // in a step (a walk along the row that ends at the first gap where there is none: a resting
  // bed makes hundreds of collisions per particle in a step, the poured bed up to 375).
  static constexpr uint32_t kJamCheck = 64;
  // The largest slack (sum of the gaps of the row, walls included) of a jammed row, relative to the
  // box length: 1e-6 (40 nm in the 40 mm tiny bed), far below any physical roughness, where a
  // particle at 1 mm/s would collide 2,500 times in a step of 1e-4 s.
  static constexpr double kJamSlack = 1e-6;
  std::vector<uint32_t> jam_members;

  // Gathers, from slot i along direction k, the particles touching each other in a line from the
  // wall at 0 to the wall at box[k] (normals along the axis to within 1e-3 rad, total slack below
  // kJamSlack of the box length); false if there is no such row.
  bool jammed_row(uint32_t i, int k, double t) {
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
  bool resolve_row(int k, double t) {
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

  // After slot i's kJamCheck-th, 2 kJamCheck-th, ... collision in this step at step time t.
  void resolve_jam(uint32_t i, double t, double dt) {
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

  // ---- collisions ----

  // A collision reads slot i's records from three arrays; asking for all of them at once lets the
  // cache misses of a large system overlap instead of queueing.
  void prefetch_collision(uint32_t i) const {
#if defined(__GNUC__)
    __builtin_prefetch(&hot[i], 1);
    __builtin_prefetch(&cold[i], 1);
    __builtin_prefetch(nbr.data() + nbr_start[i]);  // the list may be empty: no operator[]
#else
    (void)i;
#endif
  }

  // Slot i's body, written over the components a 2D body has (the others stay 0).
  void write_body(uint32_t i, double t_abs, hsdpm_collision_body& b) const {
    b.inv_m = cold[i].inv_m;
    b.inv_i = cold[i].inv_i;
    b.radius = radius_of[i];
    b.v[0] = hot[i].vx;
    b.v[1] = hot[i].vy;
    b.w[2] = cold[i].w;
    b.since_last = t_abs - cold[i].t_last;
  }

  // The collision model's input and output, kept from one collision to the next: each collision
  // writes only what changes (zero-filling the 200-byte input every time was a tenth of collide's
  // instructions). The z components stay 0.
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

  // Applies impulse J (on a; -J on b) at step time t at the contact with normal n (from b to a).
  // Returns the kinetic energy the body gained, in closed form: v.J' + inv_m J'^2 / 2 for the
  // impulse J' = sign J and w L + inv_I L^2 / 2 for the angular impulse L, without the division by
  // inv_I and the cancellation of the energies before and after.
  double apply_impulse(uint32_t i, double sign, const double* n, const double* J, double t) {
    Cold& c = cold[i];
    const double jx = sign * J[0], jy = sign * J[1];
    const double vx = hot[i].vx, vy = hot[i].vy;
    // L = (-R n) x (sign J), z component; the same for both bodies since n and J flip together.
    const double L = -radius_of[i] * (n[0] * J[1] - n[1] * J[0]);
    const double gained = vx * jx + vy * jy + 0.5 * c.inv_m * (jx * jx + jy * jy) + c.w * L + 0.5 * c.inv_i * L * L;
    set_velocity(i, 0, vx + c.inv_m * jx, t);
    set_velocity(i, 1, vy + c.inv_m * jy, t);
    c.w += c.inv_i * L;
    return gained;
  }

  // For the guard's message: whether slot i (colliding at step time t) is pinned between
  // two bodies on opposite sides that it touches without slack (gaps below kOverlapTolerance of
  // the sum of radii), a jam that binary collisions cannot bring to rest and resolve_jam did not
  // (one that is not a straight row from wall to wall, or the guard below kJamCheck), and whether
  // the box is an exact multiple of the largest diameter in that direction. Empty if not pinned.
  std::string jam_note(uint32_t i, double t) const {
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

  void count_collision(uint32_t i, double t, double t_abs) {
    cold[i].t_last = t_abs;
    if (step_collisions[i]++ == 0) touched.push_back(i);
    if (step_collisions[i] > s.max_collisions_per_particle_step) guard_tripped(i, t, t_abs);
  }

  // Out of line, so that count_collision (twice in every collision) stays small enough to inline.
  [[noreturn, gnu::noinline, gnu::cold]] void guard_tripped(uint32_t i, double t, double t_abs) const {
    std::ostringstream msg;
    msg << "particle " << order[i] << " collided more than " << s.max_collisions_per_particle_step
        << " times in the step ending at t = " << t_abs
        << " s (collisions.max_collisions_per_particle_step); this is inelastic collapse or a "
           "particle trapped by round-off: raise collisions.contact_duration (TC model) or the limit"
        << jam_note(i, t);
    throw CollisionGuardError(msg.str());
  }

  // The invariant checker's test of every collision: the two bodies touch (the distance of the
  // centres is the sum of the radii, or the gap to the wall is 0, to kContactTolerance of the sum
  // of radii) and two particles do not recede (their normal relative speed is not above
  // kContactTolerance of their relative speed: a grazing pair meets with none, to round-off). An
  // event processed after one of its partners had changed course would fail it.
  static constexpr double kContactTolerance = 1e-6;
  // distance and normal (from the partner to a) are those collide() computed for a pair.
  [[gnu::noinline, gnu::cold]] void check_contact(uint32_t a, int32_t partner, double t, double t_abs,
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

  void collide(uint32_t a, int32_t partner, double t, double t_abs) {
    hsdpm_collision_input& in = collision_in;
    hsdpm_collision_output& out = collision_out;
    write_body(a, t_abs, in.a);
    const bool wall = partner < 0;
    uint32_t b = 0;
    double norm = 0.0;  // distance of the centres (pairs)
    in.flags = 0;
    if (wall) {
      const int w = -partner - 1, k = w / 2;
      in.flags = HSDPM_COLLISION_WALL;
      for (int q = 0; q < kDim; ++q) in.n[q] = q != k ? 0.0 : (w % 2 == 0) ? 1.0 : -1.0;
      in.b = hsdpm_collision_body{0.0, 0.0, 0.0, {0, 0, 0}, {0, 0, 0}, kInf};
    } else {
      b = static_cast<uint32_t>(partner);
      double dr[kDim] = {position_at(a, 0, t) - position_at(b, 0, t), position_at(a, 1, t) - position_at(b, 1, t)};
      wrap_separation(dr);
      for (int k = 0; k < kDim; ++k) norm += dr[k] * dr[k];
      norm = std::sqrt(norm);
      for (int k = 0; k < kDim; ++k) in.n[k] = dr[k] / norm;
      write_body(b, t_abs, in.b);
    }
    if (s.check_invariants) check_contact(a, partner, t, t_abs, norm, in.n);
    const bool tc = s.contact_duration > 0.0 &&
                    (in.a.since_last < s.contact_duration || (!wall && in.b.since_last < s.contact_duration));
    if (tc) {
      in.flags |= HSDPM_COLLISION_DISSIPATION_OFF;
      ++counters.tc_elastic;
    }
    (wall ? pw_model : pp_model).resolve(in, out);
    double gained = apply_impulse(a, 1.0, in.n, out.impulse, t);
    count_collision(a, t, t_abs);
    if (wall) {
      for (int k = 0; k < kDim; ++k) counters.wall_impulse[k] += out.impulse[k];
      ++counters.collisions_particle_wall;
    } else {
      gained += apply_impulse(b, -1.0, in.n, out.impulse, t);
      count_collision(b, t, t_abs);
      ++counters.collisions_particle_particle;
    }
    counters.energy_dissipated -= gained;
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
  void sweep_walls(double dt) {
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

  // The start of a step: each particle's earliest event within dt over its listed pairs and the
  // walls. All particles are at step time 0 here, so positions are read directly and each pair is
  // computed once for both partners; the gap bound rejects almost every pair before the root.
  void sweep(double dt) {
    specialised([&](auto kPeriodic, auto kUniform) {
      sweep_impl<decltype(kPeriodic)::value, decltype(kUniform)::value>(dt);
    });
  }

  template <bool kPeriodic, bool kUniform>  // as in predict_impl
  void sweep_impl(double dt) {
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

  // Processes this step's collisions in time order. Returns 0, or the speed of a particle that
  // a collision made faster than the flight allowance (the step must then be done again).
  double collisions_in_order(double dt, double t0) {
    const double limit2 = speed_limit * speed_limit;
    const auto speed2 = [&](uint32_t i) { return hot[i].vx * hot[i].vx + hot[i].vy * hot[i].vy; };
    uint64_t events = 0;  // for the watch over the step: a signal, a step that runs long
    while (!calendar.empty()) {
      if ((++events & (control::StepWatch::kPollEvents - 1)) == 0) poll_watch();
      const double t = calendar.top_time();
      if (t > dt) break;
      const uint32_t a = calendar.top();
      const int32_t b = event_partner[a];
      if (b >= 0 && step_collisions[b] != partner_count[a]) {
        // The partner has collided since a predicted (predict_after_collision): predict again.
        ++counters.events_stale;
        predict(a, t, dt, kNoPartner);
        continue;
      }
      prefetch_collision(a);
      if (b >= 0) prefetch_collision(static_cast<uint32_t>(b));
      // Most often the next collision is the runner-up's: its records are asked for a whole
      // collision ahead (the partner's address needs event_partner, which is small and cached).
      const uint32_t next = calendar.runner_up();
      if (next != detail::EventCalendar::kNone) {
        prefetch_collision(next);
        const int32_t next_partner = event_partner[next];
        if (next_partner >= 0) prefetch_collision(static_cast<uint32_t>(next_partner));
      }
      collide(a, b, t, t0 + t);
      const double fastest = std::max(speed2(a), b >= 0 ? speed2(static_cast<uint32_t>(b)) : 0.0);
      if (fastest > limit2) return std::sqrt(fastest);
      predict_after_collision(a, b, t, dt);
      // Every kJamCheck-th collision of a particle in this step: a jammed row? (rare: a test of
      // two counts per collision otherwise)
      if ((step_collisions[a] & (kJamCheck - 1)) == 0) resolve_jam(a, t, dt);
      if (b >= 0 && (step_collisions[b] & (kJamCheck - 1)) == 0) resolve_jam(static_cast<uint32_t>(b), t, dt);
    }
    return 0.0;
  }

  [[gnu::noinline]] void poll_watch() const {
    control::StepWatch::poll(counters.collisions_particle_particle + counters.collisions_particle_wall -
                                step_start_collisions);
  }
  uint64_t step_start_collisions = 0;

  // A step abandoned from inside (a signal, a plugin fault, the guard): the counters back to the
  // step's start but for the list rebuilds (the lists stay, built for the positions at the step's
  // start, which a resumed run finds valid) and the time spent; Particles were not written.
  void abandon_step(const EngineCounters& at_start) {
    for (uint32_t i : touched) step_collisions[i] = 0;
    touched.clear();
    const uint64_t rebuilds = counters.neighbor_rebuilds;
    const EngineCounters::StageSeconds spent = counters.seconds;
    counters = at_start;
    counters.neighbor_rebuilds = rebuilds;
    counters.seconds = spent;
  }

  void advance(double dt, double t0) {
    if (p.size() != order.size())
      throw RunError("collision engine: the number of particles changed from " + std::to_string(order.size()) +
                     " to " + std::to_string(p.size()) + " after the engine was created");
    if (p.size() == 0) {  // nothing to move (and no largest diameter to size the cells by)
      ++counters.steps;
      return;
    }
    const EngineCounters at_start = counters;
    step_start_collisions = counters.collisions_particle_particle + counters.collisions_particle_wall;
    double speed_floor = 0.0;
    Clock::time_point collided;  // the end of the last attempt's collisions
    try {
      attempts(dt, t0, at_start, speed_floor, collided);
    } catch (...) {
      abandon_step(at_start);
      throw;
    }
    counters.seconds.load_store += finish_step(dt, collided);
    uint64_t most = 0;
    for (uint32_t i : touched) {
      most = std::max<uint64_t>(most, step_collisions[i]);
      step_collisions[i] = 0;
    }
    touched.clear();
    counters.max_collisions_per_particle_step = std::max(counters.max_collisions_per_particle_step, most);
    ++counters.steps;
  }

  // The attempts at a step until one keeps every particle within the flight allowance.
  void attempts(double dt, double t0, const EngineCounters& at_start, double& speed_floor, Clock::time_point& collided) {
    for (;;) {
      // An abandoned attempt (or a step the guard stopped) leaves its counts behind; Particles
      // never saw them.
      for (uint32_t i : touched) step_collisions[i] = 0;
      touched.clear();
      const Clock::time_point start = Clock::now();
      load_hot();
      const Clock::time_point loaded = Clock::now();
      ensure_lists(dt, speed_floor);
      const Clock::time_point listed = Clock::now();
      sweep(dt);
      const Clock::time_point swept = Clock::now();
      const double too_fast = collisions_in_order(dt, t0);
      collided = Clock::now();
      EngineCounters::StageSeconds& spent = counters.seconds;
      spent.load_store += seconds_between(start, loaded);
      spent.lists += seconds_between(loaded, listed);
      spent.sweep += seconds_between(listed, swept);
      spent.collisions += seconds_between(swept, collided);
      if (too_fast == 0.0) break;
      const uint64_t rebuilds = counters.neighbor_rebuilds;
      const EngineCounters::StageSeconds spent_so_far = counters.seconds;  // the abandoned attempt cost time too
      counters = at_start;
      counters.neighbor_rebuilds = rebuilds;
      counters.seconds = spent_so_far;
      ++counters.steps_repeated;
      speed_floor = too_fast;
    }
  }

  void check_invariants(double t) const {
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
  step_abandoned_ = true;  // until the collisions are done
  if (!settings_.check_invariants) {
    impl_->advance(dt, time_);
    step_abandoned_ = false;
    time_ += dt;
    return;
  }
  // The books of the step: nothing but collisions changes velocities inside it, so the kinetic
  // energy lost equals what the collisions dissipated and the momentum gained equals the walls'
  // impulse. Tolerances: round-off of the sums over all particles (1e-9 of the totals).
  const double energy_before = particles_.kinetic_energy_translational() + particles_.kinetic_energy_rotational();
  const auto momentum_before = particles_.momentum();
  // The momentum tolerance scales with the momenta before and after the step (a step can end
  // with everything at rest, e.g. a jammed row stopped).
  const auto momentum_scale = [&] {
    double sum = 0.0;
    for (size_t i = 0; i < particles_.size(); ++i)
      for (int k = 0; k < kDim; ++k) sum += particles_.mass[i] * std::abs(particles_.v[k][i]);
    return sum;
  };
  const double scale_before = momentum_scale();
  const EngineCounters counters_before = counters_;
  impl_->advance(dt, time_);
  step_abandoned_ = false;
  time_ += dt;
  check_invariants();
  const double energy_after = particles_.kinetic_energy_translational() + particles_.kinetic_energy_rotational();
  const double dissipated = counters_.energy_dissipated - counters_before.energy_dissipated;
  // The step's dissipation is the difference of a running total, to which every collision of the
  // step added its share: each addition rounds by up to half an ulp of the total, which late in a
  // run, with a bed nearly at rest, can exceed 1e-9 of the bed's energy (a jammed row stopped in
  // the settling tiny bed, tests/cli/test_coupled_run.cpp). So the tolerance also carries that
  // rounding.
  const double additions = static_cast<double>(
      counters_.collisions_particle_particle + counters_.collisions_particle_wall + counters_.jams_resolved -
      counters_before.collisions_particle_particle - counters_before.collisions_particle_wall -
      counters_before.jams_resolved);
  const double bookkeeping =
      (additions + 1.0) * std::numeric_limits<double>::epsilon() * std::abs(counters_.energy_dissipated);
  if (std::abs(energy_before - energy_after - dissipated) > 1e-9 * std::max(energy_before, 1e-300) + bookkeeping) {
    std::ostringstream msg;
    msg << "invariant: the kinetic energy changed by " << energy_after - energy_before << " J in the step ending at t = "
        << time_ << " s, but the collisions dissipated " << dissipated << " J";
    throw RunError(msg.str());
  }
  const auto momentum_after = particles_.momentum();
  const double scale = scale_before + momentum_scale();
  for (int k = 0; k < kDim; ++k) {
    const double gained = momentum_after[k] - momentum_before[k];
    const double from_walls = counters_.wall_impulse[k] - counters_before.wall_impulse[k];
    // As for the energy: the walls' impulse is the difference of a running total (which in a bed
    // at rest grows by the bed's weight times dt every step).
    const double rounding = (additions + 1.0) * std::numeric_limits<double>::epsilon() * std::abs(counters_.wall_impulse[k]);
    if (std::abs(gained - from_walls) > 1e-9 * std::max(scale, 1e-300) + rounding) {
      std::ostringstream msg;
      msg << "invariant: the momentum changed by " << gained << " kg m/s in direction " << k
          << " in the step ending at t = " << time_ << " s, but the walls gave " << from_walls;
      throw RunError(msg.str());
    }
  }
}

void CollisionEngine::check_invariants() const { impl_->check_invariants(time_); }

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
