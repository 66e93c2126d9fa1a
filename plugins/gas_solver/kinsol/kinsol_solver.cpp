// plugins/gas_solver/kinsol/kinsol_solver.cpp - the KINSOL Newton-Krylov gas solver (see
// kinsol_solver.hpp; the discrete equations are gas_solver/common's, docs/gas.md).
//
// Unknown vector x = [u on the interior x-faces | v on the y-faces j = 1 .. ny | p in the cells],
// in the orders of MacDiscretisation::u_unknown, v_unknown and cell_unknown.
#include "gas_solver/kinsol/kinsol_solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseLU>

#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_spbcgs.h>
#include <sunlinsol/sunlinsol_spgmr.h>

#include "gas_solver/common/mac_discretisation.hpp"

namespace hsdpm::gas_kinsol {

namespace {

using gas_common::SpMat;
using gas_common::StepFailure;
constexpr int kAutoDirectLimit = 20000;  // "auto": SparseLU blocks up to this many cells

// One block of the preconditioner: exact (SparseLU, pattern analysed once) or incomplete LU.
// Either is a fixed linear operator between set-ups, as a right preconditioner of GMRES must be.
class BlockSolver {
 public:
  void configure(bool exact) {
    exact_ = exact;
    analysed_ = false;
    values_.clear();
    ilut_.setDroptol(1e-4);
    ilut_.setFillfactor(10);
  }
  // Factorizes `a` and keeps its values (the pattern is the system's, fixed per grid): what
  // save_state needs to rebuild this very operator.
  bool exact() const { return exact_; }
  bool factorize(const SpMat& a) {
    values_.assign(a.valuePtr(), a.valuePtr() + a.nonZeros());
    if (a.rows() == 0) return true;
    if (exact_) {
      if (!analysed_) {
        lu_.analyzePattern(a);
        analysed_ = true;
      }
      lu_.factorize(a);
      return lu_.info() == Eigen::Success;
    }
    ilut_.compute(a);
    return ilut_.info() == Eigen::Success;
  }
  // The values of the matrix last factorized (empty before the first).
  const std::vector<double>& values() const { return values_; }
  // Factorizes the matrix of `pattern` with `values` (saved by values()): the same operator as the
  // saving instance's, bit for bit (the factorizations are deterministic, and SparseLU's ordering
  // depends on the pattern alone).
  bool refactorize(const SpMat& pattern, const std::vector<double>& values) {
    SpMat a = pattern;
    std::copy(values.begin(), values.end(), a.valuePtr());
    return factorize(a);
  }
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
    if (b.size() == 0) return;
    if (exact_)
      x = lu_.solve(b);
    else
      x = ilut_.solve(b);
  }

 private:
  bool exact_ = true;
  bool analysed_ = false;
  std::vector<double> values_;
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu_;
  Eigen::IncompleteLUT<double> ilut_;
};

// KINSOL's messages go to the step's error text instead of stderr.
void record_error(int /*code*/, const char* /*module*/, const char* function, char* msg,
                  void* data) {
  *static_cast<std::string*>(data) = std::string(function) + ": " + msg;
}

}  // namespace

struct KinsolGas::Workspace {
  gas_common::MacDiscretisation disc;
  int n_u = 0, n_v = 0, n_p = 0, n = 0;
  bool preconditioned = true;
  // Preconditioner state of the last set-up.
  BlockSolver block_u, block_v, block_p;
  std::vector<double> d_u, d_v, er_up_x, er_up_y;
  Eigen::VectorXd r_u, r_v, r_p, z_u, z_v, z_p;
  // Newton iterations since the preconditioner was last set up, counted across steps: the
  // factorisation of one step is a good preconditioner for the next ones.
  long since_setup = 0;
  bool have_setup = false;
  // SUNDIALS objects, owned here and freed in the destructor.
  SUNContext ctx = nullptr;
  N_Vector x = nullptr, uscale = nullptr, fscale = nullptr, constraints = nullptr;
  SUNLinearSolver ls = nullptr;
  void* kin = nullptr;
  std::string kinsol_error;

  ~Workspace() {
    if (kin != nullptr) KINFree(&kin);
    if (ls != nullptr) SUNLinSolFree(ls);
    for (N_Vector v : {x, uscale, fscale, constraints})
      if (v != nullptr) N_VDestroy(v);
    if (ctx != nullptr) SUNContext_Free(&ctx);
  }

  // The working state of the discretisation from x; false for a non-positive or non-finite p.
  bool load(const double* xs) {
    gas_common::MacDiscretisation& w = disc;
    for (int j = 0; j < w.ny; ++j)
      for (int i = 1; i < w.nx; ++i) w.u[w.fx(i, j)] = xs[w.u_unknown(i, j)];
    for (int j = 1; j <= w.ny; ++j)
      for (int i = 0; i < w.nx; ++i) w.v[w.fy(i, j)] = xs[n_u + w.v_unknown(i, j)];
    for (int j = 0; j < w.ny; ++j)
      for (int i = 0; i < w.nx; ++i) {
        const double pc = xs[n_u + n_v + w.cell_unknown(i, j)];
        if (!(pc > 0.0) || !std::isfinite(pc)) return false;
        w.p[w.c(i, j)] = pc;
      }
    for (int k = 0; k < n_u + n_v; ++k)
      if (!std::isfinite(xs[k])) return false;
    return true;
  }
  void store(double* xs) const {
    const gas_common::MacDiscretisation& w = disc;
    for (int j = 0; j < w.ny; ++j)
      for (int i = 1; i < w.nx; ++i) xs[w.u_unknown(i, j)] = w.u[w.fx(i, j)];
    for (int j = 1; j <= w.ny; ++j)
      for (int i = 0; i < w.nx; ++i) xs[n_u + w.v_unknown(i, j)] = w.v[w.fy(i, j)];
    for (int j = 0; j < w.ny; ++j)
      for (int i = 0; i < w.nx; ++i) xs[n_u + n_v + w.cell_unknown(i, j)] = w.p[w.c(i, j)];
  }

  // F(x): momentum rows A(x) u - b(x), then the continuity residuals.
  void residual(double* f) {
    gas_common::MacDiscretisation& w = disc;
    w.update_mass();
    w.update_fluxes();
    if (n_u > 0) {
      w.assemble_u();
      Eigen::Map<Eigen::VectorXd>(f, n_u) = w.mom_u.matrix() * w.mom_u.x - w.mom_u.rhs;
    }
    w.assemble_v();
    Eigen::Map<Eigen::VectorXd>(f + n_u, n_v) = w.mom_v.matrix() * w.mom_v.x - w.mom_v.rhs;
    w.mass_residual();
    std::copy(w.residual.begin(), w.residual.end(), f + n_u + n_v);
  }

  // Block SIMPLE set-up at the state x: the momentum blocks A_u, A_v, the SIMPLEC Schur
  // complement S of implicit_pressure, the SIMPLEC coefficients and the donor-cell face densities.
  bool precondition_setup(const double* xs) {
    gas_common::MacDiscretisation& w = disc;
    if (!load(xs)) return false;
    w.update_mass();
    w.update_fluxes();
    w.assemble_u();
    w.assemble_v();
    w.mass_residual();
    w.assemble_pressure();
    if (!block_u.factorize(w.mom_u.matrix()) || !block_v.factorize(w.mom_v.matrix()) ||
        !block_p.factorize(w.pressure.matrix()))
      return false;
    d_u = w.d_u;
    d_v = w.d_v;
    for (int j = 0; j < w.ny; ++j)
      for (int i = 1; i < w.nx; ++i)
        er_up_x[w.fx(i, j)] = w.u[w.fx(i, j)] >= 0.0 ? w.er[w.c(i - 1, j)] : w.er[w.c(i, j)];
    for (int j = 1; j <= w.ny; ++j)
      for (int i = 0; i < w.nx; ++i)
        er_up_y[w.fy(i, j)] = w.v[w.fy(i, j)] >= 0.0 ? w.er[w.c(i, j - 1)] : w.er[w.c(i, j)];
    return true;
  }

  // z = P^-1 r in place, P = [A 0; C S] [I D G; 0 I] (block lower-upper SIMPLE factorisation):
  // z* = A^-1 r_uv; S z_p = r_p - C z*; z_uv = z* - D G z_p (D G z_p: the SIMPLEC response).
  void precondition_solve(double* r) {
    const gas_common::MacDiscretisation& w = disc;
    const int nx = w.nx, ny = w.ny;
    r_u = Eigen::Map<Eigen::VectorXd>(r, n_u);
    r_v = Eigen::Map<Eigen::VectorXd>(r + n_u, n_v);
    r_p = Eigen::Map<Eigen::VectorXd>(r + n_u + n_v, n_p);
    block_u.solve(r_u, z_u);
    block_v.solve(r_v, z_v);
    auto zu = [&](int i, int j) { return (i <= 0 || i >= nx) ? 0.0 : z_u[w.u_unknown(i, j)]; };
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        double c = 0.0;
        c += er_up_x[w.fx(i + 1, j)] * zu(i + 1, j) / w.dx;
        c -= er_up_x[w.fx(i, j)] * zu(i, j) / w.dx;
        c += er_up_y[w.fy(i, j + 1)] * z_v[w.v_unknown(i, j + 1)] / w.dy;
        if (j > 0) c -= er_up_y[w.fy(i, j)] * z_v[w.v_unknown(i, j)] / w.dy;
        r_p[w.cell_unknown(i, j)] -= c;
      }
    block_p.solve(r_p, z_p);
    // The top ghost pressure, 2 p_out - p(ny-1), moves opposite to the cell below.
    auto zp = [&](int i, int j) {
      return j >= ny ? -z_p[w.cell_unknown(i, ny - 1)] : z_p[w.cell_unknown(i, j)];
    };
    for (int j = 0; j < ny; ++j)
      for (int i = 1; i < nx; ++i)
        r[w.u_unknown(i, j)] = z_u[w.u_unknown(i, j)] +
                               d_u[w.fx(i, j)] * (zp(i - 1, j) - zp(i, j)) / w.dx;
    for (int j = 1; j <= ny; ++j)
      for (int i = 0; i < nx; ++i)
        r[n_u + w.v_unknown(i, j)] = z_v[w.v_unknown(i, j)] +
                                     d_v[w.fy(i, j)] * (zp(i, j - 1) - zp(i, j)) / w.dy;
    std::copy(z_p.data(), z_p.data() + n_p, r + n_u + n_v);
  }
};

namespace {

using Workspace = KinsolGas::Workspace;

int residual_fn(N_Vector x, N_Vector f, void* data) {
  auto& w = *static_cast<Workspace*>(data);
  try {
    if (!w.load(N_VGetArrayPointer(x))) return 1;  // recoverable: KINSOL shortens the step
    w.residual(N_VGetArrayPointer(f));
    return 0;
  } catch (const std::exception& e) {
    w.kinsol_error = e.what();
    return -1;
  } catch (const StepFailure& e) {
    w.kinsol_error = e.why;
    return -1;
  }
}

int psetup_fn(N_Vector x, N_Vector, N_Vector, N_Vector, void* data) {
  auto& w = *static_cast<Workspace*>(data);
  try {
    if (!w.precondition_setup(N_VGetArrayPointer(x))) return 1;
    w.since_setup = 0;
    w.have_setup = true;
    return 0;
  } catch (...) {
    return -1;
  }
}

int psolve_fn(N_Vector, N_Vector, N_Vector, N_Vector, N_Vector v, void* data) {
  auto& w = *static_cast<Workspace*>(data);
  try {
    w.precondition_solve(N_VGetArrayPointer(v));
    return 0;
  } catch (...) {
    return -1;
  }
}

void check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("KINSOL set-up failed in ") + what);
}

}  // namespace

KinsolGas::KinsolGas(const sdk::json& params) {
  using gas_common::choice_param;
  using gas_common::integer_param;
  settings_.tolerance = sdk::number(params, "tolerance");
  sdk::require(settings_.tolerance > 0.0 && settings_.tolerance <= 0.01, "tolerance",
               "in (0, 0.01]", settings_.tolerance);
  settings_.velocity_scale = sdk::number(params, "velocity_scale");
  sdk::require(settings_.velocity_scale > 0.0 && settings_.velocity_scale <= 1000.0,
               "velocity_scale", "in (0, 1000] m/s", settings_.velocity_scale);
  settings_.max_iterations = integer_param(params, "max_iterations");
  sdk::require(settings_.max_iterations >= 1 && settings_.max_iterations <= 10000,
               "max_iterations", "an integer in [1, 10000]", settings_.max_iterations);
  settings_.krylov = choice_param(params, "krylov", {"spgmr", "spbcgs"});
  settings_.krylov_dimension = integer_param(params, "krylov_dimension");
  sdk::require(settings_.krylov_dimension >= 1 && settings_.krylov_dimension <= 500,
               "krylov_dimension", "an integer in [1, 500]", settings_.krylov_dimension);
  settings_.krylov_tolerance = sdk::number(params, "krylov_tolerance");
  sdk::require(settings_.krylov_tolerance > 0.0 && settings_.krylov_tolerance <= 0.5,
               "krylov_tolerance", "in (0, 0.5]", settings_.krylov_tolerance);
  settings_.preconditioner = choice_param(params, "preconditioner", {"simple", "none"});
  settings_.block_solver = choice_param(params, "block_solver", {"auto", "sparse_lu", "ilut"});
  settings_.preconditioner_reuse = integer_param(params, "preconditioner_reuse");
  sdk::require(settings_.preconditioner_reuse >= 1 && settings_.preconditioner_reuse <= 1000,
               "preconditioner_reuse", "an integer in [1, 1000]",
               settings_.preconditioner_reuse);
  settings_.globalization = choice_param(params, "globalization", {"line_search", "none"});
  settings_.convection = choice_param(params, "convection", {"upwind", "van_leer"});
}

KinsolGas::~KinsolGas() = default;

void KinsolGas::setup(const hsdpm_gas_grid& grid) {
  auto ws = std::make_unique<Workspace>();
  Workspace& w = *ws;
  w.disc.setup(grid, settings_.convection == "van_leer");
  w.n_u = w.disc.n_u();
  w.n_v = w.disc.n_v();
  w.n_p = w.disc.n_p();
  w.n = w.n_u + w.n_v + w.n_p;
  w.er_up_x.assign(w.disc.u.size(), 0.0);
  w.er_up_y.assign(w.disc.v.size(), 0.0);
  const bool exact = settings_.block_solver == "sparse_lu" ||
                     (settings_.block_solver == "auto" && w.n_p <= kAutoDirectLimit);
  for (BlockSolver* b : {&w.block_u, &w.block_v, &w.block_p}) b->configure(exact);
  w.preconditioned = settings_.preconditioner == "simple";

  check(SUNContext_Create(nullptr, &w.ctx), "SUNContext_Create");
  w.x = N_VNew_Serial(w.n, w.ctx);
  w.uscale = N_VNew_Serial(w.n, w.ctx);
  w.fscale = N_VNew_Serial(w.n, w.ctx);
  w.constraints = N_VNew_Serial(w.n, w.ctx);
  if (!w.x || !w.uscale || !w.fscale || !w.constraints)
    throw std::runtime_error("KINSOL set-up failed: cannot allocate vectors");
  // p > 0 (KINSOL constraint 2: strictly positive); velocities unconstrained.
  double* con = N_VGetArrayPointer(w.constraints);
  std::fill(con, con + w.n_u + w.n_v, 0.0);
  std::fill(con + w.n_u + w.n_v, con + w.n, 2.0);
  const int prec = w.preconditioned ? SUN_PREC_RIGHT : SUN_PREC_NONE;
  w.ls = settings_.krylov == "spgmr"
             ? SUNLinSol_SPGMR(w.x, prec, settings_.krylov_dimension, w.ctx)
             : SUNLinSol_SPBCGS(w.x, prec, settings_.krylov_dimension, w.ctx);
  if (w.ls == nullptr) throw std::runtime_error("KINSOL set-up failed: no Krylov solver");
  if (settings_.krylov == "spgmr") check(SUNLinSol_SPGMRSetMaxRestarts(w.ls, 2), "SetMaxRestarts");
  w.kin = KINCreate(w.ctx);
  if (w.kin == nullptr) throw std::runtime_error("KINSOL set-up failed: KINCreate");
  check(KINSetErrHandlerFn(w.kin, record_error, &w.kinsol_error), "KINSetErrHandlerFn");
  check(KINInit(w.kin, residual_fn, w.x), "KINInit");
  check(KINSetUserData(w.kin, &w), "KINSetUserData");
  check(KINSetLinearSolver(w.kin, w.ls, nullptr), "KINSetLinearSolver");
  if (w.preconditioned) check(KINSetPreconditioner(w.kin, psetup_fn, psolve_fn), "KINSetPreconditioner");
  check(KINSetConstraints(w.kin, w.constraints), "KINSetConstraints");
  // KINSOL's own test is on the fscale of the first iterate; the step is accepted on the final
  // state's residual (advance), so KINSOL aims a factor 2 lower to absorb the change of
  // (eps rho_g) within the step (< 1e-2 relative at fluidized-bed steps).
  check(KINSetFuncNormTol(w.kin, 0.5 * settings_.tolerance), "KINSetFuncNormTol");
  check(KINSetScaledStepTol(w.kin, 1e-14), "KINSetScaledStepTol");
  check(KINSetNumMaxIters(w.kin, settings_.max_iterations), "KINSetNumMaxIters");
  check(KINSetMaxSetupCalls(w.kin, settings_.preconditioner_reuse), "KINSetMaxSetupCalls");
  check(KINSetEtaForm(w.kin, KIN_ETACONSTANT), "KINSetEtaForm");
  check(KINSetEtaConstValue(w.kin, settings_.krylov_tolerance), "KINSetEtaConstValue");
  ws_ = std::move(ws);
}

hsdpm_status KinsolGas::advance(double /*t*/, double dt, const hsdpm_gas_grid& grid,
                                hsdpm_gas_fields& fields, const hsdpm_gas_coupling& coupling,
                                const hsdpm_gas_boundary& boundary,
                                hsdpm_gas_step_report& report) {
  if (!ws_) throw sdk::ArgumentError("advance: setup() was not called");
  Workspace& w = *ws_;
  gas_common::MacDiscretisation& d = w.disc;
  d.check_same_grid(grid);
  d.begin_step(dt, fields, coupling, boundary);

  // Scales from the first iterate (the state at t with the inlet of t + dt).
  double* xs = N_VGetArrayPointer(w.x);
  double* us = N_VGetArrayPointer(w.uscale);
  double* fs = N_VGetArrayPointer(w.fscale);
  w.store(xs);
  d.update_mass();
  d.update_fluxes();
  const double vs = settings_.velocity_scale;
  if (w.n_u > 0) {
    d.assemble_u();
    for (int k = 0; k < w.n_u; ++k) fs[k] = 1.0 / (d.mom_u.matrix().coeff(k, k) * vs);
  }
  d.assemble_v();
  for (int k = 0; k < w.n_v; ++k) fs[w.n_u + k] = 1.0 / (d.mom_v.matrix().coeff(k, k) * vs);
  for (int j = 0; j < d.ny; ++j)
    for (int i = 0; i < d.nx; ++i)
      fs[w.n_u + w.n_v + d.cell_unknown(i, j)] = dt / d.er[d.c(i, j)];
  std::fill(us, us + w.n_u + w.n_v, 1.0 / vs);
  std::fill(us + w.n_u + w.n_v, us + w.n, 1.0 / d.p_out);

  w.kinsol_error.clear();
  // Reuse the last preconditioner at the start of the step while it is younger than
  // preconditioner_reuse Newton iterations (KINSOL refreshes it within the step by the same
  // count, and when a Krylov solve fails with it). With preconditioner_reuse 1 never: also not
  // after a step that took no Newton iteration, so every step depends on its own start state
  // only. The preconditioner reused is part of the solver's state (save_state): a checkpoint holds
  // it, so a resumed run reuses the same one (docs/running.md, "Checkpoints and resuming").
  const bool reuse = w.preconditioned && w.have_setup && settings_.preconditioner_reuse > 1 &&
                     w.since_setup < settings_.preconditioner_reuse;
  KINSetNoInitSetup(w.kin, reuse ? SUNTRUE : SUNFALSE);
  const int strategy = settings_.globalization == "line_search" ? KIN_LINESEARCH : KIN_NONE;
  const int flag = KINSol(w.kin, w.x, strategy, w.uscale, w.fscale);
  // KINSol resets its counters at every call, so these are the step's.
  long nni = 0, nli = 0;
  KINGetNumNonlinSolvIters(w.kin, &nni);
  KINGetNumLinIters(w.kin, &nli);
  report.outer_iterations = static_cast<uint32_t>(nni);
  report.linear_iterations = static_cast<uint32_t>(nli);
  w.since_setup += nni;

  // Accept on the final state's own residuals, whatever KINSOL's reason to stop.
  double mass = HUGE_VAL, momentum = HUGE_VAL;
  if (flag >= 0 && w.load(xs)) {
    std::vector<double> f(static_cast<size_t>(w.n));
    w.residual(f.data());
    mass = d.mass_residual();
    momentum = 0.0;
    for (int k = 0; k < w.n_u + w.n_v; ++k) momentum = std::max(momentum, std::fabs(f[k] * fs[k]));
    if (!std::isfinite(momentum)) momentum = HUGE_VAL;
  }
  report.mass_residual = std::isfinite(mass) ? mass : HUGE_VAL;
  if (!(mass < settings_.tolerance && momentum < settings_.tolerance)) {
    w.have_setup = false;  // the retry starts from a fresh preconditioner
    return HSDPM_W_RETRY_SMALLER;  // fields untouched: they are still those of time t
  }
  d.write_back(fields);
  return HSDPM_OK;
}

// ---- The state entry ---------------------------------------------------------------------------
//
// Layout (version 1), in the machine's byte order:
//   char[8] "hsdpmKSG"  uint32 version  uint32 nx  uint32 ny  uint8 preconditioned  uint8 exact
//   uint8 have_setup  uint8 0  int64 since_setup
//   with have_setup: the values of A_u, A_v, S (each uint64 n and n float64, in the order of the
//   grid's fixed patterns), then d_u, d_v, er_up_x, er_up_y (uint64 n, n float64, ABI face layout).
// Everything else in the workspace is rebuilt by setup() or recomputed by every advance(), and
// KINSOL's own memory holds nothing from one KINSol call to the next but the settings (tested:
// with preconditioner_reuse 1 a resumed run is bit for bit without any state).

namespace {

constexpr char kStateMagic[8] = {'h', 's', 'd', 'p', 'm', 'K', 'S', 'G'};
constexpr uint32_t kStateVersion = 1;
constexpr size_t kStateHeaderBytes = sizeof(kStateMagic) + 3 * sizeof(uint32_t) + 4 + sizeof(int64_t);

}  // namespace

size_t KinsolGas::state_size() const {
  if (!ws_) throw sdk::ArgumentError("state_size: setup() was not called");
  const Workspace& w = *ws_;
  size_t n = kStateHeaderBytes;
  if (w.have_setup) {
    for (const BlockSolver* b : {&w.block_u, &w.block_v, &w.block_p})
      n += sdk::StateWriter::array_bytes<double>(b->values().size());
    for (const std::vector<double>* a : {&w.d_u, &w.d_v, &w.er_up_x, &w.er_up_y})
      n += sdk::StateWriter::array_bytes<double>(a->size());
  }
  return n;
}

void KinsolGas::save_state(sdk::StateWriter& out) const {
  if (!ws_) throw sdk::ArgumentError("save_state: setup() was not called");
  const Workspace& w = *ws_;
  out.put_bytes(kStateMagic, sizeof(kStateMagic));
  out.put<uint32_t>(kStateVersion);
  out.put<uint32_t>(static_cast<uint32_t>(w.disc.nx));
  out.put<uint32_t>(static_cast<uint32_t>(w.disc.ny));
  out.put<uint8_t>(w.preconditioned ? 1 : 0);
  out.put<uint8_t>(w.block_p.exact() ? 1 : 0);
  out.put<uint8_t>(w.have_setup ? 1 : 0);
  out.put<uint8_t>(0);
  out.put<int64_t>(w.since_setup);
  if (!w.have_setup) return;
  for (const BlockSolver* b : {&w.block_u, &w.block_v, &w.block_p}) out.put_vector(b->values());
  for (const std::vector<double>* a : {&w.d_u, &w.d_v, &w.er_up_x, &w.er_up_y}) out.put_vector(*a);
}

void KinsolGas::restore_state(sdk::StateReader& in) {
  if (!ws_) throw sdk::ArgumentError("restore_state: setup() was not called");
  Workspace& w = *ws_;
  // Until the whole state is read: a refused blob leaves the instance as after setup() (the next
  // step sets up a fresh preconditioner).
  w.have_setup = false;
  w.since_setup = 0;
  char magic[sizeof(kStateMagic)];
  in.get_bytes(magic, sizeof(magic));
  if (std::memcmp(magic, kStateMagic, sizeof(magic)) != 0)
    throw sdk::ArgumentError("restore_state: the saved state is not one of the kinsol gas solver "
                             "(another plugin's, or damaged)");
  const auto version = in.get<uint32_t>();
  if (version != kStateVersion)
    throw sdk::ArgumentError("restore_state: the saved state has kinsol's layout version " +
                             std::to_string(version) + "; this kinsol reads version " +
                             std::to_string(kStateVersion) + " only (resume with the plugin that wrote it)");
  const auto nx = in.get<uint32_t>(), ny = in.get<uint32_t>();
  if (nx != static_cast<uint32_t>(w.disc.nx) || ny != static_cast<uint32_t>(w.disc.ny))
    throw sdk::ArgumentError("restore_state: the saved state is of a " + std::to_string(nx) + " x " +
                             std::to_string(ny) + " grid, this one is " + std::to_string(w.disc.nx) +
                             " x " + std::to_string(w.disc.ny));
  const auto preconditioned = in.get<uint8_t>(), exact = in.get<uint8_t>();
  const auto have_setup = in.get<uint8_t>();
  in.get<uint8_t>();
  const auto since_setup = in.get<int64_t>();
  if ((preconditioned != 0) != w.preconditioned || (exact != 0) != w.block_p.exact())
    throw sdk::ArgumentError(std::string("restore_state: the saved state is of preconditioner \"") +
                             (preconditioned != 0 ? "simple" : "none") + "\" with " +
                             (exact != 0 ? "sparse_lu" : "ilut") + " blocks, this solver has \"" +
                             settings_.preconditioner + "\" with " +
                             (w.block_p.exact() ? "sparse_lu" : "ilut") + " blocks");
  if (have_setup > 1 || since_setup < 0)
    throw sdk::ArgumentError("restore_state: the saved state is damaged (flags out of range)");
  if (have_setup == 0) {
    w.since_setup = since_setup;
    return;
  }
  gas_common::MacDiscretisation& d = w.disc;
  const std::pair<BlockSolver*, const gas_common::StencilSystem*> blocks[] = {
      {&w.block_u, &d.mom_u}, {&w.block_v, &d.mom_v}, {&w.block_p, &d.pressure}};
  const char* names[] = {"the u momentum matrix", "the v momentum matrix", "the pressure matrix"};
  std::vector<double> values[3];
  for (int k = 0; k < 3; ++k) {
    values[k].resize(static_cast<size_t>(blocks[k].second->matrix().nonZeros()));
    in.get_vector(values[k], names[k]);
  }
  // d_u, d_v are copies of the discretisation's (empty until the first set-up).
  w.d_u.resize(d.d_u.size());
  w.d_v.resize(d.d_v.size());
  in.get_vector(w.d_u, "d_u");
  in.get_vector(w.d_v, "d_v");
  in.get_vector(w.er_up_x, "er_up_x");
  in.get_vector(w.er_up_y, "er_up_y");
  for (int k = 0; k < 3; ++k)
    if (!blocks[k].first->refactorize(blocks[k].second->matrix(), values[k]))
      throw sdk::ArgumentError(std::string("restore_state: ") + names[k] +
                               " of the saved state does not factorize (damaged)");
  w.since_setup = since_setup;
  w.have_setup = true;
}

}  // namespace hsdpm::gas_kinsol
