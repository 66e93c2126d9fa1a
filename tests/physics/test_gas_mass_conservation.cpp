// Checks that the gas solvers (implicit_pressure with its linear solvers, kinsol with both Krylov
// methods) conserve gas mass in a transient: with a void fraction field that changes every step (a
// "bubble" rising through a bed), a pulsed central jet, drag and particle source terms, the gas mass entering at the bottom minus the gas leaving at the
// top must equal the change of the gas mass in the domain to 1e-10 of that mass in every step.
// The scheme is conservative by construction (face fluxes telescope), so the balance is limited by
// the converged cell residual: with tolerance 1e-12 the sum over cells is below 1e-12 of the mass,
// and round-off in sums of ~1e3 terms of order 1 is ~1e-13; 1e-10 leaves a margin of 100.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "gas_harness.hpp"
#include "gas_solvers.hpp"

namespace {

using hsdpm::test::GasCase;
using hsdpm::test::GasSolverHandle;

// Void fraction of a bed (eps 0.45) with a circular bubble (eps 0.9) of radius 15 mm centred at
// height yc.
void bubble(GasCase& gc, std::vector<double>& eps, double yc) {
  for (int j = -1; j <= gc.ny(); ++j)
    for (int i = -1; i <= gc.nx(); ++i) {
      const double x = gc.x_centre(i) - 0.05, y = gc.y_centre(j) - yc;
      const double r = std::sqrt(x * x + y * y);
      eps[gc.c(i, j)] = 0.45 + 0.45 * 0.5 * (1.0 - std::tanh((r - 0.015) / 0.004));
    }
}

void run_with(const char* solver_name, const nlohmann::json& overrides, const char* label) {
  GasCase gc(10, 20, 0.1, 0.2);
  const auto* model = hsdpm::test::gas_solver_model(solver_name);
  nlohmann::json params = overrides;
  params["tolerance"] = 1e-12;
  GasSolverHandle solver(model, hsdpm::test::params_with(model, params));
  ASSERT_EQ(solver.status(), HSDPM_OK) << solver.message();
  ASSERT_EQ(solver.setup(gc), HSDPM_OK);
  bubble(gc, gc.eps, 0.05);
  gc.eps_old = gc.eps;
  gc.set_inlet(0.5);
  const double dt = 1e-4, area = gc.grid.dx * gc.grid.depth;
  double worst = 0.0;
  for (int step = 0; step < 20; ++step) {
    const double t = step * dt;
    const double m0 = gc.gas_mass();  // at t, with eps(t)
    gc.eps_old = gc.eps;
    bubble(gc, gc.eps, 0.05 + 2.0 * (t + dt));  // the bubble rises at 2 m/s
    for (int i = 0; i < gc.nx(); ++i)
      gc.inlet_v[i] = (i == 4 || i == 5) ? 0.5 + 2.0 * std::sin(1e3 * (t + dt)) : 0.5;
    for (size_t k = 0; k < gc.k_y.size(); ++k) {
      gc.k_y[k] = 2e4 * (1.0 + 0.3 * std::sin(0.37 * k));
      gc.s_y[k] = 1e3 * std::cos(0.11 * k);
    }
    for (size_t k = 0; k < gc.k_x.size(); ++k) {
      gc.k_x[k] = 2e4;
      gc.s_x[k] = 5e2 * std::sin(0.23 * k);
    }
    hsdpm_gas_step_report report{};
    ASSERT_EQ(solver.advance(gc, t, dt, &report), HSDPM_OK) << solver.last_message();
    EXPECT_LT(report.mass_residual, 1e-12);
    EXPECT_GE(report.outer_iterations, 1u);
    double in = 0.0, out = 0.0;
    const double beta = gc.drho_dp(), p_out = gc.boundary.outlet_pressure;
    for (int i = 0; i < gc.nx(); ++i) {
      in += gc.rho_g[gc.c(i, 0)] * gc.inlet_v[i] * area * dt;  // rho_g from the local pressure
      const double v = gc.v[gc.fy(i, gc.ny())];
      const int top = gc.ny() - 1;
      const double er_up = v >= 0 ? gc.eps[gc.c(i, top)] * gc.rho_g[gc.c(i, top)]
                                  : gc.eps[gc.c(i, top)] * beta * p_out;  // donor cell
      out += er_up * v * area * dt;
    }
    const double imbalance = (gc.gas_mass() - m0) - (in - out);
    worst = std::max(worst, std::fabs(imbalance) / m0);
    EXPECT_LT(std::fabs(imbalance) / m0, 1e-10) << "step " << step;
  }
  std::printf("%s %s: worst relative mass imbalance per step %.2e\n", solver_name, label, worst);
}

// implicit_pressure with its default semi_implicit scheme (no momentum solves), or with the
// implicit scheme and a momentum solver.
void run(const char* linear_solver, const char* convection, const char* momentum_solver = nullptr) {
  nlohmann::json params = {{"linear_solver", linear_solver}, {"convection", convection}};
  std::string label = std::string(linear_solver) + "/" + convection;
  if (momentum_solver != nullptr) {
    params["momentum_scheme"] = "implicit";
    params["momentum_solver"] = momentum_solver;
    label += std::string("/implicit/") + momentum_solver;
  }
  run_with("implicit_pressure", params, label.c_str());
}

TEST(GasMassConservation, TransientBubbleAndJetSparseLU) { run("sparse_lu", "upwind"); }
TEST(GasMassConservation, TransientBubbleAndJetBiCGSTAB) { run("bicgstab_ilut", "upwind"); }
TEST(GasMassConservation, TransientBubbleAndJetIlu0Default) { run("bicgstab_ilu0", "upwind"); }
TEST(GasMassConservation, TransientBubbleAndJetVanLeer) { run("sparse_lu", "van_leer"); }
TEST(GasMassConservation, TransientBubbleAndJetImplicitScheme) {
  run("bicgstab_ilu0", "upwind", "bicgstab_jacobi");
}
TEST(GasMassConservation, TransientBubbleAndJetImplicitSchemeIlu0Everywhere) {
  run("bicgstab_ilu0", "upwind", "bicgstab_ilu0");
}
TEST(GasMassConservation, TransientBubbleAndJetImplicitSchemeAllSparseLU) {
  run("sparse_lu", "upwind", "as_pressure");
}
TEST(GasMassConservation, TransientBubbleAndJetImplicitSchemeVanLeer) {
  run("bicgstab_ilu0", "van_leer", "bicgstab_jacobi");
}
#ifdef HSDPM_HAVE_KINSOL
TEST(GasMassConservation, TransientBubbleAndJetKinsolSpgmr) {
  run_with("kinsol", {{"krylov", "spgmr"}}, "spgmr");
}
TEST(GasMassConservation, TransientBubbleAndJetKinsolSpbcgs) {
  run_with("kinsol", {{"krylov", "spbcgs"}}, "spbcgs");
}
TEST(GasMassConservation, TransientBubbleAndJetKinsolUnpreconditioned) {
  run_with("kinsol", {{"preconditioner", "none"}, {"krylov_dimension", 200}}, "no preconditioner");
}
TEST(GasMassConservation, TransientBubbleAndJetKinsolVanLeerIlut) {
  run_with("kinsol", {{"convection", "van_leer"}, {"block_solver", "ilut"}}, "van_leer/ilut");
}
#endif

}  // namespace
