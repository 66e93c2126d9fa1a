// probes.cpp - interpolation of the gas fields to probe positions (see probes.hpp).
#include "hsdpm/gas/probes.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hsdpm::gas {

namespace {

// Along one direction with nodes at origin + k h, k = 0 .. n-1: the lower node k0 of the pair
// (k0, k0 + 1) used and the weight w of the upper node (outside [0, 1] when extrapolating). With a
// single node: k0 = 0, w = 0.
struct Stencil1D {
  int k0;
  double w;
};

Stencil1D stencil(double pos, double origin, double h, int n) {
  if (n < 2) return {0, 0.0};
  const double s = (pos - origin) / h;
  const int k0 = std::clamp(static_cast<int>(std::floor(s)), 0, n - 2);
  return {k0, s - k0};
}

// Bilinear from values at nodes (ix, jy) read through at(ix, jy).
template <class At>
double bilinear(const Stencil1D& sx, const Stencil1D& sy, int nx_nodes, int ny_nodes, At at) {
  const int i1 = nx_nodes < 2 ? sx.k0 : sx.k0 + 1;
  const int j1 = ny_nodes < 2 ? sy.k0 : sy.k0 + 1;
  const double a00 = at(sx.k0, sy.k0), a10 = at(i1, sy.k0);
  const double a01 = at(sx.k0, j1), a11 = at(i1, j1);
  const double lower = a00 + sx.w * (a10 - a00);
  const double upper = a01 + sx.w * (a11 - a01);
  return lower + sy.w * (upper - lower);
}

}  // namespace

std::vector<Probe> probes_from_case(const nlohmann::json& resolved_case) {
  std::vector<Probe> probes;
  const nlohmann::json output = resolved_case.value("output", nlohmann::json::object());
  for (const auto& p : output.value("probes", nlohmann::json::array())) {
    Probe probe;
    probe.name = p.at("name").get<std::string>();
    const std::string q = p.at("quantity").get<std::string>();
    if (q == "pressure") probe.quantity = ProbeQuantity::pressure;
    else if (q == "void_fraction") probe.quantity = ProbeQuantity::void_fraction;
    else if (q == "gas_velocity_x") probe.quantity = ProbeQuantity::gas_velocity_x;
    else if (q == "gas_velocity_y") probe.quantity = ProbeQuantity::gas_velocity_y;
    else throw std::invalid_argument("output.probes: unknown quantity '" + q + "'");
    probe.x = p.at("position").at(0).get<double>();
    probe.y = p.at("position").at(1).get<double>();
    probes.push_back(std::move(probe));
  }
  return probes;
}

double interpolate_cells(const GasGrid& grid, const std::vector<double>& a, double x, double y) {
  const int nx = static_cast<int>(grid.nx()), ny = static_cast<int>(grid.ny());
  const Stencil1D sx = stencil(x, grid.xc(0), grid.dx(), nx);
  const Stencil1D sy = stencil(y, grid.yc(0), grid.dy(), ny);
  return bilinear(sx, sy, nx, ny, [&](int i, int j) { return a[grid.c(i, j)]; });
}

double interpolate_xfaces(const GasGrid& grid, const std::vector<double>& u, double x, double y) {
  const int nx = static_cast<int>(grid.nx()) + 1, ny = static_cast<int>(grid.ny());
  const Stencil1D sx = stencil(x, grid.x_face(0), grid.dx(), nx);
  const Stencil1D sy = stencil(y, grid.yc(0), grid.dy(), ny);
  return bilinear(sx, sy, nx, ny, [&](int i, int j) { return u[grid.fx(i, j)]; });
}

double interpolate_yfaces(const GasGrid& grid, const std::vector<double>& v, double x, double y) {
  const int nx = static_cast<int>(grid.nx()), ny = static_cast<int>(grid.ny()) + 1;
  const Stencil1D sx = stencil(x, grid.xc(0), grid.dx(), nx);
  const Stencil1D sy = stencil(y, grid.y_face(0), grid.dy(), ny);
  return bilinear(sx, sy, nx, ny, [&](int i, int j) { return v[grid.fy(i, j)]; });
}

double sample(const GasGrid& grid, const GasFields& fields, const Probe& probe, double outlet_pressure) {
  switch (probe.quantity) {
    case ProbeQuantity::pressure:
      return interpolate_cells(grid, fields.p, probe.x, probe.y) - outlet_pressure;
    case ProbeQuantity::void_fraction:
      return interpolate_cells(grid, fields.eps, probe.x, probe.y);
    case ProbeQuantity::gas_velocity_x:
      return interpolate_xfaces(grid, fields.u, probe.x, probe.y);
    case ProbeQuantity::gas_velocity_y:
      return interpolate_yfaces(grid, fields.v, probe.x, probe.y);
  }
  return 0.0;
}

}  // namespace hsdpm::gas
