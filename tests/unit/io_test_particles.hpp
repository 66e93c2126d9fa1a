// The particles the output tests write (test_vtk.cpp, test_hdf5_snapshots.cpp): three of different
// sizes, with x = 0, 0.1, 0.2 m, y = 0.2 m, vx = 1 m/s, vy = 0, -1, -2 m/s and a spin of 3 rad/s.
#pragma once

#include "hsdpm/particles/particles.hpp"

inline hsdpm::Particles three_particles() {
  hsdpm::Particles p;
  p.resize(3);
  for (size_t i = 0; i < 3; ++i) {
    p.set_size(i, 0.001 * static_cast<double>(i + 1), 2500.0);
    p.r[0][i] = 0.1 * static_cast<double>(i);
    p.r[1][i] = 0.2;
    p.v[0][i] = 1.0;
    p.v[1][i] = -static_cast<double>(i);
    p.w[0][i] = 3.0;
  }
  return p;
}
