// Checks case validation end to end in memory: the case schema's defaults, the messages a user gets
// for the common mistakes (misspelt key, out-of-range value, non-increasing time table, things
// outside the domain), closure params validated through the resolver, and load_case's file errors,
// because the case file is the contract every run and study starts from. Closures are resolved by a
// fake resolver here; the last tests use the real registry with the built-in plugins when built.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "hsdpm/config/case.hpp"
#include "hsdpm/schema/schema.hpp"

namespace {

namespace fs = std::filesystem;
using hsdpm::InputError;
using hsdpm::schema::ClosureResolver;
using hsdpm::config::json;
using hsdpm::config::LoadedCase;

// A stand-in for the registry: a few models per kind, with parameter schemas in the plugin style.
const json& fake_models() {
  static const json models = json::parse(R"({
    "size_distribution": {
      "uniform": {"type": "object", "additionalProperties": false, "required": ["diameter"],
                  "properties": {"diameter": {"type": "number", "exclusiveMinimum": 0, "x-units": "m"}}}
    },
    "collision": {
      "wang_mason": {"type": "object", "additionalProperties": false,
                     "properties": {"restitution": {"type": "number", "minimum": 0, "maximum": 1,
                                                    "default": 0.9, "x-units": "1"},
                                    "friction": {"type": "number", "minimum": 0, "default": 0.3}}}
    },
    "drag": {"wen_yu": {"type": "object", "additionalProperties": false, "properties": {}}},
    "gas_solver": {"ice": {"type": "object", "additionalProperties": false,
                           "properties": {"tolerance": {"type": "number", "exclusiveMinimum": 0,
                                                        "default": 1e-8}}}}
  })");
  return models;
}

struct FakeResolver {
  std::vector<std::string> calls;  // "kind path"
  ClosureResolver function() {
    return [this](const std::string& kind, json& slot, const std::string& path) {
      calls.push_back(kind + " " + path);
      const json& of_kind = fake_models().at(kind);
      const std::string name = slot["plugin"].get<std::string>();
      if (!of_kind.contains(name)) throw InputError(path + ".plugin: no " + kind + " model '" + name + "'");
      hsdpm::schema::validate(of_kind[name], slot["params"], path + ".params");
    };
  }
};

json granular_case() {
  return json::parse(R"({
    "domain": {"width": 0.15, "height": 0.5},
    "time": {"end": 1.0},
    "particles": {"count": 100, "density": 2700,
                  "size_distribution": {"plugin": "uniform", "params": {"diameter": 0.004}}},
    "collisions": {"particle_particle": {"plugin": "wang_mason", "params": {"restitution": 0.9, "friction": 0.3}},
                   "particle_wall": {"plugin": "wang_mason"}}
  })");
}

json gas_case() {
  json doc = granular_case();
  doc["gas"] = json::parse(R"({"solver": {"plugin": "ice"}, "cells": [15, 25],
                               "inlet": {"velocity": 2.67}})");
  doc["drag"] = {{"plugin", "wen_yu"}};
  return doc;
}

LoadedCase resolved(json doc, const fs::path& base = "/cases") {
  FakeResolver fake;
  return hsdpm::config::resolve_case(std::move(doc), base, fake.function());
}

std::string error_of(json doc) {
  try {
    resolved(std::move(doc));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CaseSchema, IsAValidSchemaOfTheSupportedSubset) {
  EXPECT_NO_THROW(hsdpm::schema::check_schema(hsdpm::config::case_schema()));
}

TEST(CaseSchema, EveryKeyHasADescription) {
  std::vector<std::string> missing;
  std::function<void(const json&, const std::string&)> walk = [&](const json& schema, const std::string& path) {
    if (!schema.contains("description")) missing.push_back(path);
    if (schema.contains("properties")) {
      for (auto it = schema["properties"].begin(); it != schema["properties"].end(); ++it) {
        walk(it.value(), path.empty() ? it.key() : path + "." + it.key());
      }
    }
    if (schema.contains("items") && schema["items"].contains("properties")) walk(schema["items"], path + "[]");
  };
  walk(hsdpm::config::case_schema(), "");
  EXPECT_TRUE(missing.empty()) << "keys without a description: " << ::testing::PrintToString(missing);
}

TEST(Case, MinimalGranularCaseGetsEveryDefault) {
  FakeResolver fake;
  const LoadedCase loaded = hsdpm::config::resolve_case(granular_case(), "/cases", fake.function());
  const json& c = loaded.resolved;
  EXPECT_EQ(c["name"], "case");
  EXPECT_EQ(c["time"]["step"], 1e-4);
  EXPECT_EQ(c["gravity"], json::array({0, -9.81}));
  EXPECT_TRUE(c["domain"]["depth"].is_null());
  EXPECT_EQ(c["domain"]["periodic"], json::array({false, false}));
  EXPECT_EQ(c["particles"]["seed"], 1);
  EXPECT_EQ(c["particles"]["placement"]["method"], "random");
  EXPECT_EQ(c["particles"]["placement"]["region"], json::parse("[[0.0, 0.0], [0.15, 0.5]]"));
  EXPECT_EQ(c["particles"]["initial_velocity"]["std"], 0);
  EXPECT_EQ(c["collisions"]["particle_wall"]["params"]["restitution"], 0.9) << "plugin defaults filled";
  EXPECT_TRUE(c["gas"].is_null());
  EXPECT_TRUE(c["drag"].is_null());
  EXPECT_EQ(c["coupling"]["void_fraction"], "hoomans");
  EXPECT_EQ(c["coupling"]["source"], "particle");
  EXPECT_EQ(c["coupling"]["integration"], "explicit");
  EXPECT_EQ(c["output"]["probes"], json::array());
  EXPECT_EQ(c["output"]["formats"], json::array({"csv", "vtk"}));
  EXPECT_EQ(c["plugin_paths"], json::array());
  EXPECT_TRUE(c["initialization"].is_object());
  EXPECT_FALSE(c["initialization"].contains("settle")) << "no settling unless asked";
  EXPECT_FALSE(c["provenance"]["hsdpm_version"].get<std::string>().empty());
  EXPECT_FALSE(c["provenance"]["build"]["compiler"].get<std::string>().empty());
  EXPECT_TRUE(c["provenance"]["build"]["native_cpu"].is_boolean());
  EXPECT_EQ(loaded.base_dir, fs::path("/cases"));
  EXPECT_EQ(fake.calls, (std::vector<std::string>{"collision collisions.particle_particle",
                                                  "collision collisions.particle_wall",
                                                  "size_distribution particles.size_distribution"}));
}

TEST(Case, ResolvedCaseValidatesAgainAndIsStable) {
  const json once = resolved(granular_case()).resolved;
  const json twice = resolved(once).resolved;
  EXPECT_EQ(once, twice);
}

TEST(Case, GasCaseGetsGasDefaults) {
  FakeResolver fake;
  const json c = hsdpm::config::resolve_case(gas_case(), "/cases", fake.function()).resolved;
  EXPECT_EQ(c["gas"]["viscosity"], 1.8e-5);
  EXPECT_EQ(c["gas"]["temperature"], 293.15);
  EXPECT_EQ(c["gas"]["molar_mass"], 0.028965);
  EXPECT_EQ(c["gas"]["outlet_pressure"], 101325);
  EXPECT_EQ(c["gas"]["walls"], "no_slip");
  EXPECT_EQ(c["gas"]["inlet"]["jets"], json::array());
  EXPECT_EQ(c["gas"]["solver"]["params"]["tolerance"], 1e-8);
  EXPECT_EQ(c["coupling"]["min_void_fraction"], 0.2);
  EXPECT_EQ(fake.calls.size(), 5u);
}

TEST(Case, MisspeltTopLevelKeySuggests) {
  json doc = granular_case();
  doc["partcles"] = doc["particles"];
  doc.erase("particles");
  EXPECT_EQ(error_of(doc), "partcles: unknown key (did you mean 'particles'?)");
}

TEST(Case, MisspeltNestedKeySuggests) {
  json doc = granular_case();
  doc["particles"]["placment"] = {{"method", "random"}};
  EXPECT_EQ(error_of(doc), "particles.placment: unknown key (did you mean 'placement'?)");
}

TEST(Case, NegativeDensityNamesKeyBoundAndUnit) {
  json doc = granular_case();
  doc["particles"]["density"] = -5;
  EXPECT_EQ(error_of(doc), "particles.density: must be > 0 kg/m^3, got -5");
}

TEST(Case, RequiredKeys) {
  for (const auto& [pointer, message] : std::vector<std::pair<std::string, std::string>>{
           {"/domain/width", "domain.width: required key is missing"},
           {"/time/end", "time.end: required key is missing"},
           {"/particles/count", "particles.count: required key is missing"},
           {"/particles/size_distribution", "particles.size_distribution: required key is missing"},
           {"/collisions/particle_wall", "collisions.particle_wall: required key is missing"},
           {"/collisions/particle_wall/plugin", "collisions.particle_wall.plugin: required key is missing"},
           {"/time", "time: required key is missing"}}) {
    json doc = granular_case();
    const json::json_pointer p(pointer);
    doc[p.parent_pointer()].erase(p.back());
    EXPECT_EQ(error_of(doc), message) << pointer;
  }
}

TEST(Case, TypesAndRanges) {
  auto with = [](const std::string& pointer, const json& value) {
    json doc = granular_case();
    doc[json::json_pointer(pointer)] = value;
    return error_of(doc);
  };
  EXPECT_EQ(with("/time/step", "abc"), "time.step: expected a number, got \"abc\"");
  EXPECT_EQ(with("/particles/count", 2.5), "particles.count: expected an integer, got 2.5");
  EXPECT_EQ(with("/particles/count", -1), "particles.count: must be >= 0, got -1");
  EXPECT_EQ(with("/domain/periodic", json::array({true})), "domain.periodic: expected 2 items, got 1");
  EXPECT_EQ(with("/gravity", json::array({0, -9.81, 0})), "gravity: expected 2 items, got 3");
  EXPECT_EQ(with("/particles/placement", {{"method", "randm"}}),
            "particles.placement.method: must be one of \"random\", \"lattice\", \"deposit\", \"file\", got "
            "\"randm\" (did you mean \"random\"?)");
  EXPECT_EQ(with("/particles/placement", {{"method", "deposit"}, {"gap", -0.1}}),
            "particles.placement.gap: must be >= 0, got -0.1");
  EXPECT_EQ(with("/particles/initial_velocity", {{"std", -1}}),
            "particles.initial_velocity.std: must be >= 0 m/s, got -1");
  EXPECT_EQ(with("/coupling", {{"source", "partcle"}}),
            "coupling.source: must be one of \"particle\", \"two_fluid\", got \"partcle\" (did you mean \"particle\"?)");
  EXPECT_EQ(with("/domain/depth", 0), "domain.depth: must be > 0 m, got 0");
}

TEST(Case, IntegralCountWrittenAsFloatIsAccepted) {
  json doc = granular_case();
  doc["particles"]["count"] = 2400.0;
  const json c = resolved(doc).resolved;
  EXPECT_TRUE(c["particles"]["count"].is_number_integer());
  EXPECT_EQ(c["particles"]["count"], 2400);
}

TEST(Case, PluginParamsAreValidatedWithTheSlotPath) {
  json doc = granular_case();
  doc["collisions"]["particle_wall"]["params"] = {{"restitution", 1.5}};
  EXPECT_EQ(error_of(doc), "collisions.particle_wall.params.restitution: must be <= 1, got 1.5");
  doc["collisions"]["particle_wall"]["params"] = {{"restitusion", 0.5}};
  EXPECT_EQ(error_of(doc), "collisions.particle_wall.params.restitusion: unknown key (did you mean 'restitution'?)");
  doc = granular_case();
  doc["particles"]["size_distribution"]["plugin"] = "unifrom";
  EXPECT_EQ(error_of(doc), "particles.size_distribution.plugin: no size_distribution model 'unifrom'");
  doc = granular_case();
  doc["particles"]["size_distribution"]["params"] = json::object();
  EXPECT_EQ(error_of(doc), "particles.size_distribution.params.diameter: required key is missing");
  doc = granular_case();
  doc["collisions"]["particle_wall"]["model"] = "x";
  EXPECT_EQ(error_of(doc), "collisions.particle_wall.model: unknown key (allowed: params, plugin)");
}

TEST(Case, GasNeedsADragLaw) {
  json doc = gas_case();
  doc.erase("drag");
  EXPECT_NE(error_of(doc).find("drag: required when gas is given"), std::string::npos);
  doc["drag"] = nullptr;
  EXPECT_NE(error_of(doc).find("drag: required when gas is given"), std::string::npos);
}

TEST(Case, GasCellsMustBePositiveIntegers) {
  json doc = gas_case();
  doc["gas"]["cells"] = {0, 25};
  EXPECT_EQ(error_of(doc), "gas.cells[0]: must be >= 1, got 0");
  doc["gas"]["cells"] = {15, 25, 3};
  EXPECT_EQ(error_of(doc), "gas.cells: expected 2 items, got 3");
  doc["gas"].erase("cells");
  EXPECT_EQ(error_of(doc), "gas.cells: required key is missing");
}

TEST(Case, TimeTableMustIncrease) {
  json doc = gas_case();
  doc["gas"]["inlet"]["velocity"] = json::parse("[[0, 2.67], [0.2, 2.67], [0.1, 1.78]]");
  EXPECT_EQ(error_of(doc), "gas.inlet.velocity[2][0]: times must increase, got 0.1 after 0.2");
  doc["gas"]["inlet"]["velocity"] = json::parse("[[0, 2.67], [0, 1.78]]");
  EXPECT_EQ(error_of(doc), "gas.inlet.velocity[1][0]: times must increase, got 0 after 0");
  doc["gas"]["inlet"]["velocity"] = json::parse("[[-1, 2.67]]");
  EXPECT_EQ(error_of(doc), "gas.inlet.velocity[0][0]: times must be >= 0 s, got -1");
  doc["gas"]["inlet"]["velocity"] = json::parse("[[0, 0.5], [0.2, 0.5], [0.2001, 0.25]]");
  EXPECT_EQ(error_of(doc), "");
}

TEST(Case, TimeTableFormErrorsListBothForms) {
  json doc = gas_case();
  doc["gas"]["inlet"]["velocity"] = json::parse("[[0, 2.67], [0.2]]");
  const std::string message = error_of(doc);
  EXPECT_EQ(message.rfind("gas.inlet.velocity: matches none of the allowed forms:", 0), 0u) << message;
  EXPECT_NE(message.find("gas.inlet.velocity[1]: expected 2 items, got 1"), std::string::npos) << message;
}

TEST(Case, JetsInsideTheBottomAndApart) {
  json doc = gas_case();
  doc["gas"]["inlet"]["jets"] = json::parse(R"([{"x": [0.0675, 0.0825], "velocity": [[0, 8.9], [0.2, 8.9], [0.2001, 1.78]]}])");
  EXPECT_EQ(error_of(doc), "");
  doc["gas"]["inlet"]["jets"][0]["x"] = {0.1, 0.2};
  EXPECT_EQ(error_of(doc), "gas.inlet.jets[0].x: [0.1,0.2] must lie inside [0, 0.15] m (the bottom of the domain)");
  doc["gas"]["inlet"]["jets"][0]["x"] = {0.1, 0.05};
  EXPECT_EQ(error_of(doc), "gas.inlet.jets[0].x: expected [x0, x1] with x0 < x1, got [0.1,0.05]");
  doc["gas"]["inlet"]["jets"] = json::parse(R"([{"x": [0.0, 0.05], "velocity": 1}, {"x": [0.04, 0.06], "velocity": 1}])");
  EXPECT_EQ(error_of(doc), "gas.inlet.jets[1].x: [0.04,0.06] overlaps gas.inlet.jets[0].x [0.0,0.05]");
  doc["gas"]["inlet"]["jets"] = json::parse(R"([{"x": [0.0, 0.05], "velocity": [[0.2, 1], [0.1, 1]]}])");
  EXPECT_EQ(error_of(doc), "gas.inlet.jets[0].velocity[1][0]: times must increase, got 0.1 after 0.2");
  doc["gas"]["inlet"]["jets"] = json::parse(R"([{"x": [0.0, 0.05]}])");
  EXPECT_EQ(error_of(doc), "gas.inlet.jets[0].velocity: required key is missing");
}

TEST(Case, RegionInsideTheDomain) {
  json doc = granular_case();
  doc["particles"]["placement"] = json::parse(R"({"method": "random", "region": [[0, 0], [0.15, 0.25]]})");
  EXPECT_EQ(error_of(doc), "");
  doc["particles"]["placement"]["region"] = json::parse("[[0, 0], [0.2, 0.25]]");
  EXPECT_EQ(error_of(doc),
            "particles.placement.region: [[0,0],[0.2,0.25]] must lie inside the domain [0, 0.15] x [0, 0.5] m");
  doc["particles"]["placement"]["region"] = json::parse("[[0.1, 0], [0.05, 0.25]]");
  EXPECT_NE(error_of(doc).find("x0 < x1 and y0 < y1"), std::string::npos);
}

TEST(Case, PlacementOptionsBelongToTheirMethod) {
  json doc = granular_case();
  doc["particles"]["placement"] = {{"method", "random"}, {"path", "p.csv"}};
  EXPECT_EQ(error_of(doc), "particles.placement.path: only used with method \"file\" (method is \"random\")");
  doc["particles"]["placement"] = {{"method", "random"}, {"spacing", 0.005}};
  EXPECT_EQ(error_of(doc), "particles.placement.spacing: only used with method \"lattice\" (method is \"random\")");
  doc["particles"]["placement"] = {{"method", "random"}, {"gap", 0.01}};
  EXPECT_EQ(error_of(doc), "particles.placement.gap: only used with method \"deposit\" (method is \"random\")");
  doc["particles"]["placement"] = {{"method", "file"}};
  EXPECT_EQ(error_of(doc), "particles.placement.path: required for method \"file\"");
  doc["particles"]["placement"] = {{"method", "file"}, {"path", "does-not-exist.csv"}};
  EXPECT_EQ(error_of(doc), "particles.placement.path: no such file: /cases/does-not-exist.csv");

  doc["particles"]["placement"] = {{"method", "lattice"}};
  const json c = resolved(doc).resolved;
  EXPECT_EQ(c["particles"]["placement"]["arrangement"], "square");
  EXPECT_TRUE(c["particles"]["placement"]["spacing"].is_null());
  EXPECT_EQ(c["particles"]["placement"]["region"], json::parse("[[0.0, 0.0], [0.15, 0.5]]"));
  doc["particles"]["placement"] = {{"method", "deposit"}};
  EXPECT_EQ(resolved(doc).resolved["particles"]["placement"]["gap"], 0.0);
}

TEST(Case, PlacementFileIsMadeAbsolute) {
  const fs::path dir = fs::temp_directory_path() / "hsdpm_unit_case_placement";
  fs::create_directories(dir);
  std::ofstream(dir / "particles.csv") << "x,y\n0.01,0.01\n";
  json doc = granular_case();
  doc["particles"]["placement"] = {{"method", "file"}, {"path", "particles.csv"}};
  const json c = resolved(doc, dir).resolved;
  EXPECT_EQ(c["particles"]["placement"]["path"], (dir / "particles.csv").string());
  fs::remove_all(dir);
}

TEST(Case, ProbesInsideTheDomainWithUniqueNames) {
  json doc = gas_case();
  doc["output"]["probes"] = json::parse(R"([{"name": "p_0.2", "quantity": "pressure", "position": [0.075, 0.2]}])");
  EXPECT_EQ(error_of(doc), "");
  doc["output"]["probes"][0]["position"] = {0.3, 0.2};
  EXPECT_EQ(error_of(doc), "output.probes[0].position: [0.3,0.2] is outside the domain [0, 0.15] x [0, 0.5] m");
  doc["output"]["probes"] = json::parse(R"([{"name": "p", "quantity": "pressure", "position": [0.075, 0.2]},
                                            {"name": "p", "quantity": "void_fraction", "position": [0.075, 0.1]}])");
  EXPECT_EQ(error_of(doc), "output.probes[1].name: \"p\" is already the name of output.probes[0]");
  doc["output"]["probes"] = json::parse(R"([{"name": "p", "quantity": "presure", "position": [0.075, 0.2]}])");
  EXPECT_NE(error_of(doc).find("output.probes[0].quantity: must be one of"), std::string::npos);
  doc["output"]["probes"] = json::parse(R"([{"name": "time", "quantity": "pressure", "position": [0.075, 0.2]}])");
  EXPECT_NE(error_of(doc).find("output.probes[0].name: must be a non-empty column name"), std::string::npos);

  json granular = granular_case();
  granular["output"]["probes"] = json::parse(R"([{"name": "p", "quantity": "pressure", "position": [0.075, 0.2]}])");
  EXPECT_EQ(error_of(granular), "output.probes: probes measure the gas phase, but gas is null");
}

TEST(Case, OutputFormatsOnceEach) {
  json doc = granular_case();
  doc["output"]["formats"] = {"csv", "vtk", "csv"};
  EXPECT_EQ(error_of(doc), "output.formats[2]: \"csv\" is listed twice");
  doc["output"]["formats"] = {"csv", "netcdf"};
  EXPECT_NE(error_of(doc).find("output.formats[1]: must be one of \"csv\", \"vtk\", \"hdf5\""), std::string::npos);
}

TEST(Case, ProvenanceOnInputIsReplaced) {
  json doc = granular_case();
  doc["provenance"] = {{"hsdpm_version", "0.0.0-old"}, {"anything", {1, 2, 3}}};
  const json c = resolved(doc).resolved;
  EXPECT_NE(c["provenance"]["hsdpm_version"], "0.0.0-old");
  EXPECT_FALSE(c["provenance"].contains("anything"));
}

TEST(Case, PluginPathsAreRelativeToTheCaseFolder) {
  json doc = granular_case();
  doc["plugin_paths"] = {"plugins", "/opt/hsdpm/plugins", "../shared"};
  const json c = resolved(doc, "/cases/bed").resolved;
  EXPECT_EQ(c["plugin_paths"], json::array({"/cases/bed/plugins", "/opt/hsdpm/plugins", "/cases/shared"}));
  doc["plugin_paths"] = {1};
  EXPECT_EQ(error_of(doc), "plugin_paths[0]: expected a string, got 1");
}

TEST(Case, InitializationSettle) {
  json doc = gas_case();
  doc["initialization"]["settle"] = {{"gas_velocity", 1.78}};
  EXPECT_EQ(error_of(doc), "initialization.settle.duration: required key is missing");
  doc["initialization"]["settle"]["duration"] = 0.5;
  EXPECT_EQ(error_of(doc), "");
}

TEST(Case, PaperSluggingBedValidates) {
  // docs/validation.md, "The paper's cases": the slugging bed of Figure 2 with a probe 0.2 m above the
  // centre of the bottom plate.
  const json doc = json::parse(R"({
    "name": "slugging_uniform",
    "domain": {"width": 0.15, "height": 0.5},
    "time": {"step": 1e-4, "end": 10},
    "particles": {"count": 2400, "density": 2700, "seed": 42,
                  "size_distribution": {"plugin": "uniform", "params": {"diameter": 0.004}}},
    "collisions": {"particle_particle": {"plugin": "wang_mason", "params": {"restitution": 0.9, "friction": 0.3}},
                   "particle_wall": {"plugin": "wang_mason", "params": {"restitution": 0.9, "friction": 0.3}}},
    "gas": {"solver": {"plugin": "ice"}, "cells": [15, 25], "inlet": {"velocity": 2.67}},
    "drag": {"plugin": "wen_yu"},
    "initialization": {},
    "output": {"probes": [{"name": "p_0.2m", "quantity": "pressure", "position": [0.075, 0.2]}],
               "probe_interval": 1e-3, "formats": ["csv", "hdf5"]}
  })");
  const json c = resolved(doc).resolved;
  EXPECT_EQ(c["name"], "slugging_uniform");
  EXPECT_EQ(c["particles"]["seed"], 42);
}

TEST(LoadCase, MissingFileNamesTheFile) {
  hsdpm::plugin::Registry registry(std::vector<fs::path>{});
  try {
    hsdpm::config::load_case("/nonexistent/case.json", {}, registry);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/case.json: cannot open the case file (no such file)");
  }
}

TEST(LoadCase, SyntaxErrorNamesFileLineAndColumn) {
  const fs::path file = fs::temp_directory_path() / "hsdpm_unit_syntax.json";
  std::ofstream(file) << "{\n  \"name\": \"x\",\n  \"time\": {\"end\": 1,}\n}\n";
  hsdpm::plugin::Registry registry(std::vector<fs::path>{});
  try {
    hsdpm::config::load_case(file, {}, registry);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(file.string() + ":3:", 0), 0u) << message;
    EXPECT_NE(message.find("JSON syntax error"), std::string::npos) << message;
  }
  std::ofstream(file) << "[1, 2]";
  try {
    hsdpm::config::load_case(file, {}, registry);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), file.string() + ": a case file must be a JSON object {...}, got array");
  }
  fs::remove(file);
}

TEST(LoadCase, OverridesApplyBeforeValidation) {
  const fs::path file = fs::temp_directory_path() / "hsdpm_unit_override.json";
  std::ofstream(file) << granular_case().dump();
  hsdpm::plugin::Registry registry(std::vector<fs::path>{});
  try {
    hsdpm::config::load_case(file, {"particles.density=-5"}, registry);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "particles.density: must be > 0 kg/m^3, got -5");
  }
  try {
    hsdpm::config::load_case(file, {"particles.density"}, registry);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "--set 'particles.density': expected key.path=VALUE (no '=' found)");
  }
  fs::remove(file);
}

// ---- with the real registry and the built-in plugins -------------------------------------------

bool has_built_plugins() {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(HSDPM_TEST_PLUGIN_DIR, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("hsdpm_", 0) == 0 && entry.path().extension() == ".so") return true;
  }
  return false;
}

TEST(LoadCaseWithPlugins, ResolvesBuiltInClosuresAndRecordsProvenance) {
  if (!has_built_plugins()) GTEST_SKIP() << "no built plugins in " << HSDPM_TEST_PLUGIN_DIR;
  const fs::path dir = fs::temp_directory_path() / "hsdpm_unit_real";
  fs::create_directories(dir);
  const fs::path file = dir / "slug.json";
  std::ofstream(file) << granular_case().dump(2);
  hsdpm::plugin::Registry registry(std::vector<fs::path>{HSDPM_TEST_PLUGIN_DIR});
  LoadedCase loaded;
  try {
    loaded = hsdpm::config::load_case(file, {"collisions.particle_wall.params.restitution=0.86"}, registry);
  } catch (const InputError& e) {
    fs::remove_all(dir);
    FAIL() << e.what();
  }
  const json& c = loaded.resolved;
  EXPECT_EQ(c["name"], "slug") << "the default name is the file's stem";
  EXPECT_EQ(c["collisions"]["particle_wall"]["params"]["restitution"], 0.86);
  EXPECT_TRUE(c["collisions"]["particle_wall"]["params"].contains("friction")) << "plugin defaults filled";
  const json& slot = c["provenance"]["plugins"]["collisions.particle_wall"];
  EXPECT_EQ(slot["model"], "wang_mason");
  EXPECT_EQ(slot["library"], "hard_sphere_collisions");
  EXPECT_FALSE(slot["version"].get<std::string>().empty());
  EXPECT_FALSE(slot["reference"].get<std::string>().empty());
  EXPECT_TRUE(c["provenance"]["plugins"].contains("particles.size_distribution"));
  EXPECT_EQ(c["provenance"]["case_file"], fs::absolute(file).lexically_normal().string());
  EXPECT_EQ(c["provenance"]["overrides"], json::array({"collisions.particle_wall.params.restitution=0.86"}));
  EXPECT_EQ(loaded.base_dir, fs::absolute(dir).lexically_normal());

  try {
    hsdpm::config::load_case(file, {"collisions.particle_wall.params.restitution=1.5"}, registry);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "collisions.particle_wall.params.restitution: must be <= 1, got 1.5");
  }
  try {
    hsdpm::config::load_case(file, {"collisions.particle_wall.plugin=wang_masson"}, registry);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("collisions.particle_wall.plugin", 0), 0u) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace

namespace {

TEST(BuiltInPlugins, ParameterSchemasUseTheSupportedSubset) {
  if (!has_built_plugins()) GTEST_SKIP() << "no built plugins in " << HSDPM_TEST_PLUGIN_DIR;
  hsdpm::plugin::Registry registry(std::vector<fs::path>{HSDPM_TEST_PLUGIN_DIR});
  ASSERT_FALSE(registry.models().empty());
  for (const auto& entry : registry.models()) {
    const std::string name = entry.model->name;
    json schema;
    ASSERT_NO_THROW(schema = json::parse(entry.model->params_schema)) << name;
    EXPECT_NO_THROW(hsdpm::schema::check_schema(schema)) << name;
  }
}

}  // namespace

namespace {

// The depth of a 2D bed is a property of the bed (docs/model.md, "Bed depth"): a polydisperse bed
// with a gas phase must state it, a monodisperse one may leave it to its diameter, and a granular
// run needs none.
TEST(LoadCaseWithPlugins, APolydisperseBedWithGasMustStateItsDepth) {
  if (!has_built_plugins()) GTEST_SKIP() << "no built plugins in " << HSDPM_TEST_PLUGIN_DIR;
  hsdpm::plugin::Registry registry(std::vector<fs::path>{HSDPM_TEST_PLUGIN_DIR});
  const fs::path paper = fs::path(HSDPM_SOURCE_DIR) / "configs/paper";
  try {
    hsdpm::config::load_case(paper / "slugging_sigma_1.0mm.json", {"domain.depth=null"}, registry);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("domain.depth: required for a polydisperse bed (particles.size_distribution 'lognormal' "
                         "spans 0.003 to 0.005 m)",
                         0),
              0u)
        << what;
  }
  EXPECT_NO_THROW(hsdpm::config::load_case(paper / "slugging_uniform.json", {"domain.depth=null"}, registry));
  EXPECT_NO_THROW(hsdpm::config::load_case(paper / "slugging_sigma_1.0mm.json", {"domain.depth=null", "gas=null", "output.probes=[]"}, registry));
}

}  // namespace
