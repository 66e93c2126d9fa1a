// schema.cpp - validator for the JSON Schema subset of hsdpm/schema/schema.hpp.
//
// One recursive function checks a value against a schema, fills defaults in place and collects
// every issue (each message starts with the dotted path of the offending value), so that a file
// with several mistakes is reported whole; validate() throws them as one InputError. check_schema() is the
// gatekeeper for schemas written by people (the case schema, every plugin's params_schema): it rejects
// what validate() would silently ignore, so a keyword a plugin author expects to work never does
// nothing.
#include "hsdpm/schema/schema.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "hsdpm/schema/suggest.hpp"

namespace hsdpm::schema {

namespace {

const char* const kTypes[] = {"object", "array", "number", "integer", "boolean", "string", "null"};

std::string label(const std::string& path) { return path.empty() ? "(top level)" : path; }

// The value as the user wrote it, shortened so that a big object does not flood the message.
std::string show(const json& value) {
  std::string text = value.dump();
  constexpr size_t kMax = 80;
  if (text.size() > kMax) text = text.substr(0, kMax - 3) + "...";
  return text;
}

// The issues found so far in one validation; each check adds to it and carries on, so that a file
// with several mistakes reports all of them at once.
using Issues = std::vector<Issue>;

void add(Issues& out, const std::string& path, const std::string& what) {
  out.push_back({path, label(path) + ": " + what});
}

std::string units_suffix(const json& schema) {
  auto it = schema.find("x-units");
  // "1" marks a dimensionless number: "must be <= 1", not "must be <= 1 1".
  if (it == schema.end() || !it->is_string() || it->get<std::string>().empty() || *it == "1") return "";
  return " " + it->get<std::string>();
}

std::string type_phrase(const std::string& type) {
  if (type == "object") return "an object";
  if (type == "array") return "an array";
  if (type == "number") return "a number";
  if (type == "integer") return "an integer";
  if (type == "boolean") return "a boolean (true or false)";
  if (type == "string") return "a string";
  if (type == "null") return "null";
  return type;
}

std::vector<std::string> type_list(const json& type) {
  std::vector<std::string> types;
  if (type.is_string()) {
    types.push_back(type.get<std::string>());
  } else if (type.is_array()) {
    for (const auto& t : type) types.push_back(t.get<std::string>());
  }
  return types;
}

std::string join_alternatives(const std::vector<std::string>& phrases) {
  std::string out;
  for (size_t i = 0; i < phrases.size(); ++i) {
    if (i > 0) out += (i + 1 == phrases.size()) ? " or " : ", ";
    out += phrases[i];
  }
  return out;
}

bool is_integral(const json& value) {
  if (value.is_number_integer()) return true;
  if (!value.is_number_float()) return false;
  const double x = value.get<double>();
  return std::isfinite(x) && std::floor(x) == x && std::fabs(x) < 9.007199254740992e15;
}

bool matches_type(const std::string& type, const json& value) {
  if (type == "object") return value.is_object();
  if (type == "array") return value.is_array();
  if (type == "number") return value.is_number();
  if (type == "integer") return is_integral(value);
  if (type == "boolean") return value.is_boolean();
  if (type == "string") return value.is_string();
  if (type == "null") return value.is_null();
  return false;
}

// False (with the issue) when the value has none of the schema's types.
bool check_type(const json& schema, json& value, const std::string& path, Issues& out) {
  auto it = schema.find("type");
  if (it == schema.end()) return true;
  const std::vector<std::string> types = type_list(*it);
  bool number_allowed = false;
  for (const auto& t : types) number_allowed = number_allowed || t == "number";
  for (const auto& t : types) {
    if (!matches_type(t, value)) continue;
    // 2.0 is an integer in JSON Schema; store it as one so that consumers can read it as such.
    if (t == "integer" && !number_allowed && value.is_number_float()) {
      const double x = value.get<double>();
      if (x >= 0) {
        value = static_cast<std::uint64_t>(x);
      } else {
        value = static_cast<std::int64_t>(x);
      }
    }
    return true;
  }
  std::vector<std::string> phrases;
  for (const auto& t : types) phrases.push_back(type_phrase(t));
  add(out, path, "expected " + join_alternatives(phrases) + ", got " + show(value));
  return false;
}

void check_enum(const json& schema, const json& value, const std::string& path, Issues& out) {
  auto it = schema.find("enum");
  if (it == schema.end()) return;
  std::vector<std::string> strings;
  std::string listed;
  for (const auto& option : *it) {
    if (option == value) return;
    if (!listed.empty()) listed += ", ";
    listed += option.dump();
    if (option.is_string()) strings.push_back(option.get<std::string>());
  }
  std::string message = "must be one of " + listed + ", got " + show(value);
  if (value.is_string()) {
    const std::string guess = closest(value.get<std::string>(), strings);
    if (!guess.empty()) message += " (did you mean \"" + guess + "\"?)";
  }
  add(out, path, message);
}

void check_bounds(const json& schema, const json& value, const std::string& path, Issues& out) {
  if (!value.is_number()) return;
  const double x = value.get<double>();
  struct Bound {
    const char* keyword;
    const char* relation;
    bool (*ok)(double, double);
  };
  static const Bound bounds[] = {
      {"minimum", ">=", [](double v, double b) { return v >= b; }},
      {"exclusiveMinimum", ">", [](double v, double b) { return v > b; }},
      {"maximum", "<=", [](double v, double b) { return v <= b; }},
      {"exclusiveMaximum", "<", [](double v, double b) { return v < b; }},
  };
  for (const auto& bound : bounds) {
    auto it = schema.find(bound.keyword);
    if (it == schema.end()) continue;
    if (!bound.ok(x, it->get<double>())) {
      add(out, path, std::string("must be ") + bound.relation + " " + it->dump() + units_suffix(schema) +
                         ", got " + show(value));
      return;  // one bound per value: "> 0" and "<= 1" cannot both fail
    }
  }
}

void check(const json& schema, json& value, const std::string& path, const ClosureResolver& resolver,
           Issues& out);

void check_array(const json& schema, json& value, const std::string& path, const ClosureResolver& resolver,
                 Issues& out) {
  if (!value.is_array()) return;
  const size_t n = value.size();
  auto min_it = schema.find("minItems");
  auto max_it = schema.find("maxItems");
  const bool has_min = min_it != schema.end();
  const bool has_max = max_it != schema.end();
  const size_t min_items = has_min ? min_it->get<size_t>() : 0;
  const size_t max_items = has_max ? max_it->get<size_t>() : std::numeric_limits<size_t>::max();
  auto items_word = [](size_t k) { return std::to_string(k) + (k == 1 ? " item" : " items"); };
  if (has_min && has_max && min_items == max_items && n != min_items) {
    add(out, path, "expected " + items_word(min_items) + ", got " + std::to_string(n));
  } else if (n < min_items) {
    add(out, path, "expected at least " + items_word(min_items) + ", got " + std::to_string(n));
  } else if (n > max_items) {
    add(out, path, "expected at most " + items_word(max_items) + ", got " + std::to_string(n));
  }
  auto items = schema.find("items");
  if (items == schema.end()) return;
  for (size_t i = 0; i < n; ++i) check(*items, value[i], item_path(path, i), resolver, out);
}

void check_object(const json& schema, json& value, const std::string& path, const ClosureResolver& resolver,
                  Issues& out) {
  if (!value.is_object()) return;
  auto props_it = schema.find("properties");
  const bool closed = schema.contains("additionalProperties");  // check_schema: only false exists
  static const json kNoProperties = json::object();
  const json& props = props_it != schema.end() ? *props_it : kNoProperties;

  std::set<std::string> suggested;  // a misspelt key is not reported again as the missing one
  if (closed) {
    std::vector<std::string> names;
    for (auto it = props.begin(); it != props.end(); ++it) names.push_back(it.key());
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (props.contains(it.key())) continue;
      std::string message = "unknown key";
      const std::string guess = closest(it.key(), names);
      if (!guess.empty()) {
        message += " (did you mean '" + guess + "'?)";
        suggested.insert(guess);
      } else if (names.empty()) {
        message += " (no keys are allowed here)";
      } else {
        std::string listed;
        for (const auto& name : names) listed += (listed.empty() ? "" : ", ") + name;
        message += " (allowed: " + listed + ")";
      }
      add(out, child_path(path, it.key()), message);
    }
  }

  auto required = schema.find("required");
  if (required != schema.end()) {
    for (const auto& key : *required) {
      const std::string name = key.get<std::string>();
      if (!value.contains(name) && suggested.count(name) == 0) {
        add(out, child_path(path, name), "required key is missing");
      }
    }
  }

  for (auto it = props.begin(); it != props.end(); ++it) {
    const std::string& key = it.key();
    if (!value.contains(key)) {
      auto def = it->find("default");
      if (def == it->end()) continue;  // an optional key without a default stays absent
      value[key] = *def;
    }
    check(*it, value[key], child_path(path, key), resolver, out);
  }
}

void check_any_of(const json& schema, json& value, const std::string& path, const ClosureResolver& resolver,
                  Issues& out) {
  auto it = schema.find("anyOf");
  if (it == schema.end()) return;
  std::string reasons;
  const std::string own_prefix = label(path) + ": ";
  size_t index = 0;
  for (const auto& alternative : *it) {
    ++index;
    json candidate = value;
    Issues why_not;
    check(alternative, candidate, path, resolver, why_not);
    if (why_not.empty()) {
      value = std::move(candidate);
      return;
    }
    reasons += (index > 1 ? "; " : "") + std::string("(") + std::to_string(index) + ") ";
    auto description = alternative.find("description");
    if (description != alternative.end() && description->is_string()) {
      reasons += description->get<std::string>() + ": ";
    }
    for (size_t k = 0; k < why_not.size(); ++k) {
      std::string why = why_not[k].message;
      if (why.compare(0, own_prefix.size(), own_prefix) == 0) why = why.substr(own_prefix.size());
      reasons += (k > 0 ? ", " : "") + why;
    }
  }
  add(out, path, "matches none of the allowed forms: " + reasons);
}

void check(const json& schema, json& value, const std::string& path, const ClosureResolver& resolver,
           Issues& out) {
  const size_t before = out.size();
  if (!check_type(schema, value, path, out)) return;
  check_enum(schema, value, path, out);
  check_bounds(schema, value, path, out);
  check_array(schema, value, path, resolver, out);
  check_object(schema, value, path, resolver, out);
  check_any_of(schema, value, path, resolver, out);
  auto kind = schema.find("x-closure");
  if (kind == schema.end() || !resolver || !value.is_object() || out.size() != before) return;
  try {
    resolver(kind->get<std::string>(), value, path);
  } catch (const InputError& e) {
    out.push_back({path, e.what()});
  }
}

}  // namespace

std::string child_path(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string item_path(const std::string& path, size_t index) {
  return label(path) + "[" + std::to_string(index) + "]";
}

namespace {

// ---- check_schema ------------------------------------------------------------------------------

const std::set<std::string>& supported_keywords() {
  static const std::set<std::string> keywords = {
      "type", "properties", "required", "additionalProperties", "default", "description", "enum",
      "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "items", "minItems", "maxItems",
      "anyOf", "x-units", "x-reference", "x-closure", "x-doc-skip", "x-validity",
      // pure annotations that standard tools write; accepted and ignored
      "title", "$schema", "$comment", "examples"};
  return keywords;
}

[[noreturn]] void bad_schema(const std::string& where, const std::string& what) {
  throw std::invalid_argument("schema " + (where.empty() ? std::string("(root)") : where) + ": " + what);
}

// `hsdpm_rules`: also the rules of schemas written for hsdpm (closed objects, required keys
// declared), which the validator does not need to be correct but which keep a misspelt key from
// passing unnoticed.
void check_schema_at(const json& schema, const std::string& where, bool hsdpm_rules) {
  if (!schema.is_object()) bad_schema(where, "a schema must be a JSON object, got " + show(schema));
  const auto& keywords = supported_keywords();
  for (auto it = schema.begin(); it != schema.end(); ++it) {
    if (keywords.count(it.key()) == 0) {
      std::vector<std::string> names(keywords.begin(), keywords.end());
      std::string message = "unsupported keyword '" + it.key() + "'";
      const std::string guess = closest(it.key(), names);
      if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
      bad_schema(where, message);
    }
  }
  if (auto it = schema.find("type"); it != schema.end()) {
    if (!it->is_string() && !(it->is_array() && !it->empty())) {
      bad_schema(where, "'type' must be a string or a non-empty array of strings");
    }
    const json list = it->is_string() ? json::array({*it}) : *it;
    for (const auto& t : list) {
      bool known = false;
      for (const char* name : kTypes) known = known || (t.is_string() && t.get<std::string>() == name);
      if (!known) bad_schema(where, "unknown type " + t.dump());
    }
  }
  for (const char* key : {"description", "x-units", "x-reference", "x-closure", "title", "$comment"}) {
    if (auto it = schema.find(key); it != schema.end() && !it->is_string()) {
      bad_schema(where, std::string("'") + key + "' must be a string");
    }
  }
  if (auto it = schema.find("x-doc-skip"); it != schema.end() && !it->is_boolean()) {
    bad_schema(where, "'x-doc-skip' must be true or false");
  }
  // A drag law's declared validity range (the conformance battery sweeps it): {"eps": [lo, hi],
  // "re": [lo, hi]}, each optional.
  if (auto it = schema.find("x-validity"); it != schema.end()) {
    if (!it->is_object()) bad_schema(where, "'x-validity' must be an object such as {\"eps\": [0.4, 0.9], \"re\": [0, 1000]}");
    for (const auto& [key, range] : it->items()) {
      if (key != "eps" && key != "re") bad_schema(where, "'x-validity' takes eps and re, not '" + key + "'");
      if (!range.is_array() || range.size() != 2 || !range[0].is_number() || !range[1].is_number() ||
          !(range[0].get<double>() <= range[1].get<double>()))
        bad_schema(where, "'x-validity'." + key + " must be [lo, hi] with lo <= hi, got " + show(range));
    }
  }
  for (const char* key : {"minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"}) {
    if (auto it = schema.find(key); it != schema.end() && !it->is_number()) {
      bad_schema(where, std::string("'") + key + "' must be a number");
    }
  }
  for (const char* key : {"minItems", "maxItems"}) {
    if (auto it = schema.find(key); it != schema.end() && !(it->is_number_integer() && it->get<double>() >= 0)) {
      bad_schema(where, std::string("'") + key + "' must be a non-negative integer");
    }
  }
  if (schema.contains("minItems") && schema.contains("maxItems") &&
      schema["minItems"].get<size_t>() > schema["maxItems"].get<size_t>()) {
    bad_schema(where, "'minItems' is larger than 'maxItems'");
  }
  if (auto it = schema.find("enum"); it != schema.end() && !(it->is_array() && !it->empty())) {
    bad_schema(where, "'enum' must be a non-empty array");
  }
  if (auto it = schema.find("additionalProperties"); it != schema.end() && *it != json(false)) {
    bad_schema(where, "'additionalProperties' supports only false (unknown keys are always errors)");
  }
  if (auto it = schema.find("properties"); it != schema.end()) {
    if (!it->is_object()) bad_schema(where, "'properties' must be an object");
    if (hsdpm_rules && !schema.contains("additionalProperties")) {
      bad_schema(where, "an object with 'properties' needs \"additionalProperties\": false");
    }
    for (auto p = it->begin(); p != it->end(); ++p) {
      check_schema_at(*p, where + "/properties/" + p.key(), hsdpm_rules);
    }
  }
  if (auto it = schema.find("required"); it != schema.end()) {
    if (!it->is_array()) bad_schema(where, "'required' must be an array of key names");
    for (const auto& key : *it) {
      if (!key.is_string()) bad_schema(where, "'required' must be an array of key names");
      const auto props = schema.find("properties");
      if (hsdpm_rules && (props == schema.end() || !props->contains(key.get<std::string>()))) {
        bad_schema(where, "required key '" + key.get<std::string>() + "' is not declared in 'properties'");
      }
    }
  }
  if (auto it = schema.find("items"); it != schema.end()) check_schema_at(*it, where + "/items", hsdpm_rules);
  if (auto it = schema.find("anyOf"); it != schema.end()) {
    if (!it->is_array() || it->empty()) bad_schema(where, "'anyOf' must be a non-empty array of schemas");
    for (size_t i = 0; i < it->size(); ++i) {
      check_schema_at((*it)[i], where + "/anyOf/" + std::to_string(i), hsdpm_rules);
    }
  }
  if (auto it = schema.find("default"); it != schema.end()) {
    json value = *it;
    try {
      validate(schema, value, "default");
    } catch (const InputError& e) {
      bad_schema(where, std::string("the default does not validate: ") + e.what());
    }
  }
}

}  // namespace

std::vector<Issue> validate_all(const json& schema, json& value, const std::string& path,
                                const ClosureResolver& resolver) {
  Issues out;
  check(schema, value, path, resolver, out);
  return out;
}

InputError issues_error(const std::vector<Issue>& issues) {
  if (issues.size() == 1) return InputError(issues.front().message);
  std::string message = std::to_string(issues.size()) + " errors:";
  for (const auto& issue : issues) {
    // An issue may itself be several lines (a plugin's parameters): each is indented alike.
    std::string text = issue.message;
    for (size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + 3)) text.replace(at, 1, "\n  ");
    message += "\n  " + text;
  }
  return InputError(message);
}

void validate(const json& schema, json& value, const std::string& path, const ClosureResolver& resolver) {
  const Issues issues = validate_all(schema, value, path, resolver);
  if (!issues.empty()) throw issues_error(issues);
}

void check_schema(const json& schema) { check_schema_at(schema, "", true); }

void check_schema_subset(const json& schema) { check_schema_at(schema, "", false); }

}  // namespace hsdpm::schema
