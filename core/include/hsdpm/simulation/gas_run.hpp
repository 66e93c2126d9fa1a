// hsdpm/simulation/gas_run.hpp - a standalone gas run (gas given, particles.count == 0).
//
// run_gas builds the grid and fields of the case (gas/grid.hpp, gas/fields.hpp), starts from gas at
// rest with a hydrostatic pressure and eps = 1, and calls the gas solver plugin once per time step
// with the inflow of the end of the step (gas/boundary.hpp). A step the solver rejects with
// HSDPM_W_RETRY_SMALLER is redone as two half steps, recursively, down to dt / 2^kMaxStepHalvings;
// below that the run fails. It writes probes.csv at output.probe_interval and summary.json at the
// end, on an interrupt (SIGINT/SIGTERM: the step in progress finishes first) and on a failure.
// docs/gas-runs.md describes the run and its files.
#pragma once

#include <cstdint>
#include <vector>

#include "hsdpm/config/case.hpp"
#include "hsdpm/gas/boundary.hpp"
#include "hsdpm/gas/fields.hpp"
#include "hsdpm/gas/grid.hpp"
#include "hsdpm/plugin/models.hpp"
#include "hsdpm/plugin/registry.hpp"
#include "hsdpm/simulation/granular_run.hpp"

namespace hsdpm::simulation {

// The deepest halving of a step the solver rejected: sub-steps down to dt / 16.
constexpr int kMaxStepHalvings = 4;

// What the solver reported, summed over the run.
struct GasStepStats {
  uint64_t solver_calls = 0;       // advance() calls (accepted and rejected)
  uint64_t sub_steps = 0;          // accepted advance() calls (= time steps without retries)
  uint64_t retries = 0;            // HSDPM_W_RETRY_SMALLER answers
  uint64_t outer_iterations = 0;   // summed over the accepted calls
  uint64_t linear_iterations = 0;  // summed over the accepted calls
  double max_mass_residual = 0.0;  // over the accepted calls
  double seconds = 0.0;            // wall time inside the solver [s]
};

// Advances the gas over one step with the retry rule above. Before every solver call the fields p,
// rho_g, u, v are copied and, when the solver answers HSDPM_W_RETRY_SMALLER, put back, so the retry
// starts from the state at t whatever the solver left. After an accepted call the fields must be
// finite, and density and pressure not negative (else a PluginFault naming the solver,
// docs/plugin-faults.md). The copy made before the step's first call stays until the next step:
// restore_step_start() puts the step back (a step abandoned later, in the particles' part),
// together with the solver's own state at the step's start (a solver with the state entry, ABI 1.2:
// saved before every step, so that the checkpoint of a step put back holds the state that step
// started from).
class GasStepper {
 public:
  GasStepper(plugin::GasSolver& solver, const gas::GasGrid& grid, gas::GasFields& fields,
             gas::GasBoundary& boundary, int max_halvings = kMaxStepHalvings);

  // Advances from t to t + dt. Throws RunError (the solver failed, did not converge even at the
  // smallest sub-step, or left non-finite fields); the fields are then those of the last accepted
  // sub-step, and failed_at_step_start() says whether that is the state at t (no sub-step of the
  // step accepted, the solver failing or not converging).
  void advance(double t, double dt);
  bool failed_at_step_start() const { return failed_at_step_start_; }
  // The fields and the solver's state as they were when the last advance() began, and with
  // `counters` the solver's counters too (but for its seconds: they were spent).
  void restore_step_start(bool counters);
  const GasStepStats& stats() const { return stats_; }
  void set_stats(const GasStepStats& stats) { stats_ = stats; }  // a resumed run's

 private:
  void attempt(double t, double dt, int depth);
  plugin::GasSolver& solver_;
  const gas::GasGrid& grid_;
  gas::GasFields& fields_;
  gas::GasBoundary& boundary_;
  int max_halvings_;
  hsdpm_gas_grid grid_abi_;
  GasStepStats stats_;
  bool failed_at_step_start_ = false;
  struct Saved {
    std::vector<double> p, rho_g, u, v;
  };
  void save(Saved& to) const;
  void restore(const Saved& from);
  // Before the step's first call (depth 0), and before a sub-step's (reused by every depth: each
  // is put back, if at all, before the next is made).
  Saved step_start_, sub_step_;
  GasStepStats stats_at_start_;
  std::vector<unsigned char> solver_state_at_start_;  // with solver_.has_state()
  bool solver_state_saved_ = false;
};

// Runs a resolved case with a gas phase and no particles into options.out_dir. Throws InputError
// for a case it cannot take (gas null, particles present, the solver refusing its parameters or the
// grid) and RunError, after writing summary.json with status "failed", when the run fails; the
// message says what was saved.
RunOutcome run_gas(const config::LoadedCase& loaded, plugin::Registry& registry, const RunOptions& options);

}  // namespace hsdpm::simulation
