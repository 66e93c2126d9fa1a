// The hsdpm command as a user meets it: exit codes (0 ok, 2 bad input, 1 run failure) and messages
// that name the key, the value and what was expected (docs/running.md, "Exit codes"; docs/input-errors.md).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "run_dir.hpp"

namespace fs = std::filesystem;

namespace {

using Result = cli_test::CommandResult;
using cli_test::slurp;

// Runs hsdpm with the arguments (already shell-quoted where needed), capturing both streams.
Result hsdpm(const std::string& args) { return cli_test::run_hsdpm(args, "", "cli"); }

// The same with environment assignments before the command ("NAME='value' ").
Result hsdpm_with_env(const std::string& env, const std::string& args) {
  return cli_test::run_hsdpm(args, env, "cli_env");
}

std::string data(const std::string& name) { return std::string("'") + HSDPM_CLI_DATA + "/" + name + "'"; }

}  // namespace

TEST(Cli, Version) {
  const auto r = hsdpm("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("hsdpm 0."), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("plugin ABI 1.2"), std::string::npos) << r.out;
}

TEST(Cli, ValidateAGoodCase) {
  const auto r = hsdpm("validate " + data("granular.json"));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("valid"), std::string::npos);
}

TEST(Cli, MisspeltTopLevelKeySuggestsTheRightOne) {
  const auto r = hsdpm("validate " + data("typo_particles.json"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("partcles"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did you mean 'particles'"), std::string::npos) << r.err;
}

TEST(Cli, NegativeDensityNamesTheKey) {
  const auto r = hsdpm("validate " + data("granular.json") + " --set particles.density=-5");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("particles.density"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("-5"), std::string::npos) << r.err;
}

TEST(Cli, UnknownPluginListsTheAvailableOnesOfThatKind) {
  const auto r = hsdpm("validate " + data("granular.json") +
                       " --set 'collisions.particle_particle.plugin=\"wang_masn\"'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("collisions.particle_particle.plugin"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no collision plugin named 'wang_masn'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("walton"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("wang_mason"), std::string::npos) << r.err;
}

TEST(Cli, BadPluginParameterNamesTheParamsKey) {
  const auto r = hsdpm("validate " + data("granular.json") +
                       " --set collisions.particle_wall.params.restitution=1.5");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("collisions.particle_wall.params.restitution"), std::string::npos) << r.err;
}

// A parameter only the plugin can judge (the schema cannot say that fractions sum to 1): validate
// creates the closure once, so it refuses the case as run would, naming the slot and the key.
TEST(Cli, ValidateAsksThePluginAboutItsParameters) {
  const auto r = hsdpm("validate " + data("granular.json") +
                       " --set 'particles.size_distribution={\"plugin\": \"table\", \"params\": "
                       "{\"bounds\": [0.003, 0.004, 0.005], \"fractions\": [0.5, 0.6], \"basis\": \"number\"}}'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("particles.size_distribution.params"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/fractions: must sum to 1"), std::string::npos) << r.err;
}

TEST(Cli, MissingCaseFile) {
  const auto r = hsdpm("validate /nonexistent/case.json");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/nonexistent/case.json"), std::string::npos) << r.err;
}

TEST(Cli, UnknownOptionIsBadInput) {
  EXPECT_EQ(hsdpm("validate " + data("granular.json") + " --no-such-option").status, 2);
  EXPECT_EQ(hsdpm("").status, 2) << "a subcommand is required";
}

TEST(Cli, PluginsListingAsJson) {
  const auto r = hsdpm("plugins --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto listing = nlohmann::json::parse(r.out);
  std::set<std::string> names;
  for (const auto& m : listing["models"]) names.insert(m["kind"].get<std::string>() + "." + m["name"].get<std::string>());
  for (const char* expected : {"drag.gidaspow", "drag.gidaspow_blend", "size_distribution.uniform",
                               "size_distribution.lognormal", "collision.wang_mason", "collision.walton"})
    EXPECT_TRUE(names.count(expected)) << expected;
  EXPECT_TRUE(listing["refused"].empty()) << listing["refused"].dump();
}

TEST(Cli, DescribeShowsParametersUnitsAndReference) {
  const auto r = hsdpm("plugins describe wang_mason");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("restitution"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("friction"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("reference:"), std::string::npos) << r.out;
  EXPECT_EQ(hsdpm("plugins describe collision.walton").status, 0);
  const auto bad = hsdpm("plugins describe wang_masn");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("did you mean 'wang_mason'"), std::string::npos) << bad.err;
}

TEST(Cli, RunWritesTheResolvedCaseAndRefusesToOverwrite) {
  const fs::path out = fs::temp_directory_path() / ("hsdpm_cli_run_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const auto r = hsdpm("run " + data("granular.json") + " --out '" + out.string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto resolved = nlohmann::json::parse(slurp(out / "case.resolved.json"));
  EXPECT_EQ(resolved["particles"]["seed"], 1) << "defaults are filled in";
  EXPECT_TRUE(resolved["particles"]["size_distribution"]["params"].contains("count_median_diameter"));
  const auto again = hsdpm("run " + data("granular.json") + " --out '" + out.string() + "'");
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find("--overwrite"), std::string::npos) << again.err;
  EXPECT_EQ(hsdpm("run " + data("granular.json") + " --out '" + out.string() + "' --overwrite").status, 0);
  fs::remove_all(out);
}

// Every input error ends in exit 2 with its own message (docs/input-errors.md).
TEST(Cli, InputErrorsAllAtOnceAndExit2) {
  const fs::path dir = fs::temp_directory_path() / ("hsdpm_cli_input_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ifstream in(std::string(HSDPM_CLI_DATA) + "/granular.json");
  nlohmann::ordered_json doc = nlohmann::ordered_json::parse(in);
  doc["particles"]["density"] = -1;
  doc["domain"]["width"] = 0;
  std::ofstream(dir / "two.json") << doc.dump(2);
  auto r = hsdpm("validate '" + (dir / "two.json").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("hsdpm: error: 2 errors:\n  domain.width: must be > 0 m, got 0\n  particles.density: must be > 0"),
            std::string::npos)
      << r.err;

  r = hsdpm("validate '" + dir.string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is a directory, expected a case file"), std::string::npos) << r.err;

  std::ofstream(dir / "big.json") << "{\"time\": {\"end\": 1e400}}";
  r = hsdpm("validate '" + (dir / "big.json").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("big.json:1:18: the number 1e400 is too large"), std::string::npos) << r.err;

  std::ofstream(dir / "twice.json") << "{\"time\": {\"end\": 1},\n \"time\": {\"end\": 2}}";
  r = hsdpm("validate '" + (dir / "twice.json").string() + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("twice.json:2:2: time: key given twice (first at line 1)"), std::string::npos) << r.err;
  fs::remove_all(dir);
}

// What run would refuse, validate refuses (exit 2 both), before anything is allocated or written.
TEST(Cli, FeasibilityChecksFailValidateAsRun) {
  for (const char* command : {"validate", "run"}) {
    const fs::path out = fs::temp_directory_path() / ("hsdpm_cli_feasible_" + std::to_string(::getpid()));
    const std::string where = std::string(command) == "run" ? " --out '" + out.string() + "'" : "";
    const auto r = hsdpm(std::string(command) + " " + data("granular.json") + " --set particles.count=1000000000000" +
                         where);
    EXPECT_EQ(r.status, 2) << command << ": " << r.err;
    EXPECT_NE(r.err.find("particles.count: 1000000000000 particles need more than"), std::string::npos) << r.err;
    fs::remove_all(out);
  }
}

// A library that crashes in its entry point on HSDPM_PLUGIN_PATH: `hsdpm plugins` lists it as
// refused with the reason and lists every other plugin; other commands work.
TEST(Cli, CrashingPluginOnThePathIsListedAsRefused) {
  const std::string env = std::string("HSDPM_PLUGIN_PATH='") + HSDPM_TEST_FIXTURE_DIR + "/crash_in_entry' ";
  const Result r = hsdpm_with_env(env, "plugins");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("Refused:\n  plugin [" + std::string(HSDPM_TEST_FIXTURE_DIR) +
                       "/crash_in_entry/hsdpm_fixture_crash_in_entry.so]: "),
            std::string::npos)
      << r.out;
  // "crashed ... with signal 11"; under AddressSanitizer, which handles SIGSEGV itself, "exited with
  // status 1".
  EXPECT_NE(r.out.find(" in its entry point hsdpm_plugin_entry"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(trial load in a child process)"),
            std::string::npos)
      << r.out;
  for (const char* builtin : {"gidaspow", "wang_mason", "lognormal", "implicit_pressure"}) {
    EXPECT_NE(r.out.find(builtin), std::string::npos) << builtin << " missing from\n" << r.out;
  }
  const Result json_listing = hsdpm_with_env(env, "plugins --json");
  ASSERT_EQ(json_listing.status, 0) << json_listing.err;
  EXPECT_EQ(nlohmann::json::parse(json_listing.out)["refused"].size(), 1u);
  EXPECT_EQ(hsdpm_with_env(env, "validate " + data("granular.json")).status, 0);
}

// A plugin name found in two places: validate (and run) say which library is used and which not.
TEST(Cli, ShadowedPluginIsAWarningAtValidate) {
  const std::string shadow = std::string(HSDPM_TEST_FIXTURE_DIR) + "/shadow";
  const std::string env = "HSDPM_PLUGIN_PATH='" + shadow + "' ";
  const std::string gas = " --set 'gas={\"solver\": {\"plugin\": \"implicit_pressure\"}, \"cells\": [3, 10]}'"
                          " --set drag.plugin=gidaspow --set domain.depth=0.004";
  const Result r = hsdpm_with_env(env, "validate " + data("granular.json") + gas);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("hsdpm: warning: drag.plugin: drag model 'gidaspow' is found in more than one place: using [" +
                       shadow + "/hsdpm_fixture_shadow.so], not ["),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("hsdpm_drag_classic.so]"), std::string::npos) << r.err;
  EXPECT_EQ(hsdpm("validate " + data("granular.json") + gas).err, "") << "no warning without the shadow";
}

// case.resolved.json records each library's file and SHA-256; a rerun of it warns when a library
// changed.
TEST(Cli, RerunOfAResolvedCaseWarnsWhenALibraryChanged) {
  const fs::path dir = fs::temp_directory_path() / ("hsdpm_cli_rerun_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const Result run = hsdpm("run " + data("granular.json") + " --set time.end=0.001 --out '" + (dir / "run").string() + "'");
  ASSERT_EQ(run.status, 0) << run.err;
  nlohmann::json resolved = nlohmann::json::parse(slurp(dir / "run" / "case.resolved.json"));
  const auto& slot = resolved["provenance"]["plugins"]["collisions.particle_wall"];
  EXPECT_EQ(slot["sha256"].get<std::string>().size(), 64u) << slot.dump();
  EXPECT_EQ(hsdpm("validate '" + (dir / "run" / "case.resolved.json").string() + "'").err, "")
      << "unchanged libraries: no warning";
  resolved["provenance"]["plugins"]["collisions.particle_wall"]["sha256"] = std::string(64, '0');
  std::ofstream(dir / "changed.json") << resolved.dump(2);
  const Result r = hsdpm("validate '" + (dir / "changed.json").string() + "'");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("hsdpm: warning: collisions.particle_wall.plugin: [" + slot["file"].get<std::string>() +
                       "] has changed since the case recorded it (sha256 0000"),
            std::string::npos)
      << r.err;
  fs::remove_all(dir);
}
