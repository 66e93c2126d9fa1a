// hsdpm/gas/probes.hpp - point probes of the gas fields (output.probes).
//
// Interpolation (docs/gas-runs.md): bilinear between the four nearest nodes of the quantity's own
// grid - cell centres for pressure and void fraction, x-face midpoints (x_i, yc_j) for
// gas_velocity_x, y-face midpoints (xc_i, y_j) for gas_velocity_y. Only interior nodes are used
// (ghost values are the solver's business and may hold anything): within half a cell of a boundary,
// where a position has interior nodes on one side only, the same bilinear formula extrapolates
// linearly from the two nearest interior rows or columns. So a field linear in x and y is reproduced
// exactly everywhere in the domain; with a single interior row (or column) the field is taken as
// constant across it.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hsdpm/gas/fields.hpp"
#include "hsdpm/gas/grid.hpp"

namespace hsdpm::gas {

enum class ProbeQuantity { pressure, void_fraction, gas_velocity_x, gas_velocity_y };

struct Probe {
  std::string name;
  ProbeQuantity quantity = ProbeQuantity::pressure;
  double x = 0.0, y = 0.0;  // [m]
};

// output.probes of a resolved case.
std::vector<Probe> probes_from_case(const nlohmann::json& resolved_case);

// Bilinear interpolation of a cell-centred array (pressure, void fraction) at (x, y).
double interpolate_cells(const GasGrid& grid, const std::vector<double>& a, double x, double y);
// Of an x-face array (u) and of a y-face array (v).
double interpolate_xfaces(const GasGrid& grid, const std::vector<double>& u, double x, double y);
double interpolate_yfaces(const GasGrid& grid, const std::vector<double>& v, double x, double y);

// The probe's value: gauge pressure p - outlet_pressure [Pa], void fraction [1], or an interstitial
// velocity component [m s^-1].
double sample(const GasGrid& grid, const GasFields& fields, const Probe& probe, double outlet_pressure);

}  // namespace hsdpm::gas
