// Checks the JSON Schema subset validator keyword by keyword, the exact wording of its error
// messages and its default filling, because users (case files) and plugin authors (params schemas)
// meet these messages first and must be able to act on them without reading the code.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "hsdpm/schema/schema.hpp"

namespace {

using hsdpm::InputError;
using hsdpm::schema::check_schema;
using json = nlohmann::json;
using hsdpm::schema::validate;

// The message validate() throws, or "" when the value is accepted.
std::string error_of(const json& schema, json value, const std::string& path = "x") {
  try {
    validate(schema, value, path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

json validated(const json& schema, json value) {
  validate(schema, value, "");
  return value;
}

std::string schema_error(const json& schema) {
  try {
    check_schema(schema);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// ---- type --------------------------------------------------------------------------------------

TEST(SchemaType, AcceptsEachType) {
  EXPECT_EQ(error_of({{"type", "object"}}, json::object()), "");
  EXPECT_EQ(error_of({{"type", "array"}}, json::array()), "");
  EXPECT_EQ(error_of({{"type", "number"}}, 1.5), "");
  EXPECT_EQ(error_of({{"type", "number"}}, 3), "");
  EXPECT_EQ(error_of({{"type", "integer"}}, 3), "");
  EXPECT_EQ(error_of({{"type", "integer"}}, -3), "");
  EXPECT_EQ(error_of({{"type", "boolean"}}, true), "");
  EXPECT_EQ(error_of({{"type", "string"}}, "s"), "");
  EXPECT_EQ(error_of({{"type", "null"}}, nullptr), "");
}

TEST(SchemaType, MismatchNamesPathExpectationAndValue) {
  EXPECT_EQ(error_of({{"type", "number"}}, "abc", "time.step"), "time.step: expected a number, got \"abc\"");
  EXPECT_EQ(error_of({{"type", "integer"}}, 2.5, "particles.count"),
            "particles.count: expected an integer, got 2.5");
  EXPECT_EQ(error_of({{"type", "object"}}, json::array({1}), "domain"), "domain: expected an object, got [1]");
  EXPECT_EQ(error_of({{"type", "array"}}, 1, "gravity"), "gravity: expected an array, got 1");
  EXPECT_EQ(error_of({{"type", "boolean"}}, "yes", "b"), "b: expected a boolean (true or false), got \"yes\"");
  EXPECT_EQ(error_of({{"type", "string"}}, nullptr, "name"), "name: expected a string, got null");
  EXPECT_EQ(error_of({{"type", "null"}}, 0, "n"), "n: expected null, got 0");
}

TEST(SchemaType, ArrayOfTypes) {
  const json schema = {{"type", {"number", "null"}}};
  EXPECT_EQ(error_of(schema, nullptr), "");
  EXPECT_EQ(error_of(schema, 0.1), "");
  EXPECT_EQ(error_of(schema, "a", "domain.depth"), "domain.depth: expected a number or null, got \"a\"");
  EXPECT_EQ(error_of({{"type", {"object", "array", "null"}}}, 1, "v"),
            "v: expected an object, an array or null, got 1");
}

TEST(SchemaType, IntegralFloatIsAnIntegerAndStoredAsOne) {
  const json v = validated({{"type", "integer"}}, 2400.0);
  EXPECT_TRUE(v.is_number_integer());
  EXPECT_EQ(v.get<int>(), 2400);
  const json negative = validated({{"type", "integer"}}, -3.0);
  EXPECT_TRUE(negative.is_number_integer());
  EXPECT_EQ(negative.get<int>(), -3);
  // Where a number is allowed too, the value stays as written.
  EXPECT_TRUE(validated({{"type", {"number", "integer"}}}, 2.0).is_number_float());
}

TEST(SchemaType, LongValuesAreShortenedInMessages) {
  json big = json::array();
  for (int i = 0; i < 100; ++i) big.push_back(i);
  const std::string message = error_of({{"type", "object"}}, big, "v");
  EXPECT_LT(message.size(), 120u);
  EXPECT_NE(message.find("..."), std::string::npos);
}

TEST(SchemaType, RootPathIsNamedTopLevel) {
  EXPECT_EQ(error_of({{"type", "object"}}, 1, ""), "(top level): expected an object, got 1");
}

// ---- numbers -----------------------------------------------------------------------------------

TEST(SchemaBounds, EachBoundWithUnits) {
  const json density = {{"type", "number"}, {"exclusiveMinimum", 0}, {"x-units", "kg/m^3"}};
  EXPECT_EQ(error_of(density, -5, "particles.density"), "particles.density: must be > 0 kg/m^3, got -5");
  EXPECT_EQ(error_of(density, 0, "particles.density"), "particles.density: must be > 0 kg/m^3, got 0");
  EXPECT_EQ(error_of(density, 2700, "particles.density"), "");

  const json std_dev = {{"type", "number"}, {"minimum", 0}, {"x-units", "m/s"}};
  EXPECT_EQ(error_of(std_dev, 0), "");
  EXPECT_EQ(error_of(std_dev, -0.5, "s"), "s: must be >= 0 m/s, got -0.5");

  const json fraction = {{"type", "number"}, {"maximum", 1}, {"exclusiveMaximum", 2}};
  EXPECT_EQ(error_of(fraction, 1), "");
  EXPECT_EQ(error_of(fraction, 1.5, "e"), "e: must be <= 1, got 1.5");
  EXPECT_EQ(error_of({{"type", "number"}, {"exclusiveMaximum", 1}}, 1, "eps"), "eps: must be < 1, got 1");
}

TEST(SchemaBounds, BoundsApplyToIntegersAndSkipOtherTypes) {
  EXPECT_EQ(error_of({{"type", "integer"}, {"minimum", 1}}, 0, "gas.cells[0]"),
            "gas.cells[0]: must be >= 1, got 0");
  // Without a type, a bound constrains numbers only.
  EXPECT_EQ(error_of({{"minimum", 1}}, "text"), "");
}

TEST(SchemaBounds, FractionalBoundsPrintShortest) {
  EXPECT_EQ(error_of({{"type", "number"}, {"minimum", 0.0001}, {"x-units", "s"}}, 0.00001, "time.step"),
            "time.step: must be >= 0.0001 s, got 1e-05");
}

// ---- enum --------------------------------------------------------------------------------------

TEST(SchemaEnum, AcceptsListedValuesAndSuggests) {
  const json schema = {{"type", "string"}, {"enum", {"random", "lattice", "file"}}};
  EXPECT_EQ(error_of(schema, "lattice"), "");
  EXPECT_EQ(error_of(schema, "randm", "particles.placement.method"),
            "particles.placement.method: must be one of \"random\", \"lattice\", \"file\", got \"randm\" "
            "(did you mean \"random\"?)");
  EXPECT_EQ(error_of(schema, "grid", "m"), "m: must be one of \"random\", \"lattice\", \"file\", got \"grid\"");
}

TEST(SchemaEnum, NonStringValues) {
  EXPECT_EQ(error_of({{"enum", {1, 2, nullptr}}}, nullptr), "");
  EXPECT_EQ(error_of({{"enum", {1, 2}}}, 3, "k"), "k: must be one of 1, 2, got 3");
}

// ---- objects -----------------------------------------------------------------------------------

const json kParticles = json::parse(R"({
  "type": "object", "additionalProperties": false, "required": ["count"],
  "properties": {
    "count": {"type": "integer", "minimum": 0},
    "placement": {"type": "object", "additionalProperties": false,
                  "properties": {"method": {"type": "string", "default": "random"}}},
    "seed": {"type": "integer", "default": 1}
  }
})");

TEST(SchemaObject, UnknownKeyWithSuggestionTopLevelAndNested) {
  const json root = {{"type", "object"},
                     {"additionalProperties", false},
                     {"properties", {{"particles", kParticles}, {"domain", {{"type", "object"}}}}}};
  EXPECT_EQ(error_of(root, {{"partcles", json::object()}}, ""),
            "partcles: unknown key (did you mean 'particles'?)");
  EXPECT_EQ(error_of(root, {{"particles", {{"count", 1}, {"placment", json::object()}}}}, ""),
            "particles.placment: unknown key (did you mean 'placement'?)");
}

TEST(SchemaObject, UnknownKeyWithoutSuggestionListsAllowedKeys) {
  EXPECT_EQ(error_of(kParticles, {{"count", 1}, {"colour", "red"}}, "particles"),
            "particles.colour: unknown key (allowed: count, placement, seed)");
  EXPECT_EQ(error_of({{"type", "object"}, {"additionalProperties", false}}, {{"a", 1}}, "p"),
            "p.a: unknown key (no keys are allowed here)");
}

TEST(SchemaObject, RequiredKeyMissing) {
  EXPECT_EQ(error_of(kParticles, json::object(), "particles"), "particles.count: required key is missing");
  EXPECT_EQ(error_of(kParticles, json::object(), ""), "count: required key is missing");
}

TEST(SchemaObject, UnknownKeyIsReportedBeforeTheMissingOneItReplaces) {
  EXPECT_EQ(error_of(kParticles, {{"cont", 1}}, "particles"),
            "particles.cont: unknown key (did you mean 'count'?)");
}

TEST(SchemaObject, ObjectWithoutPropertiesAcceptsAnything) {
  EXPECT_EQ(error_of({{"type", "object"}}, {{"anything", {1, 2}}, {"else", nullptr}}), "");
}

TEST(SchemaObject, NestedValueErrorsCarryTheFullPath) {
  EXPECT_EQ(error_of(kParticles, {{"count", -1}}, "particles"), "particles.count: must be >= 0, got -1");
}

// ---- defaults ----------------------------------------------------------------------------------

TEST(SchemaDefaults, FilledForAbsentKeys) {
  const json v = validated(kParticles, {{"count", 5}});
  EXPECT_EQ(v["seed"], 1);
  EXPECT_FALSE(v.contains("placement")) << "an absent optional object without a default stays absent";
}

TEST(SchemaDefaults, PresentObjectGetsNestedDefaults) {
  const json v = validated(kParticles, {{"count", 5}, {"placement", json::object()}});
  EXPECT_EQ(v["placement"]["method"], "random");
}

TEST(SchemaDefaults, GivenValuesAreKept) {
  const json v = validated(kParticles, {{"count", 5}, {"seed", 7}, {"placement", {{"method", "file"}}}});
  EXPECT_EQ(v["seed"], 7);
  EXPECT_EQ(v["placement"]["method"], "file");
}

TEST(SchemaDefaults, ObjectDefaultIsItselfFilledRecursively) {
  const json schema = json::parse(R"({
    "type": "object", "additionalProperties": false,
    "properties": {
      "coupling": {"type": "object", "additionalProperties": false, "default": {},
                   "properties": {"source": {"type": "string", "default": "particle"},
                                  "inner": {"type": "object", "additionalProperties": false,
                                            "default": {"a": 2},
                                            "properties": {"a": {"type": "number"},
                                                           "b": {"type": "number", "default": 3}}}}}
    }
  })");
  const json v = validated(schema, json::object());
  EXPECT_EQ(v["coupling"]["source"], "particle");
  EXPECT_EQ(v["coupling"]["inner"]["a"], 2);
  EXPECT_EQ(v["coupling"]["inner"]["b"], 3);
}

TEST(SchemaDefaults, NullDefaultIsFilled) {
  const json schema = {{"type", "object"},
                       {"additionalProperties", false},
                       {"properties", {{"depth", {{"type", {"number", "null"}}, {"default", nullptr}}}}}};
  const json v = validated(schema, json::object());
  ASSERT_TRUE(v.contains("depth"));
  EXPECT_TRUE(v["depth"].is_null());
}

// ---- arrays ------------------------------------------------------------------------------------

TEST(SchemaArray, ItemCounts) {
  const json pair = {{"type", "array"}, {"minItems", 2}, {"maxItems", 2}};
  EXPECT_EQ(error_of(pair, {1, 2}), "");
  EXPECT_EQ(error_of(pair, {1, 2, 3}, "gas.cells"), "gas.cells: expected 2 items, got 3");
  EXPECT_EQ(error_of({{"type", "array"}, {"minItems", 1}}, json::array(), "t"), "t: expected at least 1 item, got 0");
  EXPECT_EQ(error_of({{"type", "array"}, {"minItems", 2}, {"maxItems", 3}}, {1}, "t"),
            "t: expected at least 2 items, got 1");
  EXPECT_EQ(error_of({{"type", "array"}, {"maxItems", 3}}, {1, 2, 3, 4}, "t"), "t: expected at most 3 items, got 4");
}

TEST(SchemaArray, ItemErrorsNameTheIndex) {
  const json probes = json::parse(R"({
    "type": "array",
    "items": {"type": "object", "additionalProperties": false, "required": ["name"],
              "properties": {"name": {"type": "string"}, "position": {"type": "array",
                             "items": {"type": "number"}, "minItems": 2, "maxItems": 2}}}
  })");
  EXPECT_EQ(error_of(probes, json::parse(R"([{"name": "a"}, {"name": 3}])"), "output.probes"),
            "output.probes[1].name: expected a string, got 3");
  EXPECT_EQ(error_of(probes, json::parse(R"([{"name": "a", "position": [0, "y"]}])"), "output.probes"),
            "output.probes[0].position[1]: expected a number, got \"y\"");
  EXPECT_EQ(error_of(probes, json::parse(R"([{}])"), "output.probes"),
            "output.probes[0].name: required key is missing");
}

TEST(SchemaArray, ItemDefaultsAreFilled) {
  const json schema = json::parse(R"({"type": "array", "items": {"type": "object",
    "additionalProperties": false, "properties": {"q": {"type": "string", "default": "pressure"}}}})");
  const json v = validated(schema, json::parse(R"([{}, {"q": "void_fraction"}])"));
  EXPECT_EQ(v[0]["q"], "pressure");
  EXPECT_EQ(v[1]["q"], "void_fraction");
}

TEST(SchemaArray, NestedArrays) {
  const json region = json::parse(R"({"type": "array", "minItems": 2, "maxItems": 2,
    "items": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}})");
  EXPECT_EQ(error_of(region, json::parse("[[0, 0], [1, 1]]")), "");
  EXPECT_EQ(error_of(region, json::parse("[[0, 0], [1]]"), "particles.placement.region"),
            "particles.placement.region[1]: expected 2 items, got 1");
}

// ---- anyOf -------------------------------------------------------------------------------------

const json kVelocity = json::parse(R"({
  "x-units": "m/s",
  "anyOf": [
    {"type": "number", "description": "a constant velocity"},
    {"type": "array", "minItems": 1, "description": "a table [[t, u], ...]",
     "items": {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}}
  ]
})");

TEST(SchemaAnyOf, FirstMatchingAlternativeWins) {
  EXPECT_EQ(error_of(kVelocity, 1.5), "");
  EXPECT_EQ(error_of(kVelocity, json::parse("[[0, 1], [0.2, 2]]")), "");
}

TEST(SchemaAnyOf, ErrorListsEachAlternative) {
  EXPECT_EQ(error_of(kVelocity, "fast", "gas.inlet.velocity"),
            "gas.inlet.velocity: matches none of the allowed forms: (1) a constant velocity: expected a number, "
            "got \"fast\"; (2) a table [[t, u], ...]: expected an array, got \"fast\"");
  const std::string deep = error_of(kVelocity, json::parse("[[0, 1], [0.2]]"), "gas.inlet.velocity");
  EXPECT_NE(deep.find("(2) a table [[t, u], ...]: gas.inlet.velocity[1]: expected 2 items, got 1"),
            std::string::npos)
      << deep;
}

TEST(SchemaAnyOf, DefaultsOfTheWinningAlternativeAreFilled) {
  const json schema = json::parse(R"({"anyOf": [
    {"type": "object", "additionalProperties": false, "required": ["a"],
     "properties": {"a": {"type": "number"}, "fill": {"type": "string", "default": "A"}}},
    {"type": "object", "additionalProperties": false, "required": ["b"],
     "properties": {"b": {"type": "number"}, "fill": {"type": "string", "default": "B"}}}
  ]})");
  EXPECT_EQ(validated(schema, {{"a", 1}})["fill"], "A");
  const json b = validated(schema, {{"b", 1}});
  EXPECT_EQ(b["fill"], "B");
  EXPECT_FALSE(b.contains("a")) << "a failed alternative must leave no trace";
}

// ---- closures and annotations ------------------------------------------------------------------

TEST(SchemaClosure, ResolverIsCalledWithKindSlotAndPath) {
  const json schema = json::parse(R"({
    "type": "object", "additionalProperties": false,
    "properties": {"drag": {"type": ["object", "null"], "x-closure": "drag", "additionalProperties": false,
      "required": ["plugin"],
      "properties": {"plugin": {"type": "string"}, "params": {"type": "object", "default": {}}}}}
  })");
  json value = {{"drag", {{"plugin", "wen_yu"}}}};
  std::string seen_kind, seen_path;
  validate(schema, value, "", [&](const std::string& kind, json& slot, const std::string& path) {
    seen_kind = kind;
    seen_path = path;
    EXPECT_TRUE(slot["params"].is_object()) << "slot defaults are filled before the resolver runs";
    slot["params"]["filled"] = true;
  });
  EXPECT_EQ(seen_kind, "drag");
  EXPECT_EQ(seen_path, "drag");
  EXPECT_EQ(value["drag"]["params"]["filled"], true);

  bool called = false;
  json none = {{"drag", nullptr}};
  validate(schema, none, "", [&](const std::string&, json&, const std::string&) { called = true; });
  EXPECT_FALSE(called) << "a null slot has nothing to resolve";
}

TEST(SchemaClosure, ResolverErrorsPropagate) {
  const json schema = {{"type", "object"}, {"x-closure", "drag"}};
  json value = json::object();
  EXPECT_THROW(validate(schema, value, "drag",
                        [](const std::string&, json&, const std::string& path) {
                          throw InputError(path + ".plugin: no drag model 'x'");
                        }),
               InputError);
}

TEST(SchemaAnnotations, DoNotConstrain) {
  const json schema = {{"type", "number"},
                       {"description", "d"},
                       {"x-units", "m"},
                       {"x-reference", "Hoomans et al. (1996)"},
                       {"x-doc-skip", true},
                       {"title", "t"}};
  EXPECT_EQ(error_of(schema, 1), "");
  EXPECT_EQ(schema_error(schema), "");
}

// ---- check_schema ------------------------------------------------------------------------------

TEST(CheckSchema, AcceptsTheSubset) {
  EXPECT_EQ(schema_error(kParticles), "");
  EXPECT_EQ(schema_error(kVelocity), "");
}

TEST(CheckSchema, RejectsUnsupportedKeyword) {
  const std::string message = schema_error({{"type", "string"}, {"pattern", "^a"}});
  EXPECT_NE(message.find("unsupported keyword 'pattern'"), std::string::npos) << message;
  const std::string nested = schema_error(
      {{"type", "object"}, {"additionalProperties", false}, {"properties", {{"e", {{"type", "number"}, {"minimun", 0}}}}}});
  EXPECT_NE(nested.find("/properties/e"), std::string::npos) << nested;
  EXPECT_NE(nested.find("did you mean 'minimum'?"), std::string::npos) << nested;
  EXPECT_NE(schema_error({{"oneOf", json::array({json::object()})}}).find("'oneOf'"), std::string::npos);
}

TEST(CheckSchema, PropertiesNeedAdditionalPropertiesFalse) {
  EXPECT_NE(schema_error({{"type", "object"}, {"properties", {{"a", {{"type", "number"}}}}}})
                .find("additionalProperties"),
            std::string::npos);
  EXPECT_NE(schema_error({{"type", "object"}, {"additionalProperties", true}}).find("only false"), std::string::npos);
}

TEST(CheckSchema, RejectsDefaultsThatDoNotValidate) {
  const std::string message = schema_error({{"type", "object"},
                                            {"additionalProperties", false},
                                            {"properties", {{"e", {{"type", "number"}, {"maximum", 1}, {"default", 2}}}}}});
  EXPECT_NE(message.find("/properties/e"), std::string::npos) << message;
  EXPECT_NE(message.find("must be <= 1, got 2"), std::string::npos) << message;
  EXPECT_NE(schema_error({{"type", "string"}, {"enum", {"a", "b"}}, {"default", "c"}}).find("default"),
            std::string::npos);
}

TEST(CheckSchema, RejectsMalformedKeywords) {
  EXPECT_NE(schema_error({{"type", "float"}}), "");
  EXPECT_NE(schema_error({{"type", json::array()}}), "");
  EXPECT_NE(schema_error({{"minimum", "0"}}), "");
  EXPECT_NE(schema_error({{"minItems", -1}}), "");
  EXPECT_NE(schema_error({{"minItems", 3}, {"maxItems", 2}}), "");
  EXPECT_NE(schema_error({{"enum", json::array()}}), "");
  EXPECT_NE(schema_error({{"anyOf", json::array()}}), "");
  EXPECT_NE(schema_error({{"items", {{"type", "nope"}}}}), "");
  EXPECT_NE(schema_error({{"x-units", 1}}), "");
  EXPECT_NE(schema_error({{"x-doc-skip", "yes"}}), "");
  EXPECT_NE(schema_error(json::array()), "");
  EXPECT_NE(schema_error({{"type", "object"},
                          {"additionalProperties", false},
                          {"properties", {{"a", {{"type", "number"}}}}},
                          {"required", {"b"}}})
                .find("'b' is not declared"),
            std::string::npos);
}

}  // namespace
