// boundary.cpp - bottom inflow (background, jets, time tables) and the ABI boundary struct.
#include "hsdpm/gas/boundary.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hsdpm::gas {

TimeTable::TimeTable(std::vector<std::pair<double, double>> points) : points_(std::move(points)) {
  if (points_.empty()) throw std::invalid_argument("TimeTable: no points");
  for (size_t k = 1; k < points_.size(); ++k)
    if (!(points_[k].first > points_[k - 1].first))
      throw std::invalid_argument("TimeTable: times must increase");
}

TimeTable TimeTable::from_json(const nlohmann::json& value) {
  if (value.is_number()) return TimeTable(value.get<double>());
  std::vector<std::pair<double, double>> points;
  for (const auto& row : value) points.emplace_back(row.at(0).get<double>(), row.at(1).get<double>());
  return TimeTable(std::move(points));
}

double TimeTable::at(double t) const {
  if (t <= points_.front().first) return points_.front().second;
  if (t >= points_.back().first) return points_.back().second;
  // First point with time > t; t lies in [points_[k-1].first, points_[k].first).
  const auto it = std::upper_bound(points_.begin(), points_.end(), t,
                                   [](double x, const std::pair<double, double>& p) { return x < p.first; });
  const auto& [t1, u1] = *it;
  const auto& [t0, u0] = *(it - 1);
  const double w = (t - t0) / (t1 - t0);
  return u0 + w * (u1 - u0);
}

Inlet Inlet::from_json(const nlohmann::json& inlet) {
  Inlet result;
  result.background = TimeTable::from_json(inlet.value("velocity", nlohmann::json(0.0)));
  for (const auto& j : inlet.value("jets", nlohmann::json::array())) {
    Jet jet;
    jet.x0 = j.at("x").at(0).get<double>();
    jet.x1 = j.at("x").at(1).get<double>();
    jet.velocity = TimeTable::from_json(j.at("velocity"));
    result.jets.push_back(std::move(jet));
  }
  return result;
}

std::vector<double> inlet_velocity_at(double t, const GasGrid& grid, const Inlet& inlet) {
  const double background = inlet.background.at(t);
  std::vector<double> u(grid.nx(), background);
  for (const Jet& jet : inlet.jets) {
    const double u_jet = jet.velocity.at(t);
    for (int i = 0; i < static_cast<int>(grid.nx()); ++i) {
      const double a = grid.x_face(i), b = grid.x_face(i + 1);
      const double overlap = std::min(b, jet.x1) - std::max(a, jet.x0);
      if (overlap <= 0) continue;
      if (overlap >= b - a) {
        u[i] = u_jet;  // exact, not background + (u_jet - background) * 1
      } else {
        u[i] += (u_jet - background) * overlap / grid.dx();
      }
    }
  }
  return u;
}

GasBoundary::GasBoundary(const GasGrid& grid, GasProperties props, Inlet inlet)
    : grid_(grid), props_(props), inlet_(std::move(inlet)), inlet_v_(grid.nx(), 0.0) {
  abi_.hdr = HSDPM_HEADER_INIT(hsdpm_gas_boundary, HSDPM_TYPE_GAS_BOUNDARY);
  abi_.walls = props_.walls;
  abi_.reserved0 = 0;
  abi_.inlet_v = inlet_v_.data();
  abi_.outlet_pressure = props_.outlet_pressure;
  abi_.viscosity = props_.viscosity;
  abi_.molar_mass = props_.molar_mass;
  abi_.temperature = props_.temperature;
  abi_.gravity[0] = props_.gravity[0];
  abi_.gravity[1] = props_.gravity[1];
}

const hsdpm_gas_boundary& GasBoundary::at(double t) {
  const std::vector<double> u = inlet_velocity_at(t, grid_, inlet_);
  std::copy(u.begin(), u.end(), inlet_v_.begin());
  abi_.inlet_v = inlet_v_.data();
  return abi_;
}

}  // namespace hsdpm::gas
