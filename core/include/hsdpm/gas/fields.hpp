// hsdpm/gas/fields.hpp - the gas fields and coupling arrays owned by the core, and the gas properties.
//
// GasFields owns every array a gas solver reads or writes, in the ABI layout of grid.hpp: cell arrays
// p, rho_g, eps, eps_old (ghosts included), x-face u, y-face v, and the coupling arrays k_x, s_x
// (x-faces) and k_y, s_y (y-faces). The abi() functions fill the ABI structs with pointers into
// these arrays; the pointers stay valid while the GasFields lives and is not resized.
#pragma once

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "hsdpm/abi/hsdpm_gas_solver.h"
#include "hsdpm/gas/grid.hpp"

namespace hsdpm::gas {

// The universal gas constant R [J mol^-1 K^-1] (CODATA 2018, exact).
constexpr double kGasConstant = 8.314462618;

// Gas properties and the parts of the boundary conditions that do not vary in time.
struct GasProperties {
  double viscosity = 1.8e-5;         // mu_g [Pa s]
  double molar_mass = 0.028965;      // M [kg mol^-1]
  double temperature = 293.15;       // T [K]
  double outlet_pressure = 101325.0; // absolute pressure at the top, y = y0 + height [Pa]
  uint32_t walls = HSDPM_GAS_WALL_NO_SLIP;  // HSDPM_GAS_WALL_*
  double gravity[2] = {0.0, -9.81};  // [m s^-2]

  // Ideal gas: rho = p M / (R T) [kg m^-3].
  double density(double p) const { return p * molar_mass / (kGasConstant * temperature); }
};

// gas.viscosity, molar_mass, temperature, outlet_pressure, walls and the case's gravity.
GasProperties gas_properties_from_case(const nlohmann::json& resolved_case);

struct GasFields {
  explicit GasFields(const GasGrid& grid);

  // Cells.
  std::vector<double> p;        // absolute pressure [Pa]
  std::vector<double> rho_g;    // gas density [kg m^-3]
  std::vector<double> eps;      // void fraction at t + dt [-]
  std::vector<double> eps_old;  // void fraction at t [-]
  // Faces.
  std::vector<double> u;  // interstitial velocity x, x-faces [m s^-1]
  std::vector<double> v;  // interstitial velocity y, y-faces [m s^-1]
  // Coupling (S_p = k u - s).
  std::vector<double> k_x, s_x;  // x-faces
  std::vector<double> k_y, s_y;  // y-faces

  hsdpm_gas_fields abi();
  hsdpm_gas_coupling coupling_abi() const;
};

// The initial state of a gas run: at rest (u = v = 0), coupling arrays 0, eps = eps_old = 1 in every
// cell, and the pressure hydrostatic from the outlet pressure at the top y_top = y0 + height down,
//   p(y) = p_out + rho_mean(y) |g_y| (y_top - y),
// where rho_mean(y) is the mean density of the gas column between y and y_top, taken trapezoidally
// from rho(p_out) and rho(p_1(y)) with p_1 = p_out + rho(p_out) |g_y| (y_top - y) (two evaluations
// of rho = p M / (R T)). This agrees with the exact isothermal profile p_out exp(M |g_y| (y_top - y)
// / (R T)) to third order in M g H / (R T) (relative error ~1e-14 for air in a 1 m bed). Every cell
// (ghosts too) gets p at its centre and rho_g = rho(p). gravity[0] does not enter.
void set_hydrostatic_at_rest(const GasGrid& grid, const GasProperties& props, GasFields& fields);

// Sets eps and eps_old of every cell (ghosts too) to a prescribed value or field (one value per
// cell in the ABI cell layout). Throws std::invalid_argument for a wrong length or a value outside
// (0, 1].
void set_void_fraction(const GasGrid& grid, GasFields& fields, double eps);
void set_void_fraction(const GasGrid& grid, GasFields& fields, const std::vector<double>& eps);

// The interior cells' values as the outputs report them (snapshots, io/vtk.hpp and
// io/hdf5_snapshots.hpp), one per cell in row order (x fastest, the bottom row first): the void
// fraction, the gauge pressure p - outlet_pressure [Pa], the gas density, and the interstitial gas
// velocity at the centre, each component the mean of the cell's two faces [m/s].
struct CellValues {
  std::vector<double> void_fraction, pressure, density, velocity_x, velocity_y;
};
CellValues interior_cell_values(const GasGrid& grid, const GasFields& fields, double outlet_pressure);

}  // namespace hsdpm::gas
