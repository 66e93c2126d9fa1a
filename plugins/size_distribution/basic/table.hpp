// plugins/size_distribution/basic/table.hpp - a sieve analysis: K size classes [b_i, b_(i+1)] [m]
// with number or mass fractions, sampled within each class.
//
// Within-class rule (both bases): the number density is constant in d inside a class, i.e. a
// particle of class i has d uniform in [b_i, b_(i+1)]. The distribution is then by number
//   pdf(d) = n_i / w_i on class i (w_i = b_(i+1) - b_i),   cdf piecewise linear,
//   E[d^k] = sum_i n_i (b_(i+1)^(k+1) - b_i^(k+1)) / ((k + 1) w_i).
// With "basis": "number" the fractions are the n_i. With "basis": "mass" they are mass fractions
// m_i (all particles of one density), converted exactly under the same rule: the mass of class i is
// proportional to n_i E_i[d^3], E_i[d^3] = (b_i^3 + b_i^2 b_(i+1) + b_i b_(i+1)^2 + b_(i+1)^3) / 4,
// so n_i = (m_i / E_i[d^3]) / sum_j (m_j / E_j[d^3]).
// The fractions must sum to 1 within 1e-6 (they are then divided by their sum). Sampling: one
// uniform picks the class from the cumulative number fractions, a second one the diameter in it.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hsdpm/sdk/plugin.hpp"
#include "size_distribution/basic/common.hpp"

namespace hsdpm::size_distribution_basic {

class Table : public sdk::SizeDistribution {
 public:
  static constexpr const char* name = "table";
  static constexpr const char* summary =
      "sieve analysis: class bounds [m] with number or mass fractions (basis), number density "
      "uniform in d within each class";
  static constexpr const char* reference =
      "T. Allen, Particle Size Measurement, 5th ed., Chapman & Hall (1997), ch. 1 and 4 (sieve "
      "analysis; number and mass weighting)";
  static constexpr const char* schema = R"json({
  "type": "object",
  "properties": {
    "bounds": {
      "type": "array",
      "minItems": 2,
      "items": {"type": "number", "exclusiveMinimum": 0, "x-units": "m"},
      "x-units": "m",
      "description": "class bounds b_0 < b_1 < ... < b_K (sieve apertures): class i holds diameters in [b_i, b_(i+1)]"
    },
    "fractions": {
      "type": "array",
      "minItems": 1,
      "items": {"type": "number", "minimum": 0, "maximum": 1, "x-units": "1"},
      "x-units": "1",
      "description": "fraction of each of the K classes, by number or by mass as basis says; must sum to 1 within 1e-6"
    },
    "basis": {
      "type": "string",
      "enum": ["number", "mass"],
      "description": "'number': fractions are number (count) fractions; 'mass': mass fractions, converted to number fractions by integrating d^3 over each class with the number density uniform in d"
    }
  },
  "required": ["bounds", "fractions", "basis"],
  "additionalProperties": false,
  "examples": [{"bounds": [0.0005, 0.0006, 0.00071, 0.00085, 0.001], "fractions": [0.1, 0.3, 0.4, 0.2], "basis": "mass"}]
})json";
  static constexpr bool has_density = true;
  // Tolerance on the sum of the fractions: sieve data are quoted to a few digits, and a sum off by
  // more than this is a typing mistake, not round-off.
  static constexpr double sum_tolerance = 1e-6;

  explicit Table(const sdk::json& params) {
    bounds_ = numbers(params, "bounds");
    std::vector<double> f = numbers(params, "fractions");
    const std::string basis = choice(params, "basis", {"number", "mass"});
    if (bounds_.size() < 2)
      throw sdk::ParamError("/bounds: expected at least 2 class bounds, got " +
                            std::to_string(bounds_.size()));
    for (size_t i = 0; i < bounds_.size(); ++i) {
      const std::string key = "bounds/" + std::to_string(i);
      if (i == 0) {
        sdk::require(std::isfinite(bounds_[0]) && bounds_[0] > 0.0, key.c_str(), "> 0 m", bounds_[0]);
      } else {
        sdk::require(std::isfinite(bounds_[i]) && bounds_[i] > bounds_[i - 1], key.c_str(),
                     "> bounds/" + std::to_string(i - 1) + " (" + sdk::format_number(bounds_[i - 1]) +
                         " m): bounds increase",
                     bounds_[i]);
      }
    }
    const size_t k = bounds_.size() - 1;
    if (f.size() != k)
      throw sdk::ParamError("/fractions: expected " + std::to_string(k) +
                            " values (one per class between the " + std::to_string(k + 1) +
                            " bounds), got " + std::to_string(f.size()));
    double sum = 0.0;
    for (size_t i = 0; i < k; ++i) {
      const std::string key = "fractions/" + std::to_string(i);
      sdk::require(std::isfinite(f[i]) && f[i] >= 0.0 && f[i] <= 1.0, key.c_str(), "in [0, 1]", f[i]);
      sum += f[i];
    }
    if (!(std::fabs(sum - 1.0) <= sum_tolerance))
      throw sdk::ParamError("/fractions: must sum to 1 within " + sdk::format_number(sum_tolerance) +
                            " (" + basis + " fractions), got a sum of " + sdk::format_number(sum));
    if (basis == "mass") {
      for (size_t i = 0; i < k; ++i) f[i] /= class_moment(i, 3);
    }
    double total = 0.0;
    for (double v : f) total += v;
    number_fraction_.resize(k);
    cumulative_.assign(k + 1, 0.0);
    for (size_t i = 0; i < k; ++i) {
      number_fraction_[i] = f[i] / total;
      cumulative_[i + 1] = cumulative_[i] + number_fraction_[i];
    }
    cumulative_[k] = 1.0;
    first_ = 0;
    while (number_fraction_[first_] == 0.0) ++first_;  // some fraction is > 0: the sum is ~1
    last_ = k - 1;
    while (number_fraction_[last_] == 0.0) --last_;
  }

  double draw(sdk::CounterRng& rng) const {
    const size_t i = select_class(cumulative_, rng.uniform());
    const double d = bounds_[i] + rng.uniform() * (bounds_[i + 1] - bounds_[i]);
    return std::clamp(d, bounds_[i], bounds_[i + 1]);
  }

  double moment(unsigned k) const {
    double m = 0.0;
    for (size_t i = 0; i < number_fraction_.size(); ++i)
      if (number_fraction_[i] > 0.0) m += number_fraction_[i] * class_moment(i, k);
    return m;
  }

  double d_min() const { return bounds_[first_]; }
  double d_max() const { return bounds_[last_ + 1]; }

  double pdf(double d) const {
    if (!(d >= d_min() && d <= d_max())) return 0.0;
    const size_t i = class_of(d);
    return number_fraction_[i] / (bounds_[i + 1] - bounds_[i]);
  }

  double cdf(double d) const {
    if (!(d > d_min())) return 0.0;
    if (d >= d_max()) return 1.0;
    const size_t i = class_of(d);
    const double within = (d - bounds_[i]) / (bounds_[i + 1] - bounds_[i]);
    return std::clamp(cumulative_[i] + number_fraction_[i] * within, 0.0, 1.0);
  }

  // Number fraction of class i after any mass-to-number conversion [-].
  double number_fraction(size_t i) const { return number_fraction_.at(i); }

 private:
  // E[d^k] over class i with d uniform in it: (b1^(k+1) - b0^(k+1)) / ((k + 1)(b1 - b0)), summed as
  // b0^k + b0^(k-1) b1 + ... + b1^k, without the cancellation of the difference for narrow classes.
  double class_moment(size_t i, unsigned k) const {
    const double b0 = bounds_[i], b1 = bounds_[i + 1];
    double sum = 0.0;
    for (unsigned j = 0; j <= k; ++j)
      sum += std::pow(b0, static_cast<double>(k - j)) * std::pow(b1, static_cast<double>(j));
    return sum / (k + 1.0);
  }

  // The class holding d in [d_min, d_max]: [b_i, b_(i+1)), the last class closed at the top.
  size_t class_of(double d) const {
    const auto it = std::upper_bound(bounds_.begin(), bounds_.end(), d);
    const size_t i = it == bounds_.begin() ? 0 : static_cast<size_t>(it - bounds_.begin()) - 1;
    return std::min(i, number_fraction_.size() - 1);
  }

  std::vector<double> bounds_;
  std::vector<double> number_fraction_;
  std::vector<double> cumulative_;  // cumulative_[i] = n_0 + ... + n_(i-1)
  size_t first_ = 0, last_ = 0;     // first and last class of nonzero fraction
};

}  // namespace hsdpm::size_distribution_basic
