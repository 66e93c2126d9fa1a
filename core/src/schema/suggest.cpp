// suggest.cpp - "did you mean" suggestions: optimal string alignment distance and a typo threshold.
//
// The threshold: a candidate is suggested when its distance from the word is at most
// max(1, length(word) / 3) (integer division), compared case-insensitively. That accepts one slip in
// short words ("dens" -> "dense") and two in longer ones ("partcles" -> "particles",
// "restitusion" -> "restitution"), but not unrelated words of similar length. Ties go to the
// candidate listed first.
#include "hsdpm/schema/suggest.hpp"

#include <algorithm>
#include <cctype>
#include <limits>

namespace hsdpm::schema {

namespace {

std::string lower(const std::string& s) {
  std::string out = s;
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

}  // namespace

size_t edit_distance(const std::string& a, const std::string& b) {
  const size_t n = a.size();
  const size_t m = b.size();
  // d[i][j]: distance between the first i characters of a and the first j of b.
  std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1, 0));
  for (size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (size_t i = 1; i <= n; ++i) {
    for (size_t j = 1; j <= m; ++j) {
      const size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);  // transposition of two neighbours
      }
    }
  }
  return d[n][m];
}

std::string closest(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string w = lower(word);
  const size_t threshold = std::max<size_t>(1, word.size() / 3);
  size_t best = std::numeric_limits<size_t>::max();
  std::string choice;
  for (const auto& candidate : candidates) {
    const size_t distance = edit_distance(w, lower(candidate));
    if (distance <= threshold && distance < best) {
      best = distance;
      choice = candidate;
    }
  }
  return choice;
}

}  // namespace hsdpm::schema
