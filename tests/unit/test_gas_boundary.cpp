// Bottom inflow of the gas phase: time tables (linear interpolation, first/last values held), jets
// replacing the background over their range with area weighting (the inflow rate of every jet is
// exact on any grid), and the ABI boundary struct the solver reads.
#include <gtest/gtest.h>

#include <numeric>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "hsdpm/gas/boundary.hpp"

using hsdpm::gas::GasGrid;
using hsdpm::gas::Inlet;
using hsdpm::gas::Jet;
using hsdpm::gas::TimeTable;
using json = nlohmann::json;

TEST(TimeTable, ConstantInterpolationAndHolds) {
  EXPECT_EQ(TimeTable(1.5).at(-1.0), 1.5);
  EXPECT_EQ(TimeTable(1.5).at(1e9), 1.5);
  const TimeTable t({{0.1, 1.0}, {0.3, 3.0}, {0.4, -1.0}});
  EXPECT_EQ(t.at(0.0), 1.0) << "first value held before the first time";
  EXPECT_EQ(t.at(0.1), 1.0);
  EXPECT_DOUBLE_EQ(t.at(0.2), 2.0);
  EXPECT_DOUBLE_EQ(t.at(0.15), 1.5);
  EXPECT_EQ(t.at(0.3), 3.0) << "exact at a node";
  EXPECT_NEAR(t.at(0.35), 1.0, 1e-14);
  EXPECT_EQ(t.at(0.4), -1.0);
  EXPECT_EQ(t.at(7.0), -1.0) << "last value held after the last time";
  const TimeTable single({{0.2, 4.0}});
  EXPECT_EQ(single.at(0.0), 4.0);
  EXPECT_EQ(single.at(1.0), 4.0);
  EXPECT_THROW(TimeTable({{0.2, 1.0}, {0.2, 2.0}}), std::invalid_argument);
  EXPECT_THROW(TimeTable(std::vector<std::pair<double, double>>{}), std::invalid_argument);
}

TEST(TimeTable, FromJson) {
  EXPECT_EQ(TimeTable::from_json(json(2.5)).at(3.0), 2.5);
  const TimeTable t = TimeTable::from_json(json::parse("[[0, 0], [0.2, 4]]"));
  EXPECT_DOUBLE_EQ(t.at(0.05), 1.0);
  EXPECT_EQ(t.at(0.5), 4.0);
}

TEST(InletVelocity, BackgroundOnEveryBottomFace) {
  const GasGrid g(15, 25, 0.15, 0.5, 1.0);
  Inlet inlet;
  inlet.background = TimeTable({{0.0, 0.0}, {1.0, 2.0}});
  const auto u = hsdpm::gas::inlet_velocity_at(0.25, g, inlet);
  ASSERT_EQ(u.size(), 15u);
  for (double v : u) EXPECT_DOUBLE_EQ(v, 0.5);
}

// A jet whose edges lie on face edges: exactly the faces whose centres lie in [x0, x1].
TEST(InletVelocity, AlignedJetReplacesTheBackgroundOnItsFaces) {
  const GasGrid g(10, 10, 0.1, 0.1, 1.0);  // dx = 0.01
  Inlet inlet;
  inlet.background = TimeTable(1.0);
  inlet.jets.push_back(Jet{0.03, 0.06, TimeTable({{0.0, 5.0}, {0.2, 5.0}, {0.2001, 0.0}})});
  auto u = hsdpm::gas::inlet_velocity_at(0.1, g, inlet);
  for (int i = 0; i < 10; ++i) {
    const bool inside = g.xc(i) >= 0.03 && g.xc(i) <= 0.06;
    EXPECT_DOUBLE_EQ(u[i], inside ? 5.0 : 1.0) << "face " << i;
  }
  EXPECT_EQ(u[3], 5.0);
  EXPECT_EQ(u[5], 5.0);
  // After the jet's table ends at 0: the jet's own value, 0, not the background.
  u = hsdpm::gas::inlet_velocity_at(0.3, g, inlet);
  EXPECT_DOUBLE_EQ(u[4], 0.0);
  EXPECT_DOUBLE_EQ(u[2], 1.0);
}

// Jets narrower than a cell or with edges inside cells: length-weighted, so the total inflow per
// unit depth, sum u_i dx, equals u_bg (W - sum L) + sum u_jet L exactly.
TEST(InletVelocity, UnalignedAndNarrowJetsAreAreaWeighted) {
  const GasGrid g(39, 60, 0.2, 0.3, 1.0);  // the jet case of the paper: dx = 5.128 mm
  Inlet inlet;
  inlet.background = TimeTable(0.5);
  inlet.jets.push_back(Jet{0.0925, 0.1075, TimeTable(2.5)});  // 15 mm central nozzle at 5 u_mf
  inlet.jets.push_back(Jet{0.0210, 0.0230, TimeTable(10.0)}); // 2 mm, inside one cell
  const auto u = hsdpm::gas::inlet_velocity_at(0.0, g, inlet);
  const double flow = std::accumulate(u.begin(), u.end(), 0.0) * g.dx();
  const double expected = 0.5 * (0.2 - 0.015 - 0.002) + 2.5 * 0.015 + 10.0 * 0.002;
  EXPECT_NEAR(flow, expected, 1e-15);
  // The narrow jet's face: background plus the jet's share of the face.
  const int k = static_cast<int>(0.022 / g.dx());
  ASSERT_LT(g.x_face(k), 0.0210);
  ASSERT_GT(g.x_face(k + 1), 0.0230);
  EXPECT_NEAR(u[k], 0.5 + (10.0 - 0.5) * 0.002 / g.dx(), 1e-13);
  EXPECT_DOUBLE_EQ(u[k - 1], 0.5);
  EXPECT_DOUBLE_EQ(u[k + 1], 0.5);
  // Faces 18 .. 20 meet the nozzle [92.5, 107.5] mm: 19 ([97.4, 102.6] mm) lies inside and gets
  // 2.5 exactly, 18 and 20 are partly covered and lie between; 17 and 21 keep the background.
  EXPECT_EQ(u[19], 2.5);
  EXPECT_NEAR(u[18], 0.5 + 2.0 * (g.x_face(19) - 0.0925) / g.dx(), 1e-13);
  EXPECT_NEAR(u[20], 0.5 + 2.0 * (0.1075 - g.x_face(20)) / g.dx(), 1e-13);
  EXPECT_GT(u[18], 0.5);
  EXPECT_LT(u[18], 2.5);
  EXPECT_DOUBLE_EQ(u[17], 0.5);
  EXPECT_DOUBLE_EQ(u[21], 0.5);
}

TEST(InletVelocity, FromResolvedCaseJson) {
  const json inlet = json::parse(R"({"velocity": [[0, 1], [0.1, 3]],
                                     "jets": [{"x": [0.04, 0.06], "velocity": [[0, 8], [0.1, 0]]}]})");
  const Inlet in = Inlet::from_json(inlet);
  ASSERT_EQ(in.jets.size(), 1u);
  const GasGrid g(10, 5, 0.1, 0.1, 1.0);
  const auto u = hsdpm::gas::inlet_velocity_at(0.05, g, in);
  EXPECT_DOUBLE_EQ(u[0], 2.0);
  EXPECT_DOUBLE_EQ(u[4], 4.0);
  EXPECT_DOUBLE_EQ(u[5], 4.0);
  EXPECT_DOUBLE_EQ(u[6], 2.0);
}

TEST(GasBoundary, AbiStructCarriesTheCaseAndTheInflowAtT) {
  const GasGrid g(4, 4, 0.04, 0.1, 1.0);
  hsdpm::gas::GasProperties props;
  props.walls = HSDPM_GAS_WALL_FREE_SLIP;
  props.viscosity = 2e-5;
  props.outlet_pressure = 1e5;
  props.molar_mass = 0.03;
  props.temperature = 300.0;
  props.gravity[0] = 0.1;
  props.gravity[1] = -9.0;
  Inlet inlet;
  inlet.background = TimeTable({{0.0, 0.0}, {1.0, 1.0}});
  hsdpm::gas::GasBoundary boundary(g, props, inlet);
  const hsdpm_gas_boundary& b = boundary.at(0.5);
  EXPECT_EQ(b.hdr.type, static_cast<uint32_t>(HSDPM_TYPE_GAS_BOUNDARY));
  EXPECT_EQ(b.hdr.size, sizeof(hsdpm_gas_boundary));
  EXPECT_EQ(b.walls, HSDPM_GAS_WALL_FREE_SLIP);
  EXPECT_EQ(b.viscosity, 2e-5);
  EXPECT_EQ(b.outlet_pressure, 1e5);
  EXPECT_EQ(b.molar_mass, 0.03);
  EXPECT_EQ(b.temperature, 300.0);
  EXPECT_EQ(b.gravity[0], 0.1);
  EXPECT_EQ(b.gravity[1], -9.0);
  ASSERT_EQ(b.inlet_v, boundary.inlet_v().data());
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(b.inlet_v[i], 0.5);
  boundary.at(0.75);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(b.inlet_v[i], 0.75) << "the same array, updated";
}
