// plugins/gas_solver/common/mac_discretisation.cpp - the shared discrete gas equations (see
// mac_discretisation.hpp and docs/gas.md).
#include "gas_solver/common/mac_discretisation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace hsdpm::gas_common {

namespace {

using E = StencilSystem;
constexpr double third2 = 2.0 / 3.0;

inline double coupled(const double* a, int idx) { return a != nullptr ? a[idx] : 0.0; }

// The van Leer limiter psi(r) = (r + |r|) / (1 + |r|).
inline double van_leer(double r) { return (r + std::fabs(r)) / (1.0 + std::fabs(r)); }

// Deferred-correction flux of a limited face value: F (phi_face - phi_upwind), with phi_face =
// phi_U + psi(r) (phi_D - phi_U) / 2 and r = (phi_U - phi_UU) / (phi_D - phi_U).
inline double limited_correction(double flux, double up, double down, double upup) {
  const double delta = down - up;
  if (std::fabs(delta) < 1e-300) return 0.0;
  return flux * 0.5 * van_leer((up - upup) / delta) * delta;
}

}  // namespace

int integer_param(const sdk::json& params, const char* key) {
  const auto it = params.find(key);
  if (it == params.end() || !it->is_number())
    throw sdk::ParamError(std::string("/") + key + ": expected an integer");
  const double value = it->get<double>();
  if (value != std::floor(value))
    throw sdk::ParamError(std::string("/") + key + ": must be an integer, got " +
                          sdk::format_number(value));
  return static_cast<int>(std::max(-1e9, std::min(1e9, value)));
}

std::string choice_param(const sdk::json& params, const char* key,
                         std::initializer_list<const char*> allowed) {
  const auto it = params.find(key);
  if (it == params.end() || !it->is_string())
    throw sdk::ParamError(std::string("/") + key + ": expected a string");
  const std::string value = it->get<std::string>();
  std::string list;
  for (const char* a : allowed) {
    if (value == a) return value;
    list += std::string(list.empty() ? "" : ", ") + "\"" + a + "\"";
  }
  throw sdk::ParamError(std::string("/") + key + ": must be one of " + list + ", got \"" + value +
                        "\"");
}

void StencilSystem::build(int n, const std::vector<std::array<int, 5>>& columns) {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(5 * static_cast<size_t>(n));
  for (int r = 0; r < n; ++r)
    for (int k = 0; k < 5; ++k)
      if (columns[r][k] >= 0) triplets.emplace_back(r, columns[r][k], 0.0);
  a_.resize(n, n);
  a_.setFromTriplets(triplets.begin(), triplets.end());
  a_.makeCompressed();
  offset_.assign(5 * static_cast<size_t>(n), -1);
  for (int col = 0; col < n; ++col)
    for (int idx = a_.outerIndexPtr()[col]; idx < a_.outerIndexPtr()[col + 1]; ++idx) {
      const int row = a_.innerIndexPtr()[idx];
      for (int k = 0; k < 5; ++k)
        if (columns[row][k] == col) offset_[5 * row + k] = idx;
    }
  columns_ = columns;
  rhs.setZero(n);
  x.setZero(n);
}

void MacDiscretisation::setup(const hsdpm_gas_grid& grid, bool van_leer) {
  MacDiscretisation& w = *this;
  w.van_leer_on = van_leer;
  w.nx = static_cast<int>(grid.nx);
  w.ny = static_cast<int>(grid.ny);
  w.dx = grid.dx;
  w.dy = grid.dy;
  w.inv_dx_ = 1.0 / grid.dx;
  w.inv_dy_ = 1.0 / grid.dy;
  const size_t n_cells = static_cast<size_t>(nx + 2) * (ny + 2);
  const size_t n_fx = static_cast<size_t>(nx + 1) * (ny + 2);
  const size_t n_fy = static_cast<size_t>(nx + 2) * (ny + 1);
  for (auto* a : {&w.p, &w.er, &w.er_old, &w.eps, &w.eps_old}) a->assign(n_cells, 0.0);
  for (auto* a : {&w.u, &w.u_old, &w.d_u, &w.flux_x}) a->assign(n_fx, 0.0);
  for (auto* a : {&w.v, &w.v_old, &w.d_v, &w.flux_y}) a->assign(n_fy, 0.0);
  w.residual.assign(static_cast<size_t>(nx) * ny, 0.0);
  for (auto* a : {&w.b_u, &w.m_u}) a->assign(n_fx, 0.0);
  for (auto* a : {&w.b_v, &w.m_v}) a->assign(n_fy, 0.0);

  std::vector<std::array<int, 5>> cols;
  // x-momentum: interior x-faces.
  cols.assign(static_cast<size_t>(std::max(0, nx - 1)) * ny, {-1, -1, -1, -1, -1});
  for (int j = 0; j < ny; ++j)
    for (int i = 1; i < nx; ++i) {
      auto& r = cols[w.u_unknown(i, j)];
      r[E::P] = w.u_unknown(i, j);
      if (i > 1) r[E::W] = w.u_unknown(i - 1, j);
      if (i < nx - 1) r[E::E] = w.u_unknown(i + 1, j);
      if (j > 0) r[E::S] = w.u_unknown(i, j - 1);
      if (j < ny - 1) r[E::N] = w.u_unknown(i, j + 1);
    }
  w.mom_u.build(static_cast<int>(cols.size()), cols);
  // y-momentum: y-faces j = 1 .. ny.
  cols.assign(static_cast<size_t>(nx) * ny, {-1, -1, -1, -1, -1});
  for (int j = 1; j <= ny; ++j)
    for (int i = 0; i < nx; ++i) {
      auto& r = cols[w.v_unknown(i, j)];
      r[E::P] = w.v_unknown(i, j);
      if (i > 0) r[E::W] = w.v_unknown(i - 1, j);
      if (i < nx - 1) r[E::E] = w.v_unknown(i + 1, j);
      if (j > 1) r[E::S] = w.v_unknown(i, j - 1);
      if (j < ny) r[E::N] = w.v_unknown(i, j + 1);
    }
  w.mom_v.build(static_cast<int>(cols.size()), cols);
  // Pressure: interior cells.
  cols.assign(static_cast<size_t>(nx) * ny, {-1, -1, -1, -1, -1});
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      auto& r = cols[w.cell_unknown(i, j)];
      r[E::P] = w.cell_unknown(i, j);
      if (i > 0) r[E::W] = w.cell_unknown(i - 1, j);
      if (i < nx - 1) r[E::E] = w.cell_unknown(i + 1, j);
      if (j > 0) r[E::S] = w.cell_unknown(i, j - 1);
      if (j < ny - 1) r[E::N] = w.cell_unknown(i, j + 1);
    }
  w.pressure.build(static_cast<int>(cols.size()), cols);
}

void MacDiscretisation::check_same_grid(const hsdpm_gas_grid& grid) const {
  if (static_cast<int>(grid.nx) != nx || static_cast<int>(grid.ny) != ny || grid.dx != dx ||
      grid.dy != dy)
    throw sdk::ArgumentError("advance: the grid differs from the one given to setup()");
}

void MacDiscretisation::begin_step(double step, const hsdpm_gas_fields& fields,
                                   const hsdpm_gas_coupling& coupling_in,
                                   const hsdpm_gas_boundary& boundary) {
  MacDiscretisation& w = *this;
  mu = boundary.viscosity;
  p_out = boundary.outlet_pressure;
  if (!(mu >= 0.0) || !std::isfinite(mu))
    throw sdk::ArgumentError("gas boundary: viscosity must be >= 0 Pa s, got " +
                             sdk::format_number(mu));
  if (!(boundary.molar_mass > 0.0) || !(boundary.temperature > 0.0))
    throw sdk::ArgumentError("gas boundary: molar_mass and temperature must be > 0");
  if (!(p_out > 0.0) || !std::isfinite(p_out))
    throw sdk::ArgumentError("gas boundary: outlet_pressure must be > 0 Pa, got " +
                             sdk::format_number(p_out));
  if (boundary.walls != HSDPM_GAS_WALL_NO_SLIP && boundary.walls != HSDPM_GAS_WALL_FREE_SLIP)
    throw sdk::ArgumentError("gas boundary: walls must be HSDPM_GAS_WALL_NO_SLIP or _FREE_SLIP");
  no_slip = boundary.walls == HSDPM_GAS_WALL_NO_SLIP;
  dt = step;
  beta = boundary.molar_mass / (kGasConstant * boundary.temperature);
  gx = boundary.gravity[0];
  gy = boundary.gravity[1];
  inlet = boundary.inlet_v;
  coupling = coupling_in;

  // Inputs: void fractions with zero-gradient ghosts, old mass, old velocities, first guess.
  for (int j = -1; j <= ny; ++j)
    for (int i = -1; i <= nx; ++i) {
      const int src = w.c(std::clamp(i, 0, nx - 1), std::clamp(j, 0, ny - 1));
      w.eps[w.c(i, j)] = fields.eps[src];
      w.eps_old[w.c(i, j)] = fields.eps_old[src];
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double e = w.eps[w.c(i, j)];
      if (!(e > 0.0 && e <= 1.0) || !(w.eps_old[w.c(i, j)] > 0.0 && w.eps_old[w.c(i, j)] <= 1.0))
        throw sdk::ArgumentError("gas fields: eps and eps_old must be in (0, 1] in every cell");
      w.er_old[w.c(i, j)] = w.eps_old[w.c(i, j)] * fields.rho_g[w.c(i, j)];
      w.p[w.c(i, j)] = fields.p[w.c(i, j)];
      if (!(w.p[w.c(i, j)] > 0.0) || !std::isfinite(fields.rho_g[w.c(i, j)]))
        throw sdk::ArgumentError("gas fields: p must be > 0 Pa and rho_g finite in every cell");
    }
  for (int i = 0; i < nx; ++i) w.er_old[w.c(i, ny)] = w.eps_old[w.c(i, ny)] * beta * p_out;
  const size_t n_fx = w.u.size(), n_fy = w.v.size();
  std::copy(fields.u, fields.u + n_fx, w.u_old.begin());
  std::copy(fields.v, fields.v + n_fy, w.v_old.begin());
  for (int j = 0; j < ny; ++j) w.u_old[w.fx(0, j)] = w.u_old[w.fx(nx, j)] = 0.0;
  w.u = w.u_old;
  w.v = w.v_old;
  for (int i = 0; i < nx; ++i) {
    if (!std::isfinite(inlet[i])) throw sdk::ArgumentError("gas boundary: inlet_v is not finite");
    w.v[w.fy(i, 0)] = inlet[i] / w.eps[w.c(i, 0)];
  }
}

// The top ghost row carries the density at the outlet plane, rho_g(p_out): the donor density of
// backflow and the upper half of the top face's density.
void MacDiscretisation::update_mass() {
  MacDiscretisation& w = *this;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) w.er[w.c(i, j)] = w.eps[w.c(i, j)] * beta * w.p[w.c(i, j)];
  for (int i = 0; i < nx; ++i) w.er[w.c(i, ny)] = w.eps[w.c(i, ny)] * beta * p_out;
}

// Ghost rows of flux_x copy the neighbouring interior row at the top (zero gradient) and are 0 at
// the bottom; the inlet flux carries rho_g of the local pressure.
void MacDiscretisation::update_fluxes() {
  MacDiscretisation& w = *this;
  for (int j = 0; j < ny; ++j) {
    for (int i = 1; i < nx; ++i) {
      const double uf = w.u[w.fx(i, j)];
      w.flux_x[w.fx(i, j)] = (uf >= 0.0 ? w.er[w.c(i - 1, j)] : w.er[w.c(i, j)]) * uf;
    }
    w.flux_x[w.fx(0, j)] = w.flux_x[w.fx(nx, j)] = 0.0;
  }
  for (int i = 0; i <= nx; ++i) {
    w.flux_x[w.fx(i, -1)] = 0.0;
    w.flux_x[w.fx(i, ny)] = w.flux_x[w.fx(i, ny - 1)];
  }
  for (int i = 0; i < nx; ++i) {
    w.flux_y[w.fy(i, 0)] = beta * w.p[w.c(i, 0)] * inlet[i];
    for (int j = 1; j <= ny; ++j) {
      const double vf = w.v[w.fy(i, j)];
      w.flux_y[w.fy(i, j)] = (vf >= 0.0 ? w.er[w.c(i, j - 1)] : w.er[w.c(i, j)]) * vf;
    }
  }
}

double MacDiscretisation::mass_residual() {
  MacDiscretisation& w = *this;
  double worst = 0.0;
  const double inv_dt = 1.0 / dt, inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double d = (w.er[w.c(i, j)] - w.er_old[w.c(i, j)]) * inv_dt +
                       (w.flux_x[w.fx(i + 1, j)] - w.flux_x[w.fx(i, j)]) * inv_dx +
                       (w.flux_y[w.fy(i, j + 1)] - w.flux_y[w.fy(i, j)]) * inv_dy;
      w.residual[w.cell_unknown(i, j)] = d;
      const double rel = std::fabs(d) * dt / w.er[w.c(i, j)];
      if (!(rel <= worst)) worst = rel;  // NaN propagates
    }
  return worst;
}

void MacDiscretisation::assemble_u() { momentum_u<false>(); }

// kExplicit: the same spatial operator applied to the current u (the state at t, see
// explicit_momentum()) instead of assembled; ap and b then collect only the spatial terms.
template <bool kExplicit>
double MacDiscretisation::momentum_u() {
  MacDiscretisation& w = *this;
  if (nx < 2) return 0.0;
  StencilSystem& s = w.mom_u;
  if (!kExplicit) s.clear();
  double worst = 0.0;
  // Multiplications by inverses: divisions were most of the cost of this loop.
  const double inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  const double mu_dx2 = mu * inv_dx * inv_dx, mu_dy2 = mu * inv_dy * inv_dy;
  for (int j = 0; j < ny; ++j)
    for (int i = 1; i < nx; ++i) {
      const int r = w.u_unknown(i, j);
      const int L = w.c(i - 1, j), R = w.c(i, j), f = w.fx(i, j);
      const double erf = 0.5 * (w.er[L] + w.er[R]);
      const double erof = 0.5 * (w.er_old[L] + w.er_old[R]);
      const double epsf = 0.5 * (w.eps[L] + w.eps[R]);
      double ap = kExplicit ? 0.0 : erf / dt + coupled(coupling.k_x, f);
      double b = kExplicit ? 0.0
                           : erof * w.u_old[f] / dt + coupled(coupling.s_x, f) + erf * gx -
                                 epsf * (w.p[R] - w.p[L]) * inv_dx;
      double sum_nb = 0.0, nb_value = 0.0, ap_viscous = 0.0;
      auto neighbour = [&](E::Entry k, bool unknown, double a) {
        if (unknown) {
          if (kExplicit) {
            const int nb = k == E::E ? w.fx(i + 1, j) : k == E::W ? w.fx(i - 1, j)
                         : k == E::N ? w.fx(i, j + 1) : w.fx(i, j - 1);
            nb_value += a * w.u[nb];
          } else {
            s.add(r, k, -a);
          }
          sum_nb += a;
        }
      };
      const bool has_e = i + 1 < nx, has_w = i - 1 > 0, has_n = j + 1 < ny, has_s = j > 0;
      // Convection, donor cell, mass fluxes lagged (Picard).
      const double fe = 0.5 * (w.flux_x[w.fx(i, j)] + w.flux_x[w.fx(i + 1, j)]);
      const double fw = 0.5 * (w.flux_x[w.fx(i - 1, j)] + w.flux_x[w.fx(i, j)]);
      const double fn = 0.5 * (w.flux_y[w.fy(i - 1, j + 1)] + w.flux_y[w.fy(i, j + 1)]);
      const double fs = 0.5 * (w.flux_y[w.fy(i - 1, j)] + w.flux_y[w.fy(i, j)]);
      ap += std::max(fe, 0.0) * inv_dx + std::max(-fw, 0.0) * inv_dx + std::max(fn, 0.0) * inv_dy +
            std::max(-fs, 0.0) * inv_dy;
      neighbour(E::E, has_e, std::max(-fe, 0.0) * inv_dx);  // wall: u = 0
      neighbour(E::W, has_w, std::max(fw, 0.0) * inv_dx);
      if (has_n) neighbour(E::N, true, std::max(-fn, 0.0) * inv_dy);
      else ap -= std::max(-fn, 0.0) * inv_dy;  // outlet: zero gradient, u_N = u_P
      if (has_s) neighbour(E::S, true, std::max(fs, 0.0) * inv_dy);  // inlet: gas enters with u = 0
      // Viscous stress: the Laplacian part implicit, the rest lagged.
      if (mu > 0.0) {
        const double ce = w.eps[R] * mu_dx2, cw = w.eps[L] * mu_dx2;
        const double en = 0.25 * (w.eps[L] + w.eps[R] + w.eps[w.c(i - 1, j + 1)] +
                                  w.eps[w.c(i, j + 1)]);
        const double es = 0.25 * (w.eps[L] + w.eps[R] + w.eps[w.c(i - 1, j - 1)] +
                                  w.eps[w.c(i, j - 1)]);
        const double cn = en * mu_dy2, cs = es * mu_dy2;
        const double ap_before = ap;
        ap += ce + cw;
        neighbour(E::E, has_e, ce);
        neighbour(E::W, has_w, cw);
        if (has_n) {
          ap += cn;
          neighbour(E::N, true, cn);
        }
        if (has_s) {
          ap += cs;
          neighbour(E::S, true, cs);
        } else {
          ap += 2.0 * cs;  // u = 0 on the distributor plane, dy / 2 away
        }
        ap_viscous = ap - ap_before;
        auto normal = [&](int ci) {
          const double ux = (w.u[w.fx(ci + 1, j)] - w.u[w.fx(ci, j)]) * inv_dx;
          return w.eps[w.c(ci, j)] * mu * (ux - third2 * div_at(ci, j));
        };
        b += (normal(i) - normal(i - 1)) * inv_dx;
        const double tn =
            has_n ? en * mu * (w.v[w.fy(i, j + 1)] - w.v[w.fy(i - 1, j + 1)]) * inv_dx : 0.0;
        const double ts = es * mu * (w.v[w.fy(i, j)] - w.v[w.fy(i - 1, j)]) * inv_dx;
        b += (tn - ts) * inv_dy;
      }
      if (van_leer_on) {
        auto uu = [&](int ii, int jj) {  // u with the boundary values of the convection
          if (ii <= 0 || ii >= nx) return 0.0;
          if (jj < 0) return 0.0;
          if (jj >= ny) return w.u[w.fx(ii, ny - 1)];
          return w.u[w.fx(ii, jj)];
        };
        const double up = w.u[f];
        double corr = 0.0;  // net outflow of the correction from the control volume
        corr += (fe >= 0 ? limited_correction(fe, up, uu(i + 1, j), uu(i - 1, j))
                         : limited_correction(fe, uu(i + 1, j), up, uu(i + 2, j))) * inv_dx;
        corr -= (fw >= 0 ? limited_correction(fw, uu(i - 1, j), up, uu(i - 2, j))
                         : limited_correction(fw, up, uu(i - 1, j), uu(i + 1, j))) * inv_dx;
        corr += (fn >= 0 ? limited_correction(fn, up, uu(i, j + 1), uu(i, j - 1))
                         : limited_correction(fn, uu(i, j + 1), up, uu(i, j + 2))) * inv_dy;
        corr -= (fs >= 0 ? limited_correction(fs, uu(i, j - 1), up, uu(i, j - 2))
                         : limited_correction(fs, up, uu(i, j - 1), uu(i, j + 1))) * inv_dy;
        b -= corr;
      }
      if (kExplicit) {
        const double k = coupled(coupling.k_x, f);
        w.b_u[f] = erof * w.u_old[f] / dt + coupled(coupling.s_x, f) + nb_value - ap * w.u[f] + b;
        worst = std::max(worst, stability_number(ap, ap_viscous, erof, k));
      } else {
        s.add(r, E::P, ap);
        s.rhs[r] = b;
        s.x[r] = w.u[f];
        const double floor = 0.5 * (erf / dt + coupled(coupling.k_x, f));
        w.d_u[f] = epsf / std::max(ap - sum_nb, floor);
      }
    }
  return worst;
}

void MacDiscretisation::assemble_v() { momentum_v<false>(); }

template <bool kExplicit>
double MacDiscretisation::momentum_v() {
  MacDiscretisation& w = *this;
  StencilSystem& s = w.mom_v;
  if (!kExplicit) s.clear();
  double worst = 0.0;
  // Multiplications by inverses: divisions were most of the cost of this loop.
  const double inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  const double mu_dx2 = mu * inv_dx * inv_dx, mu_dy2 = mu * inv_dy * inv_dy;
  for (int j = 1; j <= ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int r = w.v_unknown(i, j);
      const bool top = j == ny;
      const int B = w.c(i, j - 1), T = w.c(i, j), f = w.fy(i, j);
      const double erf = 0.5 * (w.er[B] + w.er[T]);
      const double erof = 0.5 * (w.er_old[B] + w.er_old[T]);
      const double epsf = 0.5 * (w.eps[B] + w.eps[T]);
      // The outlet plane y = H holds p_out: the top ghost pressure is its linear extrapolation,
      // 2 p_out - p_B, so that the top face sees (p_out - p_B) / (dy / 2).
      const double p_top = top ? 2.0 * p_out - w.p[B] : w.p[T];
      double ap = kExplicit ? 0.0 : erf / dt + coupled(coupling.k_y, f);
      double b = kExplicit ? 0.0
                           : erof * w.v_old[f] / dt + coupled(coupling.s_y, f) + erf * gy -
                                 epsf * (p_top - w.p[B]) * inv_dy;
      double sum_nb = 0.0, nb_value = 0.0, ap_viscous = 0.0;
      auto neighbour = [&](E::Entry k, bool unknown, double a) {
        if (unknown) {
          if (kExplicit) {
            const int nb = k == E::E ? w.fy(i + 1, j) : k == E::W ? w.fy(i - 1, j)
                         : k == E::N ? w.fy(i, j + 1) : w.fy(i, j - 1);
            nb_value += a * w.v[nb];
          } else {
            s.add(r, k, -a);
          }
          sum_nb += a;
        }
      };
      const bool has_e = i + 1 < nx, has_w = i > 0, has_s = j > 1;
      const double v_in = w.v[w.fy(i, 0)];
      const double fn =
          top ? w.flux_y[f] : 0.5 * (w.flux_y[f] + w.flux_y[w.fy(i, j + 1)]);
      const double fs = 0.5 * (w.flux_y[w.fy(i, j - 1)] + w.flux_y[f]);
      const double fe = 0.5 * (w.flux_x[w.fx(i + 1, j - 1)] + w.flux_x[w.fx(i + 1, j)]);
      const double fw = 0.5 * (w.flux_x[w.fx(i, j - 1)] + w.flux_x[w.fx(i, j)]);
      if (top) {
        ap += fn * inv_dy;  // zero gradient above the outlet: v_N = v_P in both directions
      } else {
        ap += std::max(fn, 0.0) * inv_dy;
        neighbour(E::N, true, std::max(-fn, 0.0) * inv_dy);
      }
      ap += std::max(-fs, 0.0) * inv_dy + std::max(fe, 0.0) * inv_dx + std::max(-fw, 0.0) * inv_dx;
      if (has_s) neighbour(E::S, true, std::max(fs, 0.0) * inv_dy);
      else b += std::max(fs, 0.0) * inv_dy * v_in;
      neighbour(E::E, has_e, std::max(-fe, 0.0) * inv_dx);  // walls: no flux
      neighbour(E::W, has_w, std::max(fw, 0.0) * inv_dx);
      if (mu > 0.0) {
        const double ap_before = ap;
        const double cs = w.eps[B] * mu_dy2;
        ap += cs;
        if (has_s) neighbour(E::S, true, cs);
        else b += cs * v_in;
        if (!top) {
          const double cn = w.eps[T] * mu_dy2;
          ap += cn;
          neighbour(E::N, true, cn);
        }
        const double ee = 0.25 * (w.eps[B] + w.eps[T] + w.eps[w.c(i + 1, j - 1)] +
                                  w.eps[w.c(i + 1, j)]);
        const double ew = 0.25 * (w.eps[B] + w.eps[T] + w.eps[w.c(i - 1, j - 1)] +
                                  w.eps[w.c(i - 1, j)]);
        const double ce = ee * mu_dx2, cw = ew * mu_dx2;
        if (has_e) {
          ap += ce;
          neighbour(E::E, true, ce);
        } else if (no_slip) {
          ap += 2.0 * ce;  // v = 0 on the wall, dx / 2 away
        }
        if (has_w) {
          ap += cw;
          neighbour(E::W, true, cw);
        } else if (no_slip) {
          ap += 2.0 * cw;
        }
        ap_viscous = ap - ap_before;
        auto normal = [&](int cj) {
          const double vy = (w.v[w.fy(i, cj + 1)] - w.v[w.fy(i, cj)]) * inv_dy;
          return w.eps[w.c(i, cj)] * mu * (vy - third2 * div_at(i, cj));
        };
        b += ((top ? 0.0 : normal(j)) - normal(j - 1)) * inv_dy;
        const double te =
            has_e && !top ? ee * mu * (w.u[w.fx(i + 1, j)] - w.u[w.fx(i + 1, j - 1)]) * inv_dy : 0.0;
        const double tw =
            has_w && !top ? ew * mu * (w.u[w.fx(i, j)] - w.u[w.fx(i, j - 1)]) * inv_dy : 0.0;
        b += (te - tw) * inv_dx;
      }
      if (van_leer_on) {
        auto vv = [&](int ii, int jj) {  // v with the boundary values of the convection
          if (jj <= 0) return w.v[w.fy(std::clamp(ii, 0, nx - 1), 0)];
          if (jj > ny) return w.v[w.fy(std::clamp(ii, 0, nx - 1), ny)];
          if (ii < 0 || ii >= nx) return no_slip ? -w.v[w.fy(std::clamp(ii, 0, nx - 1), jj)]
                                                 : w.v[w.fy(std::clamp(ii, 0, nx - 1), jj)];
          return w.v[w.fy(ii, jj)];
        };
        const double up = w.v[f];
        double corr = 0.0;
        if (!top)
          corr += (fn >= 0 ? limited_correction(fn, up, vv(i, j + 1), vv(i, j - 1))
                           : limited_correction(fn, vv(i, j + 1), up, vv(i, j + 2))) * inv_dy;
        corr -= (fs >= 0 ? limited_correction(fs, vv(i, j - 1), up, vv(i, j - 2))
                         : limited_correction(fs, up, vv(i, j - 1), vv(i, j + 1))) * inv_dy;
        corr += (fe >= 0 ? limited_correction(fe, up, vv(i + 1, j), vv(i - 1, j))
                         : limited_correction(fe, vv(i + 1, j), up, vv(i + 2, j))) * inv_dx;
        corr -= (fw >= 0 ? limited_correction(fw, vv(i - 1, j), up, vv(i - 2, j))
                         : limited_correction(fw, up, vv(i - 1, j), vv(i + 1, j))) * inv_dx;
        b -= corr;
      }
      if (kExplicit) {
        const double k = coupled(coupling.k_y, f);
        w.b_v[f] = erof * w.v_old[f] / dt + coupled(coupling.s_y, f) + nb_value - ap * w.v[f] + b;
        worst = std::max(worst, stability_number(ap, ap_viscous, erof, k));
      } else {
        s.add(r, E::P, ap);
        s.rhs[r] = b;
        s.x[r] = w.v[f];
        const double floor = 0.5 * (erf / dt + coupled(coupling.k_y, f));
        w.d_v[f] = epsf / std::max(ap - sum_nb, floor);
      }
    }
  return worst;
}

void MacDiscretisation::assemble_pressure() {
  MacDiscretisation& w = *this;
  StencilSystem& s = w.pressure;
  s.clear();
  const double storage = beta / dt, inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int r = w.cell_unknown(i, j), P = w.c(i, j);
      s.add(r, E::P, w.eps[P] * storage);
      s.rhs[r] = -w.residual[r];
      s.x[r] = 0.0;
      // Outgoing face with neighbour cell `nb` (or none): flux response enters with sign +1,
      // incoming face with sign -1. `own_first`: the face velocity points from P to nb.
      // m: the face velocity's response to its own mass (m_u, m_v; 0 in the implicit scheme),
      // du_f = m d(eps rho_g)_f with d(eps rho_g)_f = (eps_P dp_P + eps_nb dp_nb) beta / 2.
      // inv_h = 1 / h (the divisions were a fifth of this assembly's cost).
      auto face = [&](double sign, double vel, double d, double m, double inv_h, bool nb_unknown,
                      E::Entry nb_entry, int nb_cell, bool nb_is_upwind_if_positive) {
        const bool from_p = (vel >= 0.0) != nb_is_upwind_if_positive;
        const double er_up = from_p ? w.er[P] : w.er[nb_cell];
        const double coef = er_up * d * (inv_h * inv_h);
        s.add(r, E::P, coef);
        if (nb_unknown) s.add(r, nb_entry, -coef);
        const double dens = sign * vel * beta * inv_h;
        if (from_p) s.add(r, E::P, dens * w.eps[P]);
        else if (nb_unknown) s.add(r, nb_entry, dens * w.eps[nb_cell]);
        if (m != 0.0) {
          const double cm = sign * er_up * m * 0.5 * beta * inv_h;
          s.add(r, E::P, cm * w.eps[P]);
          if (nb_unknown) s.add(r, nb_entry, cm * w.eps[nb_cell]);
        }
      };
      if (i + 1 < nx)
        face(+1.0, w.u[w.fx(i + 1, j)], w.d_u[w.fx(i + 1, j)], w.m_u[w.fx(i + 1, j)], inv_dx,
             true, E::E, w.c(i + 1, j), false);
      if (i > 0)
        face(-1.0, w.u[w.fx(i, j)], w.d_u[w.fx(i, j)], w.m_u[w.fx(i, j)], inv_dx, true, E::W,
             w.c(i - 1, j), true);
      // Top face: the ghost pressure 2 p_out - p_P moves by -dp_P, doubling the response; its
      // ghost density is that of p_out, fixed.
      face(+1.0, w.v[w.fy(i, j + 1)], (j + 1 < ny ? 1.0 : 2.0) * w.d_v[w.fy(i, j + 1)],
           w.m_v[w.fy(i, j + 1)], inv_dy, j + 1 < ny, E::N, w.c(i, j + 1), false);
      if (j > 0)
        face(-1.0, w.v[w.fy(i, j)], w.d_v[w.fy(i, j)], w.m_v[w.fy(i, j)], inv_dy, true, E::S,
             w.c(i, j - 1), true);
      else
        s.add(r, E::P, -inlet[i] * beta * inv_dy);  // inflow density from the local pressure
    }
}

double MacDiscretisation::stability_number(double ap, double ap_viscous, double er_old_face,
                                           double k) const {
  // Max-norm bound of the explicit update er_f^{n+1} u^{n+1} (1 + dt k / er_f^{n+1}) =
  // (er_f^n - dt a_P) u_P^n + dt sum a_nb u_nb^n: with the face's mass balance (sum a_nb = a_P -
  // net outflow), the coefficients' absolute sum stays below the left side's factor while
  // dt a_P <= er_f^n + dt k / 2. The Laplacian diagonal is scaled by 4/3, the compressional-mode
  // eigenvalue of the full stress (the lagged -2/3 div u and transpose terms, also explicit).
  return dt * (ap + ap_viscous / 3.0) / (er_old_face + 0.5 * dt * k);
}

double MacDiscretisation::explicit_momentum() {
  MacDiscretisation& w = *this;
  // The state at t: mass eps_old rho_g(p^n), void fraction eps_old, velocities and inflow of t.
  std::copy(w.er_old.begin(), w.er_old.end(), w.er.begin());
  std::swap(w.eps, w.eps_old);
  for (int i = 0; i < nx; ++i) w.v[w.fy(i, 0)] = w.v_old[w.fy(i, 0)];
  update_fluxes();
  for (int i = 0; i < nx; ++i) w.flux_y[w.fy(i, 0)] = w.er[w.c(i, 0)] * w.v[w.fy(i, 0)];
  const double worst = std::max(momentum_u<true>(), momentum_v<true>());
  std::swap(w.eps, w.eps_old);
  for (int i = 0; i < nx; ++i) w.v[w.fy(i, 0)] = inlet[i] / w.eps[w.c(i, 0)];
  return worst;
}

// Multiplications by the inverses of dt, dx, dy: this runs twice per step and divisions were
// most of its cost.
void MacDiscretisation::semi_implicit_velocities() {
  MacDiscretisation& w = *this;
  const double inv_dt = 1.0 / dt, inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  const double* kx = coupling.k_x;
  const double* ky = coupling.k_y;
  for (int j = 0; j < ny; ++j)
    for (int i = 1; i < nx; ++i) {
      const int L = w.c(i - 1, j), R = w.c(i, j), f = w.fx(i, j);
      const double erf = 0.5 * (w.er[L] + w.er[R]);
      const double epsf = 0.5 * (w.eps[L] + w.eps[R]);
      const double ia = 1.0 / (erf * inv_dt + (kx != nullptr ? kx[f] : 0.0));
      w.u[f] = (w.b_u[f] + erf * gx - epsf * (w.p[R] - w.p[L]) * inv_dx) * ia;
      w.d_u[f] = epsf * ia;
      w.m_u[f] = (gx - w.u[f] * inv_dt) * ia;
    }
  for (int j = 1; j <= ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int B = w.c(i, j - 1), T = w.c(i, j), f = w.fy(i, j);
      const double p_top = j == ny ? 2.0 * p_out - w.p[B] : w.p[T];
      const double erf = 0.5 * (w.er[B] + w.er[T]);
      const double epsf = 0.5 * (w.eps[B] + w.eps[T]);
      const double ia = 1.0 / (erf * inv_dt + (ky != nullptr ? ky[f] : 0.0));
      w.v[f] = (w.b_v[f] + erf * gy - epsf * (p_top - w.p[B]) * inv_dy) * ia;
      w.d_v[f] = epsf * ia;
      w.m_v[f] = (gy - w.v[f] * inv_dt) * ia;
    }
}

void MacDiscretisation::apply_pressure_change(const double* dp) {
  MacDiscretisation& w = *this;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      double& pc = w.p[w.c(i, j)];
      pc += dp[w.cell_unknown(i, j)];
      if (!(pc > 0.0) || !std::isfinite(pc)) throw StepFailure{"non-positive pressure"};
    }
}

void MacDiscretisation::store_u(const Eigen::VectorXd& x) {
  for (int j = 0; j < ny; ++j)
    for (int i = 1; i < nx; ++i) u[fx(i, j)] = x[u_unknown(i, j)];
}

void MacDiscretisation::store_v(const Eigen::VectorXd& x) {
  for (int j = 1; j <= ny; ++j)
    for (int i = 0; i < nx; ++i) v[fy(i, j)] = x[v_unknown(i, j)];
}

void MacDiscretisation::apply_pressure_correction(const Eigen::VectorXd& dp) {
  MacDiscretisation& w = *this;
  // The top ghost pressure 2 p_out - p(ny-1) moves opposite to the cell below it.
  auto dp_at = [&](int i, int j) {
    return j >= ny ? -dp[w.cell_unknown(i, ny - 1)] : dp[w.cell_unknown(i, j)];
  };
  for (int j = 0; j < ny; ++j)
    for (int i = 1; i < nx; ++i)
      w.u[w.fx(i, j)] += w.d_u[w.fx(i, j)] * (dp_at(i - 1, j) - dp_at(i, j)) / dx;
  for (int j = 1; j <= ny; ++j)
    for (int i = 0; i < nx; ++i)
      w.v[w.fy(i, j)] += w.d_v[w.fy(i, j)] * (dp_at(i, j - 1) - dp_at(i, j)) / dy;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      double& pc = w.p[w.c(i, j)];
      pc += dp[w.cell_unknown(i, j)];
      if (!(pc > 0.0) || !std::isfinite(pc)) throw StepFailure{"non-positive pressure"};
    }
}

void MacDiscretisation::write_back(hsdpm_gas_fields& fields) const {
  const MacDiscretisation& w = *this;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      fields.p[w.c(i, j)] = w.p[w.c(i, j)];
      fields.rho_g[w.c(i, j)] = beta * w.p[w.c(i, j)];
    }
  for (int j = -1; j <= ny; ++j)
    for (int i = -1; i <= nx; ++i) {
      if (i >= 0 && i < nx && j >= 0 && j < ny) continue;
      // Top ghosts: linear extrapolation through p_out at y = H (the outlet plane); elsewhere
      // zero gradient.
      const double p_in = fields.p[w.c(std::clamp(i, 0, nx - 1), std::clamp(j, 0, ny - 1))];
      const double pg = j == ny ? 2.0 * p_out - p_in : p_in;
      fields.p[w.c(i, j)] = pg;
      fields.rho_g[w.c(i, j)] = beta * pg;
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i <= nx; ++i) fields.u[w.fx(i, j)] = w.u[w.fx(i, j)];
  for (int i = 0; i <= nx; ++i) {
    fields.u[w.fx(i, -1)] = -w.u[w.fx(i, 0)];      // u = 0 on the distributor plane
    fields.u[w.fx(i, ny)] = w.u[w.fx(i, ny - 1)];  // zero gradient at the outlet
  }
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i < nx; ++i) fields.v[w.fy(i, j)] = w.v[w.fy(i, j)];
    const double sign = no_slip ? -1.0 : 1.0;
    fields.v[w.fy(-1, j)] = sign * w.v[w.fy(0, j)];
    fields.v[w.fy(nx, j)] = sign * w.v[w.fy(nx - 1, j)];
  }
}

}  // namespace hsdpm::gas_common
