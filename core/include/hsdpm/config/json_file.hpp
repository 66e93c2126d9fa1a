// hsdpm/config/json_file.hpp - reading a JSON document that a person wrote (case, study, --set value).
//
// One reader for every JSON input, so that each gets the same refusals with the same messages
// (docs/input-errors.md):
//   a directory            "cases/: is a directory, expected a case file (JSON)"
//   an unreadable file     "case.json: cannot read the case file: Permission denied"
//   a syntax error         "case.json:3:7: JSON syntax error: ..."
//   a number beyond double "case.json:4:16: the number 1e400 is too large (a double holds at most 1.8e308)"
//   a duplicate key        "case.json:9:5: particles.count: key given twice (first at line 6)"
//   nesting beyond 256     "case.json:1:257: nested deeper than 256 levels"
//   beyond 64 MiB          "/dev/zero: more than 64 MiB: too large for a case file"
// Duplicate keys are refused because the parser would silently keep the last one, so that a case
// would not run what its author reads. Every duplicate of a document is listed, one per line.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hsdpm/schema/schema.hpp"
#include "hsdpm/error.hpp"

namespace hsdpm::config {

// The line where each value of a document starts, by its key path as validation messages write
// it ("particles.density", "output.probes[0].name"; "" for the document itself).
using SourceLines = std::map<std::string, std::size_t>;

// A document that is not JSON at all; --set tells it apart to take such a value as a string.
class JsonSyntaxError : public InputError {
 public:
  using InputError::InputError;
};

// Parses `text`; `source` names it in messages (a file name, "--set a.b"). Fills `lines` when given.
// Throws JsonSyntaxError, or InputError for an overflowing number, a duplicate key or deep nesting.
template <class Json>
Json parse_json_text(const std::string& text, const std::string& source, SourceLines* lines = nullptr);

// Reads and parses a file; `what` says what the file should be ("case file", "study file").
template <class Json>
Json read_json_file(const std::filesystem::path& file, const std::string& what, SourceLines* lines = nullptr);

// Orders issues as their values appear in the document (an issue about a key the document lacks
// sorts with its nearest enclosing value; issues about no value of it, e.g. from --set, come last),
// keeping the validator's order among equals.
void sort_in_document_order(std::vector<schema::Issue>& issues, const SourceLines& lines);

extern template nlohmann::json parse_json_text<nlohmann::json>(const std::string&, const std::string&,
                                                                SourceLines*);
extern template nlohmann::ordered_json parse_json_text<nlohmann::ordered_json>(const std::string&,
                                                                                const std::string&, SourceLines*);
extern template nlohmann::json read_json_file<nlohmann::json>(const std::filesystem::path&, const std::string&,
                                                               SourceLines*);
extern template nlohmann::ordered_json read_json_file<nlohmann::ordered_json>(const std::filesystem::path&,
                                                                               const std::string&, SourceLines*);

}  // namespace hsdpm::config
