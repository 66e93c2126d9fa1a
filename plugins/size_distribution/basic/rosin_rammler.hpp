// plugins/size_distribution/basic/rosin_rammler.hpp - a Rosin-Rammler (Weibull) number
// distribution of particle diameters, optionally truncated to [d_min, d_max].
//
// By number (count): the fraction of particles larger than d is S(d) = exp(-(d / d63)^n), so 63.2 %
// of the particles by number are smaller than d63 (untruncated). Sieve analyses are often fitted
// with the same form by *mass*; that is a different distribution (its number density is
// proportional to d^(n-4) exp(-(d/d63)^n)): use `table` with "basis": "mass" for mass data.
// With x = (d / d63)^n and a window [d_lo, d_hi] (x_lo, x_hi), P = S(d_lo) - S(d_hi):
//   pdf(d) = (n / d63) (d / d63)^(n-1) exp(-x) / P,   cdf(d) = (S(d_lo) - S(d)) / P
//   E[d^k] = d63^k Gamma(1 + k/n) [P(1 + k/n, x_hi) - P(1 + k/n, x_lo)] / P
// with P(a, x) the regularised lower incomplete gamma function (untruncated: d63^k Gamma(1 + k/n)).
// Sampling needs no rejection: inverse transform restricted to the window, x = x_lo - log1p(-u q),
// q = 1 - exp(x_lo - x_hi), from one uniform of the SDK's counter-based generator. The uniform is
// clamped below 1 (common.hpp), which caps an open window at x_lo + 53 ln 2 (the tail beyond holds
// 1.1e-16 of the window); pdf, cdf, moments and support include that cap.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "hsdpm/sdk/plugin.hpp"
#include "size_distribution/basic/common.hpp"

namespace hsdpm::size_distribution_basic {

// Regularised incomplete gamma functions P(a, x) (lower) and Q(a, x) = 1 - P(a, x) (upper), a > 0,
// x >= 0: the power series for x < a + 1 and the Legendre continued fraction (modified Lentz)
// otherwise, each converged to double precision (W.H. Press et al., Numerical Recipes, 3rd ed.,
// section 6.2). Each is computed directly in the region where it is small, so differences of
// either lose no more accuracy than the difference itself.
struct IncompleteGamma {
  double p = 0.0;
  double q = 1.0;
};

inline IncompleteGamma incomplete_gamma(double a, double x) {
  if (x <= 0.0) return {0.0, 1.0};
  if (std::isinf(x)) return {1.0, 0.0};
  const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
  const double eps = std::numeric_limits<double>::epsilon();
  if (x < a + 1.0) {
    double ap = a, term = 1.0 / a, sum = term;
    for (int i = 0; i < 10000; ++i) {
      ap += 1.0;
      term *= x / ap;
      sum += term;
      if (std::fabs(term) < std::fabs(sum) * eps) break;
    }
    const double p = sum * std::exp(log_prefactor);
    return {p, 1.0 - p};
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < eps) break;
  }
  const double q = std::exp(log_prefactor) * h;
  return {1.0 - q, q};
}

class RosinRammler : public sdk::SizeDistribution {
 public:
  static constexpr const char* name = "rosin_rammler";
  static constexpr const char* summary =
      "Rosin-Rammler (Weibull) by number: fraction larger than d is exp(-(d/d63)^spread), "
      "optional window [d_min, d_max]";
  static constexpr const char* reference =
      "P. Rosin and E. Rammler, The laws governing the fineness of powdered coal, J. Inst. Fuel 7 "
      "(1933) 29-36; W. Weibull, J. Appl. Mech. 18 (1951) 293-297";
  static constexpr const char* schema = R"json({
  "type": "object",
  "properties": {
    "d63": {
      "type": "number",
      "exclusiveMinimum": 0,
      "x-units": "m",
      "description": "characteristic diameter: 63.2 % of the particles by number (count) are smaller (untruncated)"
    },
    "spread": {
      "type": "number",
      "minimum": 0.5,
      "x-units": "1",
      "description": "spread (uniformity) exponent n of the number distribution; larger is narrower (below 0.5 the diameters would span more than 30 decades)"
    },
    "d_min": {
      "type": "number",
      "default": 0,
      "minimum": 0,
      "x-units": "m",
      "description": "lower cut-off: diameters below it are never sampled (default 0: none)"
    },
    "d_max": {
      "type": "number",
      "exclusiveMinimum": 0,
      "x-units": "m",
      "description": "upper cut-off: diameters above it are never sampled (default: none)"
    }
  },
  "required": ["d63", "spread"],
  "additionalProperties": false,
  "examples": [{"d63": 0.004, "spread": 8}]
})json";
  static constexpr bool has_density = true;

  explicit RosinRammler(const sdk::json& params) {
    d63_ = sdk::number(params, "d63");
    sdk::require(std::isfinite(d63_) && d63_ > 0.0, "d63", "> 0 m", d63_);
    n_ = sdk::number(params, "spread");
    sdk::require(std::isfinite(n_) && n_ >= 0.5, "spread", ">= 0.5", n_);
    const auto [lo, hi] = diameter_window(params);
    x_lo_ = std::pow(lo / d63_, n_);
    const double x_hi_cap = x_lo_ - std::log1p(-uniform_below_one());
    x_hi_ = std::isfinite(hi) ? std::min(std::pow(hi / d63_, n_), x_hi_cap) : x_hi_cap;
    q_ = -std::expm1(x_lo_ - x_hi_);
    p_window_ = std::exp(-x_lo_) * q_;
    if (!(p_window_ >= min_window_probability))
      throw sdk::ParamError(std::string(lo > d63_ ? "/d_min" : "/d_max") + ": the window [" +
                            sdk::format_number(lo) + ", " + sdk::format_number(hi) +
                            "] m holds only " + sdk::format_number(p_window_) +
                            " of the Rosin-Rammler distribution (at least " +
                            sdk::format_number(min_window_probability) + " needed)");
    lo_ = lo;
    hi_ = std::min(hi, diameter(x_hi_));
  }

  double draw(sdk::CounterRng& rng) const {
    const double u = std::min(rng.uniform(), uniform_below_one());
    const double d = diameter(x_lo_ - std::log1p(-u * q_));
    return std::clamp(d, lo_, hi_);
  }

  double moment(unsigned k) const {
    if (k == 0) return 1.0;
    const double a = 1.0 + k / n_;
    const IncompleteGamma g_lo = incomplete_gamma(a, x_lo_), g_hi = incomplete_gamma(a, x_hi_);
    // Difference of whichever of P and Q is small at x_lo: no cancellation of two values near 1.
    const double part = x_lo_ > a ? g_lo.q - g_hi.q : g_hi.p - g_lo.p;
    return std::pow(d63_, static_cast<double>(k)) * std::tgamma(a) * part / p_window_;
  }

  double d_min() const { return lo_; }
  double d_max() const { return hi_; }

  double pdf(double d) const {
    // At d = 0 (an untruncated window) this is the limit: 0 for n > 1, 1/d63 for n = 1, +inf for n < 1.
    if (!(d >= lo_ && d <= hi_)) return 0.0;
    const double r = d / d63_;
    return n_ / d63_ * std::pow(r, n_ - 1.0) * std::exp(-std::pow(r, n_)) / p_window_;
  }

  double cdf(double d) const {
    if (!(d > lo_)) return 0.0;
    if (d >= hi_) return 1.0;
    // (S(d_lo) - S(d)) / P = exp(-x_lo) (1 - exp(x_lo - x)) / P
    const double x = std::pow(d / d63_, n_);
    return std::clamp(-std::expm1(x_lo_ - x) * std::exp(-x_lo_) / p_window_, 0.0, 1.0);
  }

 private:
  double diameter(double x) const { return d63_ * std::pow(x, 1.0 / n_); }

  double d63_ = 0.0, n_ = 0.0;
  double lo_ = 0.0, hi_ = 0.0;      // window as sampled [m]
  double x_lo_ = 0.0, x_hi_ = 0.0;  // the same window in x = (d / d63)^n
  double q_ = 1.0;                  // 1 - exp(x_lo - x_hi)
  double p_window_ = 1.0;           // S(d_lo) - S(d_hi)
};

}  // namespace hsdpm::size_distribution_basic
