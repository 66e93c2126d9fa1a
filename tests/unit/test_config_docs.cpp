// Checks that the committed docs/config.md is exactly what config_reference_markdown() generates
// from the case schema, and that the generated reference covers every key, because the contract
// says the reference documents every key with unit, default and range and must not drift.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include "hsdpm/config/case.hpp"

namespace {

using hsdpm::config::json;

TEST(ConfigDocs, CommittedFileIsUpToDate) {
  const std::string path = std::string(HSDPM_SOURCE_DIR) + "/docs/config.md";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in) << path << " is missing; generate it with `hsdpm docs config > docs/config.md` or "
                  << "`cmake --build BUILD --target hsdpm_update_config_docs`";
  std::ostringstream text;
  text << in.rdbuf();
  const std::string expected = hsdpm::config::config_reference_markdown();
  EXPECT_TRUE(text.str() == expected)
      << "docs/config.md differs from the case schema (core/src/config/case_schema.cpp). Regenerate it "
      << "with `hsdpm docs config > docs/config.md` or `cmake --build BUILD --target "
      << "hsdpm_update_config_docs` and commit the result.";
}

TEST(ConfigDocs, EveryKeyHasARow) {
  const std::string markdown = hsdpm::config::config_reference_markdown();
  std::function<void(const json&, const std::string&)> walk = [&](const json& schema, const std::string& path) {
    if (schema.value("x-doc-skip", false)) return;
    if (schema.contains("x-closure")) {
      EXPECT_NE(markdown.find("| `" + path + "` | closure"), std::string::npos) << path;
      return;
    }
    const bool own_rows = schema.contains("properties");
    if (!own_rows || path.find('.') != std::string::npos || path.find("[]") != std::string::npos) {
      if (!path.empty() && path.find('.') != std::string::npos) {
        EXPECT_NE(markdown.find("| `" + path + "` |"), std::string::npos) << "no row for " << path;
      }
    }
    if (own_rows) {
      for (auto it = schema["properties"].begin(); it != schema["properties"].end(); ++it) {
        walk(it.value(), path.empty() ? it.key() : path + "." + it.key());
      }
    }
    if (schema.contains("items") && schema["items"].contains("properties")) {
      for (auto it = schema["items"]["properties"].begin(); it != schema["items"]["properties"].end(); ++it) {
        walk(it.value(), path + "[]." + it.key());
      }
    }
  };
  walk(hsdpm::config::case_schema(), "");
  for (const char* section : {"## domain", "## particles", "## gas", "## output", "## Closure slots",
                              "## Overrides", "## Parameter schemas of plugins"}) {
    EXPECT_NE(markdown.find(section), std::string::npos) << section;
  }
  EXPECT_NE(markdown.find("| `particles.density` | number | kg/m^3 | required | > 0 |"), std::string::npos);
  EXPECT_NE(markdown.find("| `time.step` | number | s | `0.0001` | > 0 |"), std::string::npos);
}

}  // namespace
