// plugins/collision/hard_sphere/wang_mason.hpp - the two-parameter hard-sphere collision model of
// Wang & Mason (1992) used by the paper: normal restitution e and Coulomb friction mu; a sticking
// collision ends with zero tangential contact velocity. It is walton with beta0 = 0 and shares its
// impulse code (impulse.hpp).
#pragma once

#include "collision/hard_sphere/impulse.hpp"
#include "hsdpm/sdk/plugin.hpp"

namespace hsdpm::collision_hard_sphere {

class WangMason : public sdk::CollisionModel {
 public:
  static constexpr const char* name = "wang_mason";
  static constexpr const char* summary =
      "two-parameter hard-sphere collision (e, mu) of the paper; equals walton with beta0 = 0";
  static constexpr const char* reference =
      "Y. Wang and M.T. Mason, Two-dimensional rigid-body collisions with friction, J. Appl. Mech. "
      "59 (1992) 635-642; B.P.B. Hoomans, J.A.M. Kuipers, W.J. Briels and W.P.M. van Swaaij, "
      "Chem. Eng. Sci. 51 (1996) 99-118";
  static constexpr const char* schema = R"json({
  "type": "object",
  "properties": {
    "restitution": {
      "type": "number",
      "default": 0.9,
      "minimum": 0,
      "maximum": 1,
      "x-units": "1",
      "description": "normal coefficient of restitution e: n.v' = -e n.v at the contact point (paper: 0.9)"
    },
    "friction": {
      "type": "number",
      "default": 0.3,
      "minimum": 0,
      "x-units": "1",
      "description": "Coulomb coefficient of friction mu: |J_t| <= mu J_n (paper: 0.3)"
    }
  },
  "additionalProperties": false
})json";

  explicit WangMason(const sdk::json& params)
      : params_{sdk::number(params, "restitution"), sdk::number(params, "friction"), 0.0} {
    sdk::require(params_.restitution >= 0.0 && params_.restitution <= 1.0, "restitution",
                 "in [0, 1]", params_.restitution);
    sdk::require(params_.friction >= 0.0 && std::isfinite(params_.friction), "friction", ">= 0",
                 params_.friction);
  }

  void resolve(const hsdpm_collision_input& in, hsdpm_collision_output& out) const {
    resolve_impulse(in, params_, out);
  }

 private:
  ImpulseParams params_;
};

}  // namespace hsdpm::collision_hard_sphere
