// Initial placement of the particles: diameters, positions (random loose packing, lattice or a CSV
// file) and velocities, from the resolved case.
//
// Random loose packing (random sequential addition): particles are placed largest first; each tries
// up to kMaxTries uniformly random centres (CounterRng(seed, stream 1, particle index)) and takes the
// first that overlaps no particle placed before it. Overlaps are looked up in a uniform cell grid
// (cells at least one largest diameter wide), so a try costs O(1) and the packing O(N) tries for
// the loose fractions of an initial bed. Random addition of disks jams near an area fraction of
// 0.547, far below the densest packing; a request above 0.9069 (hexagonal packing) fails at once, one
// between the two after kMaxTries failed tries of one particle, both with an InputError naming
// particles.count. Disks are kept kMargin (relative) apart and away from the walls, so no two bodies
// touch at t = 0 and the collision engine starts without contacts.
#include "hsdpm/particles/placement.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "hsdpm/error.hpp"
#include "hsdpm/sdk/random.hpp"
#include "hsdpm/text.hpp"
#include "hsdpm/sdk/constants.hpp"

namespace hsdpm {

namespace {

using json = nlohmann::json;
using Vec = std::array<double, kDim>;

// A file placement's tolerated overlap, relative to the sum of radii: the collision engine's own
// (kOverlapTolerance of core/src/collisions/engine_primitives.hpp), so a bed the engine accepted is accepted when read back.
constexpr double kFileOverlapTolerance = 1e-9;

// Random streams under particles.seed (the index is the particle index).
constexpr uint64_t kStreamDiameter = 0;
constexpr uint64_t kStreamPosition = 1;
constexpr uint64_t kStreamVelocity = 2;

constexpr int kMaxTries = 10000;     // random centres tried per particle before giving up
constexpr double kMargin = 1e-9;     // relative gap kept between placed disks and to the walls


struct Box {
  Vec lo{}, hi{};
  double area() const {
    double a = 1.0;
    for (int k = 0; k < kDim; ++k) a *= hi[k] - lo[k];
    return a;
  }
  std::string text() const {  // [[x0,y0],[x1,y1]]
    std::string lo_text, hi_text;
    for (int k = 0; k < kDim; ++k) {
      lo_text += (k ? "," : "") + number_text(lo[k]);
      hi_text += (k ? "," : "") + number_text(hi[k]);
    }
    return "[[" + lo_text + "],[" + hi_text + "]]";
  }
};

// What place_particles reads from the resolved case (defaults as in the case schema, so a
// hand-built case with only the keys it needs works too).
struct Setup {
  size_t count = 0;
  double density = 0.0;
  uint64_t seed = 1;
  json placement;
  std::string method;
  Box domain;
  std::array<bool, kDim> periodic{};
  Box region;
  double v_std = 0.0;
  Vec gravity{0.0, -9.81};
};

Setup read_setup(const json& resolved_case) {
  Setup s;
  const json& particles = resolved_case.at("particles");
  s.count = particles.at("count").get<size_t>();
  s.density = particles.at("density").get<double>();
  s.seed = particles.value("seed", uint64_t{1});
  s.placement = particles.value("placement", json::object());
  s.method = s.placement.value("method", std::string("random"));
  const json& domain = resolved_case.at("domain");
  s.domain.hi = {domain.at("width").get<double>(), domain.at("height").get<double>()};
  const json periodic = domain.value("periodic", json::array({false, false}));
  for (int k = 0; k < kDim; ++k) s.periodic[k] = periodic.at(k).get<bool>();
  s.region = s.domain;
  if (s.placement.contains("region")) {
    const json& region = s.placement["region"];
    for (int k = 0; k < kDim; ++k) {
      s.region.lo[k] = region.at(0).at(k).get<double>();
      s.region.hi[k] = region.at(1).at(k).get<double>();
    }
  }
  if (particles.contains("initial_velocity")) {
    s.v_std = particles["initial_velocity"].value("std", 0.0);
  }
  if (resolved_case.contains("gravity")) {
    for (int k = 0; k < kDim; ++k) s.gravity[k] = resolved_case["gravity"].at(k).get<double>();
  }
  return s;
}

// Uniform cell grid over a box for the look-ups of every placement (the random packing's and a
// file's overlap tests, the deposit's falls and rolls); periodic directions wrap (the box is then
// the whole domain in that direction) and distances use the minimum image. Each column (cells along
// x) keeps its highest occupied row, where a deposited disk's fall starts.
class CellGrid {
 public:
  // `coarsen`: a sparse grid gets coarser cells (see below). The deposit keeps its cells as asked:
  // the order in which it scans them decides between equal contacts, so its bed must not depend
  // on the region's size beyond the cells it covers.
  CellGrid(const Box& box, const std::array<bool, kDim>& wrap, double min_cell, size_t expected, bool coarsen = true)
      : lo_(box.lo), wrap_(wrap) {
    for (int k = 0; k < kDim; ++k) {
      period_[k] = box.hi[k] - box.lo[k];
      const double fit = std::floor(period_[k] / min_cell);
      n_[k] = static_cast<int64_t>(std::clamp(fit, 1.0, 1.0e6));
    }
    // Never more than a few cells per particle: a huge, sparsely filled region gets coarser cells
    // (still at least min_cell wide, so the 3^kDim neighbour cells still hold every contact).
    const double limit = std::max(4096.0, 4.0 * static_cast<double>(expected));
    auto cells = [&] {
      double c = 1.0;
      for (int k = 0; k < kDim; ++k) c *= static_cast<double>(n_[k]);
      return c;
    };
    while (coarsen && cells() > limit) {
      const int k = static_cast<int>(std::max_element(n_.begin(), n_.end()) - n_.begin());
      n_[k] = std::max<int64_t>(1, n_[k] / 2);
    }
    for (int k = 0; k < kDim; ++k) cell_[k] = period_[k] / static_cast<double>(n_[k]);
    head_.assign(static_cast<size_t>(cells()), kNone);
    top_.assign(static_cast<size_t>(n_[0]), -1);
    next_.assign(expected, kNone);
  }

  void insert(uint32_t i, const Vec& x) {
    if (next_.size() <= i) next_.resize(static_cast<size_t>(i) + 1, kNone);
    const size_t c = flat(x);
    next_[i] = head_[c];
    head_[c] = i;
    const auto col = static_cast<size_t>(index(0, x[0]));
    top_[col] = std::max(top_[col], index(1, x[1]));
  }

  // The deposit's look-ups (a box without wrap: the indices clamp to the grid).
  int64_t column(double x) const { return index(0, x); }
  int64_t row(double y) const { return index(1, y); }
  double row_top(int64_t r) const { return lo_[1] + static_cast<double>(r + 1) * cell_[1]; }
  int64_t top(int64_t c) const { return top_[static_cast<size_t>(c)]; }
  template <class F>
  void in_cell(int64_t c, int64_t r, F&& f) const {
    for (uint32_t j = head_[static_cast<size_t>(r * n_[0] + c)]; j != kNone; j = next_[j]) f(j);
  }
  // Calls f(j) for every disk whose cell meets the square of half-side reach around x.
  template <class F>
  void near(const Vec& x, double reach, F&& f) const {
    const int64_t c0 = column(x[0] - reach), c1 = column(x[0] + reach);
    const int64_t r0 = row(x[1] - reach), r1 = row(x[1] + reach);
    for (int64_t r = r0; r <= r1; ++r)
      for (int64_t c = c0; c <= c1; ++c) in_cell(c, r, f);
  }

  // Minimum-image separation a - b.
  Vec separation(const Vec& a, const Vec& b) const {
    Vec dx{};
    for (int k = 0; k < kDim; ++k) {
      dx[k] = a[k] - b[k];
      if (wrap_[k]) dx[k] -= period_[k] * std::round(dx[k] / period_[k]);
    }
    return dx;
  }

  // Calls f(j) for every particle j in the cells around x until it returns true; returns whether
  // one did.
  template <class F>
  bool any_near(const Vec& x, F&& f) const {
    std::array<std::array<int64_t, 3>, kDim> cand{};
    std::array<int, kDim> m{};
    for (int k = 0; k < kDim; ++k) {
      const int64_t c = index(k, x[k]);
      m[k] = 0;
      if (wrap_[k] && n_[k] < 3) {
        for (int64_t j = 0; j < n_[k]; ++j) cand[k][m[k]++] = j;
      } else {
        for (int64_t d = -1; d <= 1; ++d) {
          int64_t j = c + d;
          if (wrap_[k]) {
            j = (j + n_[k]) % n_[k];
          } else if (j < 0 || j >= n_[k]) {
            continue;
          }
          cand[k][m[k]++] = j;
        }
      }
    }
    std::array<int, kDim> at{};
    while (true) {
      size_t flat_index = 0;
      for (int k = kDim - 1; k >= 0; --k) flat_index = flat_index * static_cast<size_t>(n_[k]) + cand[k][at[k]];
      for (uint32_t j = head_[flat_index]; j != kNone; j = next_[j]) {
        if (f(j)) return true;
      }
      int k = 0;
      while (k < kDim && ++at[k] == m[k]) at[k++] = 0;
      if (k == kDim) return false;
    }
  }

  static constexpr uint32_t kNone = 0xffffffffu;

 private:
  int64_t index(int k, double x) const {
    const auto c = static_cast<int64_t>(std::floor((x - lo_[k]) / cell_[k]));
    if (wrap_[k]) return ((c % n_[k]) + n_[k]) % n_[k];
    return std::clamp<int64_t>(c, 0, n_[k] - 1);
  }
  size_t flat(const Vec& x) const {
    size_t f = 0;
    for (int k = kDim - 1; k >= 0; --k) f = f * static_cast<size_t>(n_[k]) + static_cast<size_t>(index(k, x[k]));
    return f;
  }

  Vec lo_{}, period_{}, cell_{};
  std::array<int64_t, kDim> n_{};
  std::array<bool, kDim> wrap_{};
  std::vector<uint32_t> head_, next_;
  std::vector<int64_t> top_;
};

Vec position(const Particles& p, size_t i) {
  Vec x{};
  for (int k = 0; k < kDim; ++k) x[k] = p.r[k][i];
  return x;
}

double norm2(const Vec& x) {
  double s = 0.0;
  for (int k = 0; k < kDim; ++k) s += x[k] * x[k];
  return s;
}

const char* const kAxis[] = {"x", "y", "z"};

void place_random(const Setup& s, Particles& p) {
  const size_t n = p.size();
  if (n == 0) return;
  const Box& region = s.region;
  double disk_area = 0.0;
  for (size_t i = 0; i < n; ++i) disk_area += kPi * p.radius[i] * p.radius[i];
  const double region_area = region.area();
  if (disk_area > kDensestDiskPacking * region_area) {
    throw InputError("particles.count: " + std::to_string(n) + " particles with a total disk area of " +
                     number_text(disk_area) + " m^2 cannot fit in the region " + region.text() + " of area " +
                     number_text(region_area) + " m^2 (area fraction " + number_text(disk_area / region_area) +
                     " > 0.9069, the densest packing of disks); enlarge the region or reduce the count");
  }
  const double d_max = p.largest_diameter();
  for (int k = 0; k < kDim; ++k) {
    if (!s.periodic[k] && region.hi[k] - region.lo[k] <= d_max * (1.0 + kMargin)) {
      throw InputError("particles.placement.region: " + region.text() + " is not wider in " + kAxis[k] +
                       " than the largest particle (d = " + number_text(d_max) + " m)");
    }
  }

  // Periodic directions: centres anywhere in the region's extent (a disk may cross the region's
  // edge: there is no wall), wrapped into the domain; the grid then spans the whole period.
  Box grid_box = region;
  for (int k = 0; k < kDim; ++k) {
    if (s.periodic[k]) {
      grid_box.lo[k] = s.domain.lo[k];
      grid_box.hi[k] = s.domain.hi[k];
    }
  }
  CellGrid grid(grid_box, s.periodic, d_max * (1.0 + 1e-6), n);

  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return p.d[a] > p.d[b]; });

  double placed_area = 0.0;
  for (size_t rank = 0; rank < n; ++rank) {
    const uint32_t i = order[rank];
    const double r_i = p.radius[i];
    const double gap_i = r_i * (1.0 + kMargin);
    sdk::CounterRng rng(s.seed, kStreamPosition, i);
    bool placed = false;
    for (int attempt = 0; attempt < kMaxTries && !placed; ++attempt) {
      Vec x{};
      for (int k = 0; k < kDim; ++k) {
        const double u = rng.uniform();
        if (s.periodic[k]) {
          x[k] = region.lo[k] + u * (region.hi[k] - region.lo[k]);
          if (x[k] >= s.domain.hi[k]) x[k] -= s.domain.hi[k] - s.domain.lo[k];
        } else {
          const double a = region.lo[k] + gap_i, b = region.hi[k] - gap_i;
          x[k] = a + u * (b - a);
        }
      }
      const bool overlaps = grid.any_near(x, [&](uint32_t j) {
        const double contact = (r_i + p.radius[j]) * (1.0 + kMargin);
        return norm2(grid.separation(x, position(p, j))) < contact * contact;
      });
      if (overlaps) continue;
      for (int k = 0; k < kDim; ++k) p.r[k][i] = x[k];
      grid.insert(i, x);
      placed = true;
    }
    if (!placed) {
      throw InputError("particles.count: could not place particle " + std::to_string(rank + 1) + " of " +
                       std::to_string(n) + " without overlap in the region " + region.text() + " after " +
                       std::to_string(kMaxTries) + " tries (area fraction so far " +
                       number_text(placed_area / region_area) + "); enlarge the region or reduce the count");
    }
    placed_area += kPi * r_i * r_i;
  }
}

void place_lattice(const Setup& s, Particles& p) {
  const size_t n = p.size();
  if (n == 0) return;
  const Box& region = s.region;
  const double d_max = p.largest_diameter();
  double spacing = 1.01 * d_max;
  if (s.placement.contains("spacing") && !s.placement["spacing"].is_null()) {
    spacing = s.placement["spacing"].get<double>();
    if (!(spacing > d_max)) {
      throw InputError("particles.placement.spacing: " + number_text(spacing) +
                       " m is not larger than the largest particle diameter " + number_text(d_max) +
                       " m: neighbouring particles would overlap");
    }
  }
  const std::string arrangement = s.placement.value("arrangement", std::string("square"));
  if (arrangement != "square" && arrangement != "hexagonal") {
    throw InputError("particles.placement.arrangement: must be \"square\" or \"hexagonal\", got \"" +
                     arrangement + "\"");
  }
  const bool hexagonal = arrangement == "hexagonal";
  const double row_step = hexagonal ? spacing * std::sqrt(3.0) / 2.0 : spacing;
  const double shift = hexagonal ? spacing / 2.0 : 0.0;  // of odd rows

  // Sites from the bottom-left corner, one largest radius (plus the margin) in from the edges.
  const double inset = 0.5 * d_max * (1.0 + kMargin);
  const double x_first = region.lo[0] + inset, x_last = region.hi[0] - inset;
  const double y_first = region.lo[1] + inset, y_last = region.hi[1] - inset;
  auto sites_in_row = [&](double offset) {
    return x_last >= x_first + offset ? std::floor((x_last - x_first - offset) / spacing) + 1.0 : 0.0;
  };
  const double rows = y_last >= y_first ? std::floor((y_last - y_first) / row_step) + 1.0 : 0.0;
  const double even_sites = sites_in_row(0.0), odd_sites = sites_in_row(shift);
  const double capacity = std::ceil(rows / 2.0) * even_sites + std::floor(rows / 2.0) * odd_sites;
  if (static_cast<double>(n) > capacity) {
    throw InputError("particles.count: " + std::to_string(n) + " particles do not fit on the " + arrangement +
                     " lattice of spacing " + number_text(spacing) + " m in the region " + region.text() +
                     ": it has " + number_text(capacity) +
                     " sites; enlarge the region, reduce the spacing or reduce the count");
  }
  size_t i = 0;
  for (size_t row = 0; i < n; ++row) {
    const bool odd = row % 2 == 1;
    const auto sites = static_cast<size_t>(odd ? odd_sites : even_sites);
    const double y = y_first + static_cast<double>(row) * row_step;
    for (size_t col = 0; col < sites && i < n; ++col, ++i) {
      p.r[0][i] = x_first + (odd ? shift : 0.0) + static_cast<double>(col) * spacing;
      p.r[1][i] = y;
    }
  }
}

double cross(const Vec& a, const Vec& b) { return a[0] * b[1] - a[1] * b[0]; }
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1]; }

// How far a disk rolling from direction u0 (seen from its support's centre) in sense sigma (+1:
// clockwise, down to the right; -1: counterclockwise, down to the left) has turned on reaching
// direction u: tan(alpha / 2), which grows with the turned angle alpha from 0 to pi and is exact
// near 0. Negative for directions just behind u0.
double turn_key(const Vec& u0, const Vec& u, double sigma) {
  return sigma * cross(u, u0) / (1.0 + dot(u0, u));
}

// Random sequential deposition (Visscher and Bolsterli 1972, in 2D; docs/model.md "Preparing the
// bed"): the disks are dropped one at a time, in index order (the diameters are independent draws,
// so the order is random), each at a uniformly random x (CounterRng(seed, stream 1, index)). A disk
// falls straight down until it touches the floor (it rests there) or a disk; on a disk it rolls
// down that disk's surface, without friction and without inertia, until it touches a wall or the
// floor (it rests there), or another disk: it rests on the two disks when their contact normals
// can carry its weight (gravity lies between them), else it rolls on down the new disk. A disk that
// rolls past the side of its support (its centre level with the support's) falls straight down again.
// Every disk is placed at rest, placement.gap (relative; at least kMargin, as in the random
// packing) clear of every other and of the walls and floor. Geometry is in sqrt and arithmetic only (no trigonometric functions), which IEEE
// rounds exactly, so the same seed gives the same bed on every machine. A disk looks only at the
// disks in the grid cells around it, and a fall starts at the top of its columns, so the deposit
// costs O(N). Limits: gravity along -y, walls on both sides (no periodic direction).
void place_deposit(const Setup& s, Particles& p) {
  const size_t n = p.size();
  if (n == 0) return;
  for (int k = 0; k < kDim; ++k) {
    if (s.periodic[k]) {
      throw InputError(std::string("particles.placement.method: \"deposit\" needs walls on both sides and a floor; ") +
                       "the domain is periodic in " + kAxis[k] + " (use method \"random\")");
    }
  }
  if (!(s.gravity[0] == 0.0 && s.gravity[1] < 0.0)) {
    throw InputError("particles.placement.method: \"deposit\" drops the particles along gravity, which must point "
                     "along -y; gravity is [" + number_text(s.gravity[0]) + ", " + number_text(s.gravity[1]) +
                     "] m/s^2 (use method \"random\")");
  }
  const Box& region = s.region;
  const double d_max = p.largest_diameter();
  const double r_max = 0.5 * d_max;
  if (region.hi[0] - region.lo[0] <= d_max * (1.0 + kMargin)) {
    throw InputError("particles.placement.region: " + region.text() +
                     " is not wider in x than the largest particle (d = " + number_text(d_max) + " m)");
  }
  // Contact distances grow by the requested relative gap (at least kMargin): a bed deposited with
  // gaps is the same packing, expanded, whose disks do not touch at t = 0.
  const double gap = 1.0 + std::max(kMargin, s.placement.value("gap", 0.0));
  CellGrid grid(region, {false, false}, d_max * gap, n, false);
  auto centre = [&](uint32_t j) { return position(p, j); };
  constexpr uint32_t kNone = CellGrid::kNone;

  for (uint32_t i = 0; i < n; ++i) {
    const double r_i = p.radius[i];
    const double x_lo = region.lo[0] + r_i * gap, x_hi = region.hi[0] - r_i * gap;
    const double y_floor = region.lo[1] + r_i * gap;
    const double reach_x = (r_i + r_max) * gap;
    sdk::CounterRng rng(s.seed, kStreamPosition, i);
    Vec x{x_lo + rng.uniform() * (x_hi - x_lo), std::numeric_limits<double>::infinity()};

    // Falls straight down from x, ignoring `skip` (the disk it has just rolled off); returns the
    // disk it lands on, or kNone on the floor.
    auto fall = [&](uint32_t skip) {
      double best = y_floor;
      uint32_t support = kNone;
      const int64_t c0 = grid.column(x[0] - reach_x), c1 = grid.column(x[0] + reach_x);
      int64_t r = -1;
      for (int64_t c = c0; c <= c1; ++c) r = std::max(r, grid.top(c));
      if (std::isfinite(x[1])) r = std::min(r, grid.row(x[1] + reach_x));
      // Nothing in rows at or below r can hold the disk above row_top(r) + reach_x.
      for (; r >= 0 && best < grid.row_top(r) + reach_x; --r) {
        for (int64_t c = c0; c <= c1; ++c) {
          grid.in_cell(c, r, [&](uint32_t j) {
            if (j == skip) return;
            const double contact = (r_i + p.radius[j]) * gap;
            const double dx = x[0] - p.r[0][j];
            if (!(std::abs(dx) < contact)) return;
            // A disk it touches where the fall starts (it fell off the side of one support onto
            // another) holds it there: its contact height is the start's to round-off.
            const double touch = p.r[1][j] + std::sqrt(contact * contact - dx * dx);
            if (!(touch <= x[1] + 1e-12 * contact)) return;
            const double y = std::min(x[1], touch);
            if (y > best) {
              best = y;
              support = j;
            }
          });
        }
      }
      x[1] = best;
      return support;
    };

    uint32_t on = fall(kNone);
    // Each step rolls the disk to its next contact; a step that does not end it moves to a lower
    // support or falls, so the chain is short (a few steps); the bound only guards round-off.
    for (int step = 0; on != kNone && step < 10000; ++step) {
      const Vec c = centre(on);
      const double contact = (r_i + p.radius[on]) * gap;
      const Vec u0{(x[0] - c[0]) / contact, (x[1] - c[1]) / contact};
      const double sigma = u0[0] >= 0.0 ? 1.0 : -1.0;
      if (!(u0[1] > 0.0)) {  // level with or below its support: nothing holds it there
        x = {c[0] + sigma * contact, c[1]};
        on = fall(on);
        continue;
      }
      // The first event along the roll: the side of the support (it falls), a wall or the floor
      // (it rests), or another disk.
      const Vec side{sigma, 0.0};
      double first = turn_key(u0, side, sigma);
      enum { kFalls, kRests, kDisk } event = kFalls;
      Vec u_event = side;
      uint32_t hit = kNone;
      const double wall = sigma > 0.0 ? x_hi : x_lo;
      const double cx = (wall - c[0]) / contact;
      if (std::abs(cx) <= 1.0) {
        const Vec u{cx, std::sqrt(1.0 - cx * cx)};
        const double key = turn_key(u0, u, sigma);
        if (key >= 0.0 && key <= first) {
          first = key;
          event = kRests;
          u_event = u;
        }
      }
      const double sy = (y_floor - c[1]) / contact;
      if (sy >= 0.0 && sy <= 1.0) {
        const Vec u{sigma * std::sqrt(1.0 - sy * sy), sy};
        const double key = turn_key(u0, u, sigma);
        if (key >= 0.0 && key <= first) {
          first = key;
          event = kRests;
          u_event = u;
        }
      }
      const Vec motion{sigma * u0[1], -sigma * u0[0]};  // where the disk moves at the start
      grid.near(c, contact + (r_i + r_max) * gap, [&](uint32_t k) {
        if (k == on) return;
        const double t = (r_i + p.radius[k]) * gap;
        const Vec dk{p.r[0][k] - c[0], p.r[1][k] - c[1]};
        const double dist = std::sqrt(norm2(dk));
        if (!(dist < contact + t) || !(dist > std::abs(contact - t))) return;
        // The two points at contact from `on` and t from k, as directions seen from `on`.
        const double a = (contact * contact - t * t + dist * dist) / (2.0 * dist);
        const double h = std::sqrt(std::max(0.0, contact * contact - a * a));
        const Vec e{dk[0] / dist, dk[1] / dist};
        for (const double side_sign : {1.0, -1.0}) {
          const Vec u{(a * e[0] - side_sign * h * e[1]) / contact, (a * e[1] + side_sign * h * e[0]) / contact};
          // The roll stays above the support's centre (it falls at the side), so a point below is
          // never reached; this also keeps turn_key away from the antipode of u0, where it is 0 / 0.
          if (u[1] < 0.0) continue;
          double key = turn_key(u0, u, sigma);
          // A disk touching at the start counts only if the roll moves towards it.
          if (std::abs(key) < 1e-9) {
            const Vec towards{p.r[0][k] - x[0], p.r[1][k] - x[1]};
            if (!(dot(motion, towards) > 0.0)) continue;
            key = 0.0;
          }
          if (key >= 0.0 && key < first) {
            first = key;
            event = kDisk;
            u_event = u;
            hit = k;
          }
        }
      });
      x = {c[0] + contact * u_event[0], c[1] + contact * u_event[1]};
      if (event == kFalls) {
        on = fall(on);
        continue;
      }
      if (event == kRests) break;
      // Resting on `on` and `hit`: stable when the upward vertical lies between the two contact
      // normals a and b (non-negative contact forces carry the weight).
      const Vec a = u_event;
      const double t = (r_i + p.radius[hit]) * gap;
      const Vec b{(x[0] - p.r[0][hit]) / t, (x[1] - p.r[1][hit]) / t};
      const double ab = cross(a, b);
      const bool stable = ab != 0.0 && -b[0] / ab >= 0.0 && a[0] / ab >= 0.0;
      if (stable) break;
      // Else it rolls on down `hit`, if that moves it away from `on` (else it is wedged: it stays).
      const double sigma_hit = b[0] >= 0.0 ? 1.0 : -1.0;
      const Vec away{sigma_hit * b[1], -sigma_hit * b[0]};
      const Vec from_on{x[0] - c[0], x[1] - c[1]};
      if (!(b[1] > 0.0) || !(dot(away, from_on) > 0.0)) break;
      on = hit;
    }
    if (x[1] > region.hi[1]) {
      throw InputError("particles.count: " + std::to_string(n) + " particles do not fit in the region " + region.text() +
                       " when deposited: particle " + std::to_string(i + 1) + " comes to rest at y = " + number_text(x[1]) +
                       " m, above the region; enlarge the region or reduce the count");
    }
    for (int k = 0; k < kDim; ++k) p.r[k][i] = x[k];
    grid.insert(i, x);
  }
}

std::string trim(const std::string& text) {
  const char* space = " \t\r\n";
  const size_t b = text.find_first_not_of(space);
  if (b == std::string::npos) return "";
  return text.substr(b, text.find_last_not_of(space) - b + 1);
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    fields.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

bool parse_number(const std::string& text, double& value) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && errno != ERANGE && std::isfinite(value);
}

// Reads placement method "file". Returns whether the file gave the velocities.
bool place_file(const Setup& s, Particles& p) {
  static const std::vector<std::string> kColumns = {"x", "y", "d", "vx", "vy", "omega"};
  const std::string expected = "x, y, d and optionally vx, vy (together) and omega";
  if (!s.placement.contains("path")) throw InputError("particles.placement.path: required for method \"file\"");
  const std::string path = s.placement["path"].get<std::string>();
  std::ifstream in(path);
  if (!in) throw InputError("particles.placement.path: cannot open " + path);

  std::array<int, 6> column{};  // index of x, y, d, vx, vy, omega in a row; -1: absent
  column.fill(-1);
  size_t columns = 0;
  bool have_header = false;
  struct Row {
    std::array<double, 6> value{};
    size_t line = 0;
  };
  std::vector<Row> rows;
  std::string text;
  for (size_t line = 1; std::getline(in, text); ++line) {
    text = trim(text);
    if (text.empty() || text[0] == '#') continue;
    const std::string at = path + ":" + std::to_string(line) + ": ";
    const std::vector<std::string> fields = split_csv(text);
    if (!have_header) {
      double unused = 0.0;
      if (parse_number(fields[0], unused)) {
        throw InputError(at + "expected a header row naming the columns (" + expected + "), got numbers");
      }
      for (size_t f = 0; f < fields.size(); ++f) {
        const auto it = std::find(kColumns.begin(), kColumns.end(), fields[f]);
        if (it == kColumns.end()) {
          throw InputError(at + "unknown column '" + fields[f] + "' (expected " + expected + ")");
        }
        const auto c = static_cast<size_t>(it - kColumns.begin());
        if (column[c] >= 0) throw InputError(at + "column '" + fields[f] + "' appears twice");
        column[c] = static_cast<int>(f);
      }
      for (size_t c = 0; c < 3; ++c) {
        if (column[c] < 0) throw InputError(at + "missing column '" + kColumns[c] + "' (expected " + expected + ")");
      }
      if ((column[3] < 0) != (column[4] < 0)) {
        throw InputError(at + "columns vx and vy go together (the header has only one of them)");
      }
      if (column[3] >= 0 && s.v_std > 0.0) {
        throw InputError("particles.initial_velocity.std: not used when the placement file " + path +
                         " gives the velocities (columns vx, vy); remove one of them");
      }
      columns = fields.size();
      have_header = true;
      continue;
    }
    if (fields.size() != columns) {
      throw InputError(at + "expected " + std::to_string(columns) + " columns as in the header, got " +
                       std::to_string(fields.size()));
    }
    Row row;
    row.line = line;
    for (size_t c = 0; c < kColumns.size(); ++c) {
      if (column[c] < 0) continue;
      const std::string& field = fields[static_cast<size_t>(column[c])];
      if (!parse_number(field, row.value[c])) {
        throw InputError(at + "column '" + kColumns[c] + "': expected a finite number, got '" + field + "'");
      }
    }
    if (!(row.value[2] > 0.0)) throw InputError(at + "column 'd': must be > 0 m, got " + number_text(row.value[2]));
    rows.push_back(row);
  }
  if (!have_header) throw InputError(path + ": empty; expected a header row naming the columns (" + expected + ")");
  if (rows.size() != s.count) {
    throw InputError(path + ": " + std::to_string(rows.size()) + " particles, but particles.count is " +
                     std::to_string(s.count));
  }

  const Box& domain = s.domain;
  const std::string domain_text = "[0, " + number_text(domain.hi[0]) + "] x [0, " + number_text(domain.hi[1]) + "] m";
  double d_max = 0.0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& row = rows[i];
    const double r = 0.5 * row.value[2];
    for (int k = 0; k < kDim; ++k) {
      const double x = row.value[k];
      const double tol = kFileOverlapTolerance * row.value[2];
      const bool inside = s.periodic[k] ? (x >= domain.lo[k] && x < domain.hi[k])
                                        : (x - r >= domain.lo[k] - tol && x + r <= domain.hi[k] + tol);
      if (!inside) {
        throw InputError(path + ":" + std::to_string(row.line) + ": the particle at (" + number_text(row.value[0]) +
                         ", " + number_text(row.value[1]) + ") with d = " + number_text(row.value[2]) +
                         " m is outside the domain " + domain_text);
      }
    }
    p.set_size(i, row.value[2], s.density);
    for (int k = 0; k < kDim; ++k) p.r[k][i] = row.value[k];
    if (column[3] >= 0) {
      p.v[0][i] = row.value[3];
      p.v[1][i] = row.value[4];
    }
    if (column[5] >= 0) p.w[kSpin - 1][i] = row.value[5];
    d_max = std::max(d_max, row.value[2]);
  }

  // Overlaps (touching is allowed: the file is the user's). A bed the engine wrote (settled.csv)
  // may overlap or cross a wall by round-off, which the engine itself tolerates up to
  // kFileOverlapTolerance of the sum of radii (of the diameter at a wall); beyond that it is refused.
  CellGrid grid(domain, s.periodic, d_max * (1.0 + 1e-6), rows.size());
  for (uint32_t i = 0; i < rows.size(); ++i) {
    const Vec x = position(p, i);
    uint32_t hit = 0;
    double distance = 0.0;
    const bool overlaps = grid.any_near(x, [&](uint32_t j) {
      const double contact = p.radius[i] + p.radius[j];
      const double allowed = contact * (1.0 - kFileOverlapTolerance);
      const double d2 = norm2(grid.separation(x, position(p, j)));
      if (d2 >= allowed * allowed) return false;
      hit = j;
      distance = std::sqrt(d2);
      return true;
    });
    if (overlaps) {
      throw InputError(path + ":" + std::to_string(rows[i].line) + ": the particle overlaps the one on line " +
                       std::to_string(rows[hit].line) + " (centre distance " + number_text(distance) +
                       " m < sum of radii " + number_text(p.radius[i] + p.radius[hit]) + " m)");
    }
    grid.insert(i, x);
  }
  return column[3] >= 0;
}

// Gaussian velocities with the mass-weighted mean removed: zero net momentum to round-off.
void initial_velocities(const Setup& s, Particles& p) {
  const size_t n = p.size();
  if (!(s.v_std > 0.0) || n == 0) return;
  for (size_t i = 0; i < n; ++i) {
    sdk::CounterRng rng(s.seed, kStreamVelocity, i);
    for (int k = 0; k < kDim; ++k) p.v[k][i] = s.v_std * rng.normal();
  }
  double total_mass = 0.0;
  for (size_t i = 0; i < n; ++i) total_mass += p.mass[i];
  const std::array<double, kDim> momentum = p.momentum();
  for (int k = 0; k < kDim; ++k) {
    const double mean = momentum[k] / total_mass;
    for (size_t i = 0; i < n; ++i) p.v[k][i] -= mean;
  }
}

}  // namespace

std::vector<double> sample_diameters(const nlohmann::json& resolved_case, const plugin::SizeDistribution& sizes) {
  const Setup s = read_setup(resolved_case);
  if (s.method == "file" || s.count == 0) return {};
  std::vector<double> d = sizes.sample(s.seed, kStreamDiameter, 0, s.count);
  for (size_t i = 0; i < d.size(); ++i) {
    if (!(d[i] > 0.0) || !std::isfinite(d[i])) {
      throw InputError("particles.size_distribution: sampled diameter " + std::to_string(i) + " is " + number_text(d[i]) +
                       ", expected a finite number > 0 m");
    }
  }
  return d;
}

void place_particles(const nlohmann::json& resolved_case, const plugin::SizeDistribution& sizes,
                     Particles& particles) {
  const Setup s = read_setup(resolved_case);
  particles = Particles{};
  particles.resize(s.count);
  bool velocities_given = false;
  if (s.method == "file") {
    velocities_given = place_file(s, particles);
  } else if (s.method == "random" || s.method == "lattice" || s.method == "deposit") {
    const std::vector<double> d = sample_diameters(resolved_case, sizes);
    for (size_t i = 0; i < d.size(); ++i) particles.set_size(i, d[i], s.density);
    if (s.method == "random") {
      place_random(s, particles);
    } else if (s.method == "lattice") {
      place_lattice(s, particles);
    } else {
      place_deposit(s, particles);
    }
  } else {
    throw InputError("particles.placement.method: must be \"random\", \"lattice\", \"deposit\" or \"file\", got \"" +
                     s.method + "\"");
  }
  if (!velocities_given) initial_velocities(s, particles);
}

void write_placement_csv(const Particles& particles, const std::filesystem::path& file) {
  std::ofstream out(file, std::ios::binary);
  out << "x,y,d,vx,vy,omega\n";
  char buf[160];
  for (size_t i = 0; i < particles.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", particles.r[0][i],
                  particles.r[1][i], particles.d[i], particles.v[0][i], particles.v[1][i],
                  particles.w[kSpin - 1][i]);
    out << buf;
  }
  out.flush();
  if (!out) throw RunError(file.string() + ": cannot write the particle file");
}

}  // namespace hsdpm
