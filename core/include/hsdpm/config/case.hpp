// hsdpm/config/case.hpp - case files: parse, override, validate, fill defaults, resolve closures.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hsdpm/schema/schema.hpp"
#include "hsdpm/plugin/registry.hpp"

namespace hsdpm::config {

using json = nlohmann::json;

// The JSON Schema of a case file (docs/config.md lists every key); one declaration per key, with
// unit, default, range and description. docs/config.md is generated from it.
const json& case_schema();
// The same schema with its keys in declaration order (docs/config.md lists them in this order).
const nlohmann::ordered_json& case_schema_in_order();

// Applies one --set override "a.b.c=VALUE" (VALUE in JSON syntax; a bare word that is not JSON is
// taken as a string). Intermediate objects are created. Setting a closure slot's "plugin" to
// another plugin drops the slot's "params", so the new plugin starts from its own defaults (set its
// params after it, or the whole slot at once). Throws InputError.
void apply_override(json& document, const std::string& assignment);

// apply_override for a --set given on the command line: a relative path in the value (a library
// file in a slot's "plugin", plugin_paths, particles.placement.path) is made absolute against the
// working directory, as every path on a command line is, instead of the case file's folder.
void apply_command_line_override(json& document, const std::string& assignment,
                                 const std::filesystem::path& working_dir);

struct LoadedCase {
  json resolved;                    // the validated case with every default filled
  std::filesystem::path file;       // the case file
  std::filesystem::path base_dir;   // relative paths in the case are relative to this
  // What is allowed but may surprise (a plugin name found in two places, a library that changed
  // since a case.resolved.json recorded it); load_case prints them to stderr.
  std::vector<std::string> warnings;
};

// Reads the case file, applies the overrides in order, validates it against case_schema(), puts
// its plugin_paths first in the registry's search order and resolves every closure slot: the
// plugin must exist and its params validate against the plugin's schema (defaults filled); then
// checks what the run could not do (particle memory, packing, step count, depth). Throws one
// InputError listing every issue of the first stage that has any, in the order of the file
// (docs/input-errors.md).
LoadedCase load_case(const std::filesystem::path& file, const std::vector<std::string>& overrides,
                     plugin::Registry& registry);

// The same for a case already in memory (tests, studies); base_dir resolves relative paths.
LoadedCase resolve_case(json document, const std::filesystem::path& base_dir,
                        plugin::Registry& registry);

// resolve_case with a caller-supplied closure resolver instead of a registry (tests, tools);
// plugin_paths are validated and made absolute but not searched, and provenance lists no plugins.
LoadedCase resolve_case(json document, const std::filesystem::path& base_dir,
                        const schema::ClosureResolver& resolver);

// The checks across keys that a schema cannot express (regions, jets and probes inside the domain,
// time tables strictly increasing, a drag law when there is gas, ...) and the defaults that depend
// on other keys (placement region: the whole domain). Runs on a document validated against
// case_schema(); resolve_case calls it. Throws InputError naming the key.
void check_case(json& document, const std::filesystem::path& base_dir);

// The bounds of a number in a schema, as docs/config.md and `hsdpm plugins describe` print them:
// "[0, 1]", "> 0", "<= 10", or "" when it has none.
std::string schema_bounds_text(const json& property);

// docs/config.md as generated from case_schema().
std::string config_reference_markdown();

}  // namespace hsdpm::config
