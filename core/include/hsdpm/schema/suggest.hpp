// hsdpm/schema/suggest.hpp - "did you mean" suggestions for misspelt keys and names.
#pragma once

#include <string>
#include <vector>

namespace hsdpm::schema {

// Damerau-Levenshtein (optimal string alignment) distance.
size_t edit_distance(const std::string& a, const std::string& b);

// The candidate closest to `word` if it is close enough to be a plausible typo, else "".
std::string closest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace hsdpm::schema
