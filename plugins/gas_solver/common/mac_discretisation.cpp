// plugins/gas_solver/common/mac_discretisation.cpp - the shared discrete gas equations (see
// mac_discretisation.hpp and docs/gas.md).
#include "gas_solver/common/mac_discretisation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

namespace hsdpm::gas_common {

namespace {

using E = StencilSystem;
constexpr double third2 = 2.0 / 3.0;

inline double coupled(const double* a, int idx) { return a != nullptr ? a[idx] : 0.0; }

// The row loops of explicit_u/v_interior(), semi_implicit_velocities() and assemble_pressure()
// read and write distinct arrays (no iteration reads what another writes); GCC does not trust
// block-scope __restrict and gives up on their many run-time alias checks without this, so the
// loops would not vectorise.
#if defined(__GNUC__) && !defined(__clang__)
#define HSDPM_IVDEP _Pragma("GCC ivdep")
#else
#define HSDPM_IVDEP
#endif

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
  n_ = n;
  values_.assign(5 * static_cast<size_t>(n), 0.0);
  stale_ = true;
  rhs.setZero(n);
  x.setZero(n);
}

const SpMat& StencilSystem::matrix() const {
  if (stale_) {
    double* a = a_.valuePtr();
    for (int r = 0; r < n_; ++r)
      for (int k = 0; k < 5; ++k) {
        const int o = offset_[5 * static_cast<size_t>(r) + k];
        if (o >= 0) a[o] = values_[static_cast<size_t>(k) * n_ + r];
      }
    stale_ = false;
  }
  return a_;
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
  for (auto* a : {&w.p, &w.er, &w.er_old, &w.eps, &w.eps_old, &w.tau_n_}) a->assign(n_cells, 0.0);
  for (auto* a : {&w.u, &w.u_old, &w.d_u, &w.flux_x}) a->assign(n_fx, 0.0);
  for (auto* a : {&w.v, &w.v_old, &w.d_v, &w.flux_y}) a->assign(n_fy, 0.0);
  w.residual.assign(static_cast<size_t>(nx) * ny, 0.0);
  for (auto* a : {&w.b_u, &w.m_u, &w.resp_coef_x_, &w.resp_dens_x_, &w.resp_mass_x_, &w.zeros_x_})
    a->assign(n_fx, 0.0);
  for (auto* a : {&w.b_v, &w.m_v, &w.resp_coef_y_, &w.resp_dens_y_, &w.resp_mass_y_, &w.zeros_y_})
    a->assign(n_fy, 0.0);
  for (auto* a : {&w.stab_ap_, &w.stab_visc_}) a->assign(std::max(n_fx, n_fy), 0.0);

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
  bool nan = false;
  const double inv_dt = 1.0 / dt, inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double d = (w.er[w.c(i, j)] - w.er_old[w.c(i, j)]) * inv_dt +
                       (w.flux_x[w.fx(i + 1, j)] - w.flux_x[w.fx(i, j)]) * inv_dx +
                       (w.flux_y[w.fy(i, j + 1)] - w.flux_y[w.fy(i, j)]) * inv_dy;
      w.residual[w.cell_unknown(i, j)] = d;
      // Divide only where the cell may raise the maximum (the test, without the division, has
      // a margin far above its rounding), so the maximum is that of the exact quotients; a NaN
      // stays (without this, a later finite cell used to replace it).
      const double er = w.er[w.c(i, j)];
      if (!(std::fabs(d) * dt <= worst * er * (1.0 - 1e-12))) {
        const double rel = std::fabs(d) * dt / er;
        if (std::isnan(rel)) nan = true;
        worst = std::max(worst, rel);
      }
    }
  return nan ? std::numeric_limits<double>::quiet_NaN() : worst;
}

inline void MacDiscretisation::raise_stability(double& worst, double ap, double ap_viscous,
                                               double er_old_face, double k) const {
  // A face can raise the maximum only if its number, here without the two divisions and
  // within a margin far above their rounding, reaches it; the maximum is then that of the exact
  // numbers (a NaN never raises it, as with std::max).
  const double den = er_old_face + 0.5 * dt * k;
  if (dt * (ap + ap_viscous * (1.0 / 3.0)) >= worst * den * (1.0 - 1e-12))
    worst = std::max(worst, stability_number(ap, ap_viscous, er_old_face, k));
}

inline double MacDiscretisation::stability_number(double ap, double ap_viscous,
                                                  double er_old_face, double k) const {
  // Max-norm bound of the explicit update er_f^{n+1} u^{n+1} (1 + dt k / er_f^{n+1}) =
  // (er_f^n - dt a_P) u_P^n + dt sum a_nb u_nb^n: with the face's mass balance (sum a_nb = a_P -
  // net outflow), the coefficients' absolute sum stays below the left side's factor while
  // dt a_P <= er_f^n + dt k / 2. The Laplacian diagonal is scaled by 4/3, the compressional-mode
  // eigenvalue of the full stress (the lagged -2/3 div u and transpose terms, also explicit).
  return dt * (ap + ap_viscous / 3.0) / (er_old_face + 0.5 * dt * k);
}

void MacDiscretisation::assemble_u() { momentum_u<false>(); }

// kExplicit: the same spatial operator applied to the current u (the state at t, see
// explicit_momentum()) instead of assembled; ap and b then collect only the spatial terms.
template <bool kExplicit>
double MacDiscretisation::momentum_u() {
  MacDiscretisation& w = *this;
  // Raw pointers: the vectors' data pointers stay in registers across the stores.
  const double* const a_u_old = w.u_old.data();
  const double* const a_er_old = w.er_old.data();
  const double* const a_eps = w.eps.data();
  const double* const a_er = w.er.data();
  const double* const a_flux_x = w.flux_x.data();
  const double* const a_flux_y = w.flux_y.data();
  const double* const a_tau_n = w.tau_n_.data();
  double* const a_b_u = w.b_u.data();
  double* const a_d_u = w.d_u.data();
  const double* const a_u = w.u.data();
  const double* const a_v = w.v.data();
  const double* const a_p = w.p.data();
  if (nx < 2) return 0.0;
  StencilSystem& s = w.mom_u;
  if (!kExplicit) s.clear();
  if (mu > 0.0) normal_stress(true);
  double worst = 0.0;
  // Multiplications by inverses: divisions were most of the cost of this loop.
  const double inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  const double mu_dx2 = mu * inv_dx * inv_dx, mu_dy2 = mu * inv_dy * inv_dy;
  // The explicit operator of the faces away from walls, inlet and outlet: explicit_u_interior().
  const bool interior_kernel = kExplicit && !van_leer_on && mu > 0.0;
  if (interior_kernel) worst = explicit_u_interior();
  for (int j = 0; j < ny; ++j)
    for (int i = 1; i < nx; ++i) {
      if (interior_kernel && i >= 2 && i <= nx - 2 && j >= 1 && j <= ny - 2) continue;
      const int r = w.u_unknown(i, j);
      const int L = w.c(i - 1, j), R = w.c(i, j), f = w.fx(i, j);
      const double erf = 0.5 * (a_er[L] + a_er[R]);
      const double erof = 0.5 * (a_er_old[L] + a_er_old[R]);
      const double epsf = 0.5 * (a_eps[L] + a_eps[R]);
      double ap = kExplicit ? 0.0 : erf / dt + coupled(coupling.k_x, f);
      double b = kExplicit ? 0.0
                           : erof * a_u_old[f] / dt + coupled(coupling.s_x, f) + erf * gx -
                                 epsf * (a_p[R] - a_p[L]) * inv_dx;
      double sum_nb = 0.0, nb_value = 0.0, ap_viscous = 0.0;
      auto neighbour = [&](E::Entry k, bool unknown, double a) {
        if (unknown) {
          if (kExplicit) {
            const int nb = k == E::E ? w.fx(i + 1, j) : k == E::W ? w.fx(i - 1, j)
                         : k == E::N ? w.fx(i, j + 1) : w.fx(i, j - 1);
            nb_value += a * a_u[nb];
          } else {
            s.add(r, k, -a);
          }
          sum_nb += a;
        }
      };
      const bool has_e = i + 1 < nx, has_w = i - 1 > 0, has_n = j + 1 < ny, has_s = j > 0;
      // Convection, donor cell, mass fluxes lagged (Picard).
      const double fe = 0.5 * (a_flux_x[w.fx(i, j)] + a_flux_x[w.fx(i + 1, j)]);
      const double fw = 0.5 * (a_flux_x[w.fx(i - 1, j)] + a_flux_x[w.fx(i, j)]);
      const double fn = 0.5 * (a_flux_y[w.fy(i - 1, j + 1)] + a_flux_y[w.fy(i, j + 1)]);
      const double fs = 0.5 * (a_flux_y[w.fy(i - 1, j)] + a_flux_y[w.fy(i, j)]);
      ap += std::max(fe, 0.0) * inv_dx + std::max(-fw, 0.0) * inv_dx + std::max(fn, 0.0) * inv_dy +
            std::max(-fs, 0.0) * inv_dy;
      neighbour(E::E, has_e, std::max(-fe, 0.0) * inv_dx);  // wall: u = 0
      neighbour(E::W, has_w, std::max(fw, 0.0) * inv_dx);
      if (has_n) neighbour(E::N, true, std::max(-fn, 0.0) * inv_dy);
      else ap -= std::max(-fn, 0.0) * inv_dy;  // outlet: zero gradient, u_N = u_P
      if (has_s) neighbour(E::S, true, std::max(fs, 0.0) * inv_dy);  // inlet: gas enters with u = 0
      // Viscous stress: the Laplacian part implicit, the rest lagged.
      if (mu > 0.0) {
        const double ce = a_eps[R] * mu_dx2, cw = a_eps[L] * mu_dx2;
        const double en = 0.25 * (a_eps[L] + a_eps[R] + a_eps[w.c(i - 1, j + 1)] +
                                  a_eps[w.c(i, j + 1)]);
        const double es = 0.25 * (a_eps[L] + a_eps[R] + a_eps[w.c(i - 1, j - 1)] +
                                  a_eps[w.c(i, j - 1)]);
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
        b += (a_tau_n[R] - a_tau_n[L]) * inv_dx;
        const double tn =
            has_n ? en * mu * (a_v[w.fy(i, j + 1)] - a_v[w.fy(i - 1, j + 1)]) * inv_dx : 0.0;
        const double ts = es * mu * (a_v[w.fy(i, j)] - a_v[w.fy(i - 1, j)]) * inv_dx;
        b += (tn - ts) * inv_dy;
      }
      if (van_leer_on) {
        auto uu = [&](int ii, int jj) {  // u with the boundary values of the convection
          if (ii <= 0 || ii >= nx) return 0.0;
          if (jj < 0) return 0.0;
          if (jj >= ny) return a_u[w.fx(ii, ny - 1)];
          return a_u[w.fx(ii, jj)];
        };
        const double up = a_u[f];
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
        a_b_u[f] = erof * a_u_old[f] / dt + coupled(coupling.s_x, f) + nb_value - ap * a_u[f] + b;
        raise_stability(worst, ap, ap_viscous, erof, k);
      } else {
        s.add(r, E::P, ap);
        s.rhs[r] = b;
        s.x[r] = a_u[f];
        const double floor = 0.5 * (erf / dt + coupled(coupling.k_x, f));
        a_d_u[f] = epsf / std::max(ap - sum_nb, floor);
      }
    }
  return worst;
}

// The explicit operators of momentum_u<true> and momentum_v<true> (donor cell, mu > 0) on the
// faces whose four neighbours are all unknowns: the same floating-point operations in the same
// order (so the same values, bit for bit), without the boundary branches, the stencil bookkeeping
// and the per-face stability division, so that the loops over a grid row vectorise. They store
// the face diagonal and its viscous part in stab_ap_, stab_visc_, and the stability maximum is
// taken afterwards (raise_stability). Both templates skip these faces when the kernels ran.
double MacDiscretisation::explicit_u_interior() {
  double worst = 0.0;
  if (nx < 4 || ny < 3) return worst;
  const int sx = nx + 1, sc = nx + 2, i0 = 2, i1 = nx - 1;  // strides of x-faces, cells; i range
  const double inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  const double mu_dx2 = mu * inv_dx * inv_dx, mu_dy2 = mu * inv_dy * inv_dy, m = mu, h = dt;
  const double* src_all = coupling.s_x != nullptr ? coupling.s_x : zeros_x_.data();
  const double* k_all = coupling.k_x != nullptr ? coupling.k_x : zeros_x_.data();
  for (int j = 1; j <= ny - 2; ++j) {
    // Row pointers indexed by i: x-faces (i, j + k) at xf[k sx + i], cells (i - 1, j + k) at
    // cl[k sc + i] (the face's left cell), y-faces (i, j) at ys[i], (i, j + 1) at yn[i].
    const double* __restrict xf_flux = flux_x.data() + fx(0, j);
    const double* __restrict xf_u = u.data() + fx(0, j);
    const double* __restrict xf_uo = u_old.data() + fx(0, j);
    const double* __restrict xf_src = src_all + fx(0, j);
    const double* __restrict cl_er_o = er_old.data() + c(-1, j);
    const double* __restrict cl_eps = eps.data() + c(-1, j);
    const double* __restrict cl_tau = tau_n_.data() + c(-1, j);
    const double* __restrict yn_flux = flux_y.data() + fy(0, j + 1);
    const double* __restrict ys_flux = flux_y.data() + fy(0, j);
    const double* __restrict yn_v = v.data() + fy(0, j + 1);
    const double* __restrict ys_v = v.data() + fy(0, j);
    double* __restrict out_b = b_u.data() + fx(0, j);
    double* __restrict out_ap = stab_ap_.data() + fx(0, j);
    double* __restrict out_visc = stab_visc_.data() + fx(0, j);
    HSDPM_IVDEP
    for (int i = i0; i < i1; ++i) {
      const double erof = 0.5 * (cl_er_o[i] + cl_er_o[i + 1]);
      const double fe = 0.5 * (xf_flux[i] + xf_flux[i + 1]);
      const double fw = 0.5 * (xf_flux[i - 1] + xf_flux[i]);
      const double fn = 0.5 * (yn_flux[i - 1] + yn_flux[i]);
      const double fs = 0.5 * (ys_flux[i - 1] + ys_flux[i]);
      double ap = 0.0, nb = 0.0, b = 0.0;
      ap += std::max(fe, 0.0) * inv_dx + std::max(-fw, 0.0) * inv_dx + std::max(fn, 0.0) * inv_dy +
            std::max(-fs, 0.0) * inv_dy;
      nb += std::max(-fe, 0.0) * inv_dx * xf_u[i + 1];
      nb += std::max(fw, 0.0) * inv_dx * xf_u[i - 1];
      nb += std::max(-fn, 0.0) * inv_dy * xf_u[sx + i];
      nb += std::max(fs, 0.0) * inv_dy * xf_u[i - sx];
      const double e_l = cl_eps[i], e_r = cl_eps[i + 1];
      const double ce = e_r * mu_dx2, cw = e_l * mu_dx2;
      const double en = 0.25 * (e_l + e_r + cl_eps[sc + i] + cl_eps[sc + i + 1]);
      const double es = 0.25 * (e_l + e_r + cl_eps[i - sc] + cl_eps[i + 1 - sc]);
      const double cn = en * mu_dy2, cs = es * mu_dy2;
      const double ap_before = ap;
      ap += ce + cw;
      nb += ce * xf_u[i + 1];
      nb += cw * xf_u[i - 1];
      ap += cn;
      nb += cn * xf_u[sx + i];
      ap += cs;
      nb += cs * xf_u[i - sx];
      out_visc[i] = ap - ap_before;
      b += (cl_tau[i + 1] - cl_tau[i]) * inv_dx;
      const double tn = en * m * (yn_v[i] - yn_v[i - 1]) * inv_dx;
      const double ts = es * m * (ys_v[i] - ys_v[i - 1]) * inv_dx;
      b += (tn - ts) * inv_dy;
      out_b[i] = erof * xf_uo[i] / h + xf_src[i] + nb - ap * xf_u[i] + b;
      out_ap[i] = ap;
    }
    const double* xf_k = k_all + fx(0, j);
    for (int i = i0; i < i1; ++i)
      raise_stability(worst, out_ap[i], out_visc[i], 0.5 * (cl_er_o[i] + cl_er_o[i + 1]), xf_k[i]);
  }
  return worst;
}

double MacDiscretisation::explicit_v_interior() {
  double worst = 0.0;
  if (nx < 3 || ny < 3) return worst;
  const int sc = nx + 2, i0 = 1, i1 = nx - 1;  // stride of cells and y-faces; i range
  const double inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  const double mu_dx2 = mu * inv_dx * inv_dx, mu_dy2 = mu * inv_dy * inv_dy, m = mu, h = dt;
  const double* src_all = coupling.s_y != nullptr ? coupling.s_y : zeros_y_.data();
  const double* k_all = coupling.k_y != nullptr ? coupling.k_y : zeros_y_.data();
  for (int j = 2; j <= ny - 1; ++j) {
    // Row pointers indexed by i: y-faces (i, j + k) at yf[k sc + i], cells (i, j - 1 + k) at
    // cb[k sc + i] (the face's bottom cell), x-faces (i, j) at xt[i], (i, j - 1) at xb[i].
    const double* __restrict yf_flux = flux_y.data() + fy(0, j);
    const double* __restrict yf_v = v.data() + fy(0, j);
    const double* __restrict yf_vo = v_old.data() + fy(0, j);
    const double* __restrict yf_src = src_all + fy(0, j);
    const double* __restrict cb_er_o = er_old.data() + c(0, j - 1);
    const double* __restrict cb_eps = eps.data() + c(0, j - 1);
    const double* __restrict cb_tau = tau_n_.data() + c(0, j - 1);
    const double* __restrict xt_flux = flux_x.data() + fx(0, j);
    const double* __restrict xb_flux = flux_x.data() + fx(0, j - 1);
    const double* __restrict xt_u = u.data() + fx(0, j);
    const double* __restrict xb_u = u.data() + fx(0, j - 1);
    double* __restrict out_b = b_v.data() + fy(0, j);
    double* __restrict out_ap = stab_ap_.data() + fy(0, j);
    double* __restrict out_visc = stab_visc_.data() + fy(0, j);
    HSDPM_IVDEP
    for (int i = i0; i < i1; ++i) {
      const double erof = 0.5 * (cb_er_o[i] + cb_er_o[sc + i]);
      const double fn = 0.5 * (yf_flux[i] + yf_flux[sc + i]);
      const double fs = 0.5 * (yf_flux[i - sc] + yf_flux[i]);
      const double fe = 0.5 * (xb_flux[i + 1] + xt_flux[i + 1]);
      const double fw = 0.5 * (xb_flux[i] + xt_flux[i]);
      double ap = 0.0, nb = 0.0, b = 0.0;
      ap += std::max(fn, 0.0) * inv_dy;
      nb += std::max(-fn, 0.0) * inv_dy * yf_v[sc + i];
      ap += std::max(-fs, 0.0) * inv_dy + std::max(fe, 0.0) * inv_dx + std::max(-fw, 0.0) * inv_dx;
      nb += std::max(fs, 0.0) * inv_dy * yf_v[i - sc];
      nb += std::max(-fe, 0.0) * inv_dx * yf_v[i + 1];
      nb += std::max(fw, 0.0) * inv_dx * yf_v[i - 1];
      const double e_b = cb_eps[i], e_t = cb_eps[sc + i];
      const double ap_before = ap;
      const double cs = e_b * mu_dy2;
      ap += cs;
      nb += cs * yf_v[i - sc];
      const double cn = e_t * mu_dy2;
      ap += cn;
      nb += cn * yf_v[sc + i];
      const double ee = 0.25 * (e_b + e_t + cb_eps[i + 1] + cb_eps[sc + i + 1]);
      const double ew = 0.25 * (e_b + e_t + cb_eps[i - 1] + cb_eps[sc + i - 1]);
      const double ce = ee * mu_dx2, cw = ew * mu_dx2;
      ap += ce;
      nb += ce * yf_v[i + 1];
      ap += cw;
      nb += cw * yf_v[i - 1];
      out_visc[i] = ap - ap_before;
      b += (cb_tau[sc + i] - cb_tau[i]) * inv_dy;
      const double te = ee * m * (xt_u[i + 1] - xb_u[i + 1]) * inv_dy;
      const double tw = ew * m * (xt_u[i] - xb_u[i]) * inv_dy;
      b += (te - tw) * inv_dx;
      out_b[i] = erof * yf_vo[i] / h + yf_src[i] + nb - ap * yf_v[i] + b;
      out_ap[i] = ap;
    }
    const double* yf_k = k_all + fy(0, j);
    for (int i = i0; i < i1; ++i)
      raise_stability(worst, out_ap[i], out_visc[i], 0.5 * (cb_er_o[i] + cb_er_o[sc + i]), yf_k[i]);
  }
  return worst;
}

void MacDiscretisation::assemble_v() { momentum_v<false>(); }

template <bool kExplicit>
double MacDiscretisation::momentum_v() {
  MacDiscretisation& w = *this;
  // Raw pointers: the vectors' data pointers stay in registers across the stores.
  const double* const a_v_old = w.v_old.data();
  const double* const a_er_old = w.er_old.data();
  const double* const a_eps = w.eps.data();
  const double* const a_er = w.er.data();
  const double* const a_flux_x = w.flux_x.data();
  const double* const a_flux_y = w.flux_y.data();
  const double* const a_tau_n = w.tau_n_.data();
  double* const a_b_v = w.b_v.data();
  double* const a_d_v = w.d_v.data();
  const double* const a_u = w.u.data();
  const double* const a_v = w.v.data();
  const double* const a_p = w.p.data();
  StencilSystem& s = w.mom_v;
  if (!kExplicit) s.clear();
  if (mu > 0.0) normal_stress(false);
  double worst = 0.0;
  // Multiplications by inverses: divisions were most of the cost of this loop.
  const double inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  const double mu_dx2 = mu * inv_dx * inv_dx, mu_dy2 = mu * inv_dy * inv_dy;
  // The explicit operator of the faces away from walls, inlet and outlet: explicit_v_interior().
  const bool interior_kernel = kExplicit && !van_leer_on && mu > 0.0;
  if (interior_kernel) worst = explicit_v_interior();
  for (int j = 1; j <= ny; ++j)
    for (int i = 0; i < nx; ++i) {
      if (interior_kernel && i >= 1 && i <= nx - 2 && j >= 2 && j <= ny - 1) continue;
      const int r = w.v_unknown(i, j);
      const bool top = j == ny;
      const int B = w.c(i, j - 1), T = w.c(i, j), f = w.fy(i, j);
      const double erf = 0.5 * (a_er[B] + a_er[T]);
      const double erof = 0.5 * (a_er_old[B] + a_er_old[T]);
      const double epsf = 0.5 * (a_eps[B] + a_eps[T]);
      // The outlet plane y = H holds p_out: the top ghost pressure is its linear extrapolation,
      // 2 p_out - p_B, so that the top face sees (p_out - p_B) / (dy / 2).
      const double p_top = top ? 2.0 * p_out - a_p[B] : a_p[T];
      double ap = kExplicit ? 0.0 : erf / dt + coupled(coupling.k_y, f);
      double b = kExplicit ? 0.0
                           : erof * a_v_old[f] / dt + coupled(coupling.s_y, f) + erf * gy -
                                 epsf * (p_top - a_p[B]) * inv_dy;
      double sum_nb = 0.0, nb_value = 0.0, ap_viscous = 0.0;
      auto neighbour = [&](E::Entry k, bool unknown, double a) {
        if (unknown) {
          if (kExplicit) {
            const int nb = k == E::E ? w.fy(i + 1, j) : k == E::W ? w.fy(i - 1, j)
                         : k == E::N ? w.fy(i, j + 1) : w.fy(i, j - 1);
            nb_value += a * a_v[nb];
          } else {
            s.add(r, k, -a);
          }
          sum_nb += a;
        }
      };
      const bool has_e = i + 1 < nx, has_w = i > 0, has_s = j > 1;
      const double v_in = a_v[w.fy(i, 0)];
      const double fn =
          top ? a_flux_y[f] : 0.5 * (a_flux_y[f] + a_flux_y[w.fy(i, j + 1)]);
      const double fs = 0.5 * (a_flux_y[w.fy(i, j - 1)] + a_flux_y[f]);
      const double fe = 0.5 * (a_flux_x[w.fx(i + 1, j - 1)] + a_flux_x[w.fx(i + 1, j)]);
      const double fw = 0.5 * (a_flux_x[w.fx(i, j - 1)] + a_flux_x[w.fx(i, j)]);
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
        const double cs = a_eps[B] * mu_dy2;
        ap += cs;
        if (has_s) neighbour(E::S, true, cs);
        else b += cs * v_in;
        if (!top) {
          const double cn = a_eps[T] * mu_dy2;
          ap += cn;
          neighbour(E::N, true, cn);
        }
        const double ee = 0.25 * (a_eps[B] + a_eps[T] + a_eps[w.c(i + 1, j - 1)] +
                                  a_eps[w.c(i + 1, j)]);
        const double ew = 0.25 * (a_eps[B] + a_eps[T] + a_eps[w.c(i - 1, j - 1)] +
                                  a_eps[w.c(i - 1, j)]);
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
        b += ((top ? 0.0 : a_tau_n[T]) - a_tau_n[B]) * inv_dy;
        const double te =
            has_e && !top ? ee * mu * (a_u[w.fx(i + 1, j)] - a_u[w.fx(i + 1, j - 1)]) * inv_dy : 0.0;
        const double tw =
            has_w && !top ? ew * mu * (a_u[w.fx(i, j)] - a_u[w.fx(i, j - 1)]) * inv_dy : 0.0;
        b += (te - tw) * inv_dx;
      }
      if (van_leer_on) {
        auto vv = [&](int ii, int jj) {  // v with the boundary values of the convection
          if (jj <= 0) return a_v[w.fy(std::clamp(ii, 0, nx - 1), 0)];
          if (jj > ny) return a_v[w.fy(std::clamp(ii, 0, nx - 1), ny)];
          if (ii < 0 || ii >= nx) return no_slip ? -a_v[w.fy(std::clamp(ii, 0, nx - 1), jj)]
                                                 : a_v[w.fy(std::clamp(ii, 0, nx - 1), jj)];
          return a_v[w.fy(ii, jj)];
        };
        const double up = a_v[f];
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
        a_b_v[f] = erof * a_v_old[f] / dt + coupled(coupling.s_y, f) + nb_value - ap * a_v[f] + b;
        raise_stability(worst, ap, ap_viscous, erof, k);
      } else {
        s.add(r, E::P, ap);
        s.rhs[r] = b;
        s.x[r] = a_v[f];
        const double floor = 0.5 * (erf / dt + coupled(coupling.k_y, f));
        a_d_v[f] = epsf / std::max(ap - sum_nb, floor);
      }
    }
  return worst;
}

void MacDiscretisation::assemble_pressure() {
  StencilSystem& s = pressure;
  const double storage = beta / dt, inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  const int sc = nx + 2;
  // Each face's response, once (both cells of a face use it, with opposite signs): with er_up
  // the donor-cell mass, coef = er_up d / h^2 (the pressure-difference response), dens = u beta
  // / h (the donor density's) and cm = er_up m beta / (2 h) (the face mass's: m, the velocity's
  // response to its own mass, m_u, m_v, is 0 in the implicit scheme; d(eps rho_g)_f = (eps_P dp_P
  // + eps_nb dp_nb) beta / 2). The top face's pressure response is doubled: its ghost pressure
  // 2 p_out - p_P moves by -dp_P; its ghost density is that of p_out, fixed. Negating a product
  // is exact, so the values are those once computed per cell with the sign in front. The wall
  // faces keep zeros (u = 0 there, and nothing writes them).
  for (int j = 0; j < ny; ++j) {
    const double* cl_er = er.data() + c(-1, j);  // cell (i - 1, j): the left cell of face i
    const double* f_u = u.data() + fx(0, j);
    const double* f_d = d_u.data() + fx(0, j);
    const double* f_m = m_u.data() + fx(0, j);
    double* o_coef = resp_coef_x_.data() + fx(0, j);
    double* o_dens = resp_dens_x_.data() + fx(0, j);
    double* o_mass = resp_mass_x_.data() + fx(0, j);
    HSDPM_IVDEP
    for (int i = 1; i < nx; ++i) {
      const double vel = f_u[i];
      const double er_l = cl_er[i], er_r = cl_er[i + 1];
      const double er_up = vel >= 0.0 ? er_l : er_r;
      o_coef[i] = er_up * f_d[i] * (inv_dx * inv_dx);
      o_dens[i] = vel * beta * inv_dx;
      o_mass[i] = er_up * f_m[i] * 0.5 * beta * inv_dx;
    }
  }
  for (int j = 1; j <= ny; ++j) {
    const double* cb_er = er.data() + c(0, j - 1);  // cell (i, j - 1), below face (i, j)
    const double* f_v = v.data() + fy(0, j);
    const double* f_d = d_v.data() + fy(0, j);
    const double* f_m = m_v.data() + fy(0, j);
    double* o_coef = resp_coef_y_.data() + fy(0, j);
    double* o_dens = resp_dens_y_.data() + fy(0, j);
    double* o_mass = resp_mass_y_.data() + fy(0, j);
    const double d_factor = j < ny ? 1.0 : 2.0;
    HSDPM_IVDEP
    for (int i = 0; i < nx; ++i) {
      const double vel = f_v[i];
      const double er_b = cb_er[i], er_t = cb_er[sc + i];
      const double er_up = vel >= 0.0 ? er_b : er_t;
      o_coef[i] = er_up * (d_factor * f_d[i]) * (inv_dy * inv_dy);
      o_dens[i] = vel * beta * inv_dy;
      o_mass[i] = er_up * f_m[i] * 0.5 * beta * inv_dy;
    }
  }
  // Each row's five values are summed in locals, in the order the terms were once added to the
  // sparse matrix (per face E, W, N, S: coef, dens, cm), and stored once (every row is written,
  // so nothing is cleared). Outgoing faces (E, N) enter with +, incoming (W, S) with -; the
  // donor density term goes to the upwind cell. A term that does not apply is added as a zero (a
  // donor-density term times a 0 / 1 mask; the wall faces' terms are 0, and so is the face-mass
  // term where m = 0), which leaves every sum as it was (none of them is -0): the loop has no
  // branches and vectorises. (A non-finite velocity would now turn the row into NaN: the step
  // fails, as it did before through the residual.)
  double* const a_p = s.values(E::P);
  double* const a_w = s.values(E::W);
  double* const a_e = s.values(E::E);
  double* const a_s = s.values(E::S);
  double* const a_n = s.values(E::N);
  auto row = [&](int j, auto has_n, auto has_s) {
    const double* e = eps.data() + c(0, j);
    const double* xu = u.data() + fx(0, j);  // face i: the cell's W face, i + 1: its E face
    const double* xc = resp_coef_x_.data() + fx(0, j);
    const double* xd = resp_dens_x_.data() + fx(0, j);
    const double* xa = resp_mass_x_.data() + fx(0, j);
    const double* yv = v.data() + fy(0, j);  // face i: the cell's S face, sc + i: its N face
    const double* yc = resp_coef_y_.data() + fy(0, j);
    const double* yd = resp_dens_y_.data() + fy(0, j);
    const double* ya = resp_mass_y_.data() + fy(0, j);
    const double* res = residual.data() + cell_unknown(0, j);
    const int r0 = cell_unknown(0, j);
    double* rhs = s.rhs.data() + r0;
    double* x0 = s.x.data() + r0;
    double *op = a_p + r0, *ow = a_w + r0, *oe = a_e + r0, *os = a_s + r0, *on = a_n + r0;
    HSDPM_IVDEP
    for (int i = 0; i < nx; ++i) {
      const double eps_p = e[i];
      double ap = eps_p * storage, aw = 0.0, ae = 0.0, as = 0.0, an = 0.0;
      rhs[i] = -res[i];
      x0[i] = 0.0;
      {  // E face
        const double coef = xc[i + 1], to_p = xd[i + 1] * eps_p, to_nb = xd[i + 1] * e[i + 1];
        const double m_p = xa[i + 1] * eps_p, m_nb = xa[i + 1] * e[i + 1];
        const double out = xu[i + 1] >= 0.0 ? 1.0 : 0.0, back = 1.0 - out;
        ap += coef;
        ae += -coef;
        ap += to_p * out;
        ae += to_nb * back;
        ap += m_p;
        ae += m_nb;
      }
      {  // W face
        const double coef = xc[i], to_p = xd[i] * eps_p, to_nb = xd[i] * e[i - 1];
        const double m_p = xa[i] * eps_p, m_nb = xa[i] * e[i - 1];
        const double in = xu[i] < 0.0 ? 1.0 : 0.0, fwd = 1.0 - in;
        ap += coef;
        aw += -coef;
        ap -= to_p * in;
        aw -= to_nb * fwd;
        ap -= m_p;
        aw -= m_nb;
      }
      {  // N face (the outlet plane in the top row: no neighbour)
        const double coef = yc[sc + i], to_p = yd[sc + i] * eps_p, to_nb = yd[sc + i] * e[sc + i];
        const double m_p = ya[sc + i] * eps_p, m_nb = ya[sc + i] * e[sc + i];
        const double out = yv[sc + i] >= 0.0 ? 1.0 : 0.0, back = 1.0 - out;
        ap += coef;
        if constexpr (decltype(has_n)::value) an += -coef;
        ap += to_p * out;
        if constexpr (decltype(has_n)::value) an += to_nb * back;
        ap += m_p;
        if constexpr (decltype(has_n)::value) an += m_nb;
      }
      if constexpr (decltype(has_s)::value) {
        const double coef = yc[i], to_p = yd[i] * eps_p, to_nb = yd[i] * e[i - sc];
        const double m_p = ya[i] * eps_p, m_nb = ya[i] * e[i - sc];
        const double in = yv[i] < 0.0 ? 1.0 : 0.0, fwd = 1.0 - in;
        ap += coef;
        as += -coef;
        ap -= to_p * in;
        as -= to_nb * fwd;
        ap -= m_p;
        as -= m_nb;
      } else {
        ap += -inlet[i] * beta * inv_dy;  // inflow density from the local pressure
      }
      op[i] = ap;
      ow[i] = aw;
      oe[i] = ae;
      os[i] = as;
      on[i] = an;
    }
  };
  using yes = std::true_type;
  using no = std::false_type;
  for (int j = 0; j < ny; ++j) {
    if (j == 0 && j + 1 < ny) row(j, yes{}, no{});
    else if (j == 0) row(j, no{}, no{});
    else if (j + 1 < ny) row(j, yes{}, yes{});
    else row(j, no{}, yes{});
  }
}

void MacDiscretisation::normal_stress(bool x_direction) {
  MacDiscretisation& w = *this;
  const double inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double d = x_direction ? (w.u[w.fx(i + 1, j)] - w.u[w.fx(i, j)]) * inv_dx
                                   : (w.v[w.fy(i, j + 1)] - w.v[w.fy(i, j)]) * inv_dy;
      w.tau_n_[w.c(i, j)] = w.eps[w.c(i, j)] * mu * (d - third2 * div_at(i, j));
    }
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
  const double inv_dt = 1.0 / dt, inv_dx = 1.0 / dx, inv_dy = 1.0 / dy;
  const double* k_x = coupling.k_x != nullptr ? coupling.k_x : zeros_x_.data();
  const double* k_y = coupling.k_y != nullptr ? coupling.k_y : zeros_y_.data();
  // Row pointers indexed by i (cells (i - 1, j) at cl[i] for the x-faces, (i, j - 1) at cb[i]
  // and (i, j) at cb[sc + i] for the y-faces), so that the rows vectorise.
  const int sc = nx + 2;
  for (int j = 0; j < ny; ++j) {
    const double* cl_er = er.data() + c(-1, j);
    const double* cl_eps = eps.data() + c(-1, j);
    const double* cl_p = p.data() + c(-1, j);
    const double* f_b = b_u.data() + fx(0, j);
    const double* f_k = k_x + fx(0, j);
    double* f_u = u.data() + fx(0, j);
    double* f_d = d_u.data() + fx(0, j);
    double* f_m = m_u.data() + fx(0, j);
    HSDPM_IVDEP
    for (int i = 1; i < nx; ++i) {
      const double erf = 0.5 * (cl_er[i] + cl_er[i + 1]);
      const double epsf = 0.5 * (cl_eps[i] + cl_eps[i + 1]);
      const double ia = 1.0 / (erf * inv_dt + f_k[i]);
      const double uf = (f_b[i] + erf * gx - epsf * (cl_p[i + 1] - cl_p[i]) * inv_dx) * ia;
      f_u[i] = uf;
      f_d[i] = epsf * ia;
      f_m[i] = (gx - uf * inv_dt) * ia;
    }
  }
  auto v_row = [&](int j, auto top) {
    const double* cb_er = er.data() + c(0, j - 1);
    const double* cb_eps = eps.data() + c(0, j - 1);
    const double* cb_p = p.data() + c(0, j - 1);
    const double* f_b = b_v.data() + fy(0, j);
    const double* f_k = k_y + fy(0, j);
    double* f_v = v.data() + fy(0, j);
    double* f_d = d_v.data() + fy(0, j);
    double* f_m = m_v.data() + fy(0, j);
    // The outlet plane y = H holds p_out: above the top faces the ghost pressure is 2 p_out - p_B.
    const double two_p_out = 2.0 * p_out;
    HSDPM_IVDEP
    for (int i = 0; i < nx; ++i) {
      const double p_b = cb_p[i];
      double p_top;
      if constexpr (decltype(top)::value) p_top = two_p_out - p_b;
      else p_top = cb_p[sc + i];
      const double erf = 0.5 * (cb_er[i] + cb_er[sc + i]);
      const double epsf = 0.5 * (cb_eps[i] + cb_eps[sc + i]);
      const double ia = 1.0 / (erf * inv_dt + f_k[i]);
      const double vf = (f_b[i] + erf * gy - epsf * (p_top - p_b) * inv_dy) * ia;
      f_v[i] = vf;
      f_d[i] = epsf * ia;
      f_m[i] = (gy - vf * inv_dt) * ia;
    }
  };
  for (int j = 1; j < ny; ++j) v_row(j, std::false_type{});
  v_row(ny, std::true_type{});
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
