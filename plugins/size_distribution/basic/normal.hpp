// plugins/size_distribution/basic/normal.hpp - a truncated normal number distribution of particle
// diameters.
//
// By number (count): d ~ N(mu, s^2) restricted to a window [d_lo, d_hi], d_lo >= 0 (default 0, so
// that every diameter is > 0; no upper cut-off by default). With z = (d - mu) / s and the window
// a = (d_lo - mu) / s, b = (d_hi - mu) / s:
//   pdf(d) = phi(z) / (s P)  on [d_lo, d_hi],   cdf(d) = (Phi(z) - Phi(a)) / P,   P = Phi(b) - Phi(a)
// and the raw moments follow from integrating d^(k-1) (d - mu) pdf(d) by parts (pdf' = -(d - mu) /
// s^2 pdf), with f_lo = pdf(d_lo), f_hi = pdf(d_hi):
//   E[d^0] = 1,   E[d^k] = mu E[d^(k-1)] + (k - 1) s^2 E[d^(k-2)] + s^2 (d_lo^(k-1) f_lo - d_hi^(k-1) f_hi)
// (every term is >= 0 for mu > 0 except the last, so the recursion does not cancel badly).
// `mean` and `std` are those of the untruncated normal; the moments give the truncated ones.
// Sampling: z ~ N(0, 1) from the SDK's counter-based generator, d = mu + s z, rejected outside the
// window (at most max_rejections tries). As for lognormal, the window is intersected with the
// generator's |z| <= 8.65 so that pdf, cdf, moments and support describe what sample() returns.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "hsdpm/sdk/plugin.hpp"
#include "size_distribution/basic/common.hpp"

namespace hsdpm::size_distribution_basic {

class Normal : public sdk::SizeDistribution {
 public:
  static constexpr const char* name = "normal";
  static constexpr const char* summary =
      "truncated normal by number: mean and std [m] of the untruncated normal, window [d_min, "
      "d_max] (default d > 0 only)";
  static constexpr const char* reference =
      "N.L. Johnson, S. Kotz and N. Balakrishnan, Continuous Univariate Distributions, Vol. 1, "
      "2nd ed., Wiley (1994), ch. 13.10 (truncated normal)";
  static constexpr const char* schema = R"json({
  "type": "object",
  "properties": {
    "mean": {
      "type": "number",
      "exclusiveMinimum": 0,
      "x-units": "m",
      "description": "mean mu of the untruncated normal number (count) distribution of diameters"
    },
    "std": {
      "type": "number",
      "exclusiveMinimum": 0,
      "x-units": "m",
      "description": "standard deviation s of the untruncated normal number distribution"
    },
    "d_min": {
      "type": "number",
      "default": 0,
      "minimum": 0,
      "x-units": "m",
      "description": "lower cut-off: diameters below it are rejected (the default 0 only keeps d > 0; give e.g. mean - 3 std for a sieved fraction)"
    },
    "d_max": {
      "type": "number",
      "exclusiveMinimum": 0,
      "x-units": "m",
      "description": "upper cut-off: diameters above it are rejected (default: none)"
    }
  },
  "required": ["mean", "std"],
  "additionalProperties": false,
  "examples": [{"mean": 0.004, "std": 0.0005, "d_min": 0.003, "d_max": 0.005}]
})json";
  static constexpr bool has_density = true;

  explicit Normal(const sdk::json& params) {
    mu_ = sdk::number(params, "mean");
    sdk::require(std::isfinite(mu_) && mu_ > 0.0, "mean", "> 0 m", mu_);
    s_ = sdk::number(params, "std");
    sdk::require(std::isfinite(s_) && s_ > 0.0, "std", "> 0 m", s_);
    const auto [lo, hi] = diameter_window(params);
    const double z_gen = generator_z_max();
    a_ = std::max((lo - mu_) / s_, -z_gen);
    b_ = std::min((hi - mu_) / s_, z_gen);
    lo_ = std::max(lo, mu_ - s_ * z_gen);
    hi_ = std::min(hi, mu_ + s_ * z_gen);
    p_window_ = a_ < b_ ? normal_interval(a_, b_) : 0.0;
    if (!(p_window_ >= min_window_probability))
      throw sdk::ParamError(std::string(lo > mu_ ? "/d_min" : "/d_max") + ": the window [" +
                            sdk::format_number(lo) + ", " + sdk::format_number(hi) +
                            "] m holds only " + sdk::format_number(p_window_) +
                            " of the normal distribution (at least " +
                            sdk::format_number(min_window_probability) + " needed)");
    f_lo_ = normal_pdf(a_) / (s_ * p_window_);
    f_hi_ = normal_pdf(b_) / (s_ * p_window_);
  }

  double draw(sdk::CounterRng& rng) const {
    for (long i = 0; i < max_rejections; ++i) {
      const double d = mu_ + s_ * rng.normal();
      if (d >= lo_ && d <= hi_ && d > 0.0) return d;
    }
    throw std::runtime_error("normal: " + std::to_string(max_rejections) +
                             " consecutive draws fell outside the window");
  }

  double moment(unsigned k) const {
    double m_prev = 1.0;  // E[d^(j-2)]
    double m = 1.0;       // E[d^(j-1)]
    const double s2 = s_ * s_;
    for (unsigned j = 1; j <= k; ++j) {
      const double edge = std::pow(lo_, j - 1.0) * f_lo_ - std::pow(hi_, j - 1.0) * f_hi_;
      const double next = mu_ * m + (j - 1.0) * s2 * (j >= 2 ? m_prev : 0.0) + s2 * edge;
      m_prev = m;
      m = next;
    }
    return m;
  }

  double d_min() const { return lo_; }
  double d_max() const { return hi_; }

  double pdf(double d) const {
    if (!(d >= lo_ && d <= hi_)) return 0.0;
    return normal_pdf((d - mu_) / s_) / (s_ * p_window_);
  }

  double cdf(double d) const {
    if (!(d > lo_)) return 0.0;
    if (d >= hi_) return 1.0;
    const double z = (d - mu_) / s_;
    return std::clamp(normal_interval(a_, std::max(z, a_)) / p_window_, 0.0, 1.0);
  }

 private:
  double mu_ = 0.0, s_ = 0.0;
  double lo_ = 0.0, hi_ = 0.0;  // window as sampled [m]
  double a_ = 0.0, b_ = 0.0;    // the same window in z = (d - mu) / s
  double p_window_ = 1.0;       // Phi(b) - Phi(a)
  double f_lo_ = 0.0, f_hi_ = 0.0;  // pdf at the window's edges [1/m]
};

}  // namespace hsdpm::size_distribution_basic
