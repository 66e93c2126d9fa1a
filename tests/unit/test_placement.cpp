// Checks the initial bed built by place_particles, because every run starts from it and the
// collision engine assumes no two bodies overlap at t = 0: random loose packing (count, no overlap
// by a brute-force pair check, inside the region or the walls, periodic wrap, determinism under the
// seed, polydisperse sizes from the real lognormal plugin, a 40,000-particle bed in well under a
// second, and impossible requests failing fast with a message naming particles.count); square and
// hexagonal lattices; the CSV file format (round trip and each error, with file and line); and the
// initial velocities (zero net momentum, the requested spread). Diameters are sampled through the
// built-in size-distribution plugins in HSDPM_TEST_PLUGIN_DIR.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "hsdpm/config/case.hpp"
#include "hsdpm/error.hpp"
#include "hsdpm/particles/placement.hpp"
#include "hsdpm/plugin/models.hpp"
#include "hsdpm/plugin/registry.hpp"

namespace {

namespace fs = std::filesystem;
using hsdpm::InputError;
using hsdpm::Particles;
using json = nlohmann::json;

hsdpm::plugin::Registry& registry() {
  static hsdpm::plugin::Registry r(std::vector<fs::path>{HSDPM_TEST_PLUGIN_DIR});
  return r;
}

hsdpm::plugin::SizeDistribution size_distribution(const std::string& name, const json& params) {
  const hsdpm::plugin::ModelEntry* entry = registry().find(HSDPM_KIND_SIZE_DISTRIBUTION, name);
  if (entry == nullptr) throw std::runtime_error("no size distribution '" + name + "' in " HSDPM_TEST_PLUGIN_DIR);
  return hsdpm::plugin::SizeDistribution(*entry, params);
}

hsdpm::plugin::SizeDistribution uniform(double d) { return size_distribution("uniform", {{"diameter", d}}); }

hsdpm::plugin::SizeDistribution lognormal() {
  return size_distribution("lognormal", {{"count_median_diameter", 0.004}, {"sigma", 0.001}});
}

// A resolved case by hand, with only the keys place_particles reads.
json make_case(size_t count, double width, double height, json placement = {{"method", "random"}},
               double v_std = 0.0, uint64_t seed = 1) {
  return {{"domain", {{"width", width}, {"height", height}, {"periodic", {false, false}}}},
          {"particles",
           {{"count", count},
            {"density", 2500.0},
            {"seed", seed},
            {"placement", placement},
            {"initial_velocity", {{"std", v_std}}}}}};
}

Particles place(const json& c, const hsdpm::plugin::SizeDistribution& sizes) {
  Particles p;
  hsdpm::place_particles(c, sizes, p);
  return p;
}

std::string error_of(const json& c, const hsdpm::plugin::SizeDistribution& sizes) {
  try {
    place(c, sizes);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Brute force over all pairs: the first overlapping or touching pair, as "i j", or "" if none.
// With a periodic x of length `period_x` (> 0) the minimum image is used.
std::string first_overlap(const Particles& p, double period_x = 0.0) {
  for (size_t i = 0; i < p.size(); ++i) {
    for (size_t j = i + 1; j < p.size(); ++j) {
      double dx = p.r[0][i] - p.r[0][j];
      if (period_x > 0) dx -= period_x * std::round(dx / period_x);
      const double dy = p.r[1][i] - p.r[1][j];
      const double contact = p.radius[i] + p.radius[j];
      if (dx * dx + dy * dy <= contact * contact) return std::to_string(i) + " " + std::to_string(j);
    }
  }
  return "";
}

// The same check for large beds: sweep over x-sorted centres (pairs closer than one largest
// diameter in x only), O(N) for a loose bed.
std::string first_overlap_sweep(const Particles& p) {
  std::vector<size_t> order(p.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return p.r[0][a] < p.r[0][b]; });
  const double d_max = p.largest_diameter();
  for (size_t a = 0; a < order.size(); ++a) {
    const size_t i = order[a];
    for (size_t b = a + 1; b < order.size() && p.r[0][order[b]] - p.r[0][i] < d_max; ++b) {
      const size_t j = order[b];
      const double dx = p.r[0][i] - p.r[0][j], dy = p.r[1][i] - p.r[1][j];
      const double contact = p.radius[i] + p.radius[j];
      if (dx * dx + dy * dy <= contact * contact) return std::to_string(i) + " " + std::to_string(j);
    }
  }
  return "";
}

// Index of the first particle not wholly inside [x0, x1] x [y0, y1], or -1.
long first_outside(const Particles& p, double x0, double y0, double x1, double y1) {
  for (size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i];
    if (p.r[0][i] - r < x0 || p.r[0][i] + r > x1 || p.r[1][i] - r < y0 || p.r[1][i] + r > y1) {
      return static_cast<long>(i);
    }
  }
  return -1;
}

// --- random sequential deposition ------------------------------------------------------------

// Whether disk i of a deposited bed is held against gravity by what it touches (gap below
// `touch` of the sum of radii, of the radius at a wall or the floor): the floor, or a disk and a
// wall, or two disks whose contact normals have the upward vertical between them; plus the disk
// may be wedged (then two disks on one side, both below its centre, and neither lets it roll).
// Returns "" or what is wrong.
std::string unsupported(const Particles& p, size_t i, double x0, double x1, double y0, double touch) {
  const double r = p.radius[i];
  if (p.r[1][i] - r - y0 < touch * r) return "";
  std::vector<std::array<double, 2>> normals;
  if (p.r[0][i] - r - x0 < touch * r) normals.push_back({1.0, 0.0});
  if (x1 - p.r[0][i] - r < touch * r) normals.push_back({-1.0, 0.0});
  for (size_t j = 0; j < p.size(); ++j) {
    if (j == i) continue;
    const double dx = p.r[0][i] - p.r[0][j], dy = p.r[1][i] - p.r[1][j];
    const double contact = p.radius[i] + p.radius[j];
    const double dist = std::hypot(dx, dy);
    if (dist - contact < touch * contact) normals.push_back({dx / dist, dy / dist});
  }
  for (size_t a = 0; a < normals.size(); ++a) {
    for (size_t b = a + 1; b < normals.size(); ++b) {
      const auto& u = normals[a];
      const auto& v = normals[b];
      const double uv = u[0] * v[1] - u[1] * v[0];
      if (uv == 0.0) continue;
      if (-v[0] / uv >= -1e-9 && u[0] / uv >= -1e-9) return "";
    }
  }
  return "disk " + std::to_string(i) + " at (" + std::to_string(p.r[0][i]) + ", " + std::to_string(p.r[1][i]) + ") has " +
         std::to_string(normals.size()) + " contacts and no stable pair";
}

json deposit(json region = nullptr) {
  json placement = {{"method", "deposit"}};
  if (!region.is_null()) placement["region"] = region;
  return placement;
}

// Solids area fraction of the disk centres in [y0, y1] over a width w.
double band_fraction(const Particles& p, double w, double y0, double y1) {
  double area = 0.0;
  for (size_t i = 0; i < p.size(); ++i) {
    if (p.r[1][i] >= y0 && p.r[1][i] < y1) area += M_PI * p.radius[i] * p.radius[i];
  }
  return area / (w * (y1 - y0));
}

TEST(DepositPlacement, EveryDiskRestsOnTheFloorAWallOrTwoDisksWithoutOverlap) {
  // The small bubble bed of tests/cli/test_settle.cpp: 2,000 x 850 um in 0.04 m.
  const Particles p = place(make_case(2000, 0.04, 0.08, deposit()), uniform(850e-6));
  ASSERT_EQ(p.size(), 2000u);
  EXPECT_EQ(first_overlap(p), "");
  EXPECT_EQ(first_outside(p, 0, 0, 0.04, 0.08), -1);
  size_t on_floor = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(unsupported(p, i, 0.0, 0.04, 0.0, 1e-6), "");
    on_floor += p.r[1][i] - p.radius[i] < 1e-6 * p.radius[i];
    ASSERT_EQ(p.v[0][i], 0.0);
    ASSERT_EQ(p.v[1][i], 0.0);
  }
  // A dense bed: its lowest row is nearly full (47 disks fit side by side), the packing in the
  // body of the bed is that of 2D random sequential deposition with rolling (about 0.82 for equal
  // disks; docs/model.md), and its top, about 2,000 / (0.04 m x 0.82) disk areas, near 3.3 cm.
  EXPECT_GE(on_floor, 30u);
  const double fraction = band_fraction(p, 0.04, 0.002, 0.02);
  EXPECT_GT(fraction, 0.78);
  EXPECT_LT(fraction, hsdpm::kDensestDiskPacking);
  const double top = *std::max_element(p.r[1].begin(), p.r[1].end());
  EXPECT_GT(top, 0.028);
  EXPECT_LT(top, 0.038);
}

TEST(DepositPlacement, PolydisperseBedHonoursTheRegionAndTheSeed) {
  json region = {{0.01, 0.02}, {0.14, 0.4}};
  const auto sizes = lognormal();
  const Particles a = place(make_case(1500, 0.15, 0.5, deposit(region)), sizes);
  EXPECT_EQ(a.d, sizes.sample(1, 0, 0, 1500));
  EXPECT_EQ(first_overlap(a), "");
  EXPECT_EQ(first_outside(a, 0.01, 0.02, 0.14, 0.5), -1);
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(unsupported(a, i, 0.01, 0.14, 0.02, 1e-6), "");
  const Particles b = place(make_case(1500, 0.15, 0.5, deposit(region)), sizes);
  EXPECT_EQ(a.r[0], b.r[0]);  // bit for bit
  EXPECT_EQ(a.r[1], b.r[1]);
  const Particles c = place(make_case(1500, 0.15, 0.5, deposit(region), 0.0, 2), sizes);
  EXPECT_NE(a.r[0], c.r[0]);
}

TEST(DepositPlacement, FortyThousandSmallParticlesAreFast) {
  // The paper's bubble bed: 40,000 x 850 um in 0.2 m. O(N): a fraction of a second in a Release build.
  const auto t0 = std::chrono::steady_clock::now();
  const Particles p = place(make_case(40000, 0.2, 0.3, deposit()), uniform(850e-6));
  const double t = seconds_since(t0);
  std::printf("[ info ] 40,000 x 850 um deposited in %.4f s, top %.4f m\n", t,
              *std::max_element(p.r[1].begin(), p.r[1].end()));
  EXPECT_LT(t, 5.0);
  EXPECT_EQ(first_overlap_sweep(p), "");
  EXPECT_EQ(first_outside(p, 0, 0, 0.2, 0.3), -1);
}

TEST(DepositPlacement, ImpossibleRequestsAreClearErrors) {
  // More than fit below the region's top.
  std::string message = error_of(make_case(4000, 0.04, 0.08, deposit({{0, 0}, {0.04, 0.05}})), uniform(850e-6));
  EXPECT_EQ(message.rfind("particles.count: 4000 particles do not fit in the region", 0), 0u) << message;
  // A periodic direction (no walls) and gravity not along -y.
  json c = make_case(100, 0.04, 0.08, deposit());
  c["domain"]["periodic"] = {true, false};
  message = error_of(c, uniform(850e-6));
  EXPECT_NE(message.find("particles.placement.method: \"deposit\" needs walls"), std::string::npos) << message;
  c = make_case(100, 0.04, 0.08, deposit());
  c["gravity"] = {1.0, -9.81};
  message = error_of(c, uniform(850e-6));
  EXPECT_NE(message.find("gravity, which must point along -y"), std::string::npos) << message;
  message = error_of(make_case(10, 0.04, 0.08, deposit({{0, 0}, {0.0005, 0.05}})), uniform(850e-6));
  EXPECT_NE(message.find("particles.placement.region"), std::string::npos) << message;
}

// --- random loose packing ---------------------------------------------------------------------

TEST(RandomPlacement, SlugBedHasEveryParticleInsideAndNoOverlap) {
  // The paper's slugging bed: 2400 x 4 mm in 0.15 x 0.5 m (area fraction 0.17).
  const auto t0 = std::chrono::steady_clock::now();
  const Particles p = place(make_case(2400, 0.15, 0.5), uniform(0.004));
  std::printf("[ info ] 2400 x 4 mm placed in %.4f s\n", seconds_since(t0));
  ASSERT_EQ(p.size(), 2400u);
  EXPECT_EQ(first_overlap(p), "");
  EXPECT_EQ(first_outside(p, 0, 0, 0.15, 0.5), -1);
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(p.d[i], 0.004);
    ASSERT_EQ(p.v[0][i], 0.0);
    ASSERT_EQ(p.v[1][i], 0.0);
    ASSERT_EQ(p.w[0][i], 0.0);
    ASSERT_EQ(p.t_local[i], 0.0);
    ASSERT_EQ(p.t_last_collision[i], -INFINITY);
  }
}

TEST(RandomPlacement, HonoursTheRegion) {
  json placement = {{"method", "random"}, {"region", {{0.02, 0.1}, {0.1, 0.3}}}};
  const Particles p = place(make_case(500, 0.15, 0.5, placement), uniform(0.004));
  EXPECT_EQ(first_outside(p, 0.02, 0.1, 0.1, 0.3), -1);
  EXPECT_EQ(first_overlap(p), "");
}

TEST(RandomPlacement, SameSeedSameBedOtherSeedOtherBed) {
  const auto sizes = uniform(0.004);
  const Particles a = place(make_case(2400, 0.15, 0.5), sizes);
  const Particles b = place(make_case(2400, 0.15, 0.5), sizes);
  const Particles c = place(make_case(2400, 0.15, 0.5, {{"method", "random"}}, 0.0, 2), sizes);
  EXPECT_EQ(a.r[0], b.r[0]);  // bit for bit
  EXPECT_EQ(a.r[1], b.r[1]);
  size_t same = 0;
  for (size_t i = 0; i < a.size(); ++i) same += a.r[0][i] == c.r[0][i] && a.r[1][i] == c.r[1][i];
  EXPECT_EQ(same, 0u);
}

TEST(RandomPlacement, PolydisperseLognormalBed) {
  const auto sizes = lognormal();
  const Particles p = place(make_case(2400, 0.15, 0.5), sizes);
  ASSERT_EQ(p.size(), 2400u);
  // The diameters are the plugin's draws (seed, stream 0, index i), in particle order.
  EXPECT_EQ(p.d, sizes.sample(1, 0, 0, 2400));
  const auto [lo, hi] = std::minmax_element(p.d.begin(), p.d.end());
  EXPECT_GT(*hi / *lo, 1.5) << "expected a spread of sizes in [3, 5] mm";
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_NEAR(p.mass[i], 2500.0 * M_PI * std::pow(p.d[i], 3) / 6.0, 1e-14 * p.mass[i]);
  }
  EXPECT_EQ(first_overlap(p), "");
  EXPECT_EQ(first_outside(p, 0, 0, 0.15, 0.5), -1);
}

TEST(RandomPlacement, FortyThousandSmallParticlesAreFast) {
  // 40,000 x 850 um in 0.2 x 0.3 m: area fraction 0.38. Only finishing is asserted; the time is
  // printed (the design target is well under a second in a Release build).
  const auto t0 = std::chrono::steady_clock::now();
  const Particles p = place(make_case(40000, 0.2, 0.3), uniform(850e-6));
  const double t = seconds_since(t0);
  std::printf("[ info ] 40,000 x 850 um placed in %.4f s\n", t);
  ASSERT_EQ(p.size(), 40000u);
  EXPECT_EQ(first_overlap_sweep(p), "");
  EXPECT_EQ(first_outside(p, 0, 0, 0.2, 0.3), -1);
}

TEST(RandomPlacement, MoreThanTheDensestPackingFailsAtOnce) {
  // 10,000 x 4 mm in 0.15 x 0.5 m: area fraction 1.68 > 0.9069.
  const auto t0 = std::chrono::steady_clock::now();
  const std::string message = error_of(make_case(10000, 0.15, 0.5), uniform(0.004));
  EXPECT_LT(seconds_since(t0), 1.0);
  EXPECT_EQ(message.rfind("particles.count: 10000 particles", 0), 0u) << message;
  EXPECT_NE(message.find("0.9069"), std::string::npos) << message;
  EXPECT_NE(message.find("enlarge the region or reduce the count"), std::string::npos) << message;
}

TEST(RandomPlacement, MoreThanRandomPackingJamsFailsWithTheTries) {
  // 4200 x 4 mm in 0.15 x 0.5 m: area fraction 0.70, below hexagonal packing but above the ~0.55
  // at which random sequential addition jams: a bounded search, then the particles.count message.
  const auto t0 = std::chrono::steady_clock::now();
  const std::string message = error_of(make_case(4200, 0.15, 0.5), uniform(0.004));
  std::printf("[ info ] jammed request refused in %.4f s\n", seconds_since(t0));
  EXPECT_EQ(message.rfind("particles.count: could not place particle ", 0), 0u) << message;
  EXPECT_NE(message.find(" of 4200 without overlap in the region [[0,0],[0.15,0.5]] after 10000 tries "
                         "(area fraction so far 0."),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("); enlarge the region or reduce the count"), std::string::npos) << message;
}

TEST(RandomPlacement, RegionNarrowerThanAParticleIsRefused) {
  json placement = {{"method", "random"}, {"region", {{0.0, 0.0}, {0.003, 0.5}}}};
  const std::string message = error_of(make_case(1, 0.15, 0.5, placement), uniform(0.004));
  EXPECT_EQ(message.rfind("particles.placement.region: [[0,0],[0.003,0.5]] is not wider in x", 0), 0u) << message;
}

TEST(RandomPlacement, PeriodicDirectionHasNoWalls) {
  json c = make_case(2400, 0.15, 0.5);
  c["domain"]["periodic"] = {true, false};
  const Particles p = place(c, uniform(0.004));
  size_t across = 0;  // disks crossing x = 0 or x = width
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_GE(p.r[0][i], 0.0);
    ASSERT_LT(p.r[0][i], 0.15);
    ASSERT_GE(p.r[1][i] - p.radius[i], 0.0);
    ASSERT_LE(p.r[1][i] + p.radius[i], 0.5);
    across += p.r[0][i] < p.radius[i] || p.r[0][i] > 0.15 - p.radius[i];
  }
  EXPECT_GT(across, 0u) << "about 2.7% of the centres lie within one radius of the periodic edges";
  EXPECT_EQ(first_overlap(p, 0.15), "") << "minimum image";
}

TEST(RandomPlacement, NoParticlesIsAnEmptyBed) {
  const Particles p = place(make_case(0, 0.15, 0.5, {{"method", "random"}}, 0.5), uniform(0.004));
  EXPECT_EQ(p.size(), 0u);
}

TEST(RandomPlacement, WorksOnACaseResolvedByTheConfigLayer) {
  // The region default ("the whole domain") and the other defaults come from check_case.
  json doc = json::parse(R"({
    "domain": {"width": 0.15, "height": 0.5},
    "time": {"end": 1.0},
    "particles": {"count": 300, "density": 2500, "initial_velocity": {"std": 0.1},
                  "size_distribution": {"plugin": "uniform", "params": {"diameter": 0.004}}},
    "collisions": {"particle_particle": {"plugin": "wang_mason"}, "particle_wall": {"plugin": "wang_mason"}}
  })");
  const auto loaded = hsdpm::config::resolve_case(doc, "/cases", [](const std::string&, json&, const std::string&) {});
  const Particles p = place(loaded.resolved, uniform(0.004));
  EXPECT_EQ(p.size(), 300u);
  EXPECT_EQ(first_overlap(p), "");
  EXPECT_EQ(first_outside(p, 0, 0, 0.15, 0.5), -1);
  EXPECT_GT(p.granular_temperature(), 0.0);
}

// --- lattice ----------------------------------------------------------------------------------

TEST(LatticePlacement, SquareRowsFromTheBottomLeftCorner) {
  const double d = 0.004, s = 1.01 * d;  // default spacing
  json placement = {{"method", "lattice"}, {"arrangement", "square"}, {"spacing", nullptr}};
  const Particles p = place(make_case(100, 0.15, 0.5, placement), uniform(d));
  // Sites per row: floor((0.15 - d) / s) + 1 = 37.
  const size_t per_row = 37;
  // The sites sit one radius plus the 1e-9 relative wall margin (2e-12 m) in from the corner.
  const double tol = 1e-11;
  for (size_t i = 0; i < p.size(); ++i) {
    const double col = static_cast<double>(i % per_row), row = static_cast<double>(i / per_row);
    ASSERT_NEAR(p.r[0][i], d / 2 + col * s, tol) << i;
    ASSERT_NEAR(p.r[1][i], d / 2 + row * s, tol) << i;
  }
  EXPECT_EQ(first_overlap(p), "");
  EXPECT_EQ(first_outside(p, 0, 0, 0.15, 0.5), -1);
}

TEST(LatticePlacement, HexagonalRowsAreShiftedAndCloser) {
  const double d = 0.004, s = 0.005;
  json placement = {{"method", "lattice"}, {"arrangement", "hexagonal"}, {"spacing", s},
                    {"region", {{0.01, 0.02}, {0.1, 0.4}}}};
  const Particles p = place(make_case(200, 0.15, 0.5, placement), uniform(d));
  ASSERT_EQ(p.size(), 200u);
  // Even rows: floor((0.09 - d) / s) + 1 = 18 sites; odd rows (shifted s/2): floor((0.086 - s/2) / s) + 1 = 17.
  const double tol = 1e-11;  // as for the square lattice: the 2e-12 m wall margin
  EXPECT_NEAR(p.r[0][0], 0.01 + d / 2, tol);
  EXPECT_NEAR(p.r[1][0], 0.02 + d / 2, tol);
  EXPECT_NEAR(p.r[0][17], 0.01 + d / 2 + 17 * s, tol);
  EXPECT_NEAR(p.r[0][18], 0.01 + d / 2 + s / 2, tol) << "odd rows shifted by half a spacing";
  EXPECT_NEAR(p.r[1][18], 0.02 + d / 2 + s * std::sqrt(3.0) / 2, tol) << "rows 0.866 spacing apart";
  EXPECT_NEAR(p.r[0][34], p.r[0][18] + 16 * s, tol);
  EXPECT_NEAR(p.r[0][35], p.r[0][0], tol) << "row 2 starts like row 0";
  EXPECT_NEAR(p.r[1][35], p.r[1][0] + s * std::sqrt(3.0), tol);
  // Every site's nearest neighbour is exactly one spacing away.
  double nearest = INFINITY;
  for (size_t i = 0; i < p.size(); ++i) {
    for (size_t j = i + 1; j < p.size(); ++j) {
      nearest = std::min(nearest, std::hypot(p.r[0][i] - p.r[0][j], p.r[1][i] - p.r[1][j]));
    }
  }
  EXPECT_NEAR(nearest, s, 1e-12);
  EXPECT_EQ(first_outside(p, 0.01, 0.02, 0.1, 0.4), -1);
}

TEST(LatticePlacement, PolydisperseSitesFitTheLargestParticle) {
  const auto sizes = lognormal();
  const Particles p = place(make_case(1000, 0.15, 0.5, {{"method", "lattice"}}), sizes);
  EXPECT_EQ(first_overlap(p), "");
  EXPECT_EQ(first_outside(p, 0, 0, 0.15, 0.5), -1);
}

TEST(LatticePlacement, TooManyParticlesNameTheCountAndTheSites) {
  // Square lattice of 1.01 x 4 mm in 0.15 x 0.5: 37 x 123 = 4551 sites.
  const std::string message =
      error_of(make_case(4552, 0.15, 0.5, {{"method", "lattice"}, {"arrangement", "square"}}), uniform(0.004));
  EXPECT_EQ(message, "particles.count: 4552 particles do not fit on the square lattice of spacing 0.00404 m "
                     "in the region [[0,0],[0.15,0.5]]: it has 4551 sites; enlarge the region, reduce the "
                     "spacing or reduce the count");
  EXPECT_EQ(place(make_case(4551, 0.15, 0.5, {{"method", "lattice"}}), uniform(0.004)).size(), 4551u);
}

TEST(LatticePlacement, SpacingBelowTheDiameterIsRefused) {
  const std::string message =
      error_of(make_case(10, 0.15, 0.5, {{"method", "lattice"}, {"spacing", 0.003}}), uniform(0.004));
  EXPECT_EQ(message.rfind("particles.placement.spacing: 0.003 m is not larger than the largest particle "
                          "diameter 0.004 m", 0),
            0u)
      << message;
}

// --- file -------------------------------------------------------------------------------------

class FilePlacement : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hsdpm_unit_placement_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text) {
    const fs::path file = dir_ / "particles.csv";
    std::ofstream(file, std::ios::binary) << text;
    return file.string();
  }
  static json file_case(const std::string& path, size_t count, double v_std = 0.0) {
    return make_case(count, 0.15, 0.5, {{"method", "file"}, {"path", path}}, v_std);
  }
  std::string error(const std::string& text, size_t count, double v_std = 0.0) {
    return error_of(file_case(write(text), count, v_std), uniform(0.004));
  }

  fs::path dir_;
};

TEST_F(FilePlacement, RoundTripIsExact) {
  const auto sizes = lognormal();
  const Particles a = place(make_case(500, 0.15, 0.5, {{"method", "random"}}, 0.3), sizes);
  Particles with_spin = a;
  for (size_t i = 0; i < a.size(); ++i) with_spin.w[0][i] = 10.0 * static_cast<double>(i) - 2000.0;
  const fs::path file = dir_ / "bed.csv";
  hsdpm::write_placement_csv(with_spin, file);
  const Particles b = place(file_case(file.string(), 500), uniform(0.001));  // sizes unused
  EXPECT_EQ(b.r, with_spin.r);
  EXPECT_EQ(b.v, with_spin.v);
  EXPECT_EQ(b.w, with_spin.w);
  EXPECT_EQ(b.d, with_spin.d);
  EXPECT_EQ(b.mass, with_spin.mass);
  EXPECT_EQ(b.inv_inertia, with_spin.inv_inertia);
  for (size_t i = 0; i < b.size(); ++i) ASSERT_EQ(b.t_last_collision[i], -INFINITY);
}

TEST_F(FilePlacement, OptionalColumnsAnyOrderCommentsAndBlankLines) {
  const std::string path = write("# a hand-made bed\n d , y,x\n\n0.004, 0.01, 0.02\r\n0.002,0.02,0.03\n# end\n");
  Particles p = place(file_case(path, 2), uniform(0.001));
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p.r[0][0], 0.02);
  EXPECT_EQ(p.r[1][0], 0.01);
  EXPECT_EQ(p.d[0], 0.004);
  EXPECT_EQ(p.d[1], 0.002);
  EXPECT_EQ(p.v[0][1], 0.0);
  EXPECT_EQ(p.w[0][1], 0.0);
  // Without velocity columns the case's initial_velocity applies.
  p = place(file_case(path, 2, 0.5), uniform(0.001));
  EXPECT_NE(p.v[0][0], 0.0);
  EXPECT_NEAR(p.momentum()[0], 0.0, 1e-12 * p.mass[0]);
}

TEST_F(FilePlacement, EachErrorNamesTheFileAndLine) {
  const std::string f = (dir_ / "particles.csv").string();
  EXPECT_EQ(error_of(file_case((dir_ / "none.csv").string(), 1), uniform(0.004)),
            "particles.placement.path: cannot open " + (dir_ / "none.csv").string());
  EXPECT_EQ(error("", 1), f + ": empty; expected a header row naming the columns (x, y, d and optionally "
                              "vx, vy (together) and omega)");
  EXPECT_EQ(error("0.01,0.01,0.004\n", 1),
            f + ":1: expected a header row naming the columns (x, y, d and optionally vx, vy (together) "
                "and omega), got numbers");
  EXPECT_EQ(error("x,y\n0.01,0.01\n", 1),
            f + ":1: missing column 'd' (expected x, y, d and optionally vx, vy (together) and omega)");
  EXPECT_EQ(error("x,y,d,z\n", 1),
            f + ":1: unknown column 'z' (expected x, y, d and optionally vx, vy (together) and omega)");
  EXPECT_EQ(error("x,y,d,x\n", 1), f + ":1: column 'x' appears twice");
  EXPECT_EQ(error("x,y,d,vx\n", 1), f + ":1: columns vx and vy go together (the header has only one of them)");
  EXPECT_EQ(error("x,y,d\n0.01,0.01,0.004\n0.05,abc,0.004\n", 2),
            f + ":3: column 'y': expected a finite number, got 'abc'");
  EXPECT_EQ(error("x,y,d\n0.01,0.01,0.004\n0.05,,0.004\n", 2), f + ":3: column 'y': expected a finite number, got ''");
  EXPECT_EQ(error("x,y,d\n0.01,0.01,0.004\n\n0.05,0.01\n", 2), f + ":4: expected 3 columns as in the header, got 2");
  EXPECT_EQ(error("x,y,d\n0.01,0.01,-0.004\n", 1), f + ":2: column 'd': must be > 0 m, got -0.004");
  EXPECT_EQ(error("x,y,d\n0.01,0.01,0.004\n", 2), f + ": 1 particles, but particles.count is 2");
  EXPECT_EQ(error("x,y,d\n0.01,0.01,0.004\n0.05,0.01,0.004\n0.053,0.011,0.004\n", 3),
            f + ":4: the particle overlaps the one on line 3 (centre distance 0.00316228 m < sum of radii 0.004 m)");
  EXPECT_EQ(error("x,y,d\n0.01,0.01,0.004\n0.149,0.01,0.004\n", 2),
            f + ":3: the particle at (0.149, 0.01) with d = 0.004 m is outside the domain [0, 0.15] x [0, 0.5] m");
  EXPECT_EQ(error("x,y,d,vx,vy\n0.01,0.01,0.004,1,0\n", 1, 0.1),
            "particles.initial_velocity.std: not used when the placement file " + f +
                " gives the velocities (columns vx, vy); remove one of them");
}

TEST_F(FilePlacement, TouchingIsAllowedAndPeriodicImagesAreChecked) {
  // Touching (distance = sum of radii exactly: binary fractions, no rounding) is not an overlap.
  EXPECT_EQ(place(file_case(write("x,y,d\n0.0078125,0.01,0.00390625\n0.01171875,0.01,0.00390625\n"), 2),
                  uniform(0.004)).size(),
            2u);
  // In a periodic x, a disk may cross x = 0 but must not overlap the image of one near x = width.
  json c = file_case(write("x,y,d\n0.001,0.01,0.004\n0.148,0.01,0.004\n"), 2);
  c["domain"]["periodic"] = {true, false};
  const std::string message = error_of(c, uniform(0.004));
  EXPECT_NE(message.find(":3: the particle overlaps the one on line 2"), std::string::npos) << message;
}

TEST_F(FilePlacement, RoundOffOverlapOfAnEngineBedIsAcceptedARealOneIsNot) {
  // A settled.csv holds the engine's state, whose pairs may overlap by round-off up to the engine's
  // tolerance, 1e-9 of the sum of radii (kOverlapTolerance, engine_primitives.hpp). d = 4 mm: sum of radii 4 mm,
  // so centres 4 mm (1 - 5e-10) apart (2 pm overlap) are accepted, 4 mm (1 - 1e-8) apart refused.
  const auto bed = [](double x0, double x1) {
    std::ostringstream text;
    text.precision(17);
    text << "x,y,d\n" << x0 << ",0.01,0.004\n";
    if (x1 > 0.0) text << x1 << ",0.01,0.004\n";
    return text.str();
  };
  const Particles p = place(file_case(write(bed(0.01, 0.014 - 0.004 * 5e-10)), 2), uniform(0.004));
  EXPECT_EQ(p.size(), 2u);
  const std::string message = error(bed(0.01, 0.014 - 0.004 * 1e-8), 2);
  EXPECT_NE(message.find(":3: the particle overlaps the one on line 2 (centre distance"), std::string::npos) << message;
  // The same at a wall (relative to the diameter): through the wall by 5e-10 d is in, by 1e-8 d out.
  EXPECT_EQ(place(file_case(write(bed(0.002 - 0.004 * 5e-10, 0.0)), 1), uniform(0.004)).size(), 1u);
  EXPECT_NE(error(bed(0.002 - 0.004 * 1e-8, 0.0), 1).find(":2: the particle at"), std::string::npos);
}

// --- initial velocities -----------------------------------------------------------------------

TEST(InitialVelocity, ZeroNetMomentumAndTheRequestedSpread) {
  // 40,000 polydisperse particles (mass-weighted mean matters) on a lattice in a 1 x 1.1 m box.
  // Momentum: the residual is the rounding of sums of N terms, typically sqrt(N) eps ~ 2e-14 of
  // sum m|v|, so 1e-12 is a 50x margin. Spread: the relative standard error of a sample std is
  // 1 / sqrt(2N) = 0.35%, so 3% is over 8 standard errors.
  const size_t n = 40000;
  const double v_std = 0.25;
  const Particles p = place(make_case(n, 1.0, 1.1, {{"method", "lattice"}}, v_std), lognormal());
  ASSERT_EQ(p.size(), n);
  const auto mom = p.momentum();
  for (int k = 0; k < hsdpm::kDim; ++k) {
    double scale = 0.0, sum = 0.0, sum2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
      scale += p.mass[i] * std::abs(p.v[k][i]);
      sum += p.v[k][i];
      sum2 += p.v[k][i] * p.v[k][i];
    }
    EXPECT_LE(std::abs(mom[k]), 1e-12 * scale) << "component " << k;
    const double mean = sum / n;
    const double std = std::sqrt(sum2 / n - mean * mean);
    EXPECT_NEAR(std, v_std, 0.03 * v_std) << "component " << k;
  }
  for (size_t i = 0; i < n; ++i) {
    ASSERT_EQ(p.w[0][i], 0.0);
    ASSERT_EQ(p.t_local[i], 0.0);
  }
  // Deterministic: the same seed gives the same velocities.
  const Particles q = place(make_case(n, 1.0, 1.1, {{"method", "lattice"}}, v_std), lognormal());
  EXPECT_EQ(p.v, q.v);
}

TEST(InitialVelocity, ZeroStdMeansAtRest) {
  const Particles p = place(make_case(100, 0.15, 0.5, {{"method", "random"}}, 0.0), uniform(0.004));
  for (size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(p.v[0][i], 0.0);
    ASSERT_EQ(p.v[1][i], 0.0);
  }
  EXPECT_EQ(p.kinetic_energy_translational(), 0.0);
}

}  // namespace
