// plugins/gas_solver/kinsol/kinsol_solver.hpp - the fully implicit gas solver: the same discrete
// equations as implicit_pressure (gas_solver/common: backward Euler, donor cell, the same boundary
// treatment; docs/gas.md) solved per step as one nonlinear system in (u, v, p) by SUNDIALS KINSOL,
// inexact Newton with a Krylov method (SPGMR or SPBCGS), Jacobian-vector products by finite
// differences of the residual, right-preconditioned by a block SIMPLE factorisation of the
// Jacobian (exact momentum blocks and the SIMPLEC pressure Schur complement of implicit_pressure).
//
// Residual rows and their scaling (KINSOL's fscale), which make KINSOL's stopping test
// max |fscale F| < tolerance the same relative measure as implicit_pressure's:
//   continuity of cell c, D_c [kg m^-3 s^-1], scaled by dt / (eps rho_g)_c: a relative mass error;
//   momentum of face f, A u - b [N m^-3], scaled by 1 / (a_P velocity_scale): a velocity error
//   relative to velocity_scale (a_P the diagonal of the momentum row at the first iterate).
// SUNDIALS types stay in kinsol_solver.cpp; the ABI sees plain arrays only.
//
// State across steps: the preconditioner of the last set-up is reused by later steps (for
// preconditioner_reuse Newton iterations), so the solver has the ABI 1.2 state entry: the state
// holds the matrices that set-up factorized (momentum blocks, pressure Schur complement), its
// SIMPLEC coefficients and face densities, and the Newton iterations since; restoring it
// refactorizes the same matrices, so a resumed run reuses the very same preconditioner
// (docs/running.md, "Checkpoints and resuming").
#pragma once

#include <memory>
#include <string>

#include "hsdpm/sdk/plugin.hpp"

namespace hsdpm::gas_kinsol {

struct Settings {
  double tolerance = 1e-8;       // scaled residual (mass and momentum rows) [-]
  double velocity_scale = 1.0;   // [m s^-1]
  int max_iterations = 50;       // Newton iterations per step
  std::string krylov = "spgmr";
  int krylov_dimension = 30;
  double krylov_tolerance = 1e-4;  // constant forcing term eta of the inexact Newton method
  std::string preconditioner = "simple";
  std::string block_solver = "auto";
  int preconditioner_reuse = 10;
  std::string globalization = "line_search";
  std::string convection = "upwind";
};

class KinsolGas : public sdk::GasSolver {
 public:
  static constexpr const char* name = "kinsol";
  static constexpr const char* summary =
      "fully implicit Newton-Krylov (SUNDIALS KINSOL, SPGMR or SPBCGS, block SIMPLE "
      "preconditioner) on the same discrete compressible gas equations as implicit_pressure";
  static constexpr const char* reference =
      "A.C. Hindmarsh et al., SUNDIALS: Suite of nonlinear and differential/algebraic equation "
      "solvers, ACM Trans. Math. Softw. 31 (2005) 363-396; D.A. Knoll, D.E. Keyes, J. Comput. "
      "Phys. 193 (2004) 357-397 (Jacobian-free Newton-Krylov, physics-based preconditioning)";
  static constexpr const char* schema = R"json({
  "type": "object",
  "properties": {
    "tolerance": {
      "type": "number", "default": 1e-8, "exclusiveMinimum": 0, "maximum": 0.01, "x-units": "1",
      "description": "convergence criterion on the scaled residual: every cell's |mass residual| dt / (eps rho_g) (as implicit_pressure's tolerance) and every face's momentum residual / (a_P velocity_scale) below it"
    },
    "velocity_scale": {
      "type": "number", "default": 1.0, "exclusiveMinimum": 0, "maximum": 1000, "x-units": "m/s",
      "description": "velocity against which the momentum residuals (and the Newton steps in u, v) are measured"
    },
    "max_iterations": {
      "type": "integer", "default": 50, "minimum": 1, "maximum": 10000, "x-units": "1",
      "description": "Newton iterations per step; a step that has not converged after them is refused (HSDPM_W_RETRY_SMALLER, fields left at t)"
    },
    "krylov": {
      "type": "string", "default": "spgmr", "enum": ["spgmr", "spbcgs"],
      "description": "Krylov method of the Newton systems: spgmr (restarted GMRES, 2 restarts) or spbcgs (BiCGStab)"
    },
    "krylov_dimension": {
      "type": "integer", "default": 30, "minimum": 1, "maximum": 500, "x-units": "1",
      "description": "maximum Krylov subspace dimension (spgmr) or iterations (spbcgs) per linear solve"
    },
    "krylov_tolerance": {
      "type": "number", "default": 1e-4, "exclusiveMinimum": 0, "maximum": 0.5, "x-units": "1",
      "description": "constant forcing term eta of the inexact Newton method: each linear solve reduces the scaled residual norm by this factor"
    },
    "preconditioner": {
      "type": "string", "default": "simple", "enum": ["simple", "none"],
      "description": "right preconditioner: simple (block SIMPLE factorisation: momentum blocks, then the SIMPLEC pressure Schur complement of implicit_pressure, then the velocity correction) or none (only for small grids; for comparison)"
    },
    "block_solver": {
      "type": "string", "default": "auto", "enum": ["auto", "sparse_lu", "ilut"],
      "description": "solver of the preconditioner's blocks: sparse_lu (Eigen SparseLU, exact blocks), ilut (Eigen IncompleteLUT, drop tolerance 1e-4, fill factor 10) or auto (sparse_lu up to 20000 cells, ilut above)"
    },
    "preconditioner_reuse": {
      "type": "integer", "default": 10, "minimum": 1, "maximum": 1000, "x-units": "1",
      "description": "Newton iterations between preconditioner set-ups (KINSOL msbset), counted across steps; 1 refreshes it at every iteration and step (a checkpoint holds the preconditioner, so a resumed run is bit-identical to an uninterrupted one with any value)"
    },
    "globalization": {
      "type": "string", "default": "line_search", "enum": ["line_search", "none"],
      "description": "Newton globalisation: KINSOL's backtracking line search, or full Newton steps"
    },
    "convection": {
      "type": "string", "default": "upwind", "enum": ["upwind", "van_leer"],
      "description": "momentum convection as in implicit_pressure: donor cell (upwind) or the van Leer TVD limiter added as a deferred correction; the continuity equation is always donor cell"
    }
  },
  "additionalProperties": false
})json";

  explicit KinsolGas(const sdk::json& params);
  ~KinsolGas();
  KinsolGas(const KinsolGas&) = delete;
  KinsolGas& operator=(const KinsolGas&) = delete;

  void setup(const hsdpm_gas_grid& grid);
  hsdpm_status advance(double t, double dt, const hsdpm_gas_grid& grid, hsdpm_gas_fields& fields,
                       const hsdpm_gas_coupling& coupling, const hsdpm_gas_boundary& boundary,
                       hsdpm_gas_step_report& report);

  // The ABI 1.2 state entry (hsdpm/sdk/gas_solver.hpp): layout in kinsol_solver.cpp (kStateMagic).
  static constexpr bool has_state = true;
  size_t state_size() const;
  void save_state(sdk::StateWriter& out) const;
  void restore_state(sdk::StateReader& in);

  const Settings& settings() const { return settings_; }

  struct Workspace;

 private:
  Settings settings_;
  std::unique_ptr<Workspace> ws_;
};

}  // namespace hsdpm::gas_kinsol
