// plugins/gas_solver/implicit_pressure/implicit_pressure.cpp - the implicit pressure-correction gas
// solver (see implicit_pressure.hpp for the equations and docs/gas.md for the discretisation).
//
// Unknowns: p in the nx * ny interior cells; u on the interior x-faces i = 1 .. nx-1 (the side
// walls i = 0, nx carry u = 0); v on the y-faces j = 1 .. ny (j = 0 is the inlet with a prescribed
// superficial velocity, j = ny the outlet towards the pressure ghost cells at p_out).
#include "gas_solver/implicit_pressure/implicit_pressure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

namespace hsdpm::gas_implicit {

namespace {

constexpr double kGasConstant = 8.314462618;  // R [J mol^-1 K^-1]
constexpr int kAutoDirectLimit = 20000;       // "auto": SparseLU up to this many cells

using SpMat = Eigen::SparseMatrix<double>;  // column major, as SparseLU wants

// A step that cannot be completed; the fields stay at t and the host is asked for a smaller dt.
struct StepFailure {
  const char* why;
};

int integer(const sdk::json& params, const char* key) {
  const auto it = params.find(key);
  if (it == params.end() || !it->is_number())
    throw sdk::ParamError(std::string("/") + key + ": expected an integer");
  const double value = it->get<double>();
  if (value != std::floor(value))
    throw sdk::ParamError(std::string("/") + key + ": must be an integer, got " +
                          sdk::format_number(value));
  return static_cast<int>(std::max(-1e9, std::min(1e9, value)));
}

std::string choice(const sdk::json& params, const char* key,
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

// A sparse matrix with a fixed 5-point pattern (entries P, W, E, S, N of each row, -1 where a
// neighbour is not an unknown); values are refilled in place at every assembly.
class StencilSystem {
 public:
  enum Entry { P = 0, W = 1, E = 2, S = 3, N = 4 };

  void build(int n, const std::vector<std::array<int, 5>>& columns) {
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
    rhs.setZero(n);
    x.setZero(n);
  }
  void clear() { std::fill(a_.valuePtr(), a_.valuePtr() + a_.nonZeros(), 0.0); }
  void add(int row, Entry k, double value) { a_.valuePtr()[offset_[5 * row + k]] += value; }
  const SpMat& matrix() const { return a_; }

  Eigen::VectorXd rhs, x;

 private:
  SpMat a_;
  std::vector<int> offset_;
};

// The linear solver of one system: SparseLU (pattern analysed once), BiCGSTAB + ILUT, or BiCGSTAB
// with a diagonal (Jacobi) preconditioner.
class LinearSolver {
 public:
  void configure(bool direct, double tolerance, int max_iterations, bool jacobi = false) {
    direct_ = direct;
    jacobi_ = jacobi;
    analysed_ = false;
    iterative_.setTolerance(tolerance);
    iterative_.setMaxIterations(max_iterations);
    jacobi_solver_.setTolerance(tolerance);
    jacobi_solver_.setMaxIterations(max_iterations);
  }
  // Solves A x = b starting from x; returns the iterations used (1 for the direct solver).
  int solve(const SpMat& a, const Eigen::VectorXd& b, Eigen::VectorXd& x) {
    if (direct_) {
      if (!analysed_) {
        direct_lu_.analyzePattern(a);
        analysed_ = true;
      }
      direct_lu_.factorize(a);
      if (direct_lu_.info() != Eigen::Success) throw StepFailure{"singular linear system"};
      x = direct_lu_.solve(b);
      if (!x.allFinite()) throw StepFailure{"linear solve produced NaN or Inf"};
      return 1;
    }
    if (jacobi_) {
      jacobi_solver_.compute(a);
      x = jacobi_solver_.solveWithGuess(b, Eigen::VectorXd(x));
      if (!x.allFinite() || jacobi_solver_.info() != Eigen::Success)
        throw StepFailure{"BiCGSTAB (Jacobi) did not converge"};
      return static_cast<int>(jacobi_solver_.iterations());
    }
    iterative_.compute(a);
    if (iterative_.info() != Eigen::Success) throw StepFailure{"ILUT preconditioner failed"};
    Eigen::VectorXd guess = x;
    x = iterative_.solveWithGuess(b, guess);
    if (!x.allFinite()) throw StepFailure{"linear solve produced NaN or Inf"};
    return static_cast<int>(iterative_.iterations());
  }

 private:
  bool direct_ = true;
  bool jacobi_ = false;
  bool analysed_ = false;
  Eigen::BiCGSTAB<SpMat, Eigen::DiagonalPreconditioner<double>> jacobi_solver_;
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> direct_lu_;
  Eigen::BiCGSTAB<SpMat, Eigen::IncompleteLUT<double>> iterative_;
};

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

struct ImplicitPressure::Workspace {
  int nx = 0, ny = 0;
  double dx = 0, dy = 0;
  // Cells, ABI layout with ghosts.
  std::vector<double> p, er, er_old, eps, eps_old;
  // Faces, ABI layout.
  std::vector<double> u, v, u_old, v_old, d_u, d_v, flux_x, flux_y;
  std::vector<double> residual;  // interior cells, index i + j nx
  StencilSystem mom_u, mom_v, pressure;
  LinearSolver lin_u, lin_v, lin_p;

  int c(int i, int j) const { return (i + 1) + (j + 1) * (nx + 2); }
  int fx(int i, int j) const { return i + (j + 1) * (nx + 1); }
  int fy(int i, int j) const { return (i + 1) + j * (nx + 2); }
  int cell_unknown(int i, int j) const { return i + j * nx; }
  int u_unknown(int i, int j) const { return (i - 1) + j * (nx - 1); }
  int v_unknown(int i, int j) const { return i + (j - 1) * nx; }
};

ImplicitPressure::ImplicitPressure(const sdk::json& params) {
  settings_.tolerance = sdk::number(params, "tolerance");
  sdk::require(settings_.tolerance > 0.0 && settings_.tolerance <= 0.01, "tolerance",
               "in (0, 0.01]", settings_.tolerance);
  settings_.max_iterations = integer(params, "max_iterations");
  sdk::require(settings_.max_iterations >= 1 && settings_.max_iterations <= 10000,
               "max_iterations", "an integer in [1, 10000]", settings_.max_iterations);
  settings_.linear_solver = choice(params, "linear_solver", {"auto", "sparse_lu", "bicgstab_ilut"});
  settings_.momentum_solver = choice(params, "momentum_solver", {"bicgstab_jacobi", "as_pressure"});
  settings_.linear_tolerance = sdk::number(params, "linear_tolerance");
  sdk::require(settings_.linear_tolerance > 0.0 && settings_.linear_tolerance <= 0.1,
               "linear_tolerance", "in (0, 0.1]", settings_.linear_tolerance);
  settings_.max_linear_iterations = integer(params, "max_linear_iterations");
  sdk::require(settings_.max_linear_iterations >= 1 && settings_.max_linear_iterations <= 100000,
               "max_linear_iterations", "an integer in [1, 100000]",
               settings_.max_linear_iterations);
  settings_.convection = choice(params, "convection", {"upwind", "van_leer"});
  settings_.anderson_depth = integer(params, "anderson_depth");
  sdk::require(settings_.anderson_depth >= 0 && settings_.anderson_depth <= 20, "anderson_depth",
               "an integer in [0, 20]", settings_.anderson_depth);
}

ImplicitPressure::~ImplicitPressure() = default;

void ImplicitPressure::setup(const hsdpm_gas_grid& grid) {
  auto ws = std::make_unique<Workspace>();
  Workspace& w = *ws;
  w.nx = static_cast<int>(grid.nx);
  w.ny = static_cast<int>(grid.ny);
  w.dx = grid.dx;
  w.dy = grid.dy;
  const int nx = w.nx, ny = w.ny;
  const size_t n_cells = static_cast<size_t>(nx + 2) * (ny + 2);
  const size_t n_fx = static_cast<size_t>(nx + 1) * (ny + 2);
  const size_t n_fy = static_cast<size_t>(nx + 2) * (ny + 1);
  for (auto* a : {&w.p, &w.er, &w.er_old, &w.eps, &w.eps_old}) a->assign(n_cells, 0.0);
  for (auto* a : {&w.u, &w.u_old, &w.d_u, &w.flux_x}) a->assign(n_fx, 0.0);
  for (auto* a : {&w.v, &w.v_old, &w.d_v, &w.flux_y}) a->assign(n_fy, 0.0);
  w.residual.assign(static_cast<size_t>(nx) * ny, 0.0);

  using E = StencilSystem;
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

  const bool direct = settings_.linear_solver == "sparse_lu" ||
                      (settings_.linear_solver == "auto" && nx * ny <= kAutoDirectLimit);
  const bool jacobi = settings_.momentum_solver == "bicgstab_jacobi";
  for (auto* s : {&w.lin_u, &w.lin_v})
    s->configure(direct && !jacobi, settings_.linear_tolerance, settings_.max_linear_iterations, jacobi);
  w.lin_p.configure(direct, settings_.linear_tolerance, settings_.max_linear_iterations);
  ws_ = std::move(ws);
}

hsdpm_status ImplicitPressure::advance(double /*t*/, double dt, const hsdpm_gas_grid& grid,
                                       hsdpm_gas_fields& fields,
                                       const hsdpm_gas_coupling& coupling,
                                       const hsdpm_gas_boundary& boundary,
                                       hsdpm_gas_step_report& report) {
  if (!ws_) throw sdk::ArgumentError("advance: setup() was not called");
  Workspace& w = *ws_;
  if (static_cast<int>(grid.nx) != w.nx || static_cast<int>(grid.ny) != w.ny ||
      grid.dx != w.dx || grid.dy != w.dy)
    throw sdk::ArgumentError("advance: the grid differs from the one given to setup()");
  const double mu = boundary.viscosity;
  const double p_out = boundary.outlet_pressure;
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
  const bool no_slip = boundary.walls == HSDPM_GAS_WALL_NO_SLIP;
  const bool van_leer_on = settings_.convection == "van_leer";

  const int nx = w.nx, ny = w.ny;
  const double dx = w.dx, dy = w.dy;
  const double beta = boundary.molar_mass / (kGasConstant * boundary.temperature);  // drho/dp
  const double gx = boundary.gravity[0], gy = boundary.gravity[1];
  const double* inlet = boundary.inlet_v;
  auto coupled = [](const double* a, int idx) { return a != nullptr ? a[idx] : 0.0; };

  // --- Inputs: void fractions with zero-gradient ghosts, old mass, old velocities, first guess.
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

  auto update_mass = [&]() {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) w.er[w.c(i, j)] = w.eps[w.c(i, j)] * beta * w.p[w.c(i, j)];
    for (int i = 0; i < nx; ++i) w.er[w.c(i, ny)] = w.eps[w.c(i, ny)] * beta * p_out;
  };
  // Donor-cell mass fluxes (eps rho_g u) per unit area on every face; ghost rows of flux_x copy
  // the neighbouring interior row at the top (zero gradient) and are 0 at the bottom.
  auto update_fluxes = [&]() {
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
  };
  // Max over cells of |D_c| dt / (eps rho_g)_c, D_c the continuity residual [kg m^-3 s^-1].
  auto mass_residual = [&]() {
    double worst = 0.0;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double d = (w.er[w.c(i, j)] - w.er_old[w.c(i, j)]) / dt +
                         (w.flux_x[w.fx(i + 1, j)] - w.flux_x[w.fx(i, j)]) / dx +
                         (w.flux_y[w.fy(i, j + 1)] - w.flux_y[w.fy(i, j)]) / dy;
        w.residual[w.cell_unknown(i, j)] = d;
        const double rel = std::fabs(d) * dt / w.er[w.c(i, j)];
        if (!(rel <= worst)) worst = rel;  // NaN propagates
      }
    return worst;
  };
  using E = StencilSystem;
  const double third2 = 2.0 / 3.0;
  auto div_at = [&](int i, int j) {
    return (w.u[w.fx(i + 1, j)] - w.u[w.fx(i, j)]) / dx +
           (w.v[w.fy(i, j + 1)] - w.v[w.fy(i, j)]) / dy;
  };
  uint32_t linear_iterations = 0;

  // --- x-momentum on the interior x-faces.
  auto solve_u = [&]() {
    if (nx < 2) return;
    StencilSystem& s = w.mom_u;
    s.clear();
    for (int j = 0; j < ny; ++j)
      for (int i = 1; i < nx; ++i) {
        const int r = w.u_unknown(i, j);
        const int L = w.c(i - 1, j), R = w.c(i, j), f = w.fx(i, j);
        const double erf = 0.5 * (w.er[L] + w.er[R]);
        const double erof = 0.5 * (w.er_old[L] + w.er_old[R]);
        const double epsf = 0.5 * (w.eps[L] + w.eps[R]);
        double ap = erf / dt + coupled(coupling.k_x, f);
        double b = erof * w.u_old[f] / dt + coupled(coupling.s_x, f) + erf * gx -
                   epsf * (w.p[R] - w.p[L]) / dx;
        double sum_nb = 0.0;
        auto neighbour = [&](E::Entry k, bool unknown, double a) {
          if (unknown) {
            s.add(r, k, -a);
            sum_nb += a;
          }
        };
        const bool has_e = i + 1 < nx, has_w = i - 1 > 0, has_n = j + 1 < ny, has_s = j > 0;
        // Convection, donor cell, mass fluxes lagged (Picard).
        const double fe = 0.5 * (w.flux_x[w.fx(i, j)] + w.flux_x[w.fx(i + 1, j)]);
        const double fw = 0.5 * (w.flux_x[w.fx(i - 1, j)] + w.flux_x[w.fx(i, j)]);
        const double fn = 0.5 * (w.flux_y[w.fy(i - 1, j + 1)] + w.flux_y[w.fy(i, j + 1)]);
        const double fs = 0.5 * (w.flux_y[w.fy(i - 1, j)] + w.flux_y[w.fy(i, j)]);
        ap += std::max(fe, 0.0) / dx + std::max(-fw, 0.0) / dx + std::max(fn, 0.0) / dy +
              std::max(-fs, 0.0) / dy;
        neighbour(E::E, has_e, std::max(-fe, 0.0) / dx);  // wall: u = 0
        neighbour(E::W, has_w, std::max(fw, 0.0) / dx);
        if (has_n) neighbour(E::N, true, std::max(-fn, 0.0) / dy);
        else ap -= std::max(-fn, 0.0) / dy;  // outlet: zero gradient, u_N = u_P
        if (has_s) neighbour(E::S, true, std::max(fs, 0.0) / dy);  // inlet: gas enters with u = 0
        // Viscous stress: the Laplacian part implicit, the rest lagged.
        if (mu > 0.0) {
          const double ce = w.eps[R] * mu / (dx * dx), cw = w.eps[L] * mu / (dx * dx);
          const double en = 0.25 * (w.eps[L] + w.eps[R] + w.eps[w.c(i - 1, j + 1)] +
                                    w.eps[w.c(i, j + 1)]);
          const double es = 0.25 * (w.eps[L] + w.eps[R] + w.eps[w.c(i - 1, j - 1)] +
                                    w.eps[w.c(i, j - 1)]);
          const double cn = en * mu / (dy * dy), cs = es * mu / (dy * dy);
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
          auto normal = [&](int ci) {
            const double ux = (w.u[w.fx(ci + 1, j)] - w.u[w.fx(ci, j)]) / dx;
            return w.eps[w.c(ci, j)] * mu * (ux - third2 * div_at(ci, j));
          };
          b += (normal(i) - normal(i - 1)) / dx;
          const double tn =
              has_n ? en * mu * (w.v[w.fy(i, j + 1)] - w.v[w.fy(i - 1, j + 1)]) / dx : 0.0;
          const double ts = es * mu * (w.v[w.fy(i, j)] - w.v[w.fy(i - 1, j)]) / dx;
          b += (tn - ts) / dy;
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
                           : limited_correction(fe, uu(i + 1, j), up, uu(i + 2, j))) / dx;
          corr -= (fw >= 0 ? limited_correction(fw, uu(i - 1, j), up, uu(i - 2, j))
                           : limited_correction(fw, up, uu(i - 1, j), uu(i + 1, j))) / dx;
          corr += (fn >= 0 ? limited_correction(fn, up, uu(i, j + 1), uu(i, j - 1))
                           : limited_correction(fn, uu(i, j + 1), up, uu(i, j + 2))) / dy;
          corr -= (fs >= 0 ? limited_correction(fs, uu(i, j - 1), up, uu(i, j - 2))
                           : limited_correction(fs, up, uu(i, j - 1), uu(i, j + 1))) / dy;
          b -= corr;
        }
        s.add(r, E::P, ap);
        s.rhs[r] = b;
        s.x[r] = w.u[f];
        const double floor = 0.5 * (erf / dt + coupled(coupling.k_x, f));
        w.d_u[f] = epsf / std::max(ap - sum_nb, floor);
      }
    linear_iterations += static_cast<uint32_t>(w.lin_u.solve(s.matrix(), s.rhs, s.x));
    for (int j = 0; j < ny; ++j)
      for (int i = 1; i < nx; ++i) w.u[w.fx(i, j)] = s.x[w.u_unknown(i, j)];
  };

  // --- y-momentum on the y-faces j = 1 .. ny (j = ny: outlet, ghost cell at p_out above).
  auto solve_v = [&]() {
    StencilSystem& s = w.mom_v;
    s.clear();
    for (int j = 1; j <= ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int r = w.v_unknown(i, j);
        const bool top = j == ny;
        const int B = w.c(i, j - 1), T = w.c(i, j), f = w.fy(i, j);
        const double erf = 0.5 * (w.er[B] + w.er[T]);
        const double erof = 0.5 * (w.er_old[B] + w.er_old[T]);
        const double epsf = 0.5 * (w.eps[B] + w.eps[T]);
        const double p_top = top ? p_out : w.p[T];
        double ap = erf / dt + coupled(coupling.k_y, f);
        double b = erof * w.v_old[f] / dt + coupled(coupling.s_y, f) + erf * gy -
                   epsf * (p_top - w.p[B]) / dy;
        double sum_nb = 0.0;
        auto neighbour = [&](E::Entry k, bool unknown, double a) {
          if (unknown) {
            s.add(r, k, -a);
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
          ap += fn / dy;  // zero gradient above the outlet: v_N = v_P in both directions
        } else {
          ap += std::max(fn, 0.0) / dy;
          neighbour(E::N, true, std::max(-fn, 0.0) / dy);
        }
        ap += std::max(-fs, 0.0) / dy + std::max(fe, 0.0) / dx + std::max(-fw, 0.0) / dx;
        if (has_s) neighbour(E::S, true, std::max(fs, 0.0) / dy);
        else b += std::max(fs, 0.0) / dy * v_in;
        neighbour(E::E, has_e, std::max(-fe, 0.0) / dx);  // walls: no flux
        neighbour(E::W, has_w, std::max(fw, 0.0) / dx);
        if (mu > 0.0) {
          const double cs = w.eps[B] * mu / (dy * dy);
          ap += cs;
          if (has_s) neighbour(E::S, true, cs);
          else b += cs * v_in;
          if (!top) {
            const double cn = w.eps[T] * mu / (dy * dy);
            ap += cn;
            neighbour(E::N, true, cn);
          }
          const double ee = 0.25 * (w.eps[B] + w.eps[T] + w.eps[w.c(i + 1, j - 1)] +
                                    w.eps[w.c(i + 1, j)]);
          const double ew = 0.25 * (w.eps[B] + w.eps[T] + w.eps[w.c(i - 1, j - 1)] +
                                    w.eps[w.c(i - 1, j)]);
          const double ce = ee * mu / (dx * dx), cw = ew * mu / (dx * dx);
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
          auto normal = [&](int cj) {
            const double vy = (w.v[w.fy(i, cj + 1)] - w.v[w.fy(i, cj)]) / dy;
            return w.eps[w.c(i, cj)] * mu * (vy - third2 * div_at(i, cj));
          };
          b += ((top ? 0.0 : normal(j)) - normal(j - 1)) / dy;
          const double te =
              has_e && !top ? ee * mu * (w.u[w.fx(i + 1, j)] - w.u[w.fx(i + 1, j - 1)]) / dy : 0.0;
          const double tw =
              has_w && !top ? ew * mu * (w.u[w.fx(i, j)] - w.u[w.fx(i, j - 1)]) / dy : 0.0;
          b += (te - tw) / dx;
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
                             : limited_correction(fn, vv(i, j + 1), up, vv(i, j + 2))) / dy;
          corr -= (fs >= 0 ? limited_correction(fs, vv(i, j - 1), up, vv(i, j - 2))
                           : limited_correction(fs, up, vv(i, j - 1), vv(i, j + 1))) / dy;
          corr += (fe >= 0 ? limited_correction(fe, up, vv(i + 1, j), vv(i - 1, j))
                           : limited_correction(fe, vv(i + 1, j), up, vv(i + 2, j))) / dx;
          corr -= (fw >= 0 ? limited_correction(fw, vv(i - 1, j), up, vv(i - 2, j))
                           : limited_correction(fw, up, vv(i - 1, j), vv(i + 1, j))) / dx;
          b -= corr;
        }
        s.add(r, E::P, ap);
        s.rhs[r] = b;
        s.x[r] = w.v[f];
        const double floor = 0.5 * (erf / dt + coupled(coupling.k_y, f));
        w.d_v[f] = epsf / std::max(ap - sum_nb, floor);
      }
    linear_iterations += static_cast<uint32_t>(w.lin_v.solve(s.matrix(), s.rhs, s.x));
    for (int j = 1; j <= ny; ++j)
      for (int i = 0; i < nx; ++i) w.v[w.fy(i, j)] = s.x[w.v_unknown(i, j)];
  };

  // --- Newton step for the pressure: J dp = -D with the SIMPLEC velocity response
  // du_f = d_f (dp_left - dp_right) / dx and the donor-cell density response.
  auto correct_pressure = [&]() {
    StencilSystem& s = w.pressure;
    s.clear();
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int r = w.cell_unknown(i, j), P = w.c(i, j);
        s.add(r, E::P, w.eps[P] * beta / dt);
        s.rhs[r] = -w.residual[r];
        s.x[r] = 0.0;
        // Outgoing face with neighbour cell `nb` (or none): flux response enters with sign +1,
        // incoming face with sign -1. `own_first`: the face velocity points from P to nb.
        auto face = [&](double sign, double vel, double d, double h, bool nb_unknown,
                        E::Entry nb_entry, int nb_cell, bool nb_is_upwind_if_positive) {
          const bool from_p = (vel >= 0.0) != nb_is_upwind_if_positive;
          const double er_up = from_p ? w.er[P] : w.er[nb_cell];
          const double coef = er_up * d / (h * h);
          s.add(r, E::P, coef);
          if (nb_unknown) s.add(r, nb_entry, -coef);
          const double dens = sign * vel * beta / h;
          if (from_p) s.add(r, E::P, dens * w.eps[P]);
          else if (nb_unknown) s.add(r, nb_entry, dens * w.eps[nb_cell]);
        };
        if (i + 1 < nx)
          face(+1.0, w.u[w.fx(i + 1, j)], w.d_u[w.fx(i + 1, j)], dx, true, E::E, w.c(i + 1, j),
               false);
        if (i > 0)
          face(-1.0, w.u[w.fx(i, j)], w.d_u[w.fx(i, j)], dx, true, E::W, w.c(i - 1, j), true);
        face(+1.0, w.v[w.fy(i, j + 1)], w.d_v[w.fy(i, j + 1)], dy, j + 1 < ny, E::N,
             w.c(i, j + 1), false);
        if (j > 0)
          face(-1.0, w.v[w.fy(i, j)], w.d_v[w.fy(i, j)], dy, true, E::S, w.c(i, j - 1), true);
        else
          s.add(r, E::P, -inlet[i] * beta / dy);  // inflow density from the local pressure
      }
    linear_iterations += static_cast<uint32_t>(w.lin_p.solve(s.matrix(), s.rhs, s.x));
    const Eigen::VectorXd& dp = s.x;
    auto dp_at = [&](int i, int j) { return j >= ny ? 0.0 : dp[w.cell_unknown(i, j)]; };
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
  };

  // --- The outer (Newton / pressure-correction) iterations.
  // Anderson acceleration of the fixed point p -> G(p) (one predictor + correction cycle) over
  // the last `depth` iterates: it restores fast convergence where the SIMPLEC velocity response
  // is poor (viscous-dominated steps, mu dt / (rho dx^2) > 1) and is inert when the corrections
  // already converge quadratically.
  const int depth = settings_.anderson_depth;
  const int n_p = nx * ny;
  Eigen::MatrixXd hist_f(n_p, std::max(depth, 1)), hist_g(n_p, std::max(depth, 1));
  Eigen::VectorXd g_prev(n_p), f_prev(n_p), x_now(n_p), g_now(n_p), f_now(n_p);
  int n_hist = 0, head = 0;
  auto gather_p = [&](Eigen::VectorXd& out) {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) out[w.cell_unknown(i, j)] = w.p[w.c(i, j)];
  };
  double res = 0.0;
  int it = 0;
  try {
    for (;; ++it) {
      update_mass();
      update_fluxes();
      solve_u();
      solve_v();
      update_fluxes();
      res = mass_residual();
      if (res < settings_.tolerance) break;
      if (!std::isfinite(res) || it >= settings_.max_iterations) throw StepFailure{"no convergence"};
      if (depth > 0) gather_p(x_now);
      correct_pressure();
      if (depth > 0) {
        gather_p(g_now);
        f_now = g_now - x_now;
        if (it > 0) {
          hist_f.col(head) = f_now - f_prev;
          hist_g.col(head) = g_now - g_prev;
          head = (head + 1) % depth;
          n_hist = std::min(n_hist + 1, depth);
          const Eigen::MatrixXd df = hist_f.leftCols(n_hist), dg = hist_g.leftCols(n_hist);
          const Eigen::VectorXd gamma = df.colPivHouseholderQr().solve(f_now);
          const Eigen::VectorXd mixed = g_now - dg * gamma;
          if (mixed.allFinite() && mixed.minCoeff() > 0.0)
            for (int j = 0; j < ny; ++j)
              for (int i = 0; i < nx; ++i) w.p[w.c(i, j)] = mixed[w.cell_unknown(i, j)];
        }
        f_prev = f_now;
        g_prev = g_now;
      }
    }
  } catch (const StepFailure&) {
    report.outer_iterations = static_cast<uint32_t>(it);
    report.linear_iterations = linear_iterations;
    report.mass_residual = std::isfinite(res) ? res : HUGE_VAL;
    return HSDPM_W_RETRY_SMALLER;  // fields untouched: they are still those of time t
  }

  // --- Converged: write the fields at t + dt, ghosts included.
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      fields.p[w.c(i, j)] = w.p[w.c(i, j)];
      fields.rho_g[w.c(i, j)] = beta * w.p[w.c(i, j)];
    }
  for (int j = -1; j <= ny; ++j)
    for (int i = -1; i <= nx; ++i) {
      if (i >= 0 && i < nx && j >= 0 && j < ny) continue;
      const double pg = j == ny ? p_out
                                : fields.p[w.c(std::clamp(i, 0, nx - 1), std::clamp(j, 0, ny - 1))];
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
  report.outer_iterations = static_cast<uint32_t>(it);
  report.linear_iterations = linear_iterations;
  report.mass_residual = res;
  return HSDPM_OK;
}

}  // namespace hsdpm::gas_implicit
