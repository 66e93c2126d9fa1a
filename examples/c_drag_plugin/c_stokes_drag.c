/* c_stokes: creeping-flow drag in a swarm, F_d = factor * eps^-3.65 (the Re -> 0 limit of Wen and
 * Yu 1966), written in plain C99 against the hsdpm ABI headers only: no SDK, no C++.
 *
 * Shows what the SDK otherwise does for an author: the static descriptors, reading the parameters
 * (hsdpm passes normalised JSON such as {"factor":1.0}, defaults filled in; this plugin reads its one
 * number through the host's parameter services, ABI 1.1, so it needs no JSON parser), the error
 * buffer and the checks of the structs it receives. Check it with `hsdpm plugins check c_stokes`. */
#include <math.h>
#include <stdlib.h>

#include "hsdpm/abi/hsdpm_drag.h"

struct hsdpm_instance {
  double factor;
};

static hsdpm_status c_stokes_create(const hsdpm_host* host, const char* params_json, size_t params_len,
                                    hsdpm_instance** out, hsdpm_error* err) {
  double factor = 1.0;
  hsdpm_status status;
  struct hsdpm_instance* self;
  *out = NULL;
  /* Version negotiation: the parameter services came with ABI 1.1; a 1.0 host has a shorter
   * hsdpm_host without them, which HSDPM_HAS_FIELD tells from the size the host filled in. */
  if (host == NULL || !HSDPM_HAS_FIELD(host, hsdpm_host, param_number) || host->param_number == NULL) {
    hsdpm_error_write(err, "c_stokes needs an hsdpm with plugin ABI 1.1 or later (parameter services)");
    return HSDPM_E_UNSUPPORTED;
  }
  /* The core validated the parameters against the schema below and filled the default; the plugin
   * still checks them: create() is also called directly (hsdpm plugins check does). */
  status = host->param_number(params_json, params_len, "factor", &factor, err);
  if (status < 0) return status; /* e.g. "/factor: expected a number, got \"fast\"" */
  if (!(factor > 0.0) || !isfinite(factor)) {
    hsdpm_error_write(err, "/factor: must be > 0 and finite");
    return HSDPM_E_BAD_PARAMS;
  }
  self = (struct hsdpm_instance*)malloc(sizeof(*self));
  if (self == NULL) return HSDPM_E_NO_MEMORY;
  self->factor = factor;
  *out = self;
  return HSDPM_OK;
}

static void c_stokes_destroy(hsdpm_instance* self) { free(self); }

static hsdpm_status c_stokes_evaluate(const hsdpm_instance* self, const hsdpm_drag_batch* in,
                                      hsdpm_drag_result* out, hsdpm_error* err) {
  size_t i;
  if (in == NULL || out == NULL || in->hdr.type != HSDPM_TYPE_DRAG_BATCH ||
      out->hdr.type != HSDPM_TYPE_DRAG_RESULT) {
    hsdpm_error_write(err, "c_stokes: bad batch");
    return HSDPM_E_BAD_ARGUMENT;
  }
  for (i = 0; i < in->n; ++i) {
    const double f_d = self->factor * pow(in->eps[i], -3.65);
    const double mu = in->mu_g[i], d = in->d_p[i], eps = in->eps[i];
    if (out->f_d) out->f_d[i] = f_d;
    if (out->k_p) out->k_p[i] = 3.0 * 3.14159265358979323846 * mu * d * eps * f_d;
    if (out->beta) out->beta[i] = 18.0 * mu * eps * (1.0 - eps) * f_d / (d * d);
  }
  return HSDPM_OK;
}

static const hsdpm_drag_ops c_stokes_ops = {HSDPM_HEADER_INIT(hsdpm_drag_ops, HSDPM_TYPE_DRAG_OPS), 0u, 0u,
                                            c_stokes_evaluate};

static const hsdpm_model c_stokes_model = {
    HSDPM_HEADER_INIT(hsdpm_model, HSDPM_TYPE_MODEL),
    HSDPM_KIND_DRAG,
    HSDPM_THREADS_SHARED,
    "c_stokes",
    "creeping-flow swarm drag F_d = factor eps^-3.65 (plain C example)",
    "Wen, C.Y., Yu, Y.H. (1966) Chem. Eng. Prog. Symp. Ser. 62, 100-111 (Re -> 0 limit)",
    "{\"type\": \"object\", \"properties\": {\"factor\": {\"type\": \"number\", \"default\": 1.0, "
    "\"exclusiveMinimum\": 0, \"x-units\": \"1\", \"description\": \"multiplier of the drag\"}}, "
    "\"additionalProperties\": false}",
    0u,
    c_stokes_create,
    c_stokes_destroy,
    &c_stokes_ops};

static const hsdpm_model* const c_stokes_models[] = {&c_stokes_model};

static const hsdpm_plugin c_stokes_plugin = {HSDPM_HEADER_INIT(hsdpm_plugin, HSDPM_TYPE_PLUGIN),
                                             "c_stokes_drag", "1.0.0", "0.1.0", 1u, 0u, c_stokes_models};

HSDPM_EXPORT const hsdpm_plugin* hsdpm_plugin_entry(const hsdpm_host* host) {
  (void)host;
  return &c_stokes_plugin;
}
