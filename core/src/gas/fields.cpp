// fields.cpp - gas fields, properties and the hydrostatic initial state (see fields.hpp).
#include "hsdpm/gas/fields.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>

namespace hsdpm::gas {

GasProperties gas_properties_from_case(const nlohmann::json& resolved_case) {
  const nlohmann::json& gas = resolved_case.at("gas");
  GasProperties props;
  props.viscosity = gas.at("viscosity").get<double>();
  props.molar_mass = gas.at("molar_mass").get<double>();
  props.temperature = gas.at("temperature").get<double>();
  props.outlet_pressure = gas.at("outlet_pressure").get<double>();
  const std::string walls = gas.at("walls").get<std::string>();
  if (walls == "no_slip") props.walls = HSDPM_GAS_WALL_NO_SLIP;
  else if (walls == "free_slip") props.walls = HSDPM_GAS_WALL_FREE_SLIP;
  else throw std::invalid_argument("gas.walls: unknown value '" + walls + "'");
  const nlohmann::json gravity = resolved_case.value("gravity", nlohmann::json::array({0.0, -9.81}));
  props.gravity[0] = gravity.at(0).get<double>();
  props.gravity[1] = gravity.at(1).get<double>();
  return props;
}

GasFields::GasFields(const GasGrid& grid)
    : p(grid.n_cells(), 0.0),
      rho_g(grid.n_cells(), 0.0),
      eps(grid.n_cells(), 1.0),
      eps_old(grid.n_cells(), 1.0),
      u(grid.n_xfaces(), 0.0),
      v(grid.n_yfaces(), 0.0),
      k_x(grid.n_xfaces(), 0.0),
      s_x(grid.n_xfaces(), 0.0),
      k_y(grid.n_yfaces(), 0.0),
      s_y(grid.n_yfaces(), 0.0) {}

hsdpm_gas_fields GasFields::abi() {
  hsdpm_gas_fields f{};
  f.hdr = HSDPM_HEADER_INIT(hsdpm_gas_fields, HSDPM_TYPE_GAS_FIELDS);
  f.p = p.data();
  f.rho_g = rho_g.data();
  f.eps = eps.data();
  f.eps_old = eps_old.data();
  f.u = u.data();
  f.v = v.data();
  return f;
}

hsdpm_gas_coupling GasFields::coupling_abi() const {
  hsdpm_gas_coupling c{};
  c.hdr = HSDPM_HEADER_INIT(hsdpm_gas_coupling, HSDPM_TYPE_GAS_COUPLING);
  c.k_x = k_x.data();
  c.k_y = k_y.data();
  c.s_x = s_x.data();
  c.s_y = s_y.data();
  return c;
}

void set_hydrostatic_at_rest(const GasGrid& grid, const GasProperties& props, GasFields& fields) {
  const double g = std::fabs(props.gravity[1]);
  const double y_top = grid.y0() + grid.height();
  const double p_out = props.outlet_pressure;
  const double rho_out = props.density(p_out);
  for (int j = -1; j <= static_cast<int>(grid.ny()); ++j) {
    const double h = y_top - grid.yc(j);  // negative for the ghost row above the top
    const double p1 = p_out + rho_out * g * h;
    const double rho_mean = 0.5 * (rho_out + props.density(p1));
    const double p = p_out + rho_mean * g * h;
    for (int i = -1; i <= static_cast<int>(grid.nx()); ++i) {
      fields.p[grid.c(i, j)] = p;
      fields.rho_g[grid.c(i, j)] = props.density(p);
    }
  }
  std::fill(fields.u.begin(), fields.u.end(), 0.0);
  std::fill(fields.v.begin(), fields.v.end(), 0.0);
  for (auto* a : {&fields.k_x, &fields.s_x, &fields.k_y, &fields.s_y}) std::fill(a->begin(), a->end(), 0.0);
  set_void_fraction(grid, fields, 1.0);
}

void set_void_fraction(const GasGrid& grid, GasFields& fields, double eps) {
  set_void_fraction(grid, fields, std::vector<double>(grid.n_cells(), eps));
}

void set_void_fraction(const GasGrid& grid, GasFields& fields, const std::vector<double>& eps) {
  if (eps.size() != grid.n_cells())
    throw std::invalid_argument("void fraction: " + std::to_string(eps.size()) + " values for " +
                                std::to_string(grid.n_cells()) + " cells (ghosts included)");
  for (double e : eps)
    if (!(e > 0.0 && e <= 1.0))
      throw std::invalid_argument("void fraction: values must lie in (0, 1], got " + std::to_string(e));
  fields.eps = eps;
  fields.eps_old = eps;
}

CellValues interior_cell_values(const GasGrid& grid, const GasFields& fields, double outlet_pressure) {
  const int nx = static_cast<int>(grid.nx()), ny = static_cast<int>(grid.ny());
  const size_t cells = static_cast<size_t>(nx) * ny;
  CellValues out;
  for (auto* v : {&out.void_fraction, &out.pressure, &out.density, &out.velocity_x, &out.velocity_y}) v->resize(cells);
  size_t at = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i, ++at) {
      const size_t c = grid.c(i, j);
      out.void_fraction[at] = fields.eps[c];
      out.pressure[at] = fields.p[c] - outlet_pressure;
      out.density[at] = fields.rho_g[c];
      out.velocity_x[at] = 0.5 * (fields.u[grid.fx(i, j)] + fields.u[grid.fx(i + 1, j)]);
      out.velocity_y[at] = 0.5 * (fields.v[grid.fy(i, j)] + fields.v[grid.fy(i, j + 1)]);
    }
  return out;
}

}  // namespace hsdpm::gas
