// Validation of the bubble analysis on the paper's bubble case (configs/paper/bubble_uniform.json:
// 40,000 particles of 850 um, a 15 mm nozzle at 2.5 m/s into a bed at u_mf), run to t = 0.12 s with
// snapshots every 0.01 s: the bubble that forms over the jet against the 2D analogue of Davidson &
// Harrison's (1963) formation model (docs/plotting.md, "The Davidson-Harrison estimate in 2D"): a
// bubble fed at Q per unit depth whose centre accelerates under buoyancy with an added-mass
// coefficient of 1 rises as s = g t^2 / 4 above the nozzle and detaches when s reaches its radius,
// at t_d = (16 Q / (pi g^2))^(1/3) without leakage (earlier with it).
//
// Tolerance 30%: the model ignores the jet, the walls and the gas leaking into the bed, and is an
// order-of-magnitude anchor for a forming bubble, not a prediction to a few per cent. The window
// of 0.05 to 0.10 s in which the bubble must still be fed by the jet fits the case's seed 1
// (detached at 0.11 s); over seeds 1 to 3 it detaches at 0.10 to 0.11 s (docs/analysis.md). The run
// takes about two minutes, most of it settling the bed (label validation).
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run_dir.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kG = 9.81;
constexpr double kQ = 2.5 * 0.015;  // nozzle velocity times width: the gas per unit depth [m^2/s]

using cli_test::columns_of;

}  // namespace

class BubbleValidation : public cli_test::RunDirTest {};

TEST_F(BubbleValidation, JetBubbleRisesAsTheDavidsonHarrisonEstimate) {
  const fs::path run = dir_ / "run";
  ASSERT_EQ(hsdpm("run '" + std::string(HSDPM_SOURCE_DIR) + "/configs/paper/bubble_uniform.json' --out '" +
                  run.string() + "' --end-time 0.12 --set 'output.formats=[\"csv\",\"hdf5\"]'" +
                  " --set output.snapshot_interval=0.01"),
            0)
      << err();
  auto rows = columns_of(run / "bubbles.csv");
  auto tracks = columns_of(run / "bubble_tracks.csv");
  ASSERT_FALSE(tracks["track"].empty());
  // The bubble from the jet: the largest track that was ever a jet region.
  double main = 0.0, largest = 0.0;
  for (size_t k = 0; k < tracks["track"].size(); ++k)
    if (tracks["touched_jet"][k] == 1.0 && tracks["max_equivalent_diameter"][k] > largest) {
      largest = tracks["max_equivalent_diameter"][k];
      main = tracks["track"][k];
    }
  ASSERT_GT(main, 0.0);
  std::vector<double> t, y;
  double detached = -1.0;
  for (size_t k = 0; k < rows["track"].size(); ++k) {
    if (rows["track"][k] != main) continue;
    const double time = rows["time"][k];
    if (time > 0.05 - 1e-9 && time < 0.10 + 1e-9) {
      EXPECT_EQ(rows["touches_jet"][k], 1.0) << "still fed by the jet at t = " << time;
      t.push_back(time);
      y.push_back(rows["y"][k]);
    }
    if (detached < 0 && time > 0.05 && rows["touches_jet"][k] == 0.0) detached = time;
  }
  ASSERT_EQ(t.size(), 6u) << "t = 0.05, 0.06, ..., 0.10";
  // Its centre over [0.05, 0.10] s: the mean rise velocity (least squares) against the model's
  // (s(0.10) - s(0.05)) / 0.05 = 0.368 m/s, and the height above the nozzle at 0.10 s against
  // g t^2 / 4 = 24.5 mm.
  const double rise = cli_test::least_squares_slope(t, y), model_rise = kG / 4 * (0.10 * 0.10 - 0.05 * 0.05) / 0.05;
  EXPECT_NEAR(rise, model_rise, 0.3 * model_rise) << "rise velocity during formation";
  EXPECT_NEAR(y.back(), kG * 0.01 / 4, 0.3 * kG * 0.01 / 4) << "height above the nozzle at 0.1 s";
  // Detached (no longer a jet region) by 0.12 s, not before half the model's time without leakage.
  const double t_d = std::cbrt(16 * kQ / (kPi * kG * kG));
  EXPECT_GT(detached, 0.5 * t_d) << "t_d = " << t_d;
  EXPECT_LE(detached, 0.12 + 1e-9) << "t_d = " << t_d;
  std::printf("jet bubble: rise %.3f m/s (model %.3f), height at 0.1 s %.4f m (model %.4f), detached at %.2f s "
              "(model without leakage %.3f s)\n",
              rise, model_rise, y.back(), kG * 0.01 / 4, detached, t_d);
}
