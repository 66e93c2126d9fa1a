// hsdpm/config/schema.hpp - the JSON Schema subset that case files and plugin parameters use.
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

#include <nlohmann/json.hpp>

#include "hsdpm/error.hpp"

namespace hsdpm::config {

using json = nlohmann::json;

// Called for every closure slot (a value whose schema has "x-closure": kind): it must resolve the
// plugin, validate and fill slot["params"] against the plugin's own schema. path is the slot's
// dotted path, e.g. "drag".
using ClosureResolver = std::function<void(const std::string& kind, json& slot, const std::string& path)>;

// Validates `value` against `schema` and fills defaults in place. `path` is the dotted JSON path
// of value, used in messages ("" for the document root). Throws InputError:
//   "particles.density: must be > 0 kg/m^3, got -5"
//   "partcles: unknown key (did you mean 'particles'?)"
void validate(const json& schema, json& value, const std::string& path,
              const ClosureResolver& resolver = nullptr);

// Checks that a schema uses only the supported subset and that its defaults validate against it.
// Throws std::invalid_argument with the reason.
void check_schema(const json& schema);

}  // namespace hsdpm::config
