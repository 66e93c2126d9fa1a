// Checks the contract of the implicit_pressure gas solver at its C boundary: the descriptor (kind,
// thread safety, schema defaults), bad parameters refused with a message that names the JSON path
// and the value, bad calls refused by the SDK's header checks, and a step that cannot converge
// (max_iterations = 1 on a violent step) returning HSDPM_W_RETRY_SMALLER with every field
// bit-for-bit as it was at t, so the host can retry with a smaller step.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "gas_harness.hpp"
#include "gas_solver/implicit_pressure/implicit_pressure.hpp"
#include "gas_solvers.hpp"

namespace {

using hsdpm::gas_implicit::ImplicitPressure;
using hsdpm::test::GasCase;
using hsdpm::test::GasSolverHandle;
using json = nlohmann::json;

const hsdpm_model* model() { return hsdpm::sdk::model_descriptor<ImplicitPressure>(); }

TEST(GasParameters, DescriptorDeclaresKindThreadsAndDefaults) {
  EXPECT_EQ(model()->kind, HSDPM_KIND_GAS_SOLVER);
  EXPECT_EQ(model()->threads, HSDPM_THREADS_INSTANCES);
  EXPECT_STREQ(model()->name, "implicit_pressure");
  const auto* ops = static_cast<const hsdpm_gas_solver_ops*>(model()->ops);
  EXPECT_EQ(ops->hdr.type, static_cast<uint32_t>(HSDPM_TYPE_GAS_SOLVER_OPS));
  const json p = hsdpm::test::params_with(model());
  EXPECT_EQ(p["tolerance"], 1e-6);
  EXPECT_EQ(p["max_iterations"], 50);
  EXPECT_EQ(p["momentum_scheme"], "semi_implicit");
  EXPECT_EQ(p["stability_limit"], 1);
  GasSolverHandle solver(model(), p);
  EXPECT_EQ(solver.status(), HSDPM_OK) << solver.message();
}

struct BadCase {
  json overrides;
  std::string message_start;
};

// Each set of overrides is refused at create with exactly its message.
void expect_refused(const hsdpm_model* m, const std::vector<BadCase>& cases) {
  for (const auto& bad : cases) {
    GasSolverHandle solver(m, hsdpm::test::params_with(m, bad.overrides));
    EXPECT_EQ(solver.status(), HSDPM_E_BAD_PARAMS) << bad.overrides.dump();
    EXPECT_EQ(solver.get(), nullptr);
    EXPECT_EQ(solver.message(), bad.message_start) << bad.overrides.dump();
  }
}

TEST(GasParameters, BadParametersAreRefusedWithAMessage) {
  const std::vector<BadCase> cases = {
      {{{"tolerance", -1e-8}}, "/tolerance: must be in (0, 0.01], got -1e-08"},
      {{{"tolerance", 0.0}}, "/tolerance: must be in (0, 0.01], got 0"},
      {{{"max_iterations", 0}}, "/max_iterations: must be an integer in [1, 10000], got 0"},
      {{{"max_iterations", 2.5}}, "/max_iterations: must be an integer, got 2.5"},
      {{{"max_iterations", "many"}}, "/max_iterations: expected an integer"},
      {{{"linear_tolerance", 0.5}}, "/linear_tolerance: must be in (0, 0.1], got 0.5"},
      {{{"linear_solver", "cholesky"}},
       "/linear_solver: must be one of \"auto\", \"sparse_lu\", \"bicgstab_ilut\", \"bicgstab_ilu0\", "
       "got \"cholesky\""},
      {{{"pressure_tolerance", 0.0}}, "/pressure_tolerance: must be in (0, 0.5], got 0"},
      {{{"convection", "quick"}},
       "/convection: must be one of \"upwind\", \"van_leer\", got \"quick\""},
      {{{"momentum_scheme", "explicit"}},
       "/momentum_scheme: must be one of \"semi_implicit\", \"implicit\", got \"explicit\""},
      {{{"stability_limit", 1.5}}, "/stability_limit: must be in (0, 1], got 1.5"},
      {{{"stability_limit", 0.0}}, "/stability_limit: must be in (0, 1], got 0"},
  };
  expect_refused(model(), cases);
}

TEST(GasParameters, BadCallsAreRefusedByTheHeaderChecks) {
  GasCase gc(4, 6, 0.04, 0.06);
  GasSolverHandle solver(model(), hsdpm::test::params_with(model()));
  ASSERT_EQ(solver.status(), HSDPM_OK);
  EXPECT_EQ(solver.advance(gc, 0.0, 1e-4), HSDPM_E_BAD_ARGUMENT);
  EXPECT_EQ(solver.last_message(), "advance: setup() was not called");
  ASSERT_EQ(solver.setup(gc), HSDPM_OK);
  gc.grid.hdr.type = HSDPM_TYPE_GAS_FIELDS;
  EXPECT_EQ(solver.advance(gc, 0.0, 1e-4), HSDPM_E_BAD_ARGUMENT);
  EXPECT_EQ(solver.last_message(), "gas grid has the wrong struct type");
  gc.grid.hdr.type = HSDPM_TYPE_GAS_GRID;
  EXPECT_EQ(solver.advance(gc, 0.0, -1e-4), HSDPM_E_BAD_ARGUMENT);
  EXPECT_EQ(solver.last_message(), "advance: dt must be finite and > 0 s, got -0.0001");
  gc.grid.nx = 5;
  EXPECT_EQ(solver.advance(gc, 0.0, 1e-4), HSDPM_E_BAD_ARGUMENT);
  EXPECT_EQ(solver.last_message(), "advance: the grid differs from the one given to setup()");
  gc.grid.nx = 4;
  gc.eps[gc.c(1, 1)] = 0.0;
  EXPECT_EQ(solver.advance(gc, 0.0, 1e-4), HSDPM_E_BAD_ARGUMENT);
  EXPECT_EQ(solver.last_message(), "gas fields: eps and eps_old must be in (0, 1] in every cell");
  gc.eps[gc.c(1, 1)] = 1.0;
  EXPECT_EQ(solver.advance(gc, 0.0, 1e-4), HSDPM_OK) << solver.last_message();
}

// A step from rest in which a 20 m/s jet switches on into a dense bed (eps 0.45, stiff drag).
GasCase violent_jet_into_bed() {
  GasCase gc(8, 12, 0.08, 0.12);
  gc.set_eps(0.45);
  for (int i = 0; i < gc.nx(); ++i) gc.inlet_v[i] = (i == 3 || i == 4) ? 20.0 : 0.5;
  for (auto& k : gc.k_y) k = 1e4;
  for (auto& k : gc.k_x) k = 1e4;
  return gc;
}

// A step from rest in which a 20 m/s jet switches on into a dense bed: one pressure correction
// cannot reach the default 1e-6 residual (the Newton matrix of the semi-implicit scheme is exact,
// but the terms quadratic in the pressure change, density times velocity change, are not small
// for a step that moves this much gas), so the step is refused and the fields are left at t.
TEST(GasParameters, NonConvergenceAsksForASmallerStepAndLeavesFieldsUnchanged) {
  GasCase gc = violent_jet_into_bed();
  const GasCase before = gc;
  GasSolverHandle solver(model(), hsdpm::test::params_with(model(), {{"max_iterations", 1}}));
  ASSERT_EQ(solver.setup(gc), HSDPM_OK);
  hsdpm_gas_step_report report{};
  EXPECT_EQ(solver.advance(gc, 0.0, 1e-3, &report), HSDPM_W_RETRY_SMALLER);
  EXPECT_GT(report.mass_residual, 1e-8);
  EXPECT_EQ(gc.p, before.p);
  EXPECT_EQ(gc.rho_g, before.rho_g);
  EXPECT_EQ(gc.u, before.u);
  EXPECT_EQ(gc.v, before.v);
  // The same step converges with the default iteration limit.
  GasSolverHandle patient(model(), hsdpm::test::params_with(model()));
  ASSERT_EQ(patient.setup(gc), HSDPM_OK);
  EXPECT_EQ(patient.advance(gc, 0.0, 1e-3, &report), HSDPM_OK) << patient.last_message();
  EXPECT_LT(report.mass_residual, 1e-6);
  EXPECT_GT(report.outer_iterations, 1u);
}

// The semi-implicit scheme's explicit convection is stable only while the gas Courant number
// |v| dt / dy stays below 1 (no drag, negligible viscosity: the stability number is the Courant
// number, docs/gas.md): gas moving at 20 m/s through 1 cm cells is refused at dt = 1e-3 s
// (Courant number 2) with the fields left at t, and accepted at 2.5e-4 s (0.5), which in turn a
// stability_limit of 0.25 refuses. The implicit scheme has no such limit.
TEST(GasParameters, UnstableExplicitTermsAskForASmallerStep) {
  auto make = []() {
    GasCase gc(6, 10, 0.06, 0.1);
    gc.set_inlet(20.0);
    for (int j = 0; j <= gc.ny(); ++j)
      for (int i = 0; i < gc.nx(); ++i) gc.v[gc.fy(i, j)] = 20.0;
    return gc;
  };
  GasCase gc = make();
  const GasCase before = gc;
  GasSolverHandle solver(model(), hsdpm::test::params_with(model()));
  ASSERT_EQ(solver.setup(gc), HSDPM_OK);
  EXPECT_EQ(solver.advance(gc, 0.0, 1e-3), HSDPM_W_RETRY_SMALLER);
  EXPECT_EQ(gc.p, before.p);
  EXPECT_EQ(gc.u, before.u);
  EXPECT_EQ(gc.v, before.v);
  EXPECT_EQ(solver.advance(gc, 0.0, 2.5e-4), HSDPM_OK) << solver.last_message();

  GasCase strict_case = make();
  GasSolverHandle strict(model(), hsdpm::test::params_with(model(), {{"stability_limit", 0.25}}));
  ASSERT_EQ(strict.setup(strict_case), HSDPM_OK);
  EXPECT_EQ(strict.advance(strict_case, 0.0, 2.5e-4), HSDPM_W_RETRY_SMALLER);
  EXPECT_EQ(strict.advance(strict_case, 0.0, 1e-4), HSDPM_OK) << strict.last_message();

  GasCase implicit_case = make();
  GasSolverHandle implicit(model(),
                           hsdpm::test::params_with(model(), {{"momentum_scheme", "implicit"}}));
  ASSERT_EQ(implicit.setup(implicit_case), HSDPM_OK);
  EXPECT_EQ(implicit.advance(implicit_case, 0.0, 1e-3), HSDPM_OK) << implicit.last_message();
}

#ifdef HSDPM_HAVE_KINSOL
// The kinsol solver: the same contract (descriptor, parameter errors naming the key and value,
// HSDPM_W_RETRY_SMALLER with the fields left at t when Newton does not converge).
const hsdpm_model* kinsol() { return hsdpm::test::gas_solver_model("kinsol"); }

TEST(GasParametersKinsol, DescriptorDeclaresKindThreadsAndDefaults) {
  EXPECT_EQ(kinsol()->kind, HSDPM_KIND_GAS_SOLVER);
  EXPECT_EQ(kinsol()->threads, HSDPM_THREADS_INSTANCES);
  EXPECT_STREQ(kinsol()->name, "kinsol");
  const json p = hsdpm::test::params_with(kinsol());
  EXPECT_EQ(p["tolerance"], 1e-8);
  EXPECT_EQ(p["krylov"], "spgmr");
  GasSolverHandle solver(kinsol(), p);
  EXPECT_EQ(solver.status(), HSDPM_OK) << solver.message();
}

TEST(GasParametersKinsol, BadParametersAreRefusedWithAMessage) {
  const std::vector<BadCase> cases = {
      {{{"tolerance", -1e-8}}, "/tolerance: must be in (0, 0.01], got -1e-08"},
      {{{"velocity_scale", 0.0}}, "/velocity_scale: must be in (0, 1000] m/s, got 0"},
      {{{"max_iterations", 0}}, "/max_iterations: must be an integer in [1, 10000], got 0"},
      {{{"krylov_dimension", 2.5}}, "/krylov_dimension: must be an integer, got 2.5"},
      {{{"krylov_tolerance", 0.9}}, "/krylov_tolerance: must be in (0, 0.5], got 0.9"},
      {{{"krylov", "cg"}}, "/krylov: must be one of \"spgmr\", \"spbcgs\", got \"cg\""},
      {{{"preconditioner", "jacobi"}},
       "/preconditioner: must be one of \"simple\", \"none\", got \"jacobi\""},
      {{{"preconditioner_reuse", 0}},
       "/preconditioner_reuse: must be an integer in [1, 1000], got 0"},
  };
  expect_refused(kinsol(), cases);
}

// The violent step of the implicit_pressure test above: one Newton iteration cannot reach the
// tolerance, so the step is refused with the fields at t; the default limit converges.
TEST(GasParametersKinsol, NonConvergenceAsksForASmallerStepAndLeavesFieldsUnchanged) {
  GasCase gc = violent_jet_into_bed();
  const GasCase before = gc;
  GasSolverHandle solver(kinsol(), hsdpm::test::params_with(kinsol(), {{"max_iterations", 1}}));
  ASSERT_EQ(solver.setup(gc), HSDPM_OK);
  hsdpm_gas_step_report report{};
  report.hdr = HSDPM_HEADER_INIT(hsdpm_gas_step_report, HSDPM_TYPE_GAS_STEP_REPORT);
  EXPECT_EQ(solver.advance(gc, 0.0, 1e-3, &report), HSDPM_W_RETRY_SMALLER);
  EXPECT_EQ(gc.p, before.p);
  EXPECT_EQ(gc.rho_g, before.rho_g);
  EXPECT_EQ(gc.u, before.u);
  EXPECT_EQ(gc.v, before.v);
  GasSolverHandle patient(kinsol(), hsdpm::test::params_with(kinsol()));
  ASSERT_EQ(patient.setup(gc), HSDPM_OK);
  EXPECT_EQ(patient.advance(gc, 0.0, 1e-3, &report), HSDPM_OK) << patient.last_message();
  EXPECT_LT(report.mass_residual, 1e-8);
  EXPECT_GT(report.outer_iterations, 1u);
  EXPECT_GT(report.linear_iterations, 0u);
}

// The state entry (ABI 1.2): kinsol's state after some steps, restored into a fresh instance,
// makes its next steps bit for bit those of the instance that saved it; a fresh instance without
// it (which sets up a new preconditioner) takes other ones. Blobs of another grid, truncated or
// with bytes left over are refused with a message, and a refused instance still steps.
std::vector<unsigned char> saved_state(const GasSolverHandle& solver) {
  char buf[512] = {};
  hsdpm_error err = {buf, sizeof buf, 0};
  size_t size = 0;
  EXPECT_EQ(solver.ops().state_size(solver.get(), &size, &err), HSDPM_OK) << buf;
  std::vector<unsigned char> blob(size);
  EXPECT_EQ(solver.ops().save_state(solver.get(), blob.data(), blob.size(), &err), HSDPM_OK) << buf;
  return blob;
}
std::pair<hsdpm_status, std::string> restored(GasSolverHandle& solver, const std::vector<unsigned char>& blob) {
  char buf[512] = {};
  hsdpm_error err = {buf, sizeof buf, 0};
  const hsdpm_status status = solver.ops().restore_state(solver.get(), blob.data(), blob.size(), &err);
  return {status, buf};
}

TEST(GasParametersKinsol, TheStateEntryRestoresTheSameSteps) {
  const json params = hsdpm::test::params_with(kinsol());
  GasCase gc = violent_jet_into_bed();
  for (int i = 0; i < gc.nx(); ++i) gc.inlet_v[i] = (i == 3 || i == 4) ? 2.0 : 0.5;
  GasSolverHandle saver(kinsol(), params);
  ASSERT_NE(saver.ops().state_size, nullptr);
  ASSERT_EQ(saver.setup(gc), HSDPM_OK);
  double t = 0.0;
  const double dt = 1e-4;
  for (int k = 0; k < 3; ++k, t += dt) ASSERT_EQ(saver.advance(gc, t, dt), HSDPM_OK) << saver.last_message();
  const std::vector<unsigned char> blob = saved_state(saver);
  EXPECT_EQ(saved_state(saver), blob) << "saving changes nothing";
  GasCase resumed = gc, fresh = gc;
  GasSolverHandle restorer(kinsol(), params), afresh(kinsol(), params);
  ASSERT_EQ(restorer.setup(resumed), HSDPM_OK);
  ASSERT_EQ(afresh.setup(fresh), HSDPM_OK);
  const auto [status, message] = restored(restorer, blob);
  ASSERT_EQ(status, HSDPM_OK) << message;
  EXPECT_EQ(saved_state(restorer), blob) << "the restored instance saves the same state";
  for (int k = 0; k < 5; ++k, t += dt) {
    ASSERT_EQ(saver.advance(gc, t, dt), HSDPM_OK);
    ASSERT_EQ(restorer.advance(resumed, t, dt), HSDPM_OK);
    ASSERT_EQ(afresh.advance(fresh, t, dt), HSDPM_OK);
  }
  EXPECT_TRUE(resumed.p == gc.p && resumed.rho_g == gc.rho_g && resumed.u == gc.u && resumed.v == gc.v);
  EXPECT_FALSE(fresh.p == gc.p && fresh.u == gc.u && fresh.v == gc.v)
      << "without the state the steps differ (else this test would not see a missing restore)";

  GasCase other(6, 12, 0.06, 0.12);
  GasSolverHandle elsewhere(kinsol(), params);
  ASSERT_EQ(elsewhere.setup(other), HSDPM_OK);
  const auto [grid_status, grid_message] = restored(elsewhere, blob);
  EXPECT_EQ(grid_status, HSDPM_E_BAD_ARGUMENT);
  EXPECT_EQ(grid_message, "restore_state: the saved state is of a 8 x 12 grid, this one is 6 x 12");
  EXPECT_EQ(elsewhere.advance(other, 0.0, dt), HSDPM_OK) << "as after setup()";
  GasSolverHandle damaged(kinsol(), params);
  ASSERT_EQ(damaged.setup(gc), HSDPM_OK);
  const auto [cut_status, cut_message] = restored(damaged, {blob.begin(), blob.end() - 8});
  EXPECT_EQ(cut_status, HSDPM_E_BAD_ARGUMENT);
  EXPECT_EQ(cut_message, "restore_state: the saved state is truncated");
  std::vector<unsigned char> longer = blob;
  longer.push_back(0);
  const auto [long_status, long_message] = restored(damaged, longer);
  EXPECT_EQ(long_status, HSDPM_E_BAD_ARGUMENT);
  EXPECT_EQ(long_message, "restore_state: 1 bytes after the end of the saved state (damaged, or another layout)");
}
#endif

}  // namespace
