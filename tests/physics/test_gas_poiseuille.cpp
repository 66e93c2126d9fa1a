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
#include <string>
#include <vector>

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

// viscous_number = mu dt / (rho_g dx^2) sets the step. The steady state does not depend on dt
// (for implicit_pressure's semi_implicit scheme too: with u^{n+1} = u^n its face equations are
// the backward-Euler ones), so any stable step reaches the same discrete profile.
ChannelResult run_channel(const hsdpm_model* model, const nlohmann::json& scheme, unsigned nx,
                          unsigned ny, const char* convection, double viscous_number) {
  GasCase gc(nx, ny, kWidth, kHeight);
  gc.boundary.viscosity = kMu;
  gc.set_inlet(kU);
  // A step's residual r leaves velocity noise up to about r dy / dt, which must stay below the
  // steady-state criterion (1e-6 U = 1e-8 m/s): 7e-9 m/s at tolerance 1e-8 and viscous number 5,
  // 2e-9 m/s at 1e-10 and 0.15 (the semi-implicit step). The implicit pressure-correction
  // iterations stagnate at 1e-10 (round-off of p ~ 1e5 Pa), so each gets the loosest that fits.
  const double tolerance = viscous_number < 1.0 ? 1e-10 : 1e-8;
  nlohmann::json params = scheme;
  params.update({{"convection", convection}, {"max_iterations", 400}, {"tolerance", tolerance}});
  GasSolverHandle solver(model, hsdpm::test::params_with(model, params));
  EXPECT_EQ(solver.status(), HSDPM_OK) << solver.message();
  EXPECT_EQ(solver.setup(gc), HSDPM_OK) << solver.last_message();
  const double rho = gc.drho_dp() * gc.boundary.outlet_pressure, dx = gc.grid.dx;
  const double dt = viscous_number * rho * dx * dx / kMu;
  // Steady to 1e-6 U over the interval dt_5 of viscous number 5 (one step of the implicit
  // solvers; 2.5e-3 of the smallest discretisation error compared), within 1.2 s simulated.
  const int interval = std::max(1, static_cast<int>(std::lround(5.0 / viscous_number)));
  const int max_steps = static_cast<int>(std::ceil(1.2 / dt));
  int steps = 0;
  std::vector<double> before = gc.v;
  for (; steps < max_steps; ++steps) {
    const hsdpm_status s = solver.advance(gc, steps * dt, dt);
    EXPECT_EQ(s, HSDPM_OK) << solver.last_message();
    if (s != HSDPM_OK) break;
    if ((steps + 1) % interval != 0) continue;
    double change = 0.0;
    for (size_t k = 0; k < before.size(); ++k) change = std::max(change, std::fabs(gc.v[k] - before[k]));
    if (change < 1e-6 * kU) break;
    before = gc.v;
  }
  EXPECT_LT(steps, max_steps) << "no steady state";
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

// Every solver of the build with its defaults, and implicit_pressure with its implicit momentum
// scheme ("implicit_pressure_implicit_scheme"), the one meant for viscous-dominated steps.
std::vector<std::string> variants() {
  std::vector<std::string> v = hsdpm::test::gas_solver_names();
  v.push_back("implicit_pressure_implicit_scheme");
  return v;
}

class GasPoiseuille : public ::testing::TestWithParam<std::string> {
 protected:
  bool implicit_scheme() const { return GetParam() == "implicit_pressure_implicit_scheme"; }
  const hsdpm_model* model() const {
    return hsdpm::test::gas_solver_model(implicit_scheme() ? "implicit_pressure" : GetParam());
  }
  // The implicit schemes run at viscous number 5, where implicit_pressure's pressure-correction
  // iterations still converge in tens of iterations (docs/gas.md); implicit_pressure's default
  // semi_implicit scheme has explicit viscous terms and runs at 0.15, a stability number of 0.7
  // (the 4/3 (2 / dy^2 + 3 / dx^2) mu dt / rho of the faces next to a no-slip wall).
  double viscous_number() const { return GetParam() == "implicit_pressure" ? 0.15 : 5.0; }
  ChannelResult channel(unsigned nx, unsigned ny, const char* convection) const {
    const nlohmann::json scheme = implicit_scheme() ? nlohmann::json{{"momentum_scheme", "implicit"}}
                                                    : nlohmann::json::object();
    return run_channel(model(), scheme, nx, ny, convection, viscous_number());
  }
};

TEST_P(GasPoiseuille, DevelopedProfileWithinOnePercentAt20x40) {
  const ChannelResult r = channel(20, 40, "upwind");
  std::printf("20 x 40: max |v - v_exact| / v_max = %.3e after %d steps\n", r.max_error, r.steps);
  EXPECT_LT(r.max_error, 0.01);
}

TEST_P(GasPoiseuille, VanLeerConvectionGivesTheSameDevelopedProfile) {
  const ChannelResult r = channel(20, 40, "van_leer");
  std::printf("20 x 40 van Leer: max error %.3e after %d steps\n", r.max_error, r.steps);
  EXPECT_LT(r.max_error, 0.01);
}

// Observed order p = log2(e_h / e_{h/2}) on 5 x 10, 10 x 20, 20 x 40 (40 x 80 would take ~15 s,
// beyond the time budget of the unit tests). Expected 2; the band [1.8, 2.2] allows for the
// pre-asymptotic ratio of the coarsest pair (5 cells per width).
TEST_P(GasPoiseuille, ErrorFallsAtSecondOrderUnderRefinement) {
  const double e1 = channel(5, 10, "upwind").max_error;
  const double e2 = channel(10, 20, "upwind").max_error;
  const double e3 = channel(20, 40, "upwind").max_error;
  const double p12 = std::log2(e1 / e2), p23 = std::log2(e2 / e3);
  std::printf("errors %.4e %.4e %.4e; observed order %.3f %.3f\n", e1, e2, e3, p12, p23);
  EXPECT_GT(p12, 1.8);
  EXPECT_LT(p12, 2.2);
  EXPECT_GT(p23, 1.8);
  EXPECT_LT(p23, 2.2);
}

INSTANTIATE_TEST_SUITE_P(EverySolver, GasPoiseuille, ::testing::ValuesIn(variants()),
                         hsdpm::test::solver_param_name);

}  // namespace
