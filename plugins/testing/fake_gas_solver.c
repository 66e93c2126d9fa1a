/* A fake gas solver for the tests of the core's gas run (tests/cli/test_gas_run.cpp): no physics,
 * but every behaviour the time loop must handle, each predictable exactly.
 *
 * advance() from t to t + dt:
 *  - checks the struct headers, that setup() was called for this grid and that the arrays are given;
 *  - fails with HSDPM_E_NUMERICAL and a message when t + dt > fail_after;
 *  - when dt > max_dt, writes NaN into p (a solver that gave up half-way) and returns
 *    HSDPM_W_RETRY_SMALLER: the core must restore the fields and retry with dt/2;
 *  - else adds pressure_rate dt to p in every cell, sets rho_g = p M / (R T), u = 0 and, on every
 *    y-face of interior column i, v = inlet_v[i] / eps (plug flow of the inflow at t + dt), and
 *    reports 2 outer and 7 linear iterations and a mass residual of 1e-10.
 * Its steps depend on the fields alone, so it has no state entry: it is built as against the ABI 1.1
 * headers (descriptors of minor 1, a gas solver table that ends at advance, as before ABI 1.2 appended
 * the state entry), and the checkpoint tests resume runs with it (tests/cli/test_checkpoint.cpp).
 * Built outside the plugin search path, never installed. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hsdpm/abi/hsdpm_gas_solver.h"

#ifndef FAKE_PARTIAL_STATE
#undef HSDPM_ABI_MINOR
#define HSDPM_ABI_MINOR 1u
/* The size of hsdpm_gas_solver_ops in the ABI 1.1 headers. */
#define FAKE_OPS_SIZE ((uint32_t)offsetof(hsdpm_gas_solver_ops, state_size))
#else
/* -DFAKE_PARTIAL_STATE: an ABI 1.2 table with save_state but not state_size and restore_state,
 * which the loader refuses (tests/abi/test_loader.cpp). */
#define FAKE_OPS_SIZE ((uint32_t)sizeof(hsdpm_gas_solver_ops))
#endif

struct hsdpm_instance {
  double pressure_rate, max_dt, fail_after;
  int set_up;
  uint32_t nx, ny;
};

/* The number after "key": in normalised params (the core fills every default). */
static double param(const char* json, const char* key, double fallback) {
  char pattern[64];
  const char* at;
  snprintf(pattern, sizeof(pattern), "\"%s\":", key);
  at = strstr(json, pattern);
  return at ? strtod(at + strlen(pattern), NULL) : fallback;
}

static hsdpm_status fake_create(const hsdpm_host* host, const char* params_json, size_t params_len,
                                hsdpm_instance** out, hsdpm_error* err) {
  hsdpm_instance* self;
  (void)host;
  (void)params_len;
  self = (hsdpm_instance*)calloc(1, sizeof(*self));
  if (self == NULL) {
    hsdpm_error_write(err, "out of memory");
    return HSDPM_E_NO_MEMORY;
  }
  self->pressure_rate = param(params_json, "pressure_rate", 0.0);
  self->max_dt = param(params_json, "max_dt", 1e300);
  self->fail_after = param(params_json, "fail_after", 1e300);
  *out = self;
  return HSDPM_OK;
}

static void fake_destroy(hsdpm_instance* self) { free(self); }

static hsdpm_status fake_setup(hsdpm_instance* self, const hsdpm_gas_grid* grid, hsdpm_error* err) {
  if (grid == NULL || grid->hdr.type != HSDPM_TYPE_GAS_GRID || grid->nx == 0 || grid->ny == 0 ||
      !(grid->dx > 0) || !(grid->dy > 0) || !(grid->depth > 0)) {
    hsdpm_error_write(err, "setup: bad grid");
    return HSDPM_E_BAD_ARGUMENT;
  }
  self->set_up = 1;
  self->nx = grid->nx;
  self->ny = grid->ny;
  return HSDPM_OK;
}

static hsdpm_status fake_advance(hsdpm_instance* self, double t, double dt, const hsdpm_gas_grid* grid,
                                 hsdpm_gas_fields* fields, const hsdpm_gas_coupling* coupling,
                                 const hsdpm_gas_boundary* boundary, hsdpm_gas_step_report* report,
                                 hsdpm_error* err) {
  size_t n_cells, k;
  uint32_t i, j, nx;
  char text[160];
  if (grid == NULL || fields == NULL || coupling == NULL || boundary == NULL || report == NULL ||
      grid->hdr.type != HSDPM_TYPE_GAS_GRID || fields->hdr.type != HSDPM_TYPE_GAS_FIELDS ||
      coupling->hdr.type != HSDPM_TYPE_GAS_COUPLING || boundary->hdr.type != HSDPM_TYPE_GAS_BOUNDARY ||
      report->hdr.type != HSDPM_TYPE_GAS_STEP_REPORT) {
    hsdpm_error_write(err, "advance: a struct is missing or of the wrong type");
    return HSDPM_E_BAD_ARGUMENT;
  }
  if (!self->set_up || grid->nx != self->nx || grid->ny != self->ny) {
    hsdpm_error_write(err, "advance: setup() was not called for this grid");
    return HSDPM_E_BAD_ARGUMENT;
  }
  if (fields->p == NULL || fields->rho_g == NULL || fields->eps == NULL || fields->eps_old == NULL ||
      fields->u == NULL || fields->v == NULL || coupling->k_x == NULL || coupling->k_y == NULL ||
      coupling->s_x == NULL || coupling->s_y == NULL || boundary->inlet_v == NULL || !(dt > 0)) {
    hsdpm_error_write(err, "advance: an array is missing or dt <= 0");
    return HSDPM_E_BAD_ARGUMENT;
  }
  if (t + dt > self->fail_after) {
    snprintf(text, sizeof(text), "fake failure: t + dt = %g s is past fail_after", t + dt);
    hsdpm_error_write(err, text);
    return HSDPM_E_NUMERICAL;
  }
  nx = grid->nx;
  n_cells = (size_t)(grid->nx + 2) * (grid->ny + 2);
  if (dt > self->max_dt * (1 + 1e-9)) {
    for (k = 0; k < n_cells; ++k) fields->p[k] = NAN;
    return HSDPM_W_RETRY_SMALLER;
  }
  for (k = 0; k < n_cells; ++k) {
    fields->p[k] += self->pressure_rate * dt;
    fields->rho_g[k] = fields->p[k] * boundary->molar_mass / (8.314462618 * boundary->temperature);
  }
  for (k = 0; k < (size_t)(grid->nx + 1) * (grid->ny + 2); ++k) fields->u[k] = 0.0;
  for (j = 0; j <= grid->ny; ++j)
    for (i = 0; i < nx; ++i)
      fields->v[(i + 1) + (size_t)j * (nx + 2)] =
          boundary->inlet_v[i] / fields->eps[(i + 1) + (size_t)1 * (nx + 2)];
  report->outer_iterations = 2;
  report->linear_iterations = 7;
  report->mass_residual = 1e-10;
  return HSDPM_OK;
}

#ifdef FAKE_PARTIAL_STATE
static hsdpm_status fake_save_state(const hsdpm_instance* self, void* buf, size_t size, hsdpm_error* err) {
  (void)self;
  (void)buf;
  (void)size;
  (void)err;
  return HSDPM_OK;
}
#define FAKE_SAVE_STATE fake_save_state
#else
#define FAKE_SAVE_STATE NULL
#endif

static const hsdpm_gas_solver_ops fake_ops = {
    {(uint32_t)HSDPM_TYPE_GAS_SOLVER_OPS, FAKE_OPS_SIZE, (uint16_t)HSDPM_ABI_MAJOR, (uint16_t)HSDPM_ABI_MINOR, 0u},
    fake_setup, fake_advance, NULL, FAKE_SAVE_STATE, NULL};

static const hsdpm_model fake_model = {
    HSDPM_HEADER_INIT(hsdpm_model, HSDPM_TYPE_MODEL),
    HSDPM_KIND_GAS_SOLVER,
    HSDPM_THREADS_INSTANCES,
    "fake_gas_solver",
    "test fixture: plug flow of the inflow, p += rate dt, optional retries and failures",
    "none",
    "{\"type\": \"object\", \"additionalProperties\": false, \"properties\": {"
    "\"pressure_rate\": {\"type\": \"number\", \"default\": 0, \"x-units\": \"Pa/s\"},"
    "\"max_dt\": {\"type\": \"number\", \"exclusiveMinimum\": 0, \"default\": 1e300, \"x-units\": \"s\"},"
    "\"fail_after\": {\"type\": \"number\", \"default\": 1e300, \"x-units\": \"s\"}}}",
    0u,
    fake_create,
    fake_destroy,
    &fake_ops};

static const hsdpm_model* const fake_models[] = {&fake_model};

static const hsdpm_plugin fake_plugin = {HSDPM_HEADER_INIT(hsdpm_plugin, HSDPM_TYPE_PLUGIN),
                                         "fake_gas_solver", "0.0.1", "test", 1u, 0u, fake_models};

HSDPM_EXPORT const hsdpm_plugin* hsdpm_plugin_entry(const hsdpm_host* host) {
  (void)host;
  return &fake_plugin;
}
