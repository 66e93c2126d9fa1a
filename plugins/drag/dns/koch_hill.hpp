// plugins/drag/dns/koch_hill.hpp - the Koch-Hill drag law (formula in dns_correlations.hpp).
#pragma once

#include <cmath>

#include "drag/dns/dns_correlations.hpp"
#include "hsdpm/sdk/plugin.hpp"

namespace hsdpm::drag_dns {

class KochHill : public sdk::DragLaw {
 public:
  static constexpr const char* name = "koch_hill";
  static constexpr const char* summary = "Koch & Hill (2001) simple form: eps [F0(phi) + F3(phi) Re/2], lattice-Boltzmann fit";
  static constexpr const char* reference = "D.L. Koch and R.J. Hill, Inertial effects in suspension and porous-media flows, Annu. Rev. Fluid Mech. 33 (2001) 619-647; R.J. Hill, D.L. Koch and A.J.C. Ladd, J. Fluid Mech. 448 (2001) 213-241 and 243-278";
  static constexpr const char* schema = R"json({"type": "object", "properties": {}, "additionalProperties": false})json";

  explicit KochHill(const sdk::json& /*params*/) {}

  double f_d(const sdk::DragPoint& p) const {
    return koch_hill_f_d(p.eps, p.re);
  }
};

}  // namespace hsdpm::drag_dns
