// plugins/size_distribution/basic/common.hpp - helpers shared by the basic size distributions:
// the standard normal cdf, the bounds of what the SDK's generator can produce, class selection from
// cumulative fractions, and parameter readers for arrays whose messages name the JSON pointer.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "hsdpm/sdk/plugin.hpp"

namespace hsdpm::size_distribution_basic {

// Standard normal cumulative distribution function.
inline double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// Phi(b) - Phi(a) for a <= b, written with the tail that avoids cancellation (both bounds in the
// upper or both in the lower tail); a = -inf and b = +inf are allowed.
inline double normal_interval(double a, double b) {
  const double r = 1.0 / std::sqrt(2.0);
  if (a >= 0.0) return 0.5 * (std::erfc(a * r) - std::erfc(b * r));
  if (b <= 0.0) return 0.5 * (std::erfc(-b * r) - std::erfc(-a * r));
  return 1.0 - 0.5 * std::erfc(-a * r) - 0.5 * std::erfc(b * r);
}

// Standard normal density.
inline double normal_pdf(double z) {
  return std::exp(-0.5 * z * z) / std::sqrt(2.0 * 3.14159265358979323846);
}

// The largest |z| that sdk::CounterRng::normal() can return: Box-Muller gives |z| <= sqrt(-2 ln u1)
// and u1 >= 2^-54, so |z| <= 8.65. Distributions built on normal() intersect their window with it so
// that pdf, cdf and moments describe exactly what sample() returns.
inline double generator_z_max() { return std::sqrt(-2.0 * std::log(0x1.0p-54)); }

// The largest value below 1 that a uniform draw is clamped to. CounterRng::uniform() rounds
// (k + 0.5) 2^-53 for k near 2^53 and can return exactly 1.0 (probability 2^-53); inverse-transform
// samplers clamp to this so that -log(1 - u) stays finite.
inline double uniform_below_one() { return 1.0 - 0x1.0p-53; }

// A window holding less than this of a distribution is refused at construction: rejection sampling
// would need > 1e4 draws per diameter, and such a window is far more likely a unit mistake (mm for
// m) than a wish. For the rejection samplers the attempt cap is then reached with probability
// (1 - 1e-4)^1e6 ~ e^-100.
constexpr double min_window_probability = 1e-4;
constexpr long max_rejections = 1000000;

// Index of the class a uniform u in (0, 1] falls in, given cumulative fractions c[0] = 0 <= ... <=
// c[K] = 1 of K classes: the first i with u < c[i + 1], which never selects a class of zero
// fraction. u = 1 (possible, see uniform_below_one) selects the last class of nonzero fraction.
inline size_t select_class(const std::vector<double>& cumulative, double u) {
  const auto it = std::upper_bound(cumulative.begin() + 1, cumulative.end(), u);
  if (it != cumulative.end()) return static_cast<size_t>(it - (cumulative.begin() + 1));
  size_t i = cumulative.size() - 2;
  while (i > 0 && cumulative[i + 1] == cumulative[i]) --i;
  return i;
}

// Reads a required array of numbers; messages name the key, or the item: "/bounds/2: ...".
inline std::vector<double> numbers(const sdk::json& params, const char* key) {
  const auto it = params.find(key);
  if (it == params.end() || !it->is_array())
    throw sdk::ParamError(std::string("/") + key + ": expected an array of numbers");
  std::vector<double> out;
  for (size_t i = 0; i < it->size(); ++i) {
    const sdk::json& v = (*it)[i];
    if (!v.is_number())
      throw sdk::ParamError(std::string("/") + key + "/" + std::to_string(i) +
                            ": expected a number, got " + v.dump());
    out.push_back(v.get<double>());
  }
  return out;
}

// Reads a required string that must be one of `allowed`.
inline std::string choice(const sdk::json& params, const char* key,
                          const std::vector<std::string>& allowed) {
  std::string listed;
  for (const auto& a : allowed) listed += (listed.empty() ? "\"" : ", \"") + a + "\"";
  const auto it = params.find(key);
  if (it == params.end() || !it->is_string())
    throw sdk::ParamError(std::string("/") + key + ": required, one of " + listed);
  const std::string value = it->get<std::string>();
  if (std::find(allowed.begin(), allowed.end(), value) == allowed.end())
    throw sdk::ParamError(std::string("/") + key + ": must be one of " + listed + ", got \"" +
                          value + "\"");
  return value;
}

// Reads the optional window [d_min, d_max] [m]: d_min >= 0 (0 when absent), d_max > d_min
// (+inf when absent).
inline std::pair<double, double> diameter_window(const sdk::json& params) {
  double lo = 0.0;
  double hi = std::numeric_limits<double>::infinity();
  if (sdk::has(params, "d_min")) {
    lo = sdk::number(params, "d_min");
    sdk::require(std::isfinite(lo) && lo >= 0.0, "d_min", ">= 0 m", lo);
  }
  if (sdk::has(params, "d_max")) {
    hi = sdk::number(params, "d_max");
    sdk::require(std::isfinite(hi) && hi > lo, "d_max", "> d_min (" + sdk::format_number(lo) + " m)",
                 hi);
  }
  return {lo, hi};
}

}  // namespace hsdpm::size_distribution_basic
