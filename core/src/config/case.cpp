// case.cpp - a case file from disk to a validated, fully defaulted, closure-resolved document.
//
// Order (each step's errors name the file or the key): read and parse the file; apply the --set
// overrides in order; put plugin_paths first in the registry's search order; validate against
// case_schema(), resolving each closure slot and validating its params against the plugin's own
// schema; the cross-key checks of check_case(); provenance (hsdpm version, per slot the model,
// library, version, file, its SHA-256 and reference) for case.resolved.json.
#include "hsdpm/config/case.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hsdpm/config/json_file.hpp"
#include "hsdpm/error.hpp"
#include "hsdpm/particles/placement.hpp"
#include "hsdpm/plugin/library.hpp"
#include "hsdpm/plugin/models.hpp"
#include "hsdpm/sdk/constants.hpp"
#include "hsdpm/text.hpp"
#include "hsdpm/version.h"

namespace hsdpm::config {

namespace fs = std::filesystem;

namespace {

// Numbers as the user wrote them (0 stays 0, not 0.0).
std::string num(const json& x) { return x.dump(); }

std::string text_of(const char* s) { return s == nullptr ? std::string() : std::string(s); }

fs::path absolute_from(const fs::path& base_dir, const std::string& relative) {
  fs::path p(relative);
  if (p.is_relative()) p = base_dir / p;
  return p.lexically_normal();
}

// The cross-key checks collect their issues like the validator, so that a case with several
// mistakes is reported whole.
using Issues = std::vector<schema::Issue>;

void add(Issues& out, const std::string& path, const std::string& what) { out.push_back({path, path + ": " + what}); }

// A time table [[t, u], ...]: times >= 0 and strictly increasing. A number passes unchecked.
void check_time_table(const json& value, const std::string& path, Issues& out) {
  if (!value.is_array()) return;
  for (size_t i = 0; i < value.size(); ++i) {
    const json& t = value[i][0];
    const std::string at = path + "[" + std::to_string(i) + "][0]";
    if (t.get<double>() < 0) add(out, at, "times must be >= 0 s, got " + num(t));
    if (i > 0) {
      const json& previous = value[i - 1][0];
      if (!(t.get<double>() > previous.get<double>())) {
        add(out, at, "times must increase, got " + num(t) + " after " + num(previous));
      }
    }
  }
}

std::string domain_text(const json& domain) {
  return "the domain [0, " + num(domain["width"]) + "] x [0, " + num(domain["height"]) + "] m";
}

void check_placement(json& placement, const json& domain, const fs::path& base_dir, Issues& out) {
  const double width = domain["width"].get<double>();
  const double height = domain["height"].get<double>();
  const std::string method = placement["method"].get<std::string>();
  const std::string where = "particles.placement";
  auto only_for = [&](const char* key, const char* wanted) {
    if (placement.contains(key) && method != wanted) {
      add(out, where + "." + key, std::string("only used with method \"") + wanted + "\" (method is \"" + method +
                                      "\")");
    }
  };
  only_for("path", "file");
  only_for("spacing", "lattice");
  only_for("arrangement", "lattice");
  only_for("gap", "deposit");
  if (method == "file") {
    if (placement.contains("region")) {
      add(out, where + ".region", "not used with method \"file\" (the file gives the positions)");
    }
    if (!placement.contains("path")) {
      add(out, where + ".path", "required for method \"file\"");
      return;
    }
    const fs::path file = absolute_from(base_dir, placement["path"].get<std::string>());
    if (!fs::is_regular_file(file)) add(out, where + ".path", "no such file: " + file.string());
    placement["path"] = file.string();
    return;
  }
  if (method == "deposit" && !placement.contains("gap")) placement["gap"] = 0.0;
  if (method == "lattice") {
    if (!placement.contains("spacing")) placement["spacing"] = nullptr;
    if (!placement.contains("arrangement")) placement["arrangement"] = "square";
  }
  if (!placement.contains("region")) {
    placement["region"] = json::array({json::array({0, 0}), json::array({domain["width"], domain["height"]})});
    return;
  }
  const json& region = placement["region"];
  const double x0 = region[0][0].get<double>(), y0 = region[0][1].get<double>();
  const double x1 = region[1][0].get<double>(), y1 = region[1][1].get<double>();
  if (!(x0 < x1 && y0 < y1)) {
    add(out, where + ".region",
        "expected [[x0, y0], [x1, y1]] with x0 < x1 and y0 < y1, got " + region.dump());
  } else if (x0 < 0 || y0 < 0 || x1 > width || y1 > height) {
    add(out, where + ".region", region.dump() + " must lie inside " + domain_text(domain));
  }
}

void check_gas(const json& gas, const json& domain, Issues& out) {
  const double width = domain["width"].get<double>();
  const json& inlet = gas["inlet"];
  check_time_table(inlet["velocity"], "gas.inlet.velocity", out);
  const json& jets = inlet["jets"];
  for (size_t i = 0; i < jets.size(); ++i) {
    const std::string at = "gas.inlet.jets[" + std::to_string(i) + "]";
    const json& x = jets[i]["x"];
    const double x0 = x[0].get<double>(), x1 = x[1].get<double>();
    if (!(x0 < x1)) {
      add(out, at + ".x", "expected [x0, x1] with x0 < x1, got " + x.dump());
    } else if (x0 < 0 || x1 > width) {
      add(out, at + ".x", x.dump() + " must lie inside [0, " + num(domain["width"]) + "] m (the bottom of the domain)");
    } else {
      for (size_t j = 0; j < i; ++j) {
        const json& other = jets[j]["x"];
        if (x0 < other[1].get<double>() && other[0].get<double>() < x1) {
          add(out, at + ".x", x.dump() + " overlaps gas.inlet.jets[" + std::to_string(j) + "].x " + other.dump());
        }
      }
    }
    check_time_table(jets[i]["velocity"], at + ".velocity", out);
  }
}

void check_output(const json& output, bool has_gas, const json& domain, Issues& out) {
  const double width = domain["width"].get<double>();
  const double height = domain["height"].get<double>();
  const json& probes = output["probes"];
  if (!probes.empty() && !has_gas) {
    add(out, "output.probes", "probes measure the gas phase, but gas is null");
  }
  for (size_t i = 0; i < probes.size(); ++i) {
    const std::string at = "output.probes[" + std::to_string(i) + "]";
    const std::string name = probes[i]["name"].get<std::string>();
    if (name.empty() || name == "time" || name.find_first_of(",\"\n\r") != std::string::npos) {
      add(out, at + ".name",
          "must be a non-empty column name other than \"time\" without commas, quotes or line breaks, got " +
              json(name).dump());
    }
    for (size_t j = 0; j < i; ++j) {
      if (probes[j]["name"] == probes[i]["name"]) {
        add(out, at + ".name", json(name).dump() + " is already the name of output.probes[" + std::to_string(j) + "]");
      }
    }
    const json& position = probes[i]["position"];
    const double x = position[0].get<double>(), y = position[1].get<double>();
    if (x < 0 || x > width || y < 0 || y > height) {
      add(out, at + ".position", position.dump() + " is outside " + domain_text(domain));
    }
  }
  const json& formats = output["formats"];
  for (size_t i = 0; i < formats.size(); ++i) {
    for (size_t j = 0; j < i; ++j) {
      if (formats[i] == formats[j]) {
        add(out, "output.formats[" + std::to_string(i) + "]", formats[i].dump() + " is listed twice");
      }
    }
  }
}

json prepared(json document) {
  if (!document.is_object()) {
    throw InputError("a case must be a JSON object {...}, got " + std::string(document.type_name()));
  }
  document.erase("provenance");  // written by hsdpm, ignored on input
  return document;
}

// plugin_paths validated on its own (it must be usable before any closure is resolved) and made
// absolute.
std::vector<fs::path> case_plugin_paths(json& document, const fs::path& base_dir) {
  std::vector<fs::path> dirs;
  if (!document.contains("plugin_paths")) return dirs;
  json& paths = document["plugin_paths"];
  schema::validate(case_schema()["properties"]["plugin_paths"], paths, "plugin_paths");
  for (auto& p : paths) {
    const fs::path dir = absolute_from(base_dir, p.get<std::string>());
    p = dir.string();
    dirs.push_back(dir);
  }
  return dirs;
}

std::vector<schema::Issue> check_case_all(json& document, const fs::path& base_dir) {
  Issues out;
  if (!document.contains("name")) document["name"] = "case";
  const json& domain = document["domain"];
  check_placement(document["particles"]["placement"], domain, base_dir, out);

  const bool has_gas = document["gas"].is_object();
  if (has_gas) {
    check_gas(document["gas"], domain, out);
    if (!document["drag"].is_object()) {
      add(out, "drag",
          "required when gas is given: the drag law couples gas and particles (hsdpm plugins lists the drag laws)");
    }
  }
  check_output(document["output"], has_gas, domain, out);

  if (document.contains("plugin_paths")) {
    for (auto& p : document["plugin_paths"]) p = absolute_from(base_dir, p.get<std::string>()).string();
  }
  return out;
}

[[noreturn]] void fail(std::vector<schema::Issue> issues, const SourceLines* lines) {
  if (lines != nullptr) sort_in_document_order(issues, *lines);
  throw schema::issues_error(issues);
}

LoadedCase finish(json document, const fs::path& base_dir, const schema::ClosureResolver& resolver, const json& plugins,
                  const SourceLines* lines) {
  // Everything of the case itself first, so that a misspelt key is reported before a missing
  // plugin; then the closures (validating again is idempotent and resolves each slot). Each stage
  // reports all its issues; a later stage needs the earlier one's guarantees (types, then keys
  // inside the domain), so it runs only when the earlier found none.
  if (auto issues = schema::validate_all(case_schema(), document, ""); !issues.empty()) fail(std::move(issues), lines);
  if (auto issues = check_case_all(document, base_dir); !issues.empty()) fail(std::move(issues), lines);
  if (auto issues = schema::validate_all(case_schema(), document, "", resolver); !issues.empty()) {
    fail(std::move(issues), lines);
  }
  json provenance = json::object();
  provenance["hsdpm_version"] = HSDPM_VERSION_STRING;
  // Results of a native build differ from a portable one's at round-off: which one ran is part of
  // what makes a run repeatable.
#if defined(__GNUC__) && !defined(__clang__)
  const char* compiler = "GCC " __VERSION__;  // GCC's __VERSION__ is the number alone
#else
  const char* compiler = __VERSION__;
#endif
  provenance["build"] = {{"compiler", compiler}, {"native_cpu", HSDPM_BUILD_NATIVE != 0}};
  provenance["plugins"] = plugins;
  document["provenance"] = std::move(provenance);
  LoadedCase loaded;
  loaded.resolved = std::move(document);
  loaded.base_dir = base_dir;
  return loaded;
}

// The depth of a 2D bed belongs to the bed, not to its size distribution (docs/model.md, "Bed
// depth"): the default, the largest diameter, would make beds of different distributions run at
// different depths, and with the "particle" source the gas would carry a different weight per area
// in each. So a polydisperse bed with a gas phase must state it. A stated depth below half the
// largest diameter is no bed at all where the depth enters the model: a sphere twice as wide as
// the slab that holds it, a packed cell's particle volume beyond the cell's ("volume" void
// fraction), a gas that carries the bed's weight over a fraction of its true depth ("particle"
// source; 57 kPa instead of 1 kPa for a depth 1/50 of the diameter).
void check_depth(const json& resolved, const std::pair<double, double>& support, Issues& out) {
  if (!resolved["gas"].is_object() || resolved["particles"]["count"].get<uint64_t>() == 0) return;
  if (resolved["particles"]["placement"]["method"] == "file") return;  // diameters from the file
  const auto [d_min, d_max] = support;
  const json& depth = resolved["domain"]["depth"];
  if (depth.is_null()) {
    if (!(d_min < d_max)) return;
    add(out, "domain.depth",
        "required for a polydisperse bed (particles.size_distribution '" +
            resolved["particles"]["size_distribution"]["plugin"].get<std::string>() + "' spans " +
            number_text(d_min) + " to " + number_text(d_max) +
            " m): the depth is a property of the bed, and a default from the diameters would give "
            "beds of different size distributions different depths (docs/model.md, \"Bed depth\"); "
            "state it in metres, e.g. \"domain\": {\"depth\": " + num(json(d_max)) + "}");
    return;
  }
  const json& coupling = resolved["coupling"];
  const bool volume = coupling["void_fraction"] == "volume";
  const bool particle_source = coupling["source"] == "particle";
  if (!(volume || particle_source) || !(depth.get<double>() < 0.5 * d_max)) return;
  add(out, "domain.depth",
      num(depth) + " m is less than half the largest particle diameter " + number_text(d_max) +
          " m, which with coupling." + (volume ? "void_fraction \"volume\"" : "source \"particle\"") +
          " makes the gas see " + (volume ? "more particle volume than cell volume" : "the bed's weight over a sliver of its depth") +
          " (docs/model.md, \"Bed depth\"); give the depth of the bed in metres");
}

// Bounds of what a run can do, checked before it starts (so that `validate` refuses what `run`
// would) where they are cheap and certain.
constexpr double kMaxSteps = 1e9;  // at >= 1 us a step (no gas, no particles), 1e9 steps take > 15 min;
                                   // a coupled bed's step takes ms: a run of days
// The particle state alone (core/include/hsdpm/particles/particles.hpp: 13 doubles and a counter);
// the collision engine and the gas coupling need more, so this is a lower bound.
constexpr double kBytesPerParticle = 14 * 8;

void check_feasible(const json& resolved, const std::optional<std::pair<double, double>>& support, Issues& out) {
  const json& time = resolved["time"];
  const double step = time["step"].get<double>();
  double duration = time["end"].get<double>();
  double steps = duration / step;
  const json& settle = resolved["initialization"].value("settle", json());
  if (settle.is_object()) {
    duration += settle["duration"].get<double>();
    const json& settle_step = settle.value("time_step", json());
    steps += settle["duration"].get<double>() / (settle_step.is_number() ? settle_step.get<double>() : step);
  }
  if (steps > kMaxSteps) {
    add(out, "time.step",
        num(time["step"]) + " s gives " + number_text(steps) + " steps over the " + number_text(duration) +
            " s of the run (time.end plus any settling, at initialization.settle.time_step): more than " +
            number_text(kMaxSteps) + " steps would not finish; use a larger step");
  }

  const double count = static_cast<double>(resolved["particles"]["count"].get<uint64_t>());
  const long pages = sysconf(_SC_PHYS_PAGES), page_size = sysconf(_SC_PAGE_SIZE);
  const double memory = pages > 0 && page_size > 0 ? static_cast<double>(pages) * static_cast<double>(page_size) : 0;
  if (memory > 0 && count * kBytesPerParticle > memory) {
    add(out, "particles.count",
        num(resolved["particles"]["count"]) + " particles need more than " +
            number_text(count * kBytesPerParticle / 1e9) + " GB (at least " + number_text(kBytesPerParticle) +
            " bytes each), more than the " + number_text(memory / 1e9) + " GB of memory of this machine");
    return;  // the bound below would only repeat it
  }

  if (!support || count == 0) return;
  const json& placement = resolved["particles"]["placement"];
  if (placement["method"] == "file") return;
  const json& region = placement["region"];
  const double area = (region[1][0].get<double>() - region[0][0].get<double>()) *
                      (region[1][1].get<double>() - region[0][1].get<double>());
  const double d_min = support->first;
  const double least_disk_area = count * kPi * d_min * d_min / 4.0;
  if (least_disk_area > kDensestDiskPacking * area) {
    add(out, "particles.count",
        num(resolved["particles"]["count"]) + " particles of at least " + number_text(d_min) +
            " m (the smallest diameter of particles.size_distribution) cover at least " +
            number_text(least_disk_area) + " m^2, more than " + number_text(kDensestDiskPacking) +
            " (the densest packing of disks) of the region " + region.dump() + " of area " + number_text(area) +
            " m^2; enlarge the region or reduce the count");
  }
}

}  // namespace

void check_case(json& document, const fs::path& base_dir) {
  const Issues issues = check_case_all(document, base_dir);
  if (!issues.empty()) throw schema::issues_error(issues);
}

namespace {

// A case.resolved.json given again records the libraries it ran with: a library that is now
// another file, or the same file with other contents, may give other results.
void compare_libraries(const json& recorded, const json& now, std::vector<std::string>& warnings) {
  if (!recorded.is_object()) return;
  for (auto it = recorded.begin(); it != recorded.end(); ++it) {
    const auto current = now.find(it.key());
    if (current == now.end() || !it->is_object()) continue;
    const std::string then_file = it->value("file", std::string());
    const std::string now_file = current->value("file", std::string());
    const std::string then_hash = it->value("sha256", std::string());
    const std::string now_hash = current->value("sha256", std::string());
    if (then_file != now_file) {
      warnings.push_back(it.key() + ".plugin: the case records the library [" + then_file + "], this run uses [" +
                         now_file + "]");
    } else if (!then_hash.empty() && then_hash != now_hash) {
      warnings.push_back(it.key() + ".plugin: [" + now_file + "] has changed since the case recorded it (sha256 " +
                         then_hash + ", now " + now_hash + "): results may differ from the recorded run's");
    }
  }
}

LoadedCase resolve_with_registry(json document, const fs::path& base_dir, plugin::Registry& registry,
                                 const SourceLines* lines) {
  const json recorded_plugins =
      document.is_object() && document.contains("provenance") && document["provenance"].is_object()
          ? document["provenance"].value("plugins", json())
          : json();
  std::vector<std::string> warnings;
  document = prepared(std::move(document));
  const std::vector<fs::path> dirs = case_plugin_paths(document, base_dir);
  if (!dirs.empty()) registry.set_case_plugin_paths(dirs);

  json plugins = json::object();
  std::optional<std::pair<double, double>> size_support;  // [d_min, d_max] of particles.size_distribution
  const schema::ClosureResolver resolver = [&](const std::string& kind, json& slot, const std::string& path) {
    hsdpm_kind k{};
    if (!plugin::kind_from_name(kind, &k)) {
      throw std::logic_error("case schema: unknown closure kind '" + kind + "' at " + path);
    }
    const std::string name = slot["plugin"].get<std::string>();
    const plugin::ModelEntry entry = registry.resolve(k, name, base_dir, path + ".plugin");
    for (const auto& shadowed : registry.shadowed()) {
      if (shadowed.entry.model->kind != k || name != shadowed.entry.model->name) continue;
      warnings.push_back(path + ".plugin: " + kind + " model '" + name + "' is found in more than one place: using [" +
                         entry.library->path().string() + "], not [" + shadowed.entry.library->path().string() +
                         "] (the first in the plugin search path wins; docs/abi.md, \"Discovery\")");
    }
    const hsdpm_model& model = *entry.model;
    const std::string label = path + ".plugin: " + kind + " model '" + text_of(model.name) + "' of " +
                              entry.library->path().string();
    json schema;
    const std::string schema_text = text_of(model.params_schema);
    if (schema_text.empty()) {
      schema = {{"type", "object"}, {"additionalProperties", false}};
    } else {
      try {
        schema = json::parse(schema_text);
      } catch (const json::parse_error& e) {
        throw InputError(label + " has a parameter schema that is not JSON: " + e.what());
      }
    }
    try {
      schema::check_schema(schema);
    } catch (const std::invalid_argument& e) {
      throw InputError(label + " has an unusable parameter schema: " + e.what());
    }
    schema::validate(schema, slot["params"], path + ".params");
    // Some parameters only the plugin can judge (a sieve table's fractions summing to 1, two keys
    // that exclude each other): creating one instance here makes `validate` refuse them as `run`
    // would, with the slot named.
    try {
      if (k == HSDPM_KIND_SIZE_DISTRIBUTION) {
        const plugin::SizeDistribution trial(entry, slot["params"]);
        size_support = trial.support();
      } else {
        const plugin::Instance trial(entry, slot["params"]);
      }
    } catch (const InputError& e) {
      throw InputError(path + ".params: " + e.what());
    }
    const hsdpm_plugin& library = entry.library->descriptor();
    plugins[path] = {{"kind", kind},
                     {"model", text_of(model.name)},
                     {"library", text_of(library.library)},
                     {"version", text_of(library.version)},
                     {"file", entry.library->path().string()},
                     {"sha256", plugin::sha256_of_file(entry.library->path())},
                     {"reference", text_of(model.reference)}};
  };
  LoadedCase loaded = finish(std::move(document), base_dir, resolver, plugins, lines);
  Issues issues;
  if (size_support) check_depth(loaded.resolved, *size_support, issues);
  check_feasible(loaded.resolved, size_support, issues);
  if (!issues.empty()) fail(std::move(issues), lines);
  compare_libraries(recorded_plugins, loaded.resolved["provenance"]["plugins"], warnings);
  loaded.warnings = std::move(warnings);
  return loaded;
}

}  // namespace

LoadedCase resolve_case(json document, const fs::path& base_dir, plugin::Registry& registry) {
  return resolve_with_registry(std::move(document), base_dir, registry, nullptr);
}

LoadedCase resolve_case(json document, const fs::path& base_dir, const schema::ClosureResolver& resolver) {
  document = prepared(std::move(document));
  case_plugin_paths(document, base_dir);
  return finish(std::move(document), base_dir, resolver, json::object(), nullptr);
}

LoadedCase load_case(const fs::path& file, const std::vector<std::string>& overrides,
                     plugin::Registry& registry) {
  SourceLines lines;
  json document = read_json_file<json>(file, "case file", &lines);
  if (!document.is_object()) {
    throw InputError(file.string() + ": a case file must be a JSON object {...}, got " +
                     std::string(document.type_name()));
  }
  // Paths in a --set value are the command line's, relative to the working directory.
  for (const auto& assignment : overrides) apply_command_line_override(document, assignment, fs::current_path());
  if (!document.contains("name")) document["name"] = file.stem().string();

  const fs::path base_dir = fs::absolute(file).parent_path().lexically_normal();
  LoadedCase loaded = resolve_with_registry(std::move(document), base_dir, registry, &lines);
  loaded.file = fs::absolute(file).lexically_normal();
  loaded.resolved["provenance"]["case_file"] = loaded.file.string();
  loaded.resolved["provenance"]["overrides"] = overrides;
  for (const auto& warning : loaded.warnings) std::cerr << "hsdpm: warning: " << warning << "\n";
  return loaded;
}

}  // namespace hsdpm::config
