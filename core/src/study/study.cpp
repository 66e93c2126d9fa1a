// study.cpp - a study file from disk to its expanded, validated runs (see study/study.hpp).
#include "hsdpm/study/study.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "hsdpm/config/json_file.hpp"
#include "hsdpm/schema/schema.hpp"
#include "hsdpm/error.hpp"

namespace hsdpm::study {

namespace fs = std::filesystem;

namespace {

const char* const kSchemaText = R"json({
  "type": "object",
  "additionalProperties": false,
  "description": "A study: one base case expanded into runs (cases x grid x replicates). Relative paths are relative to the study file's folder.",
  "required": ["base"],
  "properties": {
    "name": {"type": "string", "description": "Name of the study (the report's title). Default: the study file's name without its extension."},
    "description": {"type": "string", "default": "", "description": "Free text: what the study compares and why; copied to study.json."},
    "base": {"type": ["string", "object"], "description": "The base case: a case file's path (relative to the study file), or a case object inline (its relative paths are relative to the study file)."},
    "set": {"type": "object", "default": {}, "description": "Overrides applied to the base for every run, before the cases' own: {\"key.path\": value} (the key paths of --set, docs/config.md \"Overrides\")."},
    "cases": {
      "type": "array", "default": [],
      "description": "Named variants of the base; each run of the study belongs to one. Empty: one case, \"base\".",
      "items": {
        "type": "object", "additionalProperties": false, "required": ["name"],
        "properties": {
          "name": {"type": "string", "description": "Name of the case: letters, digits, '.', '-', '+' and '_' (it names run folders)."},
          "description": {"type": "string", "default": "", "description": "Free text, copied to study.json."},
          "set": {"type": "object", "default": {}, "description": "Overrides of this case: {\"key.path\": value}; a value may be a whole closure slot {\"plugin\": ..., \"params\": {...}}."}
        }
      }
    },
    "grid": {"type": "object", "default": {}, "description": "{\"key.path\": [value, ...]}: every combination of the values (cartesian product) is run for every case."},
    "replicates": {"type": ["integer", "object", "null"], "default": null, "description": "n (>= 1): seeds s0, s0 + 1, ..., s0 + n - 1 with s0 the case's particles.seed; or {\"seeds\": [s, ...]}. Each replicate sets particles.seed. null: one run per case with the case's own seed."},
    "share_settling": {"type": "boolean", "default": true, "description": "Runs whose settling stage has the same inputs (the resolved case but for gas.inlet, time.end, output and analysis) settle once: the first saves its settled bed in the study folder (settled/), the others start their run proper from it, with the same results bit for bit. false: every run settles itself."},
    "analysis": {
      "type": "object", "additionalProperties": false, "default": {},
      "description": "What the report computes for every run.",
      "properties": {
        "windows": {"type": ["array", "null"], "default": null, "description": "Time windows [[t0, t1], ...] in s for the probe statistics; null: the whole run."}
      }
    }
  }
})json";

std::string file_label(const fs::path& file) { return file.empty() ? std::string("study") : file.string(); }

[[noreturn]] void bad(const fs::path& file, const std::string& what) {
  throw InputError(file_label(file) + ": " + what);
}

bool allowed_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-' ||
         c == '+' || c == '_';
}

// A value as a run-folder name part: strings and numbers as written, a closure slot by its plugin.
std::string name_part(const json& value, size_t index) {
  std::string text;
  if (value.is_string()) text = value.get<std::string>();
  else if (value.is_number() || value.is_boolean()) text = value.dump();
  else if (value.is_object() && value.contains("plugin") && value["plugin"].is_string())
    text = value["plugin"].get<std::string>();
  else text = "v" + std::to_string(index);
  for (char& c : text)
    if (!allowed_name_char(c)) c = '_';
  return text;
}

std::vector<Override> overrides_of(const ordered_json& set, const std::string& where) {
  std::vector<Override> out;
  for (const auto& [key, value] : set.items()) {
    if (key.empty()) throw InputError(where + ": an empty key path");
    out.push_back({key, json(value)});
  }
  return out;
}

// Reads a key path ("a.b[0].c" or "a.b.0.c") from a document; null when absent.
json lookup(const json& document, const std::string& key) {
  std::string path = key;
  for (char& c : path)
    if (c == '[' || c == ']') c = '.';
  const json* node = &document;
  std::stringstream segments(path);
  std::string segment;
  while (std::getline(segments, segment, '.')) {
    if (segment.empty()) continue;
    if (node->is_object()) {
      const auto it = node->find(segment);
      if (it == node->end()) return nullptr;
      node = &*it;
    } else if (node->is_array() && segment.size() <= 9 &&  // stoul throws past 2^64; no array is that long
               segment.find_first_not_of("0123456789") == std::string::npos) {
      const size_t index = std::stoul(segment);
      if (index >= node->size()) return nullptr;
      node = &(*node)[index];
    } else {
      return nullptr;
    }
  }
  return *node;
}

ordered_json read_json_file(const fs::path& file, const std::string& what) {
  // Key order is kept: the cases and grid axes run in the order the study file gives them.
  return config::read_json_file<ordered_json>(file, what);
}

std::vector<uint64_t> replicate_seeds(const Study& study, const json& replicates, uint64_t first_seed) {
  std::vector<uint64_t> seeds;
  if (replicates.is_number_integer()) {
    const int64_t n = replicates.get<int64_t>();
    if (n < 1) bad(study.file, "replicates: must be an integer >= 1 or {\"seeds\": [...]}, got " + replicates.dump());
    for (int64_t k = 0; k < n; ++k) seeds.push_back(first_seed + static_cast<uint64_t>(k));
    return seeds;
  }
  if (replicates.size() != 1 || !replicates.contains("seeds"))
    bad(study.file, "replicates: an object must be {\"seeds\": [s, ...]}, got " + replicates.dump());
  const json& list = replicates["seeds"];
  if (!list.is_array() || list.empty())
    bad(study.file, "replicates.seeds: must be a non-empty array of integers >= 0, got " + list.dump());
  std::set<uint64_t> seen;
  for (size_t k = 0; k < list.size(); ++k) {
    if (!list[k].is_number_integer() || list[k].get<int64_t>() < 0)
      bad(study.file, "replicates.seeds[" + std::to_string(k) + "]: must be an integer >= 0, got " + list[k].dump());
    const uint64_t s = list[k].get<uint64_t>();
    if (!seen.insert(s).second)
      bad(study.file, "replicates.seeds[" + std::to_string(k) + "]: seed " + std::to_string(s) + " is listed twice");
    seeds.push_back(s);
  }
  return seeds;
}

void apply(json& document, const Override& o) { config::apply_override(document, o.key + "=" + o.value.dump()); }

std::string run_label(const StudyRun& run) {
  std::string label = "study run '" + run.name + "'";
  if (run.case_name != "base") label += " (case '" + run.case_name + "')";
  return label;
}

}  // namespace

const json& study_schema() {
  static const json schema = [] {
    json s = json::parse(kSchemaText);
    schema::check_schema(s);
    return s;
  }();
  return schema;
}

std::string override_text(const Override& o) { return o.key + "=" + o.value.dump(); }

Study expand_study(const ordered_json& in_order, const fs::path& file, const fs::path& base_dir) {
  Study study;
  study.file = file;
  if (!in_order.is_object())
    bad(file, "a study file must be a JSON object {...}, got " + std::string(in_order.type_name()));
  // The schema check and defaults on a plain copy; the key order of "set", "cases[].set" and
  // "grid" (the order of the overrides and of the grid's product) from the file.
  json document = json(in_order);
  try {
    schema::validate(study_schema(), document, "");
  } catch (const InputError& e) {
    bad(file, e.what());
  }
  study.name = document.contains("name") ? document["name"].get<std::string>()
                                         : (file.empty() ? std::string("study") : file.stem().string());
  study.description = document["description"].get<std::string>();
  study.share_settling = document["share_settling"].get<bool>();

  const json& base = document["base"];
  if (base.is_string()) {
    fs::path case_file = base.get<std::string>();
    if (case_file.is_relative()) case_file = base_dir / case_file;
    case_file = case_file.lexically_normal();
    study.base = json(read_json_file(case_file, "base case file (key \"base\")"));
    if (!study.base.is_object()) bad(file, "base: " + case_file.string() + " must hold a JSON object");
    study.base_dir = case_file.parent_path();
    study.base_source = case_file.string();
    if (!study.base.contains("name")) study.base["name"] = case_file.stem().string();
  } else {
    study.base = base;
    study.base_dir = base_dir;
    study.base_source = "inline";
  }
  const ordered_json no_overrides = ordered_json::object();
  const auto ordered = [&](const ordered_json& node, const char* key) -> const ordered_json& {
    const auto it = node.find(key);
    return it == node.end() ? no_overrides : *it;
  };
  study.common = overrides_of(ordered(in_order, "set"), file_label(file) + ": set");

  // Windows: [t0, t1] with t0 < t1.
  const json& windows = document["analysis"]["windows"];
  if (windows.is_array()) {
    for (size_t k = 0; k < windows.size(); ++k) {
      const json& w = windows[k];
      const std::string at = "analysis.windows[" + std::to_string(k) + "]";
      if (!w.is_array() || w.size() != 2 || !w[0].is_number() || !w[1].is_number())
        bad(file, at + ": must be [t0, t1] in s, got " + w.dump());
      const double t0 = w[0].get<double>(), t1 = w[1].get<double>();
      if (!(t0 >= 0) || !(t1 > t0)) bad(file, at + ": must have 0 <= t0 < t1, got " + w.dump());
      study.windows.push_back({t0, t1});
    }
  }

  // The cases: explicit ones, or the base alone.
  struct CaseEntry {
    std::string name;
    std::vector<Override> set;
  };
  std::vector<CaseEntry> cases;
  std::set<std::string> case_names;
  const json& case_list = document["cases"];
  for (size_t k = 0; k < case_list.size(); ++k) {
    const std::string at = "cases[" + std::to_string(k) + "]";
    const std::string name = case_list[k]["name"].get<std::string>();
    if (name.empty()) bad(file, at + ".name: must not be empty");
    for (char c : name)
      if (!allowed_name_char(c))
        bad(file, at + ".name: '" + name + "' may only hold letters, digits, '.', '-', '+' and '_' (it names run folders)");
    if (!case_names.insert(name).second) bad(file, at + ".name: '" + name + "' names two cases");
    cases.push_back({name, overrides_of(ordered(in_order["cases"][k], "set"), file_label(file) + ": " + at + ".set")});
  }
  const bool named_cases = !cases.empty();
  if (!named_cases) cases.push_back({"base", {}});

  // The grid: keys in file order, each a non-empty array of values.
  std::vector<std::pair<std::string, json>> grid;
  for (const auto& [key, values] : ordered(in_order, "grid").items()) {
    if (!values.is_array() || values.empty())
      bad(file, "grid." + key + ": must be a non-empty array of values, got " + values.dump());
    grid.emplace_back(key, json(values));
  }
  size_t points = 1;
  for (const auto& g : grid) points *= g.second.size();

  // Keys the study varies: every case's set keys, then the grid's.
  auto note_varied = [&](const std::string& key) {
    if (std::find(study.varied_keys.begin(), study.varied_keys.end(), key) == study.varied_keys.end())
      study.varied_keys.push_back(key);
  };
  if (cases.size() > 1)
    for (const auto& c : cases)
      for (const auto& o : c.set) note_varied(o.key);
  for (const auto& g : grid) note_varied(g.first);

  const json& replicates = document["replicates"];
  std::set<std::string> run_names;
  for (const auto& c : cases) {
    for (size_t point = 0; point < points; ++point) {
      std::vector<Override> grid_set;
      std::string group = named_cases ? c.name : std::string();
      size_t rest = point;
      std::vector<size_t> pick(grid.size());
      for (size_t g = grid.size(); g-- > 0;) {
        pick[g] = rest % grid[g].second.size();
        rest /= grid[g].second.size();
      }
      for (size_t g = 0; g < grid.size(); ++g) {
        const json& value = grid[g].second[pick[g]];
        grid_set.push_back({grid[g].first, value});
        group += (group.empty() ? "" : "_") + grid[g].first + "-" + name_part(value, pick[g]);
      }
      if (group.empty()) group = "base";

      // The document before the replicate's seed, for the first seed and the varied values.
      StudyRun prototype;
      prototype.group = group;
      prototype.case_name = c.name;
      prototype.overrides = study.common;
      prototype.overrides.insert(prototype.overrides.end(), c.set.begin(), c.set.end());
      prototype.overrides.insert(prototype.overrides.end(), grid_set.begin(), grid_set.end());
      json doc = study.base;
      for (const auto& o : prototype.overrides) {
        try {
          apply(doc, o);
        } catch (const InputError& e) {
          bad(file, "case '" + c.name + "': " + e.what());
        }
      }
      for (const auto& key : study.varied_keys) prototype.varied[key] = lookup(doc, key);

      std::vector<std::optional<uint64_t>> seeds;
      if (replicates.is_null()) {
        seeds.emplace_back();
      } else {
        const json seed = lookup(doc, "particles.seed");
        const uint64_t first = seed.is_number_unsigned() ? seed.get<uint64_t>() : 1;
        for (uint64_t s : replicate_seeds(study, replicates, first)) seeds.emplace_back(s);
      }
      for (size_t r = 0; r < seeds.size(); ++r) {
        StudyRun run = prototype;
        run.index = study.runs.size();
        run.replicate = r;
        run.seed = seeds[r];
        run.name = group;
        if (run.seed) {
          run.overrides.push_back({"particles.seed", *run.seed});
          run.name += "_s" + std::to_string(*run.seed);
        }
        if (!run_names.insert(run.name).second)
          bad(file, "two runs are named '" + run.name + "' (give the cases or grid values distinct names)");
        study.runs.push_back(std::move(run));
      }
    }
  }
  study.document = std::move(document);
  return study;
}

Study load_study(const fs::path& file) {
  const fs::path absolute = fs::absolute(file).lexically_normal();
  const ordered_json document = read_json_file(absolute, "study file");
  return expand_study(document, absolute, absolute.parent_path());
}

json run_document(const Study& study, const StudyRun& run) {
  json doc = study.base;
  for (const auto& o : run.overrides) {
    try {
      apply(doc, o);
    } catch (const InputError& e) {
      throw InputError(run_label(run) + ": " + e.what());
    }
  }
  doc["name"] = run.name;
  return doc;
}

config::LoadedCase resolve_run(const Study& study, const StudyRun& run, plugin::Registry& registry) {
  json doc = run_document(study, run);
  try {
    config::LoadedCase loaded = config::resolve_case(std::move(doc), study.base_dir, registry);
    loaded.file = study.file;
    json overrides = json::array();
    for (const auto& o : run.overrides) overrides.push_back(override_text(o));
    loaded.resolved["provenance"]["case_file"] = study.base_source;
    loaded.resolved["provenance"]["study"] = {{"file", study.file.string()}, {"run", run.name}};
    loaded.resolved["provenance"]["overrides"] = overrides;
    return loaded;
  } catch (const InputError& e) {
    throw InputError(run_label(run) + ": " + e.what());
  }
}

std::vector<config::LoadedCase> resolve_all(const Study& study, plugin::Registry& registry) {
  std::vector<config::LoadedCase> loaded;
  std::vector<std::string> errors;
  for (const auto& run : study.runs) {
    try {
      loaded.push_back(resolve_run(study, run, registry));
    } catch (const InputError& e) {
      errors.emplace_back(e.what());
    }
  }
  if (!errors.empty()) {
    std::string message = file_label(study.file) + ": " + std::to_string(errors.size()) + " of " +
                          std::to_string(study.runs.size()) + " runs are not valid cases:";
    for (const auto& e : errors) message += "\n  " + e;
    throw InputError(message);
  }
  return loaded;
}

const StudyRun& find_run(const Study& study, const std::string& which) {
  for (const auto& run : study.runs)
    if (run.name == which) return run;
  if (!which.empty() && which.size() <= 9 && which.find_first_not_of("0123456789") == std::string::npos) {
    const size_t index = std::stoul(which);
    if (index < study.runs.size()) return study.runs[index];
  }
  std::string names;
  for (const auto& run : study.runs) names += (names.empty() ? "" : ", ") + run.name;
  throw InputError("--case: no run '" + which + "' in study '" + study.name + "' (0-based index below " +
                   std::to_string(study.runs.size()) + ", or one of: " + names + ")");
}

}  // namespace hsdpm::study
