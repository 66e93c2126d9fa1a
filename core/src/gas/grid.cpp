// grid.cpp - the core's staggered gas grid (see grid.hpp).
#include "hsdpm/gas/grid.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "hsdpm/error.hpp"

namespace hsdpm::gas {

GasGrid::GasGrid(uint32_t nx, uint32_t ny, double width, double height, double depth, double x0, double y0)
    : nx_(nx), ny_(ny), dx_(0), dy_(0), x0_(x0), y0_(y0), depth_(depth) {
  if (nx == 0 || ny == 0) throw std::invalid_argument("GasGrid: nx and ny must be >= 1");
  if (!(width > 0) || !(height > 0) || !(depth > 0) || !std::isfinite(width) || !std::isfinite(height) ||
      !std::isfinite(depth))
    throw std::invalid_argument("GasGrid: width, height and depth must be finite and > 0");
  dx_ = width / nx;
  dy_ = height / ny;
}

hsdpm_gas_grid GasGrid::abi() const {
  hsdpm_gas_grid g{};
  g.hdr = HSDPM_HEADER_INIT(hsdpm_gas_grid, HSDPM_TYPE_GAS_GRID);
  g.nx = nx_;
  g.ny = ny_;
  g.dx = dx_;
  g.dy = dy_;
  g.x0 = x0_;
  g.y0 = y0_;
  g.depth = depth_;
  return g;
}

double case_depth(const nlohmann::json& resolved_case, double largest_diameter) {
  const nlohmann::json depth = resolved_case.at("domain").value("depth", nlohmann::json());
  if (depth.is_number()) return depth.get<double>();
  return largest_diameter > 0 ? largest_diameter : kParticleFreeDepth;
}

GasGrid grid_from_case(const nlohmann::json& resolved_case, double largest_diameter) {
  const nlohmann::json gas = resolved_case.value("gas", nlohmann::json());
  if (!gas.is_object()) throw InputError("gas: the case has no gas phase (gas is null)");
  const nlohmann::json& domain = resolved_case.at("domain");
  const nlohmann::json& cells = gas.at("cells");
  return GasGrid(cells.at(0).get<uint32_t>(), cells.at(1).get<uint32_t>(), domain.at("width").get<double>(),
                 domain.at("height").get<double>(), case_depth(resolved_case, largest_diameter));
}

}  // namespace hsdpm::gas
