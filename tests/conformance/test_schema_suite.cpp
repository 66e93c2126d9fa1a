// The schema validator against the JSON Schema test suite (Debian's json-schema-test-suite, draft 7:
// the draft whose exclusiveMinimum/exclusiveMaximum are numbers, as in hsdpm's schemas), so that a
// plugin author who writes a parameter schema as JSON Schema says gets what JSON Schema says.
//
// Which cases run is decided by rule, not by hand: a group of cases runs when its schema passes
// check_schema_subset() (every keyword one the validator implements, in a form it implements);
// every other group is skipped and counted. The optional/ folder (formats, big numbers) is not
// part of draft 7 proper and is not read. The test prints, per file, how many groups ran and were
// skipped; it also requires that every supported keyword's own file runs cases, so that a change
// which made the rule skip everything would fail here.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "hsdpm/schema/schema.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

struct FileTally {
  int groups_run = 0;
  int groups_skipped = 0;
  int cases_run = 0;
};

TEST(SchemaSuite, SupportedKeywordsPassTheDraft7Cases) {
  const fs::path dir = HSDPM_SCHEMA_SUITE_DIR;
  ASSERT_TRUE(fs::is_directory(dir)) << dir << " is missing: install json-schema-test-suite (scripts/install-deps.sh)";

  std::map<std::string, FileTally> tally;
  std::vector<std::string> failures;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    const std::string file = entry.path().filename().string();
    std::ifstream in(entry.path());
    const json groups = json::parse(in);
    FileTally& t = tally[file];
    for (const auto& group : groups) {
      const json& schema = group["schema"];
      try {
        hsdpm::schema::check_schema_subset(schema);
      } catch (const std::invalid_argument&) {
        ++t.groups_skipped;
        continue;
      }
      ++t.groups_run;
      for (const auto& c : group["tests"]) {
        ++t.cases_run;
        json data = c["data"];
        const auto issues = hsdpm::schema::validate_all(schema, data, "");
        const bool valid = issues.empty();
        if (valid != c["valid"].get<bool>()) {
          failures.push_back(file + ": " + group["description"].get<std::string>() + ": " +
                             c["description"].get<std::string>() + ": expected " +
                             (c["valid"].get<bool>() ? "valid" : "invalid") + ", got " +
                             (valid ? "valid" : "invalid: " + issues.front().message) + " (data " + c["data"].dump() +
                             ", schema " + schema.dump() + ")");
        }
      }
    }
  }

  int run = 0, skipped = 0, cases = 0;
  std::cout << "file                          groups run  skipped  cases\n";
  for (const auto& [file, t] : tally) {
    std::printf("%-30s %10d %8d %6d\n", file.c_str(), t.groups_run, t.groups_skipped, t.cases_run);
    run += t.groups_run;
    skipped += t.groups_skipped;
    cases += t.cases_run;
  }
  std::printf("total: %d groups (%d cases) run, %d groups skipped\n", run, cases, skipped);

  for (const auto& f : failures) ADD_FAILURE() << f;
  // Each keyword the validator implements (hsdpm/schema/schema.hpp) has cases of its own that run;
  // except "default", an annotation in JSON Schema: both of the suite's groups give an invalid
  // default, which the subset refuses (hsdpm fills defaults in, so they must validate).
  for (const char* keyword : {"type", "enum", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "items",
                              "minItems", "maxItems", "anyOf", "required", "properties", "additionalProperties"}) {
    const std::string file = std::string(keyword) + ".json";
    ASSERT_TRUE(tally.count(file)) << file << " is not in " << dir;
    EXPECT_GT(tally[file].cases_run, 0) << "no case of " << file << " runs under the rule";
  }
}

}  // namespace
