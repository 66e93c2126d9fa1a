// Checks that the implicit_pressure gas solver keeps gas at rest in a closed column (no inflow,
// prescribed pressure on top) in its discrete hydrostatic balance, dp/dy = -rho_g g on every face
// (the face density is the mean of the two cells, the top ghost at p_out), and that gas started at
// a uniform pressure relaxes to that balance. At rest the balance is exact up to round-off: p is
// ~1e5 Pa with a unit round-off of ~1e-11 Pa, the face pressure difference ~0.1 Pa, so the
// relative round-off of dp/dy is ~1e-10 (more where the initial profile accumulates it down the
// column); the bound is 1e-8. The velocity that this round-off force e rho g can drive in the
// 0.05 s simulated is at most e g t ~ 1e-10 * 9.81 * 0.05 = 5e-11 m/s; the bound is 1e-9 m/s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "gas_harness.hpp"
#include "gas_solver/implicit_pressure/implicit_pressure.hpp"

namespace {

using hsdpm::gas_implicit::ImplicitPressure;
using hsdpm::test::GasCase;
using hsdpm::test::GasSolverHandle;

constexpr double kG = 9.81;

// Discrete hydrostatic profile: p_{j-1} - p_j = a (p_{j-1} + p_j), a = g dy M / (2 R T), from the
// top ghost cell at p_out down.
void hydrostatic(GasCase& gc) {
  const double a = kG * gc.grid.dy * gc.drho_dp() / 2.0;
  for (int i = -1; i <= gc.nx(); ++i) {
    double p = gc.boundary.outlet_pressure;
    gc.p[gc.c(i, gc.ny())] = p;
    for (int j = gc.ny() - 1; j >= -1; --j) {
      p *= (1.0 + a) / (1.0 - a);
      gc.p[gc.c(i, j)] = p;
    }
  }
  for (size_t k = 0; k < gc.p.size(); ++k) gc.rho_g[k] = gc.drho_dp() * gc.p[k];
}

// Max over faces of |dp/dy + rho_f g| / (rho_f g), the top face against the ghost at p_out.
double hydrostatic_error(const GasCase& gc) {
  double worst = 0.0;
  for (int i = 0; i < gc.nx(); ++i)
    for (int j = 1; j <= gc.ny(); ++j) {
      const double p_above = j == gc.ny() ? gc.boundary.outlet_pressure : gc.p[gc.c(i, j)];
      const double rho_above = gc.drho_dp() * p_above;
      const double rho_f = 0.5 * (gc.rho_g[gc.c(i, j - 1)] + rho_above);
      const double dpdy = (p_above - gc.p[gc.c(i, j - 1)]) / gc.grid.dy;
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

void stays_at_rest(double eps, unsigned walls) {
  GasCase gc(3, 30, 0.03, 0.3);
  gc.boundary.walls = walls;
  gc.set_eps(eps);
  hydrostatic(gc);
  const std::vector<double> p0 = gc.p;
  const auto* model = hsdpm::sdk::model_descriptor<ImplicitPressure>();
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

TEST(GasHydrostatics, GasAtRestStaysAtRestNoSlip) { stays_at_rest(1.0, HSDPM_GAS_WALL_NO_SLIP); }
TEST(GasHydrostatics, GasAtRestInAPackedBedStaysAtRest) {
  stays_at_rest(0.4, HSDPM_GAS_WALL_FREE_SLIP);
}

// From a uniform pressure (no hydrostatic head) the column must settle into the balance; backward
// Euler damps the acoustic transient. After 2 s (about 2000 acoustic crossings of the 0.3 m
// column) the residual imbalance must be below 1e-6 of rho g and the gas at rest to 1e-6 m/s
// (observed: 7e-9 and 4e-7 m/s; the origin of the 4e-7 m/s residual motion is not yet analysed).
// The step tolerance is 1e-10 here: a relative cell mass residual r leaves a pressure error of up
// to r p = 1e-3 Pa at the default 1e-8, about 1% of the 0.12 Pa hydrostatic head of one cell.
TEST(GasHydrostatics, UniformStartRelaxesToHydrostaticBalance) {
  GasCase gc(3, 30, 0.03, 0.3);
  const auto* model = hsdpm::sdk::model_descriptor<ImplicitPressure>();
  GasSolverHandle solver(model, hsdpm::test::params_with(model, {{"tolerance", 1e-10}, {"max_iterations", 200}}));
  ASSERT_EQ(solver.setup(gc), HSDPM_OK);
  const double initial = hydrostatic_error(gc);
  for (int step = 0; step < 200; ++step)
    {
      hsdpm_gas_step_report rep{};
      ASSERT_EQ(solver.advance(gc, step * 1e-2, 1e-2, &rep), HSDPM_OK) << "step " << step << " residual " << rep.mass_residual;
    }
  std::printf("relaxation: hydrostatic error %.2e -> %.2e, max speed %.2e m/s\n", initial,
              hydrostatic_error(gc), max_speed(gc));
  EXPECT_GT(initial, 0.5);
  EXPECT_LT(hydrostatic_error(gc), 1e-6);
  EXPECT_LT(max_speed(gc), 1e-6);
}

}  // namespace
