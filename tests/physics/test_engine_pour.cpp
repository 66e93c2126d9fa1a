// A bed poured under gravity comes to rest (a `validation` test: it processes ~5e7 collisions).
// The slugging bed of the paper, without gas: resting contacts collide again after every gravity
// kick, the hard case of a hard-sphere model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "engine_bed.hpp"
#include "hsdpm/sdk/random.hpp"

using namespace engine_test;

TEST(Engine, PouredBedComesToRest) {
  // The slugging bed's particles (2400 x 4 mm, 2700 kg/m^3, e = 0.9, mu = 0.3) start on a loose
  // lattice in a 0.15 m wide box and fall under gravity (kick g dt per step, dt = 1e-4 s, as the
  // coupled model does). After 0.4 s the kinetic energy is below 1e-2 of its peak during the pour,
  // no particle is lost and nothing overlaps (the invariant checker runs every step). TC model
  // t_c = 1e-5 s. A bed wholly at rest would keep only the energy of one gravity kick,
  // ~N m (g dt)^2 / 2 ~ 1e-7 J against a peak of ~0.1 J, but 0.4 s after the pour a few surface
  // particles may still be bouncing, and how many is a matter of chance: over the lattice seeds
  // 3 to 7 the fraction left was 1.0e-5 to 8.3e-4 with the engine predicting every stale event
  // at once and 1.7e-5 to 1.4e-3 with the deferred predictions of 2026-12-21 (the same
  // distribution; one particle at 1 m/s is 8e-4 of the peak of 0.054 J).
  Bed s(0.15, 0.5, "wang_mason", {{"restitution", 0.9}, {"friction", 0.3}});
  s.settings.contact_duration = 1e-5;
  const double d = 0.004, spacing = 0.0045;
  const int per_row = static_cast<int>(0.15 / spacing);
  hsdpm::sdk::CounterRng rng(3, 0, 0);
  for (int i = 0; i < 2400; ++i) {
    const int row = i / per_row, col = i % per_row;
    s.add((col + 0.5) * spacing, 0.01 + row * spacing, 0.1 * (rng.uniform() - 0.5), 0.0, d);
  }
  auto& engine = s.start();
  const double dt = 1e-4;
  double peak = 0.0;
  uint64_t most_per_step = 0;
  for (int step = 0; step < 4000; ++step) {
    for (size_t i = 0; i < s.p.size(); ++i) s.p.v[1][i] -= 9.81 * dt;
    engine.advance(dt);
    peak = std::max(peak, s.kinetic());
  }
  most_per_step = engine.counters().max_collisions_per_particle_step;
  RecordProperty("max_collisions_per_particle_step", std::to_string(most_per_step));
  RecordProperty("tc_fraction", std::to_string(double(engine.counters().tc_elastic) /
                                                (engine.counters().collisions_particle_particle +
                                                 engine.counters().collisions_particle_wall)));
  RecordProperty("kinetic_over_peak", std::to_string(s.kinetic() / peak));
  EXPECT_LT(s.kinetic(), 1e-2 * peak);
  EXPECT_EQ(s.p.size(), 2400u);
  double top = 0.0;
  for (size_t i = 0; i < s.p.size(); ++i) top = std::max(top, s.p.r[1][i]);
  EXPECT_LT(top, 2400 * M_PI * d * d / 4 / 0.15 / 0.75 + 0.02) << "the bed settled to a dense layer";
  // Measured: ~1300 collisions of one particle in one step once the bed rests (the gravity kick
  // of every step runs through the resting contacts); bounded well below the 10,000 guard.
  EXPECT_LT(most_per_step, 5000u) << "collisions per particle per step stay bounded";
}
