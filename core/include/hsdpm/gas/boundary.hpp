// hsdpm/gas/boundary.hpp - the gas boundary conditions of a case: bottom inflow and the ABI struct.
//
// Inflow through the bottom plate: a background superficial velocity, replaced over each jet's x
// range by the jet's velocity. Each is a number or a table [[t, u], ...] interpolated linearly in
// time, its first value held before the first time and its last value after the last.
//
// Jets on the grid (area weighting): the superficial velocity of bottom face i (cell i's south face,
// spanning [x_i, x_i + dx]) is the length-weighted mean over the face,
//   u_i = (u_bg (dx - sum_j L_ij) + sum_j u_jet,j L_ij) / dx,  L_ij = |[x_i, x_i + dx] & [x0_j, x1_j]|,
// so that the inflow rate of every jet (u_jet (x1 - x0) per unit depth) is exact on any grid. A face
// that a jet covers completely gets the jet's velocity exactly; when the jet's edges lie on face
// edges this is the same as taking the faces whose centres lie inside [x0, x1]. A jet narrower than a
// cell raises its face's velocity by its share of the face. docs/gas-runs.md says the same.
#pragma once

#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "hsdpm/abi/hsdpm_gas_solver.h"
#include "hsdpm/gas/fields.hpp"
#include "hsdpm/gas/grid.hpp"

namespace hsdpm::gas {

// A value over time: constant, or piecewise linear through points (t_k, u_k) with t_k increasing.
class TimeTable {
 public:
  TimeTable() = default;
  explicit TimeTable(double constant) : points_{{0.0, constant}} {}
  explicit TimeTable(std::vector<std::pair<double, double>> points);  // throws std::invalid_argument
  // A number or [[t, u], ...] (validated by the case schema and check_case).
  static TimeTable from_json(const nlohmann::json& value);

  // Linear interpolation; the first value before the first time, the last after the last.
  double at(double t) const;

 private:
  std::vector<std::pair<double, double>> points_{{0.0, 0.0}};
};

struct Jet {
  double x0 = 0.0, x1 = 0.0;  // extent along the bottom [m]
  TimeTable velocity;         // superficial velocity through the nozzle [m s^-1]
};

struct Inlet {
  TimeTable background;  // superficial velocity outside the jets [m s^-1]
  std::vector<Jet> jets;

  // gas.inlet of a resolved case ({"velocity": ..., "jets": [...]}).
  static Inlet from_json(const nlohmann::json& inlet);
};

// The superficial inflow velocity of each bottom face i = 0 .. nx-1 at time t (area weighting, above).
std::vector<double> inlet_velocity_at(double t, const GasGrid& grid, const Inlet& inlet);

// The boundary conditions handed to the solver; owns the inflow array the ABI struct points into.
class GasBoundary {
 public:
  GasBoundary(const GasGrid& grid, GasProperties props, Inlet inlet);

  // Sets the inflow to its value at time t (the end of the step being taken) and returns the ABI
  // struct; its pointer stays valid until the next call or the GasBoundary's end.
  const hsdpm_gas_boundary& at(double t);
  const std::vector<double>& inlet_v() const { return inlet_v_; }
  const GasProperties& properties() const { return props_; }

 private:
  const GasGrid& grid_;
  GasProperties props_;
  Inlet inlet_;
  std::vector<double> inlet_v_;
  hsdpm_gas_boundary abi_{};
};

}  // namespace hsdpm::gas
