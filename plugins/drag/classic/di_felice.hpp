// plugins/drag/classic/di_felice.hpp - the voidage function of Di Felice (1994).
//   F_d = (C_D0 Re / 24) eps^-chi,  C_D0 = (0.63 + 4.8 / sqrt(Re))^2,
//   chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2)
// written as C_D0 Re / 24 = (0.63 sqrt(Re) + 4.8)^2 / 24, finite at Re = 0 (where chi = 3.7).
// Fitted for 1e-2 < Re < 1e4 over the whole range of eps; the exponent is for the drag-only force.
#pragma once

#include <cmath>

#include "drag/classic/correlations.hpp"
#include "hsdpm/sdk/plugin.hpp"

namespace hsdpm::drag_classic {

class DiFelice : public sdk::DragLaw {
 public:
  static constexpr const char* name = "di_felice";
  static constexpr const char* summary = "Di Felice (1994): F_d = (C_D0 Re / 24) eps^-chi, C_D0 = (0.63 + 4.8/sqrt(Re))^2, chi(Re) from 3.7";
  static constexpr const char* reference = "R. Di Felice, The voidage function for fluid-particle interaction systems, Int. J. Multiphase Flow 20 (1994) 153-159";
  static constexpr const char* schema = R"json({"type": "object", "properties": {}, "additionalProperties": false})json";

  explicit DiFelice(const sdk::json& /*params*/) {}

  double f_d(const sdk::DragPoint& p) const {
    const double root = std::sqrt(p.re);
    const double single = (0.63 * root + 4.8) * (0.63 * root + 4.8) / 24.0;
    const double chi = p.re > 0.0 ? 3.7 - 0.65 * std::exp(-0.5 * std::pow(1.5 - std::log10(p.re), 2)) : 3.7;
    return single * std::pow(p.eps, -chi);
  }
};

}  // namespace hsdpm::drag_classic
