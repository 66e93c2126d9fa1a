/* hsdpm/abi/hsdpm_abi.h - the stable C boundary between the hsdpm core and closure plugins.
 *
 * This header and its siblings in hsdpm/abi/ are the only thing a plugin needs to include. They are
 * C99 and C++17 clean. Only fixed-width integers, double, char pointers, function pointers and
 * 32-bit enums cross the boundary: no C++ types, no exceptions, no allocator ownership.
 *
 * Rules (docs/abi.md states them in full):
 *  - Every struct that crosses the boundary starts with an hsdpm_header. A reader checks `type`
 *    before casting and `size` (HSDPM_HAS_FIELD) before reading a field added after ABI 1.0.
 *  - Structs only grow at their end; fields are never reordered, resized or reused. Anything added
 *    in a minor version is optional by construction (NULL / 0 means "not provided").
 *  - A host accepts a plugin iff the ABI majors are equal; a higher or lower minor is fine.
 *  - A model sets a must_understand bit only when an older host ignoring a newer field would compute
 *    wrong physics; the host refuses bits it does not know.
 *  - Status sign is severity: 0 ok, > 0 recoverable, < 0 fatal.
 *  - Memory: whoever allocates frees. Descriptors are static and read-only until dlclose; instances
 *    are freed only by their model's destroy(); arrays passed into a call are valid only during it.
 */
#ifndef HSDPM_ABI_H
#define HSDPM_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define HSDPM_ABI_MAJOR 1u /* incompatible change: hosts refuse plugins of another major */
#define HSDPM_ABI_MINOR 2u /* additive change: new tail fields, kinds, flags, statuses      */
/* ABI 1.1: hsdpm_host gained the parameter services (param_number ...) and HSDPM_W_ABSENT.
 * ABI 1.2: hsdpm_gas_solver_ops gained the optional state entry (state_size, save_state,
 *          restore_state) for checkpoints (hsdpm_gas_solver.h). */

#if defined(_WIN32)
#define HSDPM_EXPORT __declspec(dllexport)
#else
#define HSDPM_EXPORT __attribute__((visibility("default")))
#endif

/* First member of every boundary struct. Frozen forever. */
typedef struct hsdpm_header {
  uint32_t type;      /* HSDPM_TYPE_*: checked before any cast                         */
  uint32_t size;      /* sizeof(the struct) as compiled by whoever filled it in         */
  uint16_t abi_major; /* HSDPM_ABI_MAJOR of the writer                                  */
  uint16_t abi_minor; /* HSDPM_ABI_MINOR of the writer                                  */
  uint32_t reserved;  /* 0                                                              */
} hsdpm_header;

#define HSDPM_HEADER_INIT(T, tag) \
  { (uint32_t)(tag), (uint32_t)sizeof(T), (uint16_t)HSDPM_ABI_MAJOR, (uint16_t)HSDPM_ABI_MINOR, 0u }

/* Was `field` inside the struct as its writer compiled it? Use for every field added after 1.0. */
#define HSDPM_HAS_FIELD(p, T, field) \
  ((size_t)(p)->hdr.size >= offsetof(T, field) + sizeof(((const T*)0)->field))

typedef enum hsdpm_type {
  HSDPM_TYPE_HOST = 0x4d500001,
  HSDPM_TYPE_PLUGIN = 0x4d500002,
  HSDPM_TYPE_MODEL = 0x4d500003,
  HSDPM_TYPE_DRAG_OPS = 0x4d500010,
  HSDPM_TYPE_DRAG_BATCH = 0x4d500011,
  HSDPM_TYPE_DRAG_RESULT = 0x4d500012,
  HSDPM_TYPE_COLLISION_OPS = 0x4d500020,
  HSDPM_TYPE_COLLISION_INPUT = 0x4d500021,
  HSDPM_TYPE_COLLISION_OUTPUT = 0x4d500022,
  HSDPM_TYPE_SIZE_DISTRIBUTION_OPS = 0x4d500030,
  HSDPM_TYPE_GAS_SOLVER_OPS = 0x4d500040,
  HSDPM_TYPE_GAS_GRID = 0x4d500041,
  HSDPM_TYPE_GAS_FIELDS = 0x4d500042,
  HSDPM_TYPE_GAS_COUPLING = 0x4d500043,
  HSDPM_TYPE_GAS_BOUNDARY = 0x4d500044,
  HSDPM_TYPE_GAS_STEP_REPORT = 0x4d500045,
  HSDPM_TYPE_FORCE_32BIT = 0x7fffffff
} hsdpm_type;

/* Status codes: the one table. X(symbol, value, message). Positive values are recoverable, negative
 * values fatal. Plugin-private codes are <= HSDPM_E_PLUGIN_BASE and carry their own message in the
 * error buffer. */
typedef int32_t hsdpm_status;
#define HSDPM_STATUS_TABLE(X)                                                                    \
  X(HSDPM_OK, 0, "success")                                                                      \
  X(HSDPM_W_CLAMPED, 1, "inputs outside the closure's validity range were clamped")             \
  X(HSDPM_W_RETRY_SMALLER, 2, "did not converge at this time step; a smaller step may succeed") \
  X(HSDPM_W_ABSENT, 3, "the parameter is absent (ABI 1.1 parameter services)")                  \
  X(HSDPM_E_GENERIC, -1, "failure")                                                              \
  X(HSDPM_E_BAD_PARAMS, -2, "parameters rejected")                                               \
  X(HSDPM_E_BAD_ARGUMENT, -3, "bad argument (NULL pointer, missing input array, wrong struct)") \
  X(HSDPM_E_NO_MEMORY, -4, "out of memory")                                                      \
  X(HSDPM_E_UNSUPPORTED, -5, "operation or input not supported by this model")                  \
  X(HSDPM_E_NUMERICAL, -6, "produced NaN or Inf")

#define HSDPM_STATUS_ENUM_ENTRY(sym, val, msg) sym = (val),
enum { HSDPM_STATUS_TABLE(HSDPM_STATUS_ENUM_ENTRY) HSDPM_STATUS_ENUM_END_ = 0 };
#undef HSDPM_STATUS_ENUM_ENTRY
#define HSDPM_E_PLUGIN_BASE (-1000)

/* The message of a status code; never NULL. */
static inline const char* hsdpm_status_message(hsdpm_status status) {
#define HSDPM_STATUS_CASE(sym, val, msg) \
  if (status == (val)) return msg;
  HSDPM_STATUS_TABLE(HSDPM_STATUS_CASE)
#undef HSDPM_STATUS_CASE
  return status <= HSDPM_E_PLUGIN_BASE ? "plugin-specific failure" : "unknown status";
}

/* Host-owned message buffer. A plugin writes at most capacity - 1 characters plus a NUL and stores
 * the untruncated length. Messages start with a JSON pointer into the model's parameters where one
 * applies, e.g. "/restitution: must be in [0, 1], got 1.2". */
typedef struct hsdpm_error {
  char* buf;
  size_t capacity;
  size_t length;
} hsdpm_error;

/* Writes `message` into the host's buffer as above: truncated to capacity - 1 characters and a
 * NUL, with the untruncated length recorded. A NULL err (or a host buffer of capacity 0) is
 * accepted: the message is then dropped, its length kept where there is an err. */
static inline void hsdpm_error_write(hsdpm_error* err, const char* message) {
  size_t length = 0, copied = 0;
  if (err == NULL) return;
  while (message[length] != '\0') ++length;
  err->length = length;
  if (err->buf == NULL || err->capacity == 0) return;
  for (; copied < length && copied < err->capacity - 1; ++copied) err->buf[copied] = message[copied];
  err->buf[copied] = '\0';
}

/* Log levels for hsdpm_host.log. */
#define HSDPM_LOG_DEBUG 0
#define HSDPM_LOG_INFO 1
#define HSDPM_LOG_WARNING 2
#define HSDPM_LOG_ERROR 3

/* Services lent by the core. Valid from hsdpm_plugin_entry() until the library is closed.
 * log() may be called from create() and destroy(), never on a hot path.
 *
 * Parameter services (ABI 1.1): read one value of the normalised parameters create() receives, so a
 * C plugin needs no JSON parser. Test HSDPM_HAS_FIELD(host, hsdpm_host, param_number) first: a
 * host of ABI 1.0 does not have them (docs/abi.md, "Parameter services").
 *   params_json, params_len  exactly as create() received them
 *   key                      a member of the top-level object ("factor") or a JSON pointer
 *                            ("/table/0/diameter", RFC 6901)
 * Each returns HSDPM_OK and writes *out; HSDPM_W_ABSENT when the key is absent (*out untouched: the
 * core fills every default, so this means an optional parameter without one); HSDPM_E_BAD_PARAMS
 * with a message in err ("/factor: expected a number, got \"fast\"") when the value has another
 * type; HSDPM_E_BAD_ARGUMENT for NULL arguments or params that are not JSON. No allocation is
 * handed over; they may be called from create() only. */
typedef struct hsdpm_host {
  hsdpm_header hdr;
  const char* host_version; /* e.g. "0.1.0"                                       */
  void* ctx;                /* passed back to log()                                */
  void (*log)(void* ctx, int32_t level, const char* who, const char* message);
  uint64_t known_features; /* must_understand bits this host implements          */
  /* ABI 1.1 ------------------------------------------------------------------------------- */
  /* A number (JSON integer or number). */
  hsdpm_status (*param_number)(const char* params_json, size_t params_len, const char* key, double* out,
                          hsdpm_error* err);
  /* A boolean, as 0 or 1. */
  hsdpm_status (*param_bool)(const char* params_json, size_t params_len, const char* key, int32_t* out,
                        hsdpm_error* err);
  /* A string, copied into buf as hsdpm_error's text is: at most capacity - 1 bytes and a NUL;
   * *length (if not NULL) receives the untruncated length. */
  hsdpm_status (*param_string)(const char* params_json, size_t params_len, const char* key, char* buf,
                          size_t capacity, size_t* length, hsdpm_error* err);
  /* The number of items of an array or members of an object (then read "/key/0", ...). */
  hsdpm_status (*param_count)(const char* params_json, size_t params_len, const char* key, size_t* out,
                         hsdpm_error* err);
} hsdpm_host;

typedef enum hsdpm_kind {
  HSDPM_KIND_DRAG = 1,
  HSDPM_KIND_COLLISION = 2,
  HSDPM_KIND_SIZE_DISTRIBUTION = 3,
  HSDPM_KIND_GAS_SOLVER = 4,
  HSDPM_KIND_FORCE_32BIT = 0x7fffffff
} hsdpm_kind;

/* Declared thread safety of a model's instances. */
#define HSDPM_THREADS_SERIAL 0u    /* the core serialises every call on every instance      */
#define HSDPM_THREADS_INSTANCES 1u /* distinct instances may be used concurrently           */
#define HSDPM_THREADS_SHARED 2u    /* one instance, concurrent calls; immutable after create */

/* Must-understand feature bits. ABI 1.0 defines none; a host refuses any bit it does not list in
 * hsdpm_host.known_features. */
#define HSDPM_FEATURES_1_0 0ull

typedef struct hsdpm_instance hsdpm_instance; /* opaque; defined by each plugin */

/* One model (one closure) inside a plugin library. */
typedef struct hsdpm_model {
  hsdpm_header hdr;
  hsdpm_kind kind;
  uint32_t threads;         /* HSDPM_THREADS_*                                      */
  const char* name;         /* unique within its kind, snake_case: "gidaspow"       */
  const char* summary;      /* one line for `hsdpm plugins`                         */
  const char* reference;    /* literature reference, copied into run provenance     */
  const char* params_schema;/* JSON Schema subset (docs/abi.md), static             */
  uint64_t must_understand; /* feature bits an older host must not ignore           */
  /* Creates an instance from normalised parameters (the core has validated them against
   * params_schema and filled the defaults). params_json is NUL-terminated, params_len its length.
   * On failure returns < 0, writes a message to err and leaves *out NULL. */
  hsdpm_status (*create)(const hsdpm_host* host, const char* params_json, size_t params_len,
                         hsdpm_instance** out, hsdpm_error* err);
  void (*destroy)(hsdpm_instance* self); /* NULL-safe; cannot fail */
  const void* ops; /* the kind's function table; begins with an hsdpm_header of the kind's type */
} hsdpm_model;

/* What a library's entry function returns. */
typedef struct hsdpm_plugin {
  hsdpm_header hdr;
  const char* library;       /* "classic_drag"                                         */
  const char* version;       /* semantic version of the library                        */
  const char* built_against; /* hsdpm version of the headers it was built with         */
  uint32_t n_models;
  uint32_t reserved0;
  const hsdpm_model* const* models;
} hsdpm_plugin;

/* The only symbol a plugin library exports. Returns static immutable data, or NULL (after saying why
 * through host->log) when it cannot serve this host. */
#define HSDPM_ENTRY_SYMBOL "hsdpm_plugin_entry"
typedef const hsdpm_plugin* (*hsdpm_entry_fn)(const hsdpm_host* host);

#ifdef __cplusplus
}
#endif

#endif /* HSDPM_ABI_H */
