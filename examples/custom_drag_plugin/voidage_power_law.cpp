// voidage_power_law: Schiller-Naumann single-particle drag times a power of the void fraction,
//   F_d = (1 + 0.15 Re^0.687) eps^(-n),    Re = eps rho_g |u - v| d_p / mu_g,
// the family of Wen and Yu (1966), whose n = 3.65. Valid for Re < 1000; above, the Newton regime
// C_D = 0.44 is used (F_d = 0.44 Re / 24 eps^(-n)).
//
// An example of a plugin written with the hsdpm SDK: an ordinary class and one macro.
#include <cmath>

#include "hsdpm/sdk/plugin.hpp"

class VoidagePowerLaw : public hsdpm::sdk::DragLaw {
 public:
  static constexpr const char* name = "voidage_power_law";
  static constexpr const char* summary = "Schiller-Naumann drag times eps^-n (Wen-Yu family)";
  static constexpr const char* reference = "Wen, C.Y., Yu, Y.H. (1966) Chem. Eng. Prog. Symp. Ser. 62, 100-111";
  static constexpr const char* schema = R"json({
    "type": "object",
    "properties": {
      "exponent": {"type": "number", "default": 3.65, "minimum": 0, "maximum": 10,
                   "x-units": "1", "description": "voidage exponent n (Wen-Yu: 3.65)"}
    },
    "additionalProperties": false
  })json";

  explicit VoidagePowerLaw(const hsdpm::sdk::json& params)
      : exponent_(hsdpm::sdk::number(params, "exponent")) {
    hsdpm::sdk::require(exponent_ >= 0 && exponent_ <= 10, "exponent", "in [0, 10]", exponent_);
  }

  double f_d(const hsdpm::sdk::DragPoint& p) const {
    const double single = p.re < 1000.0 ? 1.0 + 0.15 * std::pow(p.re, 0.687) : 0.44 * p.re / 24.0;
    return single * std::pow(p.eps, -exponent_);
  }

 private:
  double exponent_;
};

HSDPM_PLUGIN("voidage_power_law", "1.0.0", VoidagePowerLaw)
