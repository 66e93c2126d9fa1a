// plugins/drag/classic/ergun.hpp - the Ergun equation alone, at every void fraction.
//   F_d = 150 phi / (18 eps^2) + 1.75 Re / (18 eps^2),  phi = 1 - eps   (paper eq. 2)
// Valid for packed and dense beds (eps up to ~0.8); it overpredicts drag in dilute regions.
#pragma once

#include <cmath>

#include "drag/classic/correlations.hpp"
#include "hsdpm/sdk/plugin.hpp"

namespace hsdpm::drag_classic {

class Ergun : public sdk::DragLaw {
 public:
  static constexpr const char* name = "ergun";
  static constexpr const char* summary = "Ergun (1952) packed-bed drag at every void fraction: F_d = (150 phi + 1.75 Re) / (18 eps^2)";
  static constexpr const char* reference = "S. Ergun, Fluid flow through packed columns, Chem. Eng. Prog. 48 (1952) 89-94";
  static constexpr const char* schema = R"json({"type": "object", "properties": {}, "additionalProperties": false})json";

  explicit Ergun(const sdk::json& /*params*/) {}

  double f_d(const sdk::DragPoint& p) const {
    return ergun_f_d(p.eps, p.re);
  }
};

}  // namespace hsdpm::drag_classic
