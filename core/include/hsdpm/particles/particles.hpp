// hsdpm/particles/particles.hpp - particle storage, structure of arrays.
//
// Spheres (V = pi d^3 / 6, I = 2/5 m R^2) whose centres move in a plane: kDim position and velocity
// components, kSpin angular-velocity components (1 in 2D: the z component; 3 in 3D). Every
// per-particle loop of the core runs over these contiguous arrays; the index of a particle never
// changes during a run.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace hsdpm {

constexpr int kDim = 2;
constexpr int kSpin = kDim == 2 ? 1 : 3;

struct Particles {
  std::array<std::vector<double>, kDim> r;   // centre position                     [m]
  std::array<std::vector<double>, kDim> v;   // centre velocity                     [m s^-1]
  std::array<std::vector<double>, kSpin> w;  // angular velocity (2D: about z)      [rad s^-1]
  std::vector<double> d;                     // diameter                            [m]
  std::vector<double> radius;                // d / 2                               [m]
  std::vector<double> mass;                  // rho_p pi d^3 / 6                    [kg]
  std::vector<double> inv_mass;              // 1 / mass                            [kg^-1]
  std::vector<double> inv_inertia;           // 1 / (2/5 m R^2)                     [kg^-1 m^-2]
  std::vector<double> t_local;               // time within the step the stored position is at [s]
  std::vector<double> t_last_collision;      // simulated time of the last collision (-inf: none) [s]
  std::vector<uint64_t> collisions;          // collisions so far (particle-particle and wall)

  size_t size() const { return d.size(); }

  // Resizes every array; new particles are at the origin, at rest, with no diameter yet.
  void resize(size_t n);
  // Sets diameter, radius, mass, inverse mass and inverse inertia of particle i.
  void set_size(size_t i, double diameter, double density);

  double largest_diameter() const;
  double kinetic_energy_translational() const;  // sum 1/2 m |v|^2  [J]
  double kinetic_energy_rotational() const;     // sum 1/2 I |w|^2  [J]
  std::array<double, kDim> momentum() const;    // sum m v          [kg m s^-1]
  // <|v - v_mean|^2> / kDim with the number-averaged mean velocity [m^2 s^-2]
  double granular_temperature() const;
};

}  // namespace hsdpm
