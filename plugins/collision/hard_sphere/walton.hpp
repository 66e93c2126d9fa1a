// plugins/collision/hard_sphere/walton.hpp - the three-parameter hard-sphere collision model of
// Walton (1993): normal restitution e, Coulomb friction mu and tangential restitution beta0
// (impulse.hpp gives the equations).
#pragma once

#include "collision/hard_sphere/impulse.hpp"
#include "hsdpm/sdk/plugin.hpp"

namespace hsdpm::collision_hard_sphere {

class Walton : public sdk::CollisionModel {
 public:
  static constexpr const char* name = "walton";
  static constexpr const char* summary =
      "three-parameter hard-sphere collision (e, mu, beta0): sticking with tangential restitution "
      "beta0, else Coulomb sliding";
  static constexpr const char* reference =
      "O.R. Walton, Numerical simulation of inelastic, frictional particle-particle interactions, "
      "in: M.C. Roco (Ed.), Particulate Two-Phase Flow, Butterworth-Heinemann, 1993, 884-911; "
      "S.F. Foerster, M.Y. Louge, H. Chang and K. Allia, Phys. Fluids 6 (1994) 1108-1115";
  static constexpr const char* schema = R"json({
  "type": "object",
  "properties": {
    "restitution": {
      "type": "number",
      "default": 0.9,
      "minimum": 0,
      "maximum": 1,
      "x-units": "1",
      "description": "normal coefficient of restitution e: n.v' = -e n.v at the contact point"
    },
    "friction": {
      "type": "number",
      "default": 0.3,
      "minimum": 0,
      "x-units": "1",
      "description": "Coulomb coefficient of friction mu: |J_t| <= mu J_n"
    },
    "tangential_restitution": {
      "type": "number",
      "default": 0,
      "minimum": -1,
      "maximum": 1,
      "x-units": "1",
      "description": "tangential restitution beta0 of a sticking collision: v_t' = -beta0 v_t at the contact point; 0 gives wang_mason, 0.44 is glass (Foerster et al. 1994)"
    }
  },
  "additionalProperties": false
})json";

  explicit Walton(const sdk::json& params)
      : params_{sdk::number(params, "restitution"), sdk::number(params, "friction"),
                sdk::number(params, "tangential_restitution")} {
    sdk::require(params_.restitution >= 0.0 && params_.restitution <= 1.0, "restitution",
                 "in [0, 1]", params_.restitution);
    sdk::require(params_.friction >= 0.0 && std::isfinite(params_.friction), "friction", ">= 0",
                 params_.friction);
    sdk::require(params_.tangential_restitution >= -1.0 && params_.tangential_restitution <= 1.0,
                 "tangential_restitution", "in [-1, 1]", params_.tangential_restitution);
  }

  void resolve(const hsdpm_collision_input& in, hsdpm_collision_output& out) const {
    resolve_impulse(in, params_, out);
  }

 private:
  ImpulseParams params_;
};

}  // namespace hsdpm::collision_hard_sphere
