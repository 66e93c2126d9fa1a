// Checks, for each gas solver (implicit_pressure, kinsol), that it keeps gas at rest in a closed
// column (no inflow, prescribed pressure on top) in its discrete hydrostatic balance,
// dp/dy = -rho_g g on every face (the face density is the mean of the two cells; p_out holds at
// the outlet plane y = H), and that gas started at a uniform pressure relaxes to that balance. At
// rest the balance is exact up to round-off: p is ~1e5 Pa with a unit round-off of ~1e-11 Pa, the
// face pressure difference ~0.1 Pa, so the relative round-off of dp/dy is ~1e-10 (more where the
// initial profile accumulates it down the column); the bound is 1e-8. The velocity that this
// round-off force e rho g can drive in the 0.05 s simulated is at most e g t ~ 1e-10 * 9.81 * 0.05
// = 5e-11 m/s; the bound is 1e-9 m/s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gas_harness.hpp"
#include "gas_solvers.hpp"

namespace {

using hsdpm::test::GasCase;
using hsdpm::test::GasSolverHandle;

constexpr double kG = 9.81;

// Discrete hydrostatic profile: p_out holds at the outlet plane y = H, half a cell above the top
// row, so p_top - p_out = a' (p_top + p_out) with a' = g (dy / 2) M / (2 R T) (the trapezoidal
// half-cell balance of the top face, whose ghost pressure is 2 p_out - p_top); below,
// p_{j-1} - p_j = a (p_{j-1} + p_j), a = g dy M / (2 R T).
void hydrostatic(GasCase& gc) {
  const double a = kG * gc.grid.dy * gc.drho_dp() / 2.0, half = a / 2.0;
  const double p_out = gc.boundary.outlet_pressure;
  for (int i = -1; i <= gc.nx(); ++i) {
    double p = p_out * (1.0 + half) / (1.0 - half);
    gc.p[gc.c(i, gc.ny() - 1)] = p;
    gc.p[gc.c(i, gc.ny())] = 2.0 * p_out - p;
    for (int j = gc.ny() - 2; j >= -1; --j) {
      p *= (1.0 + a) / (1.0 - a);
      gc.p[gc.c(i, j)] = p;
    }
  }
  for (size_t k = 0; k < gc.p.size(); ++k) gc.rho_g[k] = gc.drho_dp() * gc.p[k];
}

// Max over faces of |dp/dy + rho_f g| / (rho_f g); the top face over the half cell to the outlet
// plane, (p_out - p_top) / (dy / 2) against the mean of rho_top and rho(p_out).
double hydrostatic_error(const GasCase& gc) {
  double worst = 0.0;
  const double p_out = gc.boundary.outlet_pressure;
  for (int i = 0; i < gc.nx(); ++i)
    for (int j = 1; j <= gc.ny(); ++j) {
      const bool top = j == gc.ny();
      const double p_below = gc.p[gc.c(i, j - 1)];
      const double p_above = top ? p_out : gc.p[gc.c(i, j)];
      const double h = top ? 0.5 * gc.grid.dy : gc.grid.dy;
      const double rho_f = 0.5 * (gc.drho_dp() * p_below + gc.drho_dp() * p_above);
      const double dpdy = (p_above - p_below) / h;
      worst = std::max(worst, std::fabs(dpdy + rho_f * kG) / (rho_f * kG));
    }
  return worst;
}

double max_speed(const GasCase& gc) {
  double m = 0.0;
  for (double x : gc.u) m = std::max(m, std::fabs(x));
  for (double x : gc.v) m = std::max(m, std::fabs(x));
  return m;
}

void stays_at_rest(const hsdpm_model* model, double eps, unsigned walls) {
  GasCase gc(3, 30, 0.03, 0.3);
  gc.boundary.walls = walls;
  gc.set_eps(eps);
  hydrostatic(gc);
  const std::vector<double> p0 = gc.p;
  GasSolverHandle solver(model, hsdpm::test::params_with(model));
  ASSERT_EQ(solver.setup(gc), HSDPM_OK);
  for (int step = 0; step < 50; ++step)
    ASSERT_EQ(solver.advance(gc, step * 1e-3, 1e-3), HSDPM_OK) << solver.last_message();
  double dp = 0.0;
  for (int j = 0; j < gc.ny(); ++j)
    for (int i = 0; i < gc.nx(); ++i)
      dp = std::max(dp, std::fabs(gc.p[gc.c(i, j)] - p0[gc.c(i, j)]) / p0[gc.c(i, j)]);
  std::printf("eps %.2f: max |u|,|v| %.2e m/s, max relative p change %.2e, hydrostatic error %.2e\n",
              eps, max_speed(gc), dp, hydrostatic_error(gc));
  EXPECT_LT(max_speed(gc), 1e-9);
  EXPECT_LT(dp, 1e-14);
  EXPECT_LT(hydrostatic_error(gc), 1e-8);
}

class GasHydrostatics : public ::testing::TestWithParam<std::string> {
 protected:
  const hsdpm_model* model() const { return hsdpm::test::gas_solver_model(GetParam()); }
};

TEST_P(GasHydrostatics, GasAtRestStaysAtRestNoSlip) {
  stays_at_rest(model(), 1.0, HSDPM_GAS_WALL_NO_SLIP);
}
TEST_P(GasHydrostatics, GasAtRestInAPackedBedStaysAtRest) {
  stays_at_rest(model(), 0.4, HSDPM_GAS_WALL_FREE_SLIP);
}

// From a uniform pressure (no hydrostatic head) the column must settle into the balance; backward
// Euler damps the acoustic transient. After 2 s (about 2000 acoustic crossings of the 0.3 m
// column) the residual imbalance must be below 1e-6 of rho g and the gas at rest to 1e-6 m/s.
// The step tolerance is 1e-10 here: a relative cell mass residual r leaves a pressure error of up
// to r p = 1e-3 Pa at the default 1e-8, about 1% of the 0.12 Pa hydrostatic head of one cell.
//
// What is left moving after 2 s (~4e-7 m/s) is not a defect but the slowest mode of the start-up:
// a circulation across the 3-cell width, v = (a, -2a, a) (zero net flux in a row, which the
// pressure enforces), which only viscosity damps. For that mode the discrete no-slip Laplacian
// (ghost v = -v) gives mu L v = -(11/3) mu / dx^2 v, so it decays with tau = 3 rho dx^2 / (11 mu)
// = 1.82 s, per backward-Euler step by 1 / (1 + dt / tau), per semi-implicit step (viscous stress
// explicit) by 1 - dt / tau: over 100 steps the two differ by 0.3%, which the test resolves. The test checks that decay of the
// centre column's v at mid-height between t = 1 s and 2 s to 1%: the mode is not exactly
// one-dimensional (its vertical closure over the 0.3 m height adds (pi / 0.3)^2 / 3.7e4 = 0.3% to
// the decay rate) and rho_g varies by 4e-5 over the column.
TEST_P(GasHydrostatics, UniformStartRelaxesToHydrostaticBalance) {
  GasCase gc(3, 30, 0.03, 0.3);
  GasSolverHandle solver(model(), hsdpm::test::params_with(model(), {{"tolerance", 1e-10}, {"max_iterations", 200}}));
  ASSERT_EQ(solver.setup(gc), HSDPM_OK);
  const double initial = hydrostatic_error(gc);
  const double dt = 1e-2;
  double v_at_1s = 0.0;
  for (int step = 0; step < 200; ++step) {
    hsdpm_gas_step_report rep{};
    ASSERT_EQ(solver.advance(gc, step * dt, dt, &rep), HSDPM_OK)
        << "step " << step << " residual " << rep.mass_residual;
    if (step + 1 == 100) v_at_1s = gc.v[gc.fy(1, 15)];
  }
  const double v_at_2s = gc.v[gc.fy(1, 15)];
  const double tau = 3.0 * gc.rho_g[gc.c(1, 15)] * gc.grid.dx * gc.grid.dx / (11.0 * gc.boundary.viscosity);
  // Backward Euler (kinsol) damps the mode by 1 / (1 + dt / tau) per step; implicit_pressure's
  // default semi_implicit scheme, with the viscous stress explicit, by 1 - dt / tau.
  const double expected = GetParam() == "implicit_pressure" ? std::pow(1.0 - dt / tau, 100.0)
                                                            : std::pow(1.0 + dt / tau, -100.0);
  std::printf("relaxation: hydrostatic error %.2e -> %.2e, max speed %.2e m/s; circulation decay "
              "over 1 s %.4f, viscous mode (tau %.3f s) %.4f\n",
              initial, hydrostatic_error(gc), max_speed(gc), v_at_2s / v_at_1s, tau, expected);
  EXPECT_GT(initial, 0.5);
  EXPECT_LT(hydrostatic_error(gc), 1e-6);
  EXPECT_LT(max_speed(gc), 1e-6);
  EXPECT_NEAR(v_at_2s / v_at_1s, expected, 0.01 * expected);
  EXPECT_LT(gc.v[gc.fy(0, 15)] * v_at_2s, 0.0);  // the side columns move against the centre
}

INSTANTIATE_TEST_SUITE_P(EverySolver, GasHydrostatics,
                         ::testing::ValuesIn(hsdpm::test::gas_solver_names()),
                         hsdpm::test::solver_param_name);

}  // namespace
