// plugins/drag/dns/tenneti.hpp - the Tenneti-Garg-Subramaniam drag law (formula in dns_correlations.hpp).
#pragma once

#include <cmath>

#include "drag/dns/dns_correlations.hpp"
#include "hsdpm/sdk/plugin.hpp"

namespace hsdpm::drag_dns {

class Tenneti : public sdk::DragLaw {
 public:
  static constexpr const char* name = "tenneti";
  static constexpr const char* summary = "Tenneti, Garg & Subramaniam (2011): particle-resolved DNS fit, 0.1 <= phi <= 0.5, Re <= 300";
  static constexpr const char* reference = "S. Tenneti, R. Garg and S. Subramaniam, Drag law for monodisperse gas-solid systems using particle-resolved direct numerical simulation of flow past fixed assemblies of spheres, Int. J. Multiphase Flow 37 (2011) 1072-1092";
  static constexpr const char* schema = R"json({"type": "object", "properties": {}, "additionalProperties": false})json";

  explicit Tenneti(const sdk::json& /*params*/) {}

  double f_d(const sdk::DragPoint& p) const {
    return tenneti_f_d(p.eps, p.re);
  }
};

}  // namespace hsdpm::drag_dns
