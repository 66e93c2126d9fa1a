// Checks the particle store on hand-made states: sphere mass and inertia from the diameter, the
// defaults of new particles, and the bulk quantities written to energy.csv (translational and
// rotational kinetic energy, momentum, granular temperature), because every energy and momentum
// conservation test downstream trusts these sums. Tolerances: each value is a handful of roundings
// of O(1) terms, so 1e-14 relative (about 50 ulp) leaves room for reordering only.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hsdpm/particles/particles.hpp"

namespace {

using hsdpm::Particles;

constexpr double kTol = 1e-14;

TEST(Particles, ResizeGivesParticlesAtRestWithNoCollisionYet) {
  Particles p;
  p.resize(3);
  ASSERT_EQ(p.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(p.r[0][i], 0.0);
    EXPECT_EQ(p.r[1][i], 0.0);
    EXPECT_EQ(p.v[0][i], 0.0);
    EXPECT_EQ(p.v[1][i], 0.0);
    EXPECT_EQ(p.w[0][i], 0.0);
    EXPECT_EQ(p.d[i], 0.0);
    EXPECT_EQ(p.inv_mass[i], 0.0);
    EXPECT_EQ(p.t_local[i], 0.0);
    EXPECT_EQ(p.t_last_collision[i], -std::numeric_limits<double>::infinity());
    EXPECT_EQ(p.collisions[i], 0u);
  }
  p.set_size(1, 0.004, 2500.0);
  p.r[0][1] = 0.5;
  p.resize(5);  // growing keeps what is there
  EXPECT_EQ(p.d[1], 0.004);
  EXPECT_EQ(p.r[0][1], 0.5);
  EXPECT_EQ(p.t_last_collision[4], -std::numeric_limits<double>::infinity());
  p.resize(0);
  EXPECT_EQ(p.size(), 0u);
  EXPECT_EQ(p.largest_diameter(), 0.0);
  EXPECT_EQ(p.granular_temperature(), 0.0);
  EXPECT_EQ(p.kinetic_energy_translational(), 0.0);
}

TEST(Particles, SetSizeGivesSphereMassAndInertia) {
  Particles p;
  p.resize(1);
  const double d = 0.004, rho = 2500.0;
  p.set_size(0, d, rho);
  const double m = rho * M_PI * d * d * d / 6.0;  // 8.37758e-5 kg
  const double inertia = 0.4 * m * (d / 2) * (d / 2);
  EXPECT_EQ(p.d[0], d);
  EXPECT_EQ(p.radius[0], d / 2);
  EXPECT_NEAR(p.mass[0], m, kTol * m);
  EXPECT_NEAR(p.inv_mass[0] * m, 1.0, kTol);
  EXPECT_NEAR(p.inv_inertia[0] * inertia, 1.0, kTol);
}

TEST(Particles, EnergiesAndMomentumOfAHandMadeState) {
  Particles p;
  p.resize(2);
  p.set_size(0, 0.004, 2500.0);
  p.set_size(1, 0.002, 2500.0);
  p.v[0] = {1.0, -3.0};
  p.v[1] = {2.0, 0.5};
  p.w[0] = {100.0, -40.0};
  const double m0 = p.mass[0], m1 = p.mass[1];
  const double i0 = 0.4 * m0 * 0.002 * 0.002, i1 = 0.4 * m1 * 0.001 * 0.001;
  const double e_t = 0.5 * m0 * (1.0 + 4.0) + 0.5 * m1 * (9.0 + 0.25);
  const double e_r = 0.5 * i0 * 100.0 * 100.0 + 0.5 * i1 * 40.0 * 40.0;
  EXPECT_NEAR(p.kinetic_energy_translational(), e_t, kTol * e_t);
  EXPECT_NEAR(p.kinetic_energy_rotational(), e_r, kTol * e_r);
  const auto mom = p.momentum();
  EXPECT_NEAR(mom[0], m0 * 1.0 + m1 * -3.0, kTol * (m0 + 3 * m1));
  EXPECT_NEAR(mom[1], m0 * 2.0 + m1 * 0.5, kTol * (2 * m0 + m1));
  EXPECT_EQ(p.largest_diameter(), 0.004);
}

TEST(Particles, GranularTemperatureIgnoresTheMeanVelocity) {
  // Fluctuations (+-1, 0), (0, +-2) around a mean of (5, -7): <|v'|^2> = (1 + 1 + 4 + 4) / 4 = 2.5,
  // so T = 2.5 / 2 = 1.25 m^2/s^2, the same with or without the mean (number-averaged).
  Particles p;
  p.resize(4);
  for (size_t i = 0; i < 4; ++i) p.set_size(i, 0.001 * static_cast<double>(i + 1), 1000.0);
  const double vx[] = {1.0, -1.0, 0.0, 0.0};
  const double vy[] = {0.0, 0.0, 2.0, -2.0};
  for (size_t i = 0; i < 4; ++i) {
    p.v[0][i] = vx[i];
    p.v[1][i] = vy[i];
  }
  EXPECT_NEAR(p.granular_temperature(), 1.25, kTol);
  for (size_t i = 0; i < 4; ++i) {
    p.v[0][i] += 5.0;
    p.v[1][i] -= 7.0;
  }
  EXPECT_NEAR(p.granular_temperature(), 1.25, kTol * 50);  // the mean's roundings: |v| ~ 7
}

}  // namespace
