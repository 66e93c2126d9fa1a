// Input errors as a user meets them when a file has several mistakes or is not a usable file at
// all (docs/input-errors.md): every mistake of a file at once, in the order of the file;
// duplicate keys, numbers beyond a double, directories named as such; and the feasibility checks
// that make `validate` refuse what `run` would (particle memory, packing, depth, step count).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "hsdpm/config/case.hpp"
#include "hsdpm/config/json_file.hpp"
#include "hsdpm/schema/schema.hpp"
#include "hsdpm/study/study.hpp"

namespace {

namespace fs = std::filesystem;
using hsdpm::InputError;
using hsdpm::config::json;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return lines;
}

struct TempFile {
  fs::path path;
  explicit TempFile(const std::string& text, const std::string& name = "case.json") {
    const fs::path dir = fs::temp_directory_path() / ("hsdpm_input_errors_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    path = dir / name;
    std::ofstream(path) << text;
  }
  ~TempFile() { fs::remove_all(path.parent_path()); }
};

std::string load_error(const fs::path& file, const std::vector<std::string>& overrides = {},
                       const std::vector<fs::path>& plugin_dirs = {}) {
  hsdpm::plugin::Registry registry(plugin_dirs);
  try {
    hsdpm::config::load_case(file, overrides, registry);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// ---- the validator ------------------------------------------------------------------------------

TEST(ValidateAll, ReportsEveryIssueOfAValue) {
  const json schema = json::parse(R"({
    "type": "object", "additionalProperties": false, "required": ["a", "b"],
    "properties": {"a": {"type": "number", "minimum": 0}, "b": {"type": "string"},
                   "c": {"type": "array", "items": {"type": "integer"}}}})");
  json value = json::parse(R"({"a": -1, "c": [1, "x", 2.5], "zzz": 0})");
  const auto issues = hsdpm::schema::validate_all(schema, value, "");
  std::vector<std::string> messages;
  for (const auto& issue : issues) messages.push_back(issue.message);
  EXPECT_EQ(messages, (std::vector<std::string>{"zzz: unknown key (allowed: a, b, c)", "b: required key is missing",
                                                 "a: must be >= 0, got -1", "c[1]: expected an integer, got \"x\"",
                                                 "c[2]: expected an integer, got 2.5"}));
  try {
    hsdpm::schema::validate(schema, value, "");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(lines_of(e.what()).size(), 6u) << e.what();
    EXPECT_EQ(lines_of(e.what())[0], "5 errors:");
    EXPECT_EQ(lines_of(e.what())[1], "  zzz: unknown key (allowed: a, b, c)");
  }
}

TEST(ValidateAll, AMisspeltRequiredKeyIsOneIssue) {
  const json schema = json::parse(R"({"type": "object", "additionalProperties": false, "required": ["count", "b"],
                                      "properties": {"count": {"type": "number"}, "b": {"type": "number"}}})");
  json value = json::parse(R"({"cuont": 1})");
  const auto issues = hsdpm::schema::validate_all(schema, value, "");
  ASSERT_EQ(issues.size(), 2u);
  EXPECT_EQ(issues[0].message, "cuont: unknown key (did you mean 'count'?)");
  EXPECT_EQ(issues[1].message, "b: required key is missing");
}

TEST(ValidateAll, AValueOfTheWrongTypeIsOneIssue) {
  const json schema = json::parse(R"({"type": "object", "additionalProperties": false, "required": ["a"],
                                      "properties": {"a": {"type": "number"}}})");
  json value = 5;
  EXPECT_EQ(hsdpm::schema::validate_all(schema, value, "x").size(), 1u);
}

// ---- the reader of JSON files -----------------------------------------------------------------

TEST(ReadJson, DuplicateKeysAreErrorsWithTheirLines) {
  const TempFile file("{\n  \"time\": {\"end\": 1,\n           \"end\": 2},\n  \"a\": [{\"k\": 1, \"k\": 1}]\n}\n");
  try {
    hsdpm::config::read_json_file<json>(file.path, "case file");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const auto lines = lines_of(e.what());
    ASSERT_EQ(lines.size(), 2u) << e.what();
    EXPECT_EQ(lines[0], file.path.string() +
                            ":3:12: time.end: key given twice (first at line 2); a JSON object's keys must be "
                            "unique, or only one of the values would be used");
    EXPECT_EQ(lines[1].rfind(file.path.string() + ":4:18: a[0].k: key given twice (first at line 4)", 0), 0u)
        << lines[1];
  }
  // The ordered variant (studies) refuses them alike.
  EXPECT_THROW(hsdpm::config::read_json_file<nlohmann::ordered_json>(file.path, "study file"), InputError);
}

TEST(ReadJson, NumberBeyondADoubleHasItsOwnMessage) {
  const TempFile file("{\n  \"time\": {\"end\": 1e400}\n}\n");
  try {
    hsdpm::config::read_json_file<json>(file.path, "case file");
    FAIL() << "no error";
  } catch (const hsdpm::config::JsonSyntaxError& e) {
    FAIL() << "an overflow is not a syntax error: " << e.what();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              file.path.string() + ":2:19: the number 1e400 is too large (a double holds at most 1.8e308 in magnitude)");
  }
  const TempFile negative("[-1E+999]");
  EXPECT_THROW(
      try { hsdpm::config::read_json_file<json>(negative.path, "case file"); } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(":1:2: the number -1E+999 is too large"), std::string::npos) << e.what();
        throw;
      },
      InputError);
}

TEST(ReadJson, SyntaxErrorsKeepFileLineColumn) {
  const TempFile file("{\n  \"a\": [1, 2,]\n}");
  try {
    hsdpm::config::read_json_file<json>(file.path, "case file");
    FAIL() << "no error";
  } catch (const hsdpm::config::JsonSyntaxError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(file.path.string() + ":2:14: JSON syntax error: ", 0), 0u) << e.what();
  }
}

TEST(ReadJson, DeepNestingIsRefused) {
  const TempFile file(std::string(100000, '[') + std::string(100000, ']'));
  try {
    hsdpm::config::read_json_file<json>(file.path, "case file");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nested deeper than 256 levels"), std::string::npos) << e.what();
  }
}

TEST(ReadJson, DirectoryAndUnreadableFile) {
  const TempFile file("{}");
  const fs::path dir = file.path.parent_path();
  try {
    hsdpm::config::read_json_file<json>(dir, "case file");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), dir.string() + ": is a directory, expected a case file (JSON)");
  }
  if (::geteuid() == 0) GTEST_SKIP() << "root reads any file: the unreadable case cannot be made";
  fs::permissions(file.path, fs::perms::none);
  try {
    hsdpm::config::read_json_file<json>(file.path, "case file");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), file.path.string() + ": cannot read the case file: Permission denied");
  }
}

TEST(ReadJson, LinesOfValuesOrderIssuesAsTheDocument) {
  hsdpm::config::SourceLines lines;
  hsdpm::config::parse_json_text<json>("{\"z\": 1,\n \"a\": {\"b\": [0,\n 1]}}", "t", &lines);
  EXPECT_EQ(lines.at("z"), 1u);
  EXPECT_EQ(lines.at("a"), 2u);
  EXPECT_EQ(lines.at("a.b[1]"), 3u);
  std::vector<hsdpm::schema::Issue> issues = {
      {"", "(top level): x"}, {"a.b[1]", "a.b[1]: x"}, {"a.missing", "a.missing: x"}, {"z", "z: x"}, {"q", "q: x"}};
  hsdpm::config::sort_in_document_order(issues, lines);
  std::vector<std::string> order;
  for (const auto& i : issues) order.push_back(i.path);
  EXPECT_EQ(order, (std::vector<std::string>{"", "z", "a.missing", "a.b[1]", "q"}));
}

// ---- case files -------------------------------------------------------------------------------

const char* const kSeveralErrors = R"({
  "domain": {"width": -0.15, "height": 0.5},
  "time": {"end": 1.0, "stepp": 0.001},
  "particles": {"count": 100, "density": -2700,
                "size_distribution": {"plugin": "uniform", "params": {"diameter": 0.004}}},
  "collisions": {"particle_particle": {"plugin": "wang_mason"}, "particle_wall": {"plugin": "wang_mason"}},
  "output": {"probe_interval": 0}
})";

TEST(CaseErrors, EveryErrorOfTheFileInItsOrder) {
  const TempFile file(kSeveralErrors);
  const auto lines = lines_of(load_error(file.path));
  EXPECT_EQ(lines, (std::vector<std::string>{
                       "4 errors:",
                       "  domain.width: must be > 0 m, got -0.15",
                       "  time.stepp: unknown key (did you mean 'step'?)",
                       "  particles.density: must be > 0 kg/m^3, got -2700",
                       "  output.probe_interval: must be > 0 s, got 0",
                   }));
}

TEST(CaseErrors, CrossKeyChecksReportEveryError) {
  json doc = json::parse(kSeveralErrors);
  doc["domain"]["width"] = 0.15;
  doc["time"].erase("stepp");
  doc["particles"]["density"] = 2700;
  doc["output"] = json::parse(R"({"probes": [{"name": "p", "quantity": "pressure", "position": [1, 0.1]}]})");
  doc["particles"]["placement"] = json::parse(R"({"method": "random", "region": [[0, 0], [0.2, 0.1]]})");
  const TempFile file(doc.dump(2));
  const auto lines = lines_of(load_error(file.path));
  ASSERT_EQ(lines.size(), 4u) << load_error(file.path);
  // dump() writes the keys in alphabetical order: "output" before "particles".
  EXPECT_EQ(lines[1], "  output.probes: probes measure the gas phase, but gas is null");
  EXPECT_EQ(lines[2], "  output.probes[0].position: [1,0.1] is outside the domain [0, 0.15] x [0, 0.5] m");
  EXPECT_EQ(lines[3].rfind("  particles.placement.region: [[0,0],[0.2,0.1]] must lie inside", 0), 0u) << lines[3];
}

TEST(CaseErrors, OverridesRefuseOverflowAndDuplicates) {
  const TempFile file(kSeveralErrors);
  EXPECT_EQ(load_error(file.path, {"time.end=1e400"}),
            "--set time.end:1:1: the number 1e400 is too large (a double holds at most 1.8e308 in magnitude)");
  EXPECT_NE(load_error(file.path, {"gas={\"cells\": [1, 1], \"cells\": [2, 2]}"})
                .find("--set gas:1:19: cells: key given twice"),
            std::string::npos);
}

// ---- feasibility, with the built-in plugins -----------------------------------------------------

bool has_built_plugins() {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(HSDPM_TEST_PLUGIN_DIR, ec)) {
    if (entry.path().filename().string().rfind("hsdpm_size_distribution", 0) == 0) return true;
  }
  return false;
}

const char* const kFeasible = R"({
  "domain": {"width": 0.15, "height": 0.5},
  "time": {"end": 1.0},
  "particles": {"count": 100, "density": 2700,
                "size_distribution": {"plugin": "uniform", "params": {"diameter": 0.004}}},
  "collisions": {"particle_particle": {"plugin": "wang_mason"}, "particle_wall": {"plugin": "wang_mason"}},
  "gas": {"solver": {"plugin": "implicit_pressure"}, "cells": [15, 25]},
  "drag": {"plugin": "wen_yu"}
})";

std::string feasibility_error(const std::vector<std::string>& overrides) {
  const TempFile file(kFeasible);
  return load_error(file.path, overrides, {HSDPM_TEST_PLUGIN_DIR});
}

TEST(Feasibility, AFeasibleCasePasses) {
  if (!has_built_plugins()) GTEST_SKIP() << "no built plugins in " << HSDPM_TEST_PLUGIN_DIR;
  EXPECT_EQ(feasibility_error({}), "");
  EXPECT_EQ(feasibility_error({"domain.depth=0.002"}), "") << "half the diameter is still a bed";
}

TEST(Feasibility, ParticlesBeyondMemory) {
  if (!has_built_plugins()) GTEST_SKIP() << "no built plugins in " << HSDPM_TEST_PLUGIN_DIR;
  const std::string message = feasibility_error({"particles.count=1000000000000"});
  EXPECT_EQ(message.rfind("particles.count: 1000000000000 particles need more than 112000 GB (at least 112 bytes "
                          "each), more than the ", 0),
            0u)
      << message;
}

TEST(Feasibility, MoreParticlesThanTheRegionCanHold) {
  if (!has_built_plugins()) GTEST_SKIP() << "no built plugins in " << HSDPM_TEST_PLUGIN_DIR;
  // 0.15 x 0.5 m holds at most 0.9069 * 0.075 / (pi 0.004^2 / 4) = 5412 disks of 4 mm.
  EXPECT_EQ(feasibility_error({"particles.count=5400"}), "");
  const std::string message = feasibility_error({"particles.count=5500"});
  EXPECT_EQ(message.rfind("particles.count: 5500 particles of at least 0.004 m (the smallest diameter of "
                          "particles.size_distribution) cover at least 0.069115",
                          0),
            0u)
      << message;
}

TEST(Feasibility, DepthFarBelowTheDiameter) {
  if (!has_built_plugins()) GTEST_SKIP() << "no built plugins in " << HSDPM_TEST_PLUGIN_DIR;
  const std::string message = feasibility_error({"domain.depth=0.0001"});
  EXPECT_EQ(message.rfind("domain.depth: 0.0001 m is less than half the largest particle diameter 0.004 m, which "
                          "with coupling.source \"particle\"",
                          0),
            0u)
      << message;
  EXPECT_NE(feasibility_error({"domain.depth=0.0001", "coupling.source=two_fluid", "coupling.void_fraction=volume"})
                .find("with coupling.void_fraction \"volume\""),
            std::string::npos);
  EXPECT_EQ(feasibility_error({"domain.depth=0.0001", "coupling.source=two_fluid"}), "")
      << "two_fluid with hoomans: the depth enters nowhere";
}

TEST(Feasibility, StepsBeyondAnyRun) {
  if (!has_built_plugins()) GTEST_SKIP() << "no built plugins in " << HSDPM_TEST_PLUGIN_DIR;
  EXPECT_EQ(feasibility_error({"time.step=1e-12"}).rfind("time.step: 1e-12 s gives 1e+12 steps over the 1 s", 0), 0u)
      << feasibility_error({"time.step=1e-12"});
  EXPECT_EQ(feasibility_error({"time.step=1e-8"}), "");
}

TEST(Feasibility, IssuesOfOneStageAreReportedTogether) {
  if (!has_built_plugins()) GTEST_SKIP() << "no built plugins in " << HSDPM_TEST_PLUGIN_DIR;
  const auto lines = lines_of(feasibility_error({"domain.depth=0.0001", "time.step=1e-12", "particles.count=6000"}));
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0], "3 errors:");
}

}  // namespace

namespace {

// An index beyond 2^64 made std::stoul throw std::out_of_range (exit 1, "run failed: stoul").
TEST(CaseErrors, HugeOverrideIndexIsAnInputError) {
  json doc = json::parse(R"({"gravity": [0, -9.81], "a": []})");
  for (const char* assignment : {"a[99999999999999999999999]=1", "gravity.99999999999999999999999=1"}) {
    try {
      hsdpm::config::apply_override(doc, assignment);
      ADD_FAILURE() << assignment << ": no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("array index 99999999999999999999999 is too large (at most 9 digits)"),
                std::string::npos)
          << e.what();
    }
  }
}

}  // namespace

namespace {

// Found by the fuzzer (scripts/fuzz.sh): a --set value that is not JSON is kept as a string, and one
// that is not UTF-8 made the validator's message (json::dump) throw json::type_error (exit 1).
TEST(CaseErrors, OverrideThatIsNotUtf8IsAnInputError) {
  json doc = json::object();
  try {
    hsdpm::config::apply_override(doc, "gas={\"sol\xa0" "er\": 1}");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "--set \"gas={\\\"sol\xef\xbf\xbd" "er\\\": 1}\": not valid UTF-8 (case files are JSON, which is UTF-8)");
  }
}

}  // namespace

namespace {

// A device that never ends is refused after 64 MiB instead of being read forever.
TEST(ReadJson, EndlessDeviceIsRefused) {
  try {
    hsdpm::config::read_json_file<json>("/dev/zero", "case file");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/dev/zero: more than 64 MiB: too large for a case file");
  }
}

}  // namespace

namespace {

// Study files are read by the same reader (keeping their key order): the same refusals.
TEST(ReadJson, StudyFilesGetTheSameRefusals) {
  const TempFile file("{\"base\": \"x.json\",\n \"replicates\": 2,\n \"replicates\": 3}", "study.json");
  try {
    hsdpm::study::load_study(file.path);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(file.path.string() + ":3:2: replicates: key given twice (first at line 2)", 0),
              0u)
        << e.what();
  }
  try {
    hsdpm::study::load_study(file.path.parent_path());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), file.path.parent_path().string() + ": is a directory, expected a study file (JSON)");
  }
}

}  // namespace
