/* hsdpm/abi/hsdpm_gas_solver.h - gas-phase solvers on the core's staggered grid.
 *
 * The core owns the grid, the fields and the coupling arrays; a gas solver advances the fields by
 * one step dt in place. All arrays are host-owned, valid during the call only, SI units.
 *
 * Grid and array layout (2D MAC grid, one ghost layer on every side):
 *   cells  (i, j), i = -1 .. nx, j = -1 .. ny; interior cells i = 0 .. nx-1, j = 0 .. ny-1;
 *          cell (i, j) spans [x0 + i dx, x0 + (i+1) dx] x [y0 + j dy, y0 + (j+1) dy];
 *          array index  c(i, j) = (i + 1) + (j + 1) * (nx + 2),   length (nx + 2) * (ny + 2).
 *   x-faces  u(i, j) lives on the west face of cell i (x = x0 + i dx), i = 0 .. nx, j = -1 .. ny;
 *          array index  fx(i, j) = i + (j + 1) * (nx + 1),        length (nx + 1) * (ny + 2).
 *   y-faces  v(i, j) lives on the south face of cell j (y = y0 + j dy), i = -1 .. nx, j = 0 .. ny;
 *          array index  fy(i, j) = (i + 1) + j * (nx + 2),        length (nx + 2) * (ny + 1).
 * y points up, against gravity in the usual set-up; x0, y0 is the lower left corner of the domain.
 *
 * Coupling arrays (filled by the core's coupling step, on the same faces as the velocities):
 *   k_x, k_y   implicit drag coefficient per unit volume, sum_a w_a K_a / V_cell  [kg m^-3 s^-1]
 *   s_x, s_y   explicit particle momentum term, sum_a w_a K_a v_a / V_cell        [N m^-3]
 * so that the particle source in the gas momentum equation is S_p = k u - s.
 *
 * Thread safety: solvers are normally HSDPM_THREADS_INSTANCES (they keep per-grid workspaces).
 *
 * State across steps (ABI 1.2, optional): a solver whose advance() depends on more than its
 * arguments and parameters (a preconditioner or an iterate kept from earlier steps) provides
 * state_size, save_state and restore_state, so that a checkpoint holds that state and a resumed run
 * continues bit for bit (docs/writing-a-plugin.md, "State between calls and resumed runs"). A solver
 * whose every advance() is a function of its arguments and parameters alone leaves them NULL (or
 * is built against ABI 1.0 / 1.1, whose table ends at advance). The state is an opaque blob of
 * bytes the plugin lays out and versions itself: it should begin with a magic number and a layout
 * version of its own and say what it was made for (grid size, settings), so that restore_state can
 * refuse, with a message, a blob of another plugin, layout or grid, or a damaged one.
 */
#ifndef HSDPM_GAS_SOLVER_H
#define HSDPM_GAS_SOLVER_H

#include "hsdpm_abi.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct hsdpm_gas_grid {
  hsdpm_header hdr;
  uint32_t nx, ny; /* interior cells                                   */
  double dx, dy;   /* cell size                                  [m]   */
  double x0, y0;   /* lower left corner of the domain            [m]   */
  double depth;    /* depth of the 2D bed used for cell volumes  [m]   */
} hsdpm_gas_grid;

/* Fields the solver reads at t and leaves at t + dt. */
typedef struct hsdpm_gas_fields {
  hsdpm_header hdr;
  double* p;         /* pressure (absolute), cells                  [Pa]        */
  double* rho_g;     /* gas density, cells                          [kg m^-3]   */
  double* eps;       /* void fraction at t + dt, cells (read only for the solver) [-] */
  const double* eps_old; /* void fraction at t, cells                          [-] */
  double* u;         /* interstitial gas velocity x, x-faces        [m s^-1]    */
  double* v;         /* interstitial gas velocity y, y-faces        [m s^-1]    */
} hsdpm_gas_fields;

typedef struct hsdpm_gas_coupling {
  hsdpm_header hdr;
  const double* k_x; /* x-faces [kg m^-3 s^-1] */
  const double* k_y; /* y-faces [kg m^-3 s^-1] */
  const double* s_x; /* x-faces [N m^-3]       */
  const double* s_y; /* y-faces [N m^-3]       */
} hsdpm_gas_coupling;

/* Side walls. */
#define HSDPM_GAS_WALL_NO_SLIP 0u
#define HSDPM_GAS_WALL_FREE_SLIP 1u

typedef struct hsdpm_gas_boundary {
  hsdpm_header hdr;
  uint32_t walls;          /* HSDPM_GAS_WALL_* for the left and right sides                */
  uint32_t reserved0;
  const double* inlet_v;   /* superficial inflow velocity at t + dt for each bottom face
                              i = 0 .. nx-1 (length nx)                       [m s^-1]     */
  double outlet_pressure;  /* prescribed pressure at the top                  [Pa]         */
  double viscosity;        /* gas dynamic viscosity mu_g                      [Pa s]       */
  double molar_mass;       /* for rho_g = p M / (R T)                         [kg mol^-1]  */
  double temperature;      /* isothermal gas temperature                      [K]          */
  double gravity[2];       /* gravity vector                                  [m s^-2]     */
} hsdpm_gas_boundary;

typedef struct hsdpm_gas_step_report {
  hsdpm_header hdr;
  uint32_t outer_iterations;  /* Newton / pressure-correction iterations       */
  uint32_t linear_iterations; /* summed over the step                           */
  double mass_residual;       /* final relative mass residual                   */
} hsdpm_gas_step_report;

typedef struct hsdpm_gas_solver_ops {
  hsdpm_header hdr;
  /* Called once per grid before the first advance(); allocates the solver's workspaces. */
  hsdpm_status (*setup)(hsdpm_instance* self, const hsdpm_gas_grid* grid, hsdpm_error* err);
  /* Advances the fields from t to t + dt. Returns HSDPM_OK, HSDPM_W_RETRY_SMALLER when it did not
   * converge (the fields are then left as they were at t), or < 0. */
  hsdpm_status (*advance)(hsdpm_instance* self, double t, double dt, const hsdpm_gas_grid* grid,
                          hsdpm_gas_fields* fields, const hsdpm_gas_coupling* coupling,
                          const hsdpm_gas_boundary* boundary, hsdpm_gas_step_report* report,
                          hsdpm_error* err);
  /* ABI 1.2 ------------------------------------------------------------------------------- */
  /* The state entry: all three or none (the loader refuses a table with some of them). The host
   * tests HSDPM_HAS_FIELD(ops, hsdpm_gas_solver_ops, restore_state) and non-NULL first. All three
   * are called only after setup() and between advance() calls, never concurrently with another
   * call on the instance.
   *
   * state_size: writes to *size the bytes save_state would write now (it may change with every
   * advance()). save_state: writes exactly that many bytes of the instance's state into buf, whose
   * capacity is `size` (the value state_size returned); returns HSDPM_E_BAD_ARGUMENT for a smaller
   * buffer. Neither changes the instance: saving a checkpoint must not change the run. */
  hsdpm_status (*state_size)(const hsdpm_instance* self, size_t* size, hsdpm_error* err);
  hsdpm_status (*save_state)(const hsdpm_instance* self, void* buf, size_t size, hsdpm_error* err);
  /* restore_state: after setup() with the grid and parameters of the instance that saved it (and
   * before the next advance()), puts the instance into the state save_state wrote, so that the
   * next advance() computes bit for bit what the saving instance's next advance() would have.
   * A blob the plugin cannot read (another plugin's, another layout version, another grid or
   * settings, damaged) is refused: HSDPM_E_BAD_ARGUMENT with a message saying what does not match,
   * the instance then as after setup(). */
  hsdpm_status (*restore_state)(hsdpm_instance* self, const void* buf, size_t size, hsdpm_error* err);
} hsdpm_gas_solver_ops;

#ifdef __cplusplus
}
#endif

#endif /* HSDPM_GAS_SOLVER_H */
