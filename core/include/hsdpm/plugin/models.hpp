// hsdpm/plugin/models.hpp - typed RAII wrappers around plugin instances, one per kind.
//
// A wrapper owns one instance (destroyed with its model's destroy()), keeps the library loaded,
// checks the ops table once at construction and turns statuses into exceptions: a refused create
// is an InputError (bad parameters), a failed evaluation a RunError. The core calls closures only
// through these classes, and they check every result whatever the plugin's language (a C plugin
// bypasses the SDK's checks): a result no physics allows is a PluginFault (docs/plugin-faults.md).
// While a call is in flight, in_flight_call() names it, for the crash report.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hsdpm/abi/hsdpm_collision.h"
#include "hsdpm/abi/hsdpm_drag.h"
#include "hsdpm/abi/hsdpm_gas_solver.h"
#include "hsdpm/abi/hsdpm_size_distribution.h"
#include "hsdpm/error.hpp"
#include "hsdpm/plugin/registry.hpp"

namespace hsdpm::plugin {

// A result of a plugin that the core refuses (docs/plugin-faults.md, "What is checked"): non-finite
// values, a negative drag, a collision impulse that leaves the pair approaching or gains energy, a
// diameter outside the declared support, a gas step with a negative density or pressure. The
// message names the plugin, its library and version, the call and the inputs; details() holds the
// same for summary.json ("fault"): kind, model, library, version, path, call, problem, inputs.
class PluginFault : public RunError {
 public:
  PluginFault(const std::string& message, nlohmann::json details)
      : RunError(message), details_(std::move(details)) {}
  const nlohmann::json& details() const { return details_; }

 private:
  nlohmann::json details_;
};

// The plugin call in progress, for a crash handler: a text and its JSON-escaped form, both
// NUL-terminated and alive as long as the instance (nullptr between calls). Reading it is
// async-signal-safe (a lock-free atomic pointer).
struct CallSite {
  std::string text;  // "evaluate() of drag 'gidaspow' (library 'classic_drag' 1.0.0, /path/lib.so)"
  std::string json;  // the same, escaped for a JSON string
};
const CallSite* in_flight_call();

// While one lives, the wrappers return plugins' results unchecked (never a PluginFault): for the
// conformance battery (`hsdpm plugins check`), which judges the raw results itself and reports them
// in its own terms. Runs never make one.
class UncheckedResults {
 public:
  UncheckedResults();
  ~UncheckedResults();
  UncheckedResults(const UncheckedResults&) = delete;
  UncheckedResults& operator=(const UncheckedResults&) = delete;

 private:
  bool previous_;
};

class Instance {
 public:
  // Validates params against the model's schema, fills its defaults and creates an instance;
  // throws InputError naming the parameter, or with the plugin's own message.
  Instance(ModelEntry entry, const nlohmann::json& params);
  ~Instance();
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;
  Instance(Instance&& other) noexcept;
  Instance& operator=(Instance&&) = delete;

  const hsdpm_model& model() const { return *entry_.model; }
  const std::string& label() const { return label_; }  // "drag 'gidaspow' from [path]"
  hsdpm_instance* get() const { return instance_; }
  // "drag 'gidaspow' (library 'classic_drag' 1.0.0, /path/lib.so)", for fault messages.
  const std::string& identity() const { return identity_; }
  // kind, model, library, version, path: the plugin part of summary.json's "fault".
  nlohmann::json identity_json() const;
  // The pre-formatted record of one of its calls ("evaluate"), for in_flight_call().
  CallSite call_site(const char* operation) const;
  // Throws the PluginFault of `problem` in `operation` with the given inputs (numbers by name).
  [[noreturn]] void fault(const char* operation, const std::string& problem, const nlohmann::json& inputs) const;

 private:
  ModelEntry entry_;
  hsdpm_instance* instance_ = nullptr;
  std::string label_, identity_;
};

// An error buffer owned by the caller, as the ABI asks.
// Only the first byte is cleared: a plugin writes a NUL-terminated message within the capacity
// (ABI), and zeroing all 1024 bytes on every collision call was 6% of a bed at rest's instructions.
struct ErrorBuffer {
  char text[1024];
  hsdpm_error err{text, sizeof(text), 0};
  ErrorBuffer() { text[0] = '\0'; }
  std::string message() const { return std::string(text, strnlen(text, sizeof(text))); }
};

class DragLaw {
 public:
  DragLaw(ModelEntry entry, const nlohmann::json& params);
  uint32_t needs() const { return ops_->needs; }
  const Instance& instance() const { return instance_; }
  // Evaluates one batch; returns the status (>= 0) and throws RunError on a failure, PluginFault
  // when an output it asked for is not finite or negative.
  hsdpm_status evaluate(const hsdpm_drag_batch& in, hsdpm_drag_result& out) const;

 private:
  [[noreturn, gnu::cold]] void refuse(const hsdpm_drag_batch& in, const hsdpm_drag_result& out, size_t i,
                                      const char* problem) const;
  Instance instance_;
  const hsdpm_drag_ops* ops_;
  CallSite evaluate_site_;
};

class CollisionModel {
 public:
  CollisionModel(ModelEntry entry, const nlohmann::json& params);
  const Instance& instance() const { return instance_; }
  // Throws PluginFault when the impulse is not finite, leaves the bodies approaching at the contact
  // or adds kinetic energy beyond round-off (whatever restitution the model declares).
  void resolve(const hsdpm_collision_input& in, hsdpm_collision_output& out) const;

 private:
  [[noreturn, gnu::cold, gnu::noinline]] void refuse(const hsdpm_collision_input& in, const hsdpm_collision_output& out,
                                                     double gained, double scale, double after) const;
  [[noreturn, gnu::cold]] void refuse(const hsdpm_collision_input& in, const hsdpm_collision_output& out,
                                      const std::string& problem) const;
  Instance instance_;
  const hsdpm_collision_ops* ops_;
  CallSite resolve_site_;
};

class SizeDistribution {
 public:
  SizeDistribution(ModelEntry entry, const nlohmann::json& params);
  const Instance& instance() const { return instance_; }
  // Throws PluginFault for a diameter that is not finite or lies outside support().
  std::vector<double> sample(uint64_t seed, uint64_t stream, uint64_t first_index, size_t n) const;
  std::vector<double> moments(uint32_t k_max) const;
  std::pair<double, double> support() const;
  bool has_density() const { return ops_->pdf != nullptr && ops_->cdf != nullptr; }
  std::vector<double> pdf(const std::vector<double>& d) const;
  std::vector<double> cdf(const std::vector<double>& d) const;

 private:
  std::vector<double> density(bool cumulative, const std::vector<double>& d) const;
  Instance instance_;
  const hsdpm_size_distribution_ops* ops_;
  CallSite site_;
};

// A gas solver: setup(grid) once per grid, then advance(...) per step. advance returns HSDPM_OK or
// HSDPM_W_RETRY_SMALLER (the caller retries with smaller steps) and throws RunError on a failure;
// the caller checks the fields it left (GasStepper: finite, density and pressure not negative).
// A solver with the state entry (ABI 1.2, hsdpm_gas_solver.h) also saves and restores what it keeps
// across steps, for checkpoints (docs/running.md, "Checkpoints and resuming").
class GasSolver {
 public:
  GasSolver(ModelEntry entry, const nlohmann::json& params);
  const Instance& instance() const { return instance_; }
  // Throws RunError when the solver refuses the grid.
  void setup(const hsdpm_gas_grid& grid);
  hsdpm_status advance(double t, double dt, const hsdpm_gas_grid& grid, hsdpm_gas_fields& fields,
                       const hsdpm_gas_coupling& coupling, const hsdpm_gas_boundary& boundary,
                       hsdpm_gas_step_report& report);
  // Whether the solver keeps state across steps and provides the state entry (else every
  // advance() depends on its arguments alone, and there is nothing to save).
  bool has_state() const { return has_state_; }
  // The solver's state (after setup(), between advance() calls) into `blob`, resized to it (its
  // capacity reused: no allocation per call once it is large enough). Throws RunError when the
  // solver fails; requires has_state().
  void save_state(std::vector<unsigned char>& blob) const;
  // Puts back a state save_state() gave; throws RunError with the solver's reason when it refuses
  // the blob (another plugin's, layout, grid, or damaged). Requires has_state().
  void restore_state(const std::vector<unsigned char>& blob);

 private:
  Instance instance_;
  const hsdpm_gas_solver_ops* ops_;
  bool has_state_ = false;
  CallSite setup_site_, advance_site_, save_site_, restore_site_;
};

}  // namespace hsdpm::plugin
