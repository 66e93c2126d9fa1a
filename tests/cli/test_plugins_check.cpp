// `hsdpm plugins check` and `hsdpm plugins eval` end to end, as a plugin author runs them: built-in
// plugins pass; misbehaving plain-C fixtures (tests/fixture-plugins/check_fixtures.c), given by path
// outside every search path, fail with exit 1 and the failed check named with its reason.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "run_dir.hpp"

namespace fs = std::filesystem;

namespace {

using Result = cli_test::CommandResult;

// Runs hsdpm with only the build's plugin folder on the search path.
Result hsdpm(const std::string& args, const std::string& env = "") { return cli_test::run_hsdpm(args, env, "check"); }

std::string fixture(const std::string& name) {
  return std::string("'") + HSDPM_TEST_FIXTURE_DIR + "/check/hsdpm_check_" + name + ".so'";
}

// The line of one check in the text report ("  FAIL  drag_sweep  reason").
std::string line_of(const std::string& out, const std::string& check) {
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line))
    if (line.find(" " + check + " ") != std::string::npos) return line;
  return "";
}

}  // namespace

TEST(PluginsCheck, EveryBuiltInPluginPasses) {
  const Result list = hsdpm("plugins --json");
  ASSERT_EQ(list.status, 0) << list.err;
  const auto models = nlohmann::json::parse(list.out)["models"];
  ASSERT_GT(models.size(), 15u);
  for (const auto& m : models) {
    const std::string name = m["kind"].get<std::string>() + "." + m["name"].get<std::string>();
    const Result r = hsdpm("plugins check " + name);
    EXPECT_EQ(r.status, 0) << name << "\n" << r.out << r.err;
    EXPECT_NE(r.out.find("passed: "), std::string::npos) << r.out;
  }
}

TEST(PluginsCheck, NanDragFailsTheSweepWithThePoint) {
  const Result r = hsdpm("plugins check " + fixture("nan_drag"));
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  const std::string line = line_of(r.out, "drag_sweep");
  EXPECT_NE(line.find("FAIL"), std::string::npos) << r.out;
  EXPECT_NE(line.find("non-finite result at eps = 0.91"), std::string::npos) << line;
  EXPECT_NE(line_of(r.out, "schema").find("ok"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("checks failed"), std::string::npos) << r.err;
}

TEST(PluginsCheck, NegativeDragIsNamed) {
  const Result r = hsdpm("plugins check " + fixture("negative_drag"));
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  const std::string line = line_of(r.out, "drag_sweep");
  EXPECT_NE(line.find("FAIL"), std::string::npos) << r.out;
  EXPECT_NE(line.find("negative drag F_d = -"), std::string::npos) << line;
}

TEST(PluginsCheck, EnergyGainingCollisionFailsTheImpacts) {
  const Result r = hsdpm("plugins check " + fixture("energy_gain"));
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  const std::string line = line_of(r.out, "collision_impacts");
  EXPECT_NE(line.find("FAIL"), std::string::npos) << r.out;
  EXPECT_NE(line.find("kinetic energy rose by"), std::string::npos) << line;
  EXPECT_NE(line.find("impact #0"), std::string::npos) << line;
}

TEST(PluginsCheck, OutOfWindowSampleIsNamed) {
  const Result r = hsdpm("plugins check " + fixture("out_of_window"));
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  const std::string line = line_of(r.out, "size_sample");
  EXPECT_NE(line.find("FAIL"), std::string::npos) << r.out;
  EXPECT_NE(line.find("is outside the declared window [0.001, 0.002] m"), std::string::npos) << line;
}

TEST(PluginsCheck, SamplesThatDisagreeWithTheCdfFailTheKsTest) {
  const Result r = hsdpm("plugins check " + fixture("wrong_cdf"));
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_NE(line_of(r.out, "size_sample").find("ok"), std::string::npos) << r.out;
  EXPECT_NE(line_of(r.out, "size_moments").find("ok"), std::string::npos) << r.out;
  const std::string line = line_of(r.out, "size_density");
  EXPECT_NE(line.find("FAIL"), std::string::npos) << r.out;
  EXPECT_NE(line.find("Kolmogorov-Smirnov D = 0.2"), std::string::npos) << line;
  EXPECT_NE(line.find("significance 0.001"), std::string::npos) << line;
}

TEST(PluginsCheck, AGasSolverThatStirsAQuiescentFieldFails) {
  const Result r = hsdpm("plugins check " + fixture("drifting_gas"));
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  const std::string line = line_of(r.out, "gas_quiescent");
  EXPECT_NE(line.find("FAIL"), std::string::npos) << r.out;
  EXPECT_NE(line.find("did not stay at rest: after step 1 of 0.0001 s the largest gas speed is 0.001 m/s"),
            std::string::npos) << line;
  EXPECT_NE(line_of(r.out, "gas_jet_step").find("ok"), std::string::npos) << r.out;
}

TEST(PluginsCheck, AGasSolverWhoseStateLeavesSomethingOutFails) {
  const Result r = hsdpm("plugins check " + fixture("forgetful_gas"));
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  const std::string line = line_of(r.out, "gas_state");
  EXPECT_NE(line.find("FAIL"), std::string::npos) << r.out;
  EXPECT_NE(line.find("3 steps after a save, a fresh instance given that state (4 bytes) and the same fields differs "
                      "from the instance that saved it: v["),
            std::string::npos)
      << line;
  for (const char* passing : {"gas_quiescent", "gas_jet_step"})
    EXPECT_NE(line_of(r.out, passing).find("ok"), std::string::npos) << passing << "\n" << r.out;
}

TEST(PluginsCheck, ACrashInACheckIsReportedAndTheCommandGoesOn) {
  const Result r = hsdpm("plugins check " + fixture("crash_drag") + " --json");
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  const auto report = nlohmann::json::parse(r.out);
  EXPECT_FALSE(report["passed"].get<bool>());
  std::string crashed, skipped;
  for (const auto& c : report["models"][0]["checks"]) {
    if (c["reason"].get<std::string>().find("crashed with signal 11") != std::string::npos) crashed = c["name"];
    if (c["reason"].get<std::string>().find("not run") != std::string::npos) skipped = c["name"];
  }
  EXPECT_EQ(crashed, "drag_sweep") << r.out;
  EXPECT_FALSE(skipped.empty()) << r.out;  // "not run: the battery stopped in drag_sweep"
}

TEST(PluginsCheck, FindsALibraryOnThePluginPathByName) {
  const Result r = hsdpm("plugins check check_energy_gain --only collision_impacts",
                         std::string("HSDPM_PLUGIN_PATH='") + HSDPM_TEST_FIXTURE_DIR + "/check'");
  EXPECT_EQ(r.status, 1) << r.out << r.err;
  EXPECT_NE(line_of(r.out, "collision_impacts").find("FAIL"), std::string::npos) << r.out;
  EXPECT_EQ(line_of(r.out, "schema"), "") << "--only runs only the named check";
}

TEST(PluginsCheck, BadInputIsExitTwo) {
  EXPECT_EQ(hsdpm("plugins check no_such_plugin").status, 2);
  const Result bad_params = hsdpm("plugins check wang_mason --params '{\"restitution\": 2}'");
  EXPECT_EQ(bad_params.status, 2);
  EXPECT_NE(bad_params.err.find("restitution"), std::string::npos) << bad_params.err;
  const Result bad_only = hsdpm("plugins check wang_mason --only no_such_check");
  EXPECT_EQ(bad_only.status, 2);
  EXPECT_NE(bad_only.err.find("collision_impacts"), std::string::npos) << bad_only.err;
}

TEST(PluginsEval, DragAtAPoint) {
  // Ergun at eps = 0.4, Re = 10: F_d = (150 * 0.6 + 1.75 * 10) / (18 * 0.16) = 37.33 (docs/closures.md).
  const Result r = hsdpm("plugins eval ergun --at eps=0.4 --at re=10 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["f_d"].get<double>(), (150 * 0.6 + 1.75 * 10) / (18 * 0.16), 1e-12);
  const double mu = 1.8e-5, d = 1e-3;
  EXPECT_NEAR(j["beta"].get<double>(), 18 * mu * 0.4 * 0.6 * j["f_d"].get<double>() / (d * d), 1e-9);
  // The same point given by its interstitial slip speed: Re = eps rho_g u_slip d_p / mu_g.
  const double slip = 10 * mu / (0.4 * 1.2 * d);
  const Result by_slip = hsdpm("plugins eval ergun --at eps=0.4 --at u_slip=" + std::to_string(slip) + " --json");
  ASSERT_EQ(by_slip.status, 0) << by_slip.err;
  EXPECT_NEAR(nlohmann::json::parse(by_slip.out)["f_d"].get<double>(), j["f_d"].get<double>(), 1e-6);
  const Result text = hsdpm("plugins eval ergun --at eps=0.4 --at re=10");
  EXPECT_NE(text.out.find("f_d  = 37.3"), std::string::npos) << text.out;
}

TEST(PluginsEval, CollisionAndSizeDistribution) {
  const Result c = hsdpm("plugins eval frictionless --params '{\"restitution\": 0.9}' --at vn=2 --json");
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_NEAR(nlohmann::json::parse(c.out)["normal_restitution"].get<double>(), 0.9, 1e-12);
  const Result s = hsdpm("plugins eval uniform --params '{\"diameter\": 0.002}' --at d=0.001 --at d=0.003 --json");
  ASSERT_EQ(s.status, 0) << s.err;
  const auto j = nlohmann::json::parse(s.out);
  EXPECT_EQ(j["at"][0]["cdf"].get<double>(), 0.0);
  EXPECT_EQ(j["at"][1]["cdf"].get<double>(), 1.0);
  EXPECT_EQ(hsdpm("plugins eval ergun --at eps=0.4").status, 2) << "Re or u_slip is needed";
  const Result unknown = hsdpm("plugins eval ergun --at eps=0.4 --at reynolds=3");
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.err.find("reynolds"), std::string::npos) << unknown.err;
}
