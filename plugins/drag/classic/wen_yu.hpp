// plugins/drag/classic/wen_yu.hpp - the Wen & Yu correlation alone, at every void fraction.
//   F_d = (C_D Re / 24) eps^-3.65, C_D = 24/Re (1 + 0.15 Re^0.687) (Re < 1000), 0.44 above
// (paper eqs. 3-5). Valid for dilute suspensions (eps above ~0.8); underpredicts dense-bed drag.
#pragma once

#include <cmath>

#include "drag/classic/correlations.hpp"
#include "hsdpm/sdk/plugin.hpp"

namespace hsdpm::drag_classic {

class WenYu : public sdk::DragLaw {
 public:
  static constexpr const char* name = "wen_yu";
  static constexpr const char* summary = "Wen & Yu (1966) at every void fraction: F_d = (C_D Re / 24) eps^-3.65, Schiller-Naumann C_D";
  static constexpr const char* reference = "C.Y. Wen and Y.H. Yu, Mechanics of fluidization, Chem. Eng. Prog. Symp. Ser. 62 (1966) 100-111";
  static constexpr const char* schema = R"json({"type": "object", "properties": {}, "additionalProperties": false})json";

  explicit WenYu(const sdk::json& /*params*/) {}

  double f_d(const sdk::DragPoint& p) const {
    return wen_yu_f_d(p.eps, p.re);
  }
};

}  // namespace hsdpm::drag_classic
