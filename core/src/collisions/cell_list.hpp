// cell_list.hpp - the spatial search behind the collision engine's neighbour lists
// (docs/engine.md, "One step", steps 1 and 2). Private to the engine.
//
// Owns the grid of cells and the vector kernel that tests a cell's candidates. They are apart
// from the lists themselves (neighbour_lists.hpp) because the invariant checker builds its own
// cell list on Particles, independent of the engine's order and lists, to find overlaps the
// engine might have missed; and because the kernel's operations must stay those of the scalar
// pair test (engine_primitives.hpp) so that the lists hold the same pairs on every code path.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine_primitives.hpp"
#include "huge_pages.hpp"
#include "hsdpm/collisions/engine.hpp"

namespace hsdpm::detail {

// The candidates of one cell's pair search (find_half_pairs), side by side; kCloseLanes entries
// past the last may be read (and ignored).
constexpr uint32_t kCloseLanes = 4;
// The lists' copies go by groups of this many entries and may run this far past the last.
constexpr uint32_t kListPad = 8;
struct Candidates {
  PagedVector<double> x, y, radius;
  PagedVector<uint32_t> slot;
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
  PagedVector<uint32_t> rank;
  PagedVector<uint32_t> by_rank;  // position -> cell
  bool morton = false;
  PagedVector<uint32_t> cell_start;  // by position: items of the cell at position q are
  PagedVector<uint32_t> cell_items;  // cell_items[cell_start[q] .. cell_start[q + 1])
  PagedVector<uint32_t> cell_of;
  PagedVector<uint32_t> fill;  // build's workspace, kept so that a rebuild allocates nothing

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
  PagedVector<uint32_t> forward_start;
  PagedVector<uint32_t> forward;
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

}  // namespace hsdpm::detail
