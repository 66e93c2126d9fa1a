// hsdpm/schema/schema.hpp - the JSON Schema subset that case files and plugin parameters use.
//
// Supported keywords (docs/abi.md, "Parameter schemas", lists them with examples):
//   type (string or array of: object, array, number, integer, boolean, string, null),
//   properties, required, additionalProperties (must be false for objects with properties),
//   default, description, enum, minimum, maximum, exclusiveMinimum, exclusiveMaximum,
//   items, minItems, maxItems, anyOf, and the annotations x-units, x-reference, x-closure
//   (a closure slot {plugin, params} of the named kind), x-doc-skip.
// Unknown keys in a value are errors with a "did you mean" suggestion. Defaults are filled in.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hsdpm/error.hpp"

namespace hsdpm::schema {

using json = nlohmann::json;

// Called for every closure slot (a value whose schema has "x-closure": kind): it must resolve the
// plugin, validate and fill slot["params"] against the plugin's own schema. path is the slot's
// dotted path, e.g. "drag".
using ClosureResolver = std::function<void(const std::string& kind, json& slot, const std::string& path)>;

// One problem of an input: the key path of the value concerned and the whole message, which
// starts with that path ("particles.density: must be > 0 kg/m^3, got -5").
struct Issue {
  std::string path;
  std::string message;
};

// Key paths as messages write them: child_path("particles", "count") is "particles.count",
// item_path("output.probes", 0) is "output.probes[0]" ("(top level)[0]" for the document's own).
std::string child_path(const std::string& path, const std::string& key);
std::string item_path(const std::string& path, size_t index);

// Every problem of `value` against `schema`, in the order the validator meets them; defaults are
// filled in place. `path` is the key path of value ("" for the document root). A value of the
// wrong type is one issue (its contents are not checked further); a closure slot is resolved only
// when the slot itself has no issue, and what the resolver throws (InputError) is an issue of the
// slot.
std::vector<Issue> validate_all(const json& schema, json& value, const std::string& path,
                                const ClosureResolver& resolver = nullptr);

// validate_all, throwing when there is any issue. Throws InputError:
//   "particles.density: must be > 0 kg/m^3, got -5"
//   "partcles: unknown key (did you mean 'particles'?)"
// or, for several, "3 errors:" and one indented line per issue.
void validate(const json& schema, json& value, const std::string& path,
              const ClosureResolver& resolver = nullptr);

// The InputError of validate(): the one message, or "N errors:" followed by one line per issue.
InputError issues_error(const std::vector<Issue>& issues);

// Checks that a schema uses only the supported subset and that its defaults validate against it,
// and the rules of hsdpm's schemas: an object with properties is closed ("additionalProperties":
// false) and its required keys are among them. Throws std::invalid_argument with the reason.
void check_schema(const json& schema);

// The supported subset alone: every keyword is one the validator implements, in a form it
// implements (additionalProperties only false, items one schema), and defaults validate (the
// validator fills them). A schema that passes is validated as JSON Schema (draft 7) says; the
// conformance test runs the cases of the JSON Schema test suite whose schemas pass it.
void check_schema_subset(const json& schema);

}  // namespace hsdpm::schema
