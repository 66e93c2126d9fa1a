/* Misbehaving plugins in plain C for `hsdpm plugins check` (tests/cli/test_plugins_check.cpp): each
 * variant is a first draft with one mistake a researcher makes, which the conformance battery must
 * name. One source, one variant per define:
 *   CHECK_NAN_DRAG       a drag law that returns NaN in dilute cells (eps > 0.9)
 *   CHECK_NEGATIVE_DRAG  a drag law whose fitted correction makes F_d < 0 at low Re in dilute cells
 *   CHECK_ENERGY_GAIN    a frictionless collision model with a hidden restitution of 1.02
 *   CHECK_OUT_OF_WINDOW  a size distribution that declares [1, 2] mm and samples up to 2.1 mm
 *   CHECK_WRONG_CDF      a size distribution whose cdf says uniform in [1, 2] mm while it samples
 *                        d = 1 mm (1 + u^2), u uniform: window, moments and pdf/cdf agree, the
 *                        samples do not (the Kolmogorov-Smirnov test)
 *   CHECK_DRIFTING_GAS   a gas solver that lets the gas creep upwards at 1 mm/s per step with
 *                        nothing driving it (a sign error in a source term)
 *   CHECK_FORGETFUL_GAS  a gas solver whose steps depend on how many it has taken, a count its
 *                        saved state leaves out (a resumed run would restart it)
 *   CHECK_CRASH          a drag law that dereferences NULL on batches of more than 1000 particles
 * Each has no parameters and is otherwise correct: the checks that fail are those its mistake
 * breaks (the out-of-window sampler also has the wrong mean, the energy-gaining model also ignores
 * HSDPM_COLLISION_DISSIPATION_OFF). */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "hsdpm/abi/hsdpm_collision.h"
#include "hsdpm/abi/hsdpm_drag.h"
#include "hsdpm/abi/hsdpm_gas_solver.h"
#include "hsdpm/abi/hsdpm_size_distribution.h"

struct hsdpm_instance {
  int steps; /* CHECK_FORGETFUL_GAS: the steps taken since setup */
};

static hsdpm_status fixture_create(const hsdpm_host* host, const char* params_json, size_t params_len,
                                   hsdpm_instance** out, hsdpm_error* err) {
  (void)host;
  (void)params_json;
  (void)params_len;
  (void)err;
  *out = (hsdpm_instance*)calloc(1, sizeof(hsdpm_instance));
  return *out != NULL ? HSDPM_OK : HSDPM_E_NO_MEMORY;
}

static void fixture_destroy(hsdpm_instance* self) { free(self); }

#define FIXTURE_SCHEMA "{\"type\": \"object\", \"properties\": {}, \"additionalProperties\": false}"

#if defined(CHECK_NAN_DRAG) || defined(CHECK_NEGATIVE_DRAG) || defined(CHECK_CRASH)
/* Ergun's F_d = (150 phi + 1.75 Re) / (18 eps^2), with the variant's mistake. */
static hsdpm_status fixture_evaluate(const hsdpm_instance* self, const hsdpm_drag_batch* in, hsdpm_drag_result* out,
                                     hsdpm_error* err) {
  size_t i;
  (void)self;
  (void)err;
#ifdef CHECK_CRASH
  if (in->n > 1000) {
    volatile double* nowhere = NULL;
    *nowhere = 1.0;
  }
#endif
  for (i = 0; i < in->n; ++i) {
    const double eps = in->eps[i], phi = 1.0 - eps, d = in->d_p[i], mu = in->mu_g[i];
    const double re = eps * in->rho_g[i] * in->u_slip[i] * d / mu;
    double f_d = (150.0 * phi + 1.75 * re) / (18.0 * eps * eps);
#ifdef CHECK_NAN_DRAG
    if (eps > 0.9) f_d = sqrt(0.9 - eps); /* a correction fitted for dense beds only */
#endif
#ifdef CHECK_NEGATIVE_DRAG
    f_d -= 0.5; /* a fitted offset: F_d < 0 where phi and Re are small */
#endif
    if (out->f_d) out->f_d[i] = f_d;
    if (out->k_p) out->k_p[i] = 3.0 * 3.14159265358979323846 * mu * d * eps * f_d;
    if (out->beta) out->beta[i] = 18.0 * mu * eps * phi * f_d / (d * d);
  }
  return HSDPM_OK;
}
static const hsdpm_drag_ops fixture_ops = {HSDPM_HEADER_INIT(hsdpm_drag_ops, HSDPM_TYPE_DRAG_OPS), 0u, 0u, fixture_evaluate};
#define FIXTURE_KIND HSDPM_KIND_DRAG
#endif

#ifdef CHECK_ENERGY_GAIN
/* Smooth spheres: J = -(1 + e) m_eff (n . v_ab) n, with e = 1.02 where the author meant 0.92. */
static hsdpm_status fixture_resolve(const hsdpm_instance* self, const hsdpm_collision_input* in,
                                    hsdpm_collision_output* out, hsdpm_error* err) {
  const double e = 1.02;
  const double vn = in->n[0] * (in->a.v[0] - in->b.v[0]) + in->n[1] * (in->a.v[1] - in->b.v[1]) +
                    in->n[2] * (in->a.v[2] - in->b.v[2]);
  const double j = -(1.0 + e) * vn / (in->a.inv_m + in->b.inv_m);
  int c;
  (void)self;
  (void)err;
  for (c = 0; c < 3; ++c) out->impulse[c] = j * in->n[c];
  out->regime = HSDPM_COLLISION_REGIME_NONE;
  return HSDPM_OK;
}
static const hsdpm_collision_ops fixture_ops = {HSDPM_HEADER_INIT(hsdpm_collision_ops, HSDPM_TYPE_COLLISION_OPS),
                                                fixture_resolve};
#define FIXTURE_KIND HSDPM_KIND_COLLISION
#endif

#if defined(CHECK_OUT_OF_WINDOW) || defined(CHECK_WRONG_CDF)
/* Uniform in [1, 2] mm by declaration. CHECK_OUT_OF_WINDOW: the sampler's scale is 1.1 mm instead
 * of 1 mm. CHECK_WRONG_CDF: the sampler draws d = 1 mm (1 + u^2) and the moments are those of the
 * sampler, but pdf and cdf are those of the uniform distribution. */
static double unit(uint64_t seed, uint64_t stream, uint64_t index) {
  uint64_t z = seed * 0x9e3779b97f4a7c15ull ^ stream * 0xbf58476d1ce4e5b9ull ^ (index + 1) * 0x94d049bb133111ebull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return (double)(z >> 11) * (1.0 / 9007199254740992.0);
}
static hsdpm_status fixture_sample(const hsdpm_instance* self, uint64_t seed, uint64_t stream, uint64_t first, size_t n,
                                   double* d_out, hsdpm_error* err) {
  size_t i;
  (void)self;
  (void)err;
  for (i = 0; i < n; ++i) {
    const double u = unit(seed, stream, first + i);
#ifdef CHECK_WRONG_CDF
    d_out[i] = 1e-3 * (1.0 + u * u);
#else
    d_out[i] = 1e-3 + 1.1e-3 * u;
#endif
  }
  return HSDPM_OK;
}
static hsdpm_status fixture_moments(const hsdpm_instance* self, uint32_t k_max, double* m, hsdpm_error* err) {
  uint32_t k;
  (void)self;
  (void)err;
  for (k = 0; k <= k_max; ++k) {
#ifdef CHECK_WRONG_CDF
    /* E[(1 mm (1 + u^2))^k] by Simpson's rule over u in [0, 1] (error ~1e-14). */
    const int steps = 2000;
    double sum = 0.0;
    int j;
    for (j = 0; j <= steps; ++j) {
      const double u = (double)j / steps, w = (j == 0 || j == steps) ? 1.0 : (j % 2 ? 4.0 : 2.0);
      sum += w * pow(1e-3 * (1.0 + u * u), (double)k);
    }
    m[k] = sum / (3.0 * steps);
#else
    m[k] = (pow(2e-3, k + 1.0) - pow(1e-3, k + 1.0)) / ((k + 1.0) * 1e-3);
#endif
  }
  return HSDPM_OK;
}
static hsdpm_status fixture_support(const hsdpm_instance* self, double* d_min, double* d_max, hsdpm_error* err) {
  (void)self;
  (void)err;
  *d_min = 1e-3;
  *d_max = 2e-3;
  return HSDPM_OK;
}
#ifdef CHECK_WRONG_CDF
static hsdpm_status fixture_pdf(const hsdpm_instance* self, size_t n, const double* d, double* out, hsdpm_error* err) {
  size_t i;
  (void)self;
  (void)err;
  for (i = 0; i < n; ++i) out[i] = d[i] >= 1e-3 && d[i] <= 2e-3 ? 1e3 : 0.0;
  return HSDPM_OK;
}
static hsdpm_status fixture_cdf(const hsdpm_instance* self, size_t n, const double* d, double* out, hsdpm_error* err) {
  size_t i;
  (void)self;
  (void)err;
  for (i = 0; i < n; ++i) out[i] = d[i] <= 1e-3 ? 0.0 : d[i] >= 2e-3 ? 1.0 : (d[i] - 1e-3) / 1e-3;
  return HSDPM_OK;
}
#define FIXTURE_PDF fixture_pdf
#define FIXTURE_CDF fixture_cdf
#else
#define FIXTURE_PDF NULL
#define FIXTURE_CDF NULL
#endif
static const hsdpm_size_distribution_ops fixture_ops = {
    HSDPM_HEADER_INIT(hsdpm_size_distribution_ops, HSDPM_TYPE_SIZE_DISTRIBUTION_OPS), fixture_sample, fixture_moments,
    fixture_support, FIXTURE_PDF, FIXTURE_CDF};
#define FIXTURE_KIND HSDPM_KIND_SIZE_DISTRIBUTION
#endif

#ifdef CHECK_DRIFTING_GAS
static hsdpm_status fixture_setup(hsdpm_instance* self, const hsdpm_gas_grid* grid, hsdpm_error* err) {
  (void)self;
  (void)grid;
  (void)err;
  return HSDPM_OK;
}
/* Leaves pressure and density as they are and adds 1 mm/s to every interior y-face velocity. */
static hsdpm_status fixture_advance(hsdpm_instance* self, double t, double dt, const hsdpm_gas_grid* grid,
                                    hsdpm_gas_fields* fields, const hsdpm_gas_coupling* coupling,
                                    const hsdpm_gas_boundary* boundary, hsdpm_gas_step_report* report, hsdpm_error* err) {
  uint32_t i, j;
  (void)self;
  (void)t;
  (void)dt;
  (void)coupling;
  (void)boundary;
  (void)err;
  for (j = 1; j < grid->ny; ++j)
    for (i = 0; i < grid->nx; ++i) fields->v[(i + 1) + j * (grid->nx + 2)] += 1e-3;
  report->outer_iterations = 1;
  report->mass_residual = 0.0;
  return HSDPM_OK;
}
static const hsdpm_gas_solver_ops fixture_ops = {HSDPM_HEADER_INIT(hsdpm_gas_solver_ops, HSDPM_TYPE_GAS_SOLVER_OPS),
                                                 fixture_setup, fixture_advance, NULL, NULL, NULL};
#define FIXTURE_KIND HSDPM_KIND_GAS_SOLVER
#endif

#ifdef CHECK_FORGETFUL_GAS
static const char forgetful_magic[4] = {'F', 'G', 'T', '1'};
static hsdpm_status fixture_setup(hsdpm_instance* self, const hsdpm_gas_grid* grid, hsdpm_error* err) {
  (void)grid;
  (void)err;
  self->steps = 0;
  return HSDPM_OK;
}
/* Pressure and density stay; every interior y-face velocity becomes the mean inflow, 0.1% more
 * with every step taken (a ramp it counts itself): at rest without inflow, moving with a jet. */
static hsdpm_status fixture_advance(hsdpm_instance* self, double t, double dt, const hsdpm_gas_grid* grid,
                                    hsdpm_gas_fields* fields, const hsdpm_gas_coupling* coupling,
                                    const hsdpm_gas_boundary* boundary, hsdpm_gas_step_report* report, hsdpm_error* err) {
  uint32_t i, j;
  double mean = 0.0;
  (void)t;
  (void)dt;
  (void)coupling;
  (void)err;
  for (i = 0; i < grid->nx; ++i) mean += boundary->inlet_v[i] / grid->nx;
  self->steps += 1;
  for (j = 1; j < grid->ny; ++j)
    for (i = 0; i < grid->nx; ++i) fields->v[(i + 1) + j * (grid->nx + 2)] = mean * (1.0 + 1e-3 * self->steps);
  report->outer_iterations = 1;
  report->mass_residual = 0.0;
  return HSDPM_OK;
}
/* The mistake: the state is a magic number alone, without the step count. */
static hsdpm_status fixture_state_size(const hsdpm_instance* self, size_t* size, hsdpm_error* err) {
  (void)self;
  (void)err;
  *size = sizeof forgetful_magic;
  return HSDPM_OK;
}
static hsdpm_status fixture_save_state(const hsdpm_instance* self, void* buf, size_t size, hsdpm_error* err) {
  size_t k;
  (void)self;
  (void)err;
  if (size < sizeof forgetful_magic) return HSDPM_E_BAD_ARGUMENT;
  for (k = 0; k < sizeof forgetful_magic; ++k) ((char*)buf)[k] = forgetful_magic[k];
  return HSDPM_OK;
}
static hsdpm_status fixture_restore_state(hsdpm_instance* self, const void* buf, size_t size, hsdpm_error* err) {
  size_t k;
  (void)self;
  if (size != sizeof forgetful_magic) {
    hsdpm_error_write(err, "the state must be 4 bytes");
    return HSDPM_E_BAD_ARGUMENT;
  }
  for (k = 0; k < sizeof forgetful_magic; ++k)
    if (((const char*)buf)[k] != forgetful_magic[k]) {
      hsdpm_error_write(err, "not a state of this fixture");
      return HSDPM_E_BAD_ARGUMENT;
    }
  return HSDPM_OK;
}
static const hsdpm_gas_solver_ops fixture_ops = {HSDPM_HEADER_INIT(hsdpm_gas_solver_ops, HSDPM_TYPE_GAS_SOLVER_OPS),
                                                 fixture_setup,
                                                 fixture_advance,
                                                 fixture_state_size,
                                                 fixture_save_state,
                                                 fixture_restore_state};
#define FIXTURE_KIND HSDPM_KIND_GAS_SOLVER
#endif

static const hsdpm_model fixture_model = {HSDPM_HEADER_INIT(hsdpm_model, HSDPM_TYPE_MODEL),
                                          FIXTURE_KIND,
                                          HSDPM_THREADS_SHARED,
                                          FIXTURE_NAME,
                                          "a misbehaving fixture for hsdpm plugins check",
                                          "none (test fixture)",
                                          FIXTURE_SCHEMA,
                                          0u,
                                          fixture_create,
                                          fixture_destroy,
                                          &fixture_ops};

static const hsdpm_model* const fixture_models[] = {&fixture_model};

static const hsdpm_plugin fixture_plugin = {HSDPM_HEADER_INIT(hsdpm_plugin, HSDPM_TYPE_PLUGIN), "check_fixture_" FIXTURE_NAME,
                                            "0.0.1", "0.1.0", 1u, 0u, fixture_models};

HSDPM_EXPORT const hsdpm_plugin* hsdpm_plugin_entry(const hsdpm_host* host) {
  (void)host;
  return &fixture_plugin;
}
