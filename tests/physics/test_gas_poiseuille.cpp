// Checks the viscous, pressure and convection terms of each gas solver (implicit_pressure, kinsol)
// against an exact solution: single-phase (eps = 1) flow entering a vertical channel between no-slip walls
// with a uniform velocity develops into plane Poiseuille flow, v(x) = 6 U x (W - x) / W^2, whose
// developed profile (upper part of the channel) must match within 1% at 20 x 40 cells, and whose
// error must fall at the scheme's second order under refinement (the wall treatment and the
// central viscous stencil are second order; donor-cell convection vanishes in developed flow).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gas_harness.hpp"
#include "gas_solvers.hpp"

namespace {

using hsdpm::test::GasCase;
using hsdpm::test::GasSolverHandle;

// Channel W = 10 mm wide, H = 40 mm high, U = 0.01 m/s and a test gas with mu = 1e-3 Pa s
// (Re = rho U W / mu = 0.12): the inlet disturbance decays like exp(-4.2 y / W) (Stokes channel
// eigenvalue), so it is below 1e-3 of U at the rows compared (0.5 H .. 0.75 H, 2 W from the inlet
// and 1 W from the outlet, whose prescribed-pressure condition disturbs the last ~0.5 W by ~1%).
constexpr double kWidth = 0.01, kHeight = 0.04, kU = 0.01, kMu = 1e-3;

struct ChannelResult {
  double max_error;  // max |v - v_exact| / v_max over the compared rows [-]
  int steps;
};

ChannelResult run_channel(const hsdpm_model* model, unsigned nx, unsigned ny,
                          const char* convection) {
  GasCase gc(nx, ny, kWidth, kHeight);
  gc.boundary.viscosity = kMu;
  gc.set_inlet(kU);
  GasSolverHandle solver(model, hsdpm::test::params_with(
                                    model, {{"convection", convection}, {"max_iterations", 400}}));
  EXPECT_EQ(solver.status(), HSDPM_OK) << solver.message();
  EXPECT_EQ(solver.setup(gc), HSDPM_OK) << solver.last_message();
  // The steady state of backward Euler does not depend on dt; march until it is reached. dt keeps
  // the viscous number mu dt / (rho dx^2) at 5, where the pressure-correction iterations still
  // converge in tens of iterations (docs/gas.md, convergence).
  const double dt = 1.5e-3 * std::pow(20.0 / nx, 2);
  int steps = 0;
  for (; steps < 600; ++steps) {
    const std::vector<double> before = gc.v;
    const hsdpm_status s = solver.advance(gc, steps * dt, dt);
    EXPECT_EQ(s, HSDPM_OK) << solver.last_message();
    if (s != HSDPM_OK) break;
    double change = 0.0;
    for (size_t k = 0; k < before.size(); ++k) change = std::max(change, std::fabs(gc.v[k] - before[k]));
    // Steady to 1e-6 U per step: about the noise that the 1e-8 mass tolerance leaves in each
    // step, and three orders below the smallest discretisation error compared (2.5e-3).
    if (change < 1e-6 * kU) break;
  }
  EXPECT_LT(steps, 600) << "no steady state";
  double worst = 0.0;
  for (int j = 0; j <= gc.ny(); ++j) {
    const double y = j * gc.grid.dy;
    if (y < 0.5 * kHeight || y > 0.75 * kHeight) continue;
    // Mean velocity from mass conservation: the inlet mass flux over the local upwind density.
    double inflow = 0.0, rho_row = 0.0;
    for (int i = 0; i < gc.nx(); ++i) {
      inflow += gc.rho_g[gc.c(i, 0)] * kU;
      rho_row += gc.rho_g[gc.c(i, j - 1)];
    }
    const double u_mean = inflow / rho_row;
    const double v_max = 1.5 * u_mean;
    for (int i = 0; i < gc.nx(); ++i) {
      const double x = gc.x_centre(i);
      const double exact = 6.0 * u_mean * x * (kWidth - x) / (kWidth * kWidth);
      worst = std::max(worst, std::fabs(gc.v[gc.fy(i, j)] - exact) / v_max);
    }
  }
  return {worst, steps};
}

class GasPoiseuille : public ::testing::TestWithParam<std::string> {
 protected:
  const hsdpm_model* model() const { return hsdpm::test::gas_solver_model(GetParam()); }
};

TEST_P(GasPoiseuille, DevelopedProfileWithinOnePercentAt20x40) {
  const ChannelResult r = run_channel(model(), 20, 40, "upwind");
  std::printf("20 x 40: max |v - v_exact| / v_max = %.3e after %d steps\n", r.max_error, r.steps);
  EXPECT_LT(r.max_error, 0.01);
}

TEST_P(GasPoiseuille, VanLeerConvectionGivesTheSameDevelopedProfile) {
  const ChannelResult r = run_channel(model(), 20, 40, "van_leer");
  std::printf("20 x 40 van Leer: max error %.3e after %d steps\n", r.max_error, r.steps);
  EXPECT_LT(r.max_error, 0.01);
}

// Observed order p = log2(e_h / e_{h/2}) on 5 x 10, 10 x 20, 20 x 40 (40 x 80 would take ~15 s,
// beyond the time budget of the unit tests). Expected 2; the band [1.8, 2.2] allows for the
// pre-asymptotic ratio of the coarsest pair (5 cells per width).
TEST_P(GasPoiseuille, ErrorFallsAtSecondOrderUnderRefinement) {
  const double e1 = run_channel(model(), 5, 10, "upwind").max_error;
  const double e2 = run_channel(model(), 10, 20, "upwind").max_error;
  const double e3 = run_channel(model(), 20, 40, "upwind").max_error;
  const double p12 = std::log2(e1 / e2), p23 = std::log2(e2 / e3);
  std::printf("errors %.4e %.4e %.4e; observed order %.3f %.3f\n", e1, e2, e3, p12, p23);
  EXPECT_GT(p12, 1.8);
  EXPECT_LT(p12, 2.2);
  EXPECT_GT(p23, 1.8);
  EXPECT_LT(p23, 2.2);
}

INSTANTIATE_TEST_SUITE_P(EverySolver, GasPoiseuille,
                         ::testing::ValuesIn(hsdpm::test::gas_solver_names()),
                         hsdpm::test::solver_param_name);

}  // namespace
