// plugins/gas_solver/implicit_pressure/implicit_pressure.hpp - the default gas solver: the
// volume-averaged, compressible, isothermal gas equations (PHYSICS.md 1.7) on the core's MAC grid,
// first-order implicit (backward Euler) in time, solved by Newton-type pressure-correction
// iterations (ICE / SIMPLEC family, PHYSICS.md 1.9). docs/gas.md describes the discretisation.
//
//   d(eps rho_g)/dt + div(eps rho_g u) = 0
//   d(eps rho_g u)/dt + div(eps rho_g u u) = -eps grad p - (k u - s) + div(eps tau_g) + eps rho_g g
//   rho_g = p M / (R T),  R = 8.314462618 J mol^-1 K^-1
// with eps [-], rho_g [kg m^-3], u interstitial [m s^-1], p [Pa], k [kg m^-3 s^-1], s [N m^-3],
// tau_g the Newtonian viscous stress of eps mu_g (lambda_g = 0) [Pa], g [m s^-2].
//
// Each step: (1) momentum predictor for u and v with the current pressure, drag k implicit and
// donor-cell convection with lagged mass fluxes (Picard); (2) the cell mass residual D_c; (3) if
// max |D_c| dt / (eps rho_g)_c >= tolerance, a linearised (Newton) equation for the pressure change
// on the 5-point stencil, then update p, rho_g and the face velocities, and repeat. A step that does
// not converge within max_iterations restores the fields of time t and returns
// HSDPM_W_RETRY_SMALLER.
#pragma once

#include <memory>
#include <string>

#include "hsdpm/sdk/plugin.hpp"

namespace hsdpm::gas_implicit {

// Settings read from the parameters (schema below).
struct Settings {
  double tolerance = 1e-8;          // relative cell mass residual [-]
  int max_iterations = 50;          // pressure corrections per step
  std::string linear_solver = "auto";
  std::string momentum_solver = "bicgstab_jacobi";
  double linear_tolerance = 1e-12;  // relative residual of the iterative momentum solves [-]
  double pressure_tolerance = 1e-6; // relative residual of the iterative pressure solves [-]
  int max_linear_iterations = 500;
  std::string convection = "upwind";
  int anderson_depth = 5;           // 0: plain pressure-correction iterations
};

class ImplicitPressure : public sdk::GasSolver {
 public:
  static constexpr const char* name = "implicit_pressure";
  static constexpr const char* summary =
      "implicit pressure-correction (ICE/SIMPLEC, Newton in the pressure) for the compressible "
      "isothermal volume-averaged gas equations on the MAC grid; backward Euler, donor-cell or "
      "van Leer convection, implicit drag";
  static constexpr const char* reference =
      "J.A.M. Kuipers, K.J. van Duin, F.P.H. van Beckum, W.P.M. van Swaaij, Chem. Eng. Sci. 47 "
      "(1992) 1913-1924; F.H. Harlow, A.A. Amsden, J. Comput. Phys. 8 (1971) 197-213; B.P.B. "
      "Hoomans, J.A.M. Kuipers, W.J. Briels, W.P.M. van Swaaij, Chem. Eng. Sci. 51 (1996) 99-118";
  static constexpr const char* schema = R"json({
  "type": "object",
  "properties": {
    "tolerance": {
      "type": "number", "default": 1e-8, "exclusiveMinimum": 0, "maximum": 0.01, "x-units": "1",
      "description": "convergence criterion: max over cells of |mass residual| dt / (eps rho_g), the relative mass error a step may leave in any cell"
    },
    "max_iterations": {
      "type": "integer", "default": 50, "minimum": 1, "maximum": 10000, "x-units": "1",
      "description": "pressure-correction iterations per step; a step that has not converged after them is refused (HSDPM_W_RETRY_SMALLER, fields left at t)"
    },
    "linear_solver": {
      "type": "string", "default": "auto", "enum": ["auto", "sparse_lu", "bicgstab_ilut", "bicgstab_ilu0"],
      "description": "sparse linear solver for the pressure system: sparse_lu (direct, Eigen SparseLU), bicgstab_ilut (Eigen BiCGSTAB with an IncompleteLUT preconditioner), bicgstab_ilu0 (BiCGSTAB with an ILU(0) preconditioner written on the 5-point stencil, no allocation per solve) or auto (sparse_lu up to 20000 cells, bicgstab_ilut above)"
    },
    "momentum_solver": {
      "type": "string", "default": "bicgstab_jacobi", "enum": ["bicgstab_jacobi", "bicgstab_ilu0", "as_pressure"],
      "description": "linear solver of the two momentum systems: bicgstab_jacobi (Eigen BiCGSTAB with a diagonal preconditioner; the momentum systems are diagonally dominant at fluidized-bed time steps, and this is 2.5 to 4.4 times faster per step than SparseLU at 39 x 60 and 15 x 25), bicgstab_ilu0 (the stencil BiCGSTAB with ILU(0) of linear_solver bicgstab_ilu0) or as_pressure (the linear_solver of the pressure system)"
    },
    "linear_tolerance": {
      "type": "number", "default": 1e-12, "exclusiveMinimum": 0, "maximum": 0.1, "x-units": "1",
      "description": "relative residual to which the iterative solvers (bicgstab_jacobi, bicgstab_ilu0, bicgstab_ilut) solve the momentum systems (unused by sparse_lu); the momentum equations are not re-checked after the solve, so this stays tight"
    },
    "pressure_tolerance": {
      "type": "number", "default": 1e-6, "exclusiveMinimum": 0, "maximum": 0.5, "x-units": "1",
      "description": "relative residual to which the iterative solvers (bicgstab_ilu0, bicgstab_ilut) solve the pressure-correction system of each iteration (unused by sparse_lu). The step is accepted on the mass residual of the corrected state, so an inexact correction costs at most extra iterations, never accuracy. Looser is faster (1e-2: about 1.5 to 2 times at 15 x 25 and 39 x 60) but the ILU(0) sweep order is not mirror symmetric, so a symmetric set-up drifts from symmetry by about 1e-5 of this tolerance in m/s per step (4e-7 m/s at 1e-2, 6e-11 m/s at 1e-6)"
    },
    "max_linear_iterations": {
      "type": "integer", "default": 500, "minimum": 1, "maximum": 100000, "x-units": "1",
      "description": "iteration limit of the iterative solvers per linear system"
    },
    "anderson_depth": {
      "type": "integer", "default": 5, "minimum": 0, "maximum": 20, "x-units": "1",
      "description": "number of previous pressure iterates combined by Anderson acceleration of the pressure-correction iterations; 0 switches it off"
    },
    "convection": {
      "type": "string", "default": "upwind", "enum": ["upwind", "van_leer"],
      "description": "momentum convection: first-order donor cell (upwind), or the van Leer TVD limiter added to it as a deferred correction; the continuity equation is always donor cell"
    }
  },
  "additionalProperties": false
})json";

  explicit ImplicitPressure(const sdk::json& params);
  ~ImplicitPressure();
  ImplicitPressure(const ImplicitPressure&) = delete;
  ImplicitPressure& operator=(const ImplicitPressure&) = delete;

  void setup(const hsdpm_gas_grid& grid);
  hsdpm_status advance(double t, double dt, const hsdpm_gas_grid& grid, hsdpm_gas_fields& fields,
                       const hsdpm_gas_coupling& coupling, const hsdpm_gas_boundary& boundary,
                       hsdpm_gas_step_report& report);

  const Settings& settings() const { return settings_; }

 private:
  struct Workspace;
  Settings settings_;
  std::unique_ptr<Workspace> ws_;
};

}  // namespace hsdpm::gas_implicit
