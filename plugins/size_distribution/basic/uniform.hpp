// plugins/size_distribution/basic/uniform.hpp - a monodisperse "distribution": every particle has
// the same diameter d.
//
// By number: E[d^k] = d^k exactly, support [d, d]; the number density is a Dirac delta at d, so the
// model reports pdf 0 everywhere and the step cdf H(x - d) (the convention of
// hsdpm/abi/hsdpm_size_distribution.h). Sampling consumes no random numbers.
#pragma once

#include <cmath>

#include "hsdpm/sdk/plugin.hpp"

namespace hsdpm::size_distribution_basic {

class Uniform : public sdk::SizeDistribution {
 public:
  static constexpr const char* name = "uniform";
  static constexpr const char* summary =
      "monodisperse: every particle has the same diameter (number and mass weighting coincide)";
  static constexpr const char* reference =
      "B.P.B. Hoomans, J.A.M. Kuipers and W.P.M. van Swaaij, The influence of a particle size "
      "distribution on the granular dynamics of dense gas-fluidized beds: a computer simulation "
      "study (reference cases with uniform 4.0 mm and 850 um particles)";
  static constexpr const char* schema = R"json({
  "type": "object",
  "properties": {
    "diameter": {
      "type": "number",
      "default": 0.004,
      "exclusiveMinimum": 0,
      "x-units": "m",
      "description": "diameter of every particle; the default 4 mm is the paper's slugging-bed particle"
    }
  },
  "additionalProperties": false
})json";
  static constexpr bool has_density = true;

  explicit Uniform(const sdk::json& params) : diameter_(sdk::number(params, "diameter")) {
    sdk::require(std::isfinite(diameter_) && diameter_ > 0.0, "diameter", "> 0 m", diameter_);
  }

  double draw(sdk::CounterRng& /*rng*/) const { return diameter_; }
  double moment(unsigned k) const { return std::pow(diameter_, static_cast<double>(k)); }
  double d_min() const { return diameter_; }
  double d_max() const { return diameter_; }
  double pdf(double /*d*/) const { return 0.0; }
  double cdf(double d) const { return d >= diameter_ ? 1.0 : 0.0; }

 private:
  double diameter_;
};

}  // namespace hsdpm::size_distribution_basic
