/* Prints the layout (size and field offsets) of every struct of the plugin ABI, compiled as C11,
 * so that abi.layout can compare it with the committed manifest docs/abi/hsdpm_abi_v1.txt: a 1.x
 * change that moves, resizes or removes an existing field fails CI. Fields may only be appended.
 * The static assertions pin the rules that every boundary struct starts with the 16-byte header. */
#include <stddef.h>
#include <stdio.h>

#include "hsdpm/abi/hsdpm_abi.h"
#include "hsdpm/abi/hsdpm_collision.h"
#include "hsdpm/abi/hsdpm_drag.h"
#include "hsdpm/abi/hsdpm_gas_solver.h"
#include "hsdpm/abi/hsdpm_size_distribution.h"

_Static_assert(sizeof(hsdpm_header) == 16, "hsdpm_header is frozen at 16 bytes");
_Static_assert(sizeof(hsdpm_kind) == 4 && sizeof(hsdpm_type) == 4, "ABI enums are 32-bit");

#define HEADED(T) _Static_assert(offsetof(T, hdr) == 0, #T " must start with its hsdpm_header");
HEADED(hsdpm_host)
HEADED(hsdpm_model)
HEADED(hsdpm_plugin)
HEADED(hsdpm_drag_batch)
HEADED(hsdpm_drag_result)
HEADED(hsdpm_drag_ops)
HEADED(hsdpm_collision_input)
HEADED(hsdpm_collision_output)
HEADED(hsdpm_collision_ops)
HEADED(hsdpm_size_distribution_ops)
HEADED(hsdpm_gas_grid)
HEADED(hsdpm_gas_fields)
HEADED(hsdpm_gas_coupling)
HEADED(hsdpm_gas_boundary)
HEADED(hsdpm_gas_step_report)
HEADED(hsdpm_gas_solver_ops)

#define STRUCT(T) printf("%s size %zu\n", #T, sizeof(T));
#define FIELD(T, f) printf("%s.%s offset %zu size %zu\n", #T, #f, offsetof(T, f), sizeof(((T*)0)->f));

int main(void) {
  STRUCT(hsdpm_header) FIELD(hsdpm_header, type) FIELD(hsdpm_header, size)
  FIELD(hsdpm_header, abi_major) FIELD(hsdpm_header, abi_minor) FIELD(hsdpm_header, reserved)

  STRUCT(hsdpm_error) FIELD(hsdpm_error, buf) FIELD(hsdpm_error, capacity) FIELD(hsdpm_error, length)

  STRUCT(hsdpm_host) FIELD(hsdpm_host, hdr) FIELD(hsdpm_host, host_version) FIELD(hsdpm_host, ctx)
  FIELD(hsdpm_host, log) FIELD(hsdpm_host, known_features)
  FIELD(hsdpm_host, param_number) FIELD(hsdpm_host, param_bool) FIELD(hsdpm_host, param_string)
  FIELD(hsdpm_host, param_count)

  STRUCT(hsdpm_model) FIELD(hsdpm_model, hdr) FIELD(hsdpm_model, kind) FIELD(hsdpm_model, threads)
  FIELD(hsdpm_model, name) FIELD(hsdpm_model, summary) FIELD(hsdpm_model, reference)
  FIELD(hsdpm_model, params_schema) FIELD(hsdpm_model, must_understand) FIELD(hsdpm_model, create)
  FIELD(hsdpm_model, destroy) FIELD(hsdpm_model, ops)

  STRUCT(hsdpm_plugin) FIELD(hsdpm_plugin, hdr) FIELD(hsdpm_plugin, library)
  FIELD(hsdpm_plugin, version) FIELD(hsdpm_plugin, built_against) FIELD(hsdpm_plugin, n_models)
  FIELD(hsdpm_plugin, reserved0) FIELD(hsdpm_plugin, models)

  STRUCT(hsdpm_drag_batch) FIELD(hsdpm_drag_batch, hdr) FIELD(hsdpm_drag_batch, n)
  FIELD(hsdpm_drag_batch, d_p) FIELD(hsdpm_drag_batch, rho_g) FIELD(hsdpm_drag_batch, mu_g)
  FIELD(hsdpm_drag_batch, eps) FIELD(hsdpm_drag_batch, u_slip) FIELD(hsdpm_drag_batch, d_sauter)
  FIELD(hsdpm_drag_batch, phi_s)

  STRUCT(hsdpm_drag_result) FIELD(hsdpm_drag_result, hdr) FIELD(hsdpm_drag_result, f_d)
  FIELD(hsdpm_drag_result, k_p) FIELD(hsdpm_drag_result, beta) FIELD(hsdpm_drag_result, n_clamped)

  STRUCT(hsdpm_drag_ops) FIELD(hsdpm_drag_ops, hdr) FIELD(hsdpm_drag_ops, needs)
  FIELD(hsdpm_drag_ops, reserved0) FIELD(hsdpm_drag_ops, evaluate)

  STRUCT(hsdpm_collision_body) FIELD(hsdpm_collision_body, inv_m) FIELD(hsdpm_collision_body, inv_i)
  FIELD(hsdpm_collision_body, radius) FIELD(hsdpm_collision_body, v) FIELD(hsdpm_collision_body, w)
  FIELD(hsdpm_collision_body, since_last)

  STRUCT(hsdpm_collision_input) FIELD(hsdpm_collision_input, hdr) FIELD(hsdpm_collision_input, flags)
  FIELD(hsdpm_collision_input, reserved0) FIELD(hsdpm_collision_input, n)
  FIELD(hsdpm_collision_input, a) FIELD(hsdpm_collision_input, b)

  STRUCT(hsdpm_collision_output) FIELD(hsdpm_collision_output, hdr)
  FIELD(hsdpm_collision_output, impulse) FIELD(hsdpm_collision_output, regime)
  FIELD(hsdpm_collision_output, reserved0)

  STRUCT(hsdpm_collision_ops) FIELD(hsdpm_collision_ops, hdr) FIELD(hsdpm_collision_ops, resolve)

  STRUCT(hsdpm_size_distribution_ops) FIELD(hsdpm_size_distribution_ops, hdr)
  FIELD(hsdpm_size_distribution_ops, sample) FIELD(hsdpm_size_distribution_ops, moments)
  FIELD(hsdpm_size_distribution_ops, support) FIELD(hsdpm_size_distribution_ops, pdf)
  FIELD(hsdpm_size_distribution_ops, cdf)

  STRUCT(hsdpm_gas_grid) FIELD(hsdpm_gas_grid, hdr) FIELD(hsdpm_gas_grid, nx) FIELD(hsdpm_gas_grid, ny)
  FIELD(hsdpm_gas_grid, dx) FIELD(hsdpm_gas_grid, dy) FIELD(hsdpm_gas_grid, x0)
  FIELD(hsdpm_gas_grid, y0) FIELD(hsdpm_gas_grid, depth)

  STRUCT(hsdpm_gas_fields) FIELD(hsdpm_gas_fields, hdr) FIELD(hsdpm_gas_fields, p)
  FIELD(hsdpm_gas_fields, rho_g) FIELD(hsdpm_gas_fields, eps) FIELD(hsdpm_gas_fields, eps_old)
  FIELD(hsdpm_gas_fields, u) FIELD(hsdpm_gas_fields, v)

  STRUCT(hsdpm_gas_coupling) FIELD(hsdpm_gas_coupling, hdr) FIELD(hsdpm_gas_coupling, k_x)
  FIELD(hsdpm_gas_coupling, k_y) FIELD(hsdpm_gas_coupling, s_x) FIELD(hsdpm_gas_coupling, s_y)

  STRUCT(hsdpm_gas_boundary) FIELD(hsdpm_gas_boundary, hdr) FIELD(hsdpm_gas_boundary, walls)
  FIELD(hsdpm_gas_boundary, reserved0) FIELD(hsdpm_gas_boundary, inlet_v)
  FIELD(hsdpm_gas_boundary, outlet_pressure) FIELD(hsdpm_gas_boundary, viscosity)
  FIELD(hsdpm_gas_boundary, molar_mass) FIELD(hsdpm_gas_boundary, temperature)
  FIELD(hsdpm_gas_boundary, gravity)

  STRUCT(hsdpm_gas_step_report) FIELD(hsdpm_gas_step_report, hdr)
  FIELD(hsdpm_gas_step_report, outer_iterations) FIELD(hsdpm_gas_step_report, linear_iterations)
  FIELD(hsdpm_gas_step_report, mass_residual)

  STRUCT(hsdpm_gas_solver_ops) FIELD(hsdpm_gas_solver_ops, hdr) FIELD(hsdpm_gas_solver_ops, setup)
  FIELD(hsdpm_gas_solver_ops, advance) FIELD(hsdpm_gas_solver_ops, state_size)
  FIELD(hsdpm_gas_solver_ops, save_state) FIELD(hsdpm_gas_solver_ops, restore_state)
  return 0;
}
