// Typed wrappers: the only place the core calls into plugin function tables.
#include "hsdpm/plugin/models.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <utility>

#include "hsdpm/schema/schema.hpp"

namespace hsdpm::plugin {

namespace {

// The call in flight (CallSite): set around every call into a plugin, read by a crash handler. A
// relaxed load and two relaxed stores per call, plain moves (an exchange would be a locked
// instruction, 20 cycles, in every collision); a crash handler runs in the thread it interrupts,
// which sees its own stores.
std::atomic<const CallSite*> g_in_flight{nullptr};

// Whether the wrappers check results (UncheckedResults turns it off for the conformance battery).
bool g_check_results = true;

// Marks a call in flight for its scope.
class InFlight {
 public:
  explicit InFlight(const CallSite& site) : previous_(g_in_flight.load(std::memory_order_relaxed)) {
    g_in_flight.store(&site, std::memory_order_relaxed);
  }
  ~InFlight() { g_in_flight.store(previous_, std::memory_order_relaxed); }
  InFlight(const InFlight&) = delete;
  InFlight& operator=(const InFlight&) = delete;

 private:
  const CallSite* previous_;
};

// Round-off allowance of the collision checks, relative to the scale of the terms summed: 1e-9 is
// far above double round-off (1e-16 per operation) and far below any physical gain (a restitution
// of 1.0001 gains 1e-4 of the normal kinetic energy).
constexpr double kCollisionTolerance = 1e-9;

// %.17g: the inputs of a fault are quoted exactly, so the author can reproduce the call.
std::string exact_text(double x) {
  std::ostringstream s;
  s.precision(17);
  s << x;
  return s.str();
}

// Numbers in JSON: non-finite values (which JSON lacks) as their text.
nlohmann::json number_json(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(exact_text(x)); }

// Reads a model's ops table after checking its header; the loader has checked it already, this
// guards the cast in one place.
template <class Ops>
const Ops* checked_ops(const hsdpm_model& model, uint32_t type, size_t min_size) {
  const auto* hdr = static_cast<const hsdpm_header*>(model.ops);
  if (hdr == nullptr || hdr->type != type || hdr->size < min_size)
    throw PluginError(std::string("model '") + model.name + "': unexpected function table");
  return static_cast<const Ops*>(model.ops);
}

}  // namespace

const CallSite* in_flight_call() { return g_in_flight.load(std::memory_order_relaxed); }

UncheckedResults::UncheckedResults() : previous_(g_check_results) { g_check_results = false; }
UncheckedResults::~UncheckedResults() { g_check_results = previous_; }

Instance::Instance(ModelEntry entry, const nlohmann::json& params) : entry_(std::move(entry)) {
  label_ = std::string(kind_name(entry_.model->kind)) + " '" + entry_.model->name + "' from [" +
           entry_.library->path().string() + "]";
  const hsdpm_plugin& plugin = entry_.library->descriptor();
  identity_ = std::string(kind_name(entry_.model->kind)) + " '" + entry_.model->name + "' (library '" +
              (plugin.library != nullptr ? plugin.library : "") + "' " + (plugin.version != nullptr ? plugin.version : "") +
              ", " + entry_.library->path().string() + ")";
  // Parameters are validated and completed against the model's schema here too, so that every
  // instance, from a case file or not, is created from normalised parameters (idempotent for a
  // resolved case).
  nlohmann::json normalized = params.is_null() ? nlohmann::json::object() : params;
  schema::validate(nlohmann::json::parse(entry_.model->params_schema), normalized, label_ + " params");
  const std::string text = normalized.dump();
  ErrorBuffer error;
  const hsdpm_status status =
      entry_.model->create(host_services(), text.c_str(), text.size(), &instance_, &error.err);
  if (status < 0 || instance_ == nullptr) {
    instance_ = nullptr;
    throw InputError(label_ + " refused its parameters: " +
                     (error.err.length > 0 ? error.message() : hsdpm_status_message(status)));
  }
}

Instance::Instance(Instance&& other) noexcept
    : entry_(std::move(other.entry_)), instance_(other.instance_), label_(std::move(other.label_)),
      identity_(std::move(other.identity_)) {
  other.instance_ = nullptr;
}

nlohmann::json Instance::identity_json() const {
  const hsdpm_plugin& plugin = entry_.library->descriptor();
  return {{"kind", kind_name(entry_.model->kind)},
          {"model", entry_.model->name},
          {"library", plugin.library != nullptr ? plugin.library : ""},
          {"version", plugin.version != nullptr ? plugin.version : ""},
          {"path", entry_.library->path().string()}};
}

CallSite Instance::call_site(const char* operation) const {
  CallSite site;
  site.text = std::string(operation) + "() of " + identity_;
  site.json = nlohmann::json(site.text).dump();
  site.json = site.json.substr(1, site.json.size() - 2);  // without the quotes
  return site;
}

void Instance::fault(const char* operation, const std::string& problem, const nlohmann::json& inputs) const {
  // The inputs first, then (keys "=> ...") what the plugin returned.
  std::string listed;
  for (const bool results : {false, true})
    for (const auto& [key, value] : inputs.items()) {
      if ((key.rfind("=> ", 0) == 0) != results) continue;
      if (!listed.empty()) listed += ", ";
      listed += key + " = " +
                (value.is_number_float() ? exact_text(value.get<double>())
                 : value.is_string()     ? value.get<std::string>()
                                         : value.dump());
    }
  nlohmann::json details = identity_json();
  details["call"] = operation;
  details["problem"] = problem;
  details["inputs"] = inputs;
  throw PluginFault(identity_ + ": " + operation + "() " + problem + (listed.empty() ? "" : " for " + listed) +
                        " (docs/plugin-faults.md)",
                    std::move(details));
}

Instance::~Instance() {
  if (instance_ != nullptr) entry_.model->destroy(instance_);
}

namespace {

[[noreturn]] void fail(const Instance& instance, const char* operation, hsdpm_status status,
                       const ErrorBuffer& error) {
  throw RunError(instance.label() + ": " + operation + " failed: " +
                 (error.err.length > 0 ? error.message() : hsdpm_status_message(status)));
}

}  // namespace

DragLaw::DragLaw(ModelEntry entry, const nlohmann::json& params)
    : instance_(std::move(entry), params),
      ops_(checked_ops<hsdpm_drag_ops>(instance_.model(), HSDPM_TYPE_DRAG_OPS, sizeof(hsdpm_drag_ops))),
      evaluate_site_(instance_.call_site("evaluate")) {}

namespace {

// Whether every x[0..n) is finite and not negative: a flag over the whole array (no branch per
// entry, so the loop vectorizes; one pass over the batch, a fraction of the law's own cost).
bool all_drag_valid(const double* x, size_t n) {
  bool bad = false;
  for (size_t i = 0; i < n; ++i) bad |= !(x[i] >= 0.0 && x[i] <= std::numeric_limits<double>::max());
  return !bad;
}

}  // namespace

hsdpm_status DragLaw::evaluate(const hsdpm_drag_batch& in, hsdpm_drag_result& out) const {
  ErrorBuffer error;
  hsdpm_status status;
  {
    const InFlight call(evaluate_site_);
    status = ops_->evaluate(instance_.get(), &in, &out, &error.err);
  }
  if (status < 0) fail(instance_, "evaluate", status, error);
  if (!g_check_results) return status;
  for (double* a : {out.f_d, out.k_p, out.beta}) {
    if (a == nullptr || all_drag_valid(a, in.n)) continue;
    for (size_t i = 0; i < in.n; ++i)
      if (!(a[i] >= 0.0 && a[i] <= std::numeric_limits<double>::max()))
        refuse(in, out, i, std::isfinite(a[i]) ? "returned a negative drag" : "returned a non-finite drag");
  }
  return status;
}

void DragLaw::refuse(const hsdpm_drag_batch& in, const hsdpm_drag_result& out, size_t i, const char* problem) const {
  nlohmann::json inputs = nlohmann::json::object();
  const std::pair<const char*, const double*> arrays[] = {
      {"d_p", in.d_p},           {"rho_g", in.rho_g}, {"mu_g", in.mu_g},   {"eps", in.eps},  {"u_slip", in.u_slip},
      {"d_sauter", in.d_sauter}, {"phi_s", in.phi_s}, {"=> f_d", out.f_d}, {"=> k_p", out.k_p}, {"=> beta", out.beta}};
  for (const auto& [name, a] : arrays)
    if (a != nullptr) inputs[name] = number_json(a[i]);
  inputs["batch_entry"] = i;
  inputs["batch_size"] = in.n;
  instance_.fault("evaluate", problem, inputs);
}

CollisionModel::CollisionModel(ModelEntry entry, const nlohmann::json& params)
    : instance_(std::move(entry), params),
      ops_(checked_ops<hsdpm_collision_ops>(instance_.model(), HSDPM_TYPE_COLLISION_OPS,
                                            sizeof(hsdpm_collision_ops))),
      resolve_site_(instance_.call_site("resolve")) {}

namespace {

double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

void CollisionModel::resolve(const hsdpm_collision_input& in, hsdpm_collision_output& out) const {
  ErrorBuffer error;
  hsdpm_status status;
  {
    const InFlight call(resolve_site_);
    status = ops_->resolve(instance_.get(), &in, &out, &error.err);
  }
  if (status < 0) fail(instance_, "resolve", status, error);
  if (!g_check_results) return;
  // The impulse applied as the engine applies it (hsdpm_collision.h): the kinetic energy it adds,
  // translational and rotational, of both bodies, must not be positive beyond the round-off of its
  // terms, and the normal relative speed after must not be approaching. NaN fails both tests.
  // Body k's spin changes by inv_i_k L_k with L_k = (-r_k n) x J = -r_k c, c = n x J, so its
  // rotational energy by -r_k (w_k . c) + inv_i_k r_k^2 |c|^2 / 2; the translational energies by
  // J . (v_a - v_b) + (inv_m_a + inv_m_b) |J|^2 / 2.
  const double* J = out.impulse;
  const double c[3] = {in.n[1] * J[2] - in.n[2] * J[1], in.n[2] * J[0] - in.n[0] * J[2], in.n[0] * J[1] - in.n[1] * J[0]};
  const double va = dot3(in.a.v, J), vb = dot3(in.b.v, J);
  const double wa = in.a.radius * dot3(in.a.w, c), wb = in.b.radius * dot3(in.b.w, c);
  const double inv_m = in.a.inv_m + in.b.inv_m;
  const double kick = 0.5 * (inv_m * dot3(J, J) + (in.a.inv_i * in.a.radius * in.a.radius +
                                                    in.b.inv_i * in.b.radius * in.b.radius) * dot3(c, c));
  const double gained = va - vb - wa - wb + kick;
  const double scale = std::abs(va) + std::abs(vb) + std::abs(wa) + std::abs(wb) + kick;
  const double na = dot3(in.n, in.a.v), nb = dot3(in.n, in.b.v);
  const double after = na - nb + inv_m * dot3(in.n, J);
  // The round-off of the normal speeds is that of each body's, not of their difference: two
  // bodies moving together (a resting contact, a bed deposited at rest and kicked alike by gravity)
  // approach at a difference of nearly equal terms, known only to ~1e-16 of each.
  const double normal_scale = std::abs(na) + std::abs(nb) + inv_m * (std::abs(J[0]) + std::abs(J[1]) + std::abs(J[2]));
  if (gained <= kCollisionTolerance * scale && after >= -kCollisionTolerance * normal_scale) return;
  refuse(in, out, gained, scale, after);
}


// Out of line (the check above stays small in every collision): which test failed, and why.
void CollisionModel::refuse(const hsdpm_collision_input& in, const hsdpm_collision_output& out, double gained,
                            double scale, double after) const {
  const double* J = out.impulse;
  std::string problem;
  const bool finite_impulse = std::isfinite(J[0]) && std::isfinite(J[1]) && std::isfinite(J[2]);
  if (finite_impulse && !std::isfinite(std::abs(in.a.v[0]) + std::abs(in.a.v[1]) + std::abs(in.a.v[2]) +
                                         std::abs(in.b.v[0]) + std::abs(in.b.v[1]) + std::abs(in.b.v[2]) + scale))
    // Not the model's fault: the bodies came with speeds whose energy overflows a double.
    throw RunError("a collision of bodies flying at " + exact_text(std::max(std::hypot(in.a.v[0], in.a.v[1], in.a.v[2]),
                                                                              std::hypot(in.b.v[0], in.b.v[1], in.b.v[2]))) +
                   " m/s, a kinetic energy beyond the range of a double: something accelerated the particles far "
                   "beyond any physical speed before this collision");
  if (!finite_impulse)
    problem = "returned a non-finite impulse";
  else if (!(gained <= kCollisionTolerance * scale))
    problem = "returned an impulse that adds " + exact_text(gained) + " J of kinetic energy";
  else
    problem = "returned an impulse that leaves the bodies approaching at " + exact_text(-after) + " m/s";
  refuse(in, out, problem);
}
void CollisionModel::refuse(const hsdpm_collision_input& in, const hsdpm_collision_output& out,
                            const std::string& problem) const {
  const auto vec = [](const double* v) { return nlohmann::json::array({number_json(v[0]), number_json(v[1]), number_json(v[2])}); };
  const auto body = [&](const hsdpm_collision_body& b) {
    return nlohmann::json{{"inv_m", number_json(b.inv_m)}, {"inv_i", number_json(b.inv_i)}, {"radius", number_json(b.radius)},
                          {"v", vec(b.v)}, {"w", vec(b.w)}};
  };
  nlohmann::json inputs = {{"wall", (in.flags & HSDPM_COLLISION_WALL) != 0},
                           {"dissipation_off", (in.flags & HSDPM_COLLISION_DISSIPATION_OFF) != 0},
                           {"n", vec(in.n)}, {"a", body(in.a)}, {"b", body(in.b)}, {"=> impulse", vec(out.impulse)}};
  instance_.fault("resolve", problem, inputs);
}

SizeDistribution::SizeDistribution(ModelEntry entry, const nlohmann::json& params)
    : instance_(std::move(entry), params),
      ops_(checked_ops<hsdpm_size_distribution_ops>(instance_.model(), HSDPM_TYPE_SIZE_DISTRIBUTION_OPS,
                                                    sizeof(hsdpm_size_distribution_ops))),
      site_(instance_.call_site("a function")) {}

std::vector<double> SizeDistribution::sample(uint64_t seed, uint64_t stream, uint64_t first_index,
                                             size_t n) const {
  std::vector<double> d(n);
  ErrorBuffer error;
  hsdpm_status status;
  {
    const InFlight call(site_);
    status = ops_->sample(instance_.get(), seed, stream, first_index, n, d.data(), &error.err);
  }
  if (status < 0) fail(instance_, "sample", status, error);
  if (!g_check_results) return d;
  // Every diameter finite, positive and within the support the model declares (which the case's
  // checks and the neighbour lists are sized by).
  const auto [lo, hi] = support();
  for (size_t i = 0; i < n; ++i) {
    if (d[i] > 0.0 && d[i] >= lo && d[i] <= hi) continue;
    const char* problem = !std::isfinite(d[i]) ? "returned a non-finite diameter"
                          : !(d[i] > 0.0)       ? "returned a diameter that is not positive"
                                                : "returned a diameter outside its declared support [d_min, d_max]";
    instance_.fault("sample", problem,
                    {{"seed", seed}, {"stream", stream}, {"index", first_index + i}, {"d_min", lo}, {"d_max", hi},
                     {"=> d", number_json(d[i])}});
  }
  return d;
}

std::vector<double> SizeDistribution::moments(uint32_t k_max) const {
  std::vector<double> m(k_max + 1);
  ErrorBuffer error;
  hsdpm_status status;
  {
    const InFlight call(site_);
    status = ops_->moments(instance_.get(), k_max, m.data(), &error.err);
  }
  if (status < 0) fail(instance_, "moments", status, error);
  if (!g_check_results) return m;
  for (uint32_t k = 0; k <= k_max; ++k)
    if (!std::isfinite(m[k]))
      instance_.fault("moments", "returned a non-finite moment", {{"k", k}, {"=> moment", number_json(m[k])}});
  return m;
}

std::pair<double, double> SizeDistribution::support() const {
  std::pair<double, double> range{0.0, 0.0};
  ErrorBuffer error;
  hsdpm_status status;
  {
    const InFlight call(site_);
    status = ops_->support(instance_.get(), &range.first, &range.second, &error.err);
  }
  if (status < 0) fail(instance_, "support", status, error);
  if (!g_check_results) return range;
  // d_min = 0 is a support's honest lower end (Rosin-Rammler's); the diameters sampled are > 0.
  if (!(range.first >= 0.0 && range.first <= range.second && range.second <= std::numeric_limits<double>::max()))
    instance_.fault("support", "returned a support that is not 0 <= d_min <= d_max < inf",
                    {{"=> d_min", number_json(range.first)}, {"=> d_max", number_json(range.second)}});
  return range;
}

std::vector<double> SizeDistribution::pdf(const std::vector<double>& d) const { return density(false, d); }

std::vector<double> SizeDistribution::cdf(const std::vector<double>& d) const { return density(true, d); }

std::vector<double> SizeDistribution::density(bool cumulative, const std::vector<double>& d) const {
  const auto fn = cumulative ? ops_->cdf : ops_->pdf;
  if (fn == nullptr) throw RunError(instance_.label() + ": has no " + (cumulative ? "cdf" : "pdf"));
  std::vector<double> out(d.size());
  ErrorBuffer error;
  hsdpm_status status;
  {
    const InFlight call(site_);
    status = fn(instance_.get(), d.size(), d.data(), out.data(), &error.err);
  }
  if (status < 0) fail(instance_, cumulative ? "cdf" : "pdf", status, error);
  return out;
}

GasSolver::GasSolver(ModelEntry entry, const nlohmann::json& params)
    : instance_(std::move(entry), params),
      // The table of ABI 1.0 and 1.1 ends at advance; 1.2 appended the state entry.
      ops_(checked_ops<hsdpm_gas_solver_ops>(instance_.model(), HSDPM_TYPE_GAS_SOLVER_OPS,
                                             offsetof(hsdpm_gas_solver_ops, state_size))) {
  if (ops_->setup == nullptr || ops_->advance == nullptr)
    throw PluginError(instance_.label() + ": function table lacks setup or advance");
  // The loader refused a table with part of the entry; all three are there or none.
  has_state_ = HSDPM_HAS_FIELD(ops_, hsdpm_gas_solver_ops, restore_state) && ops_->state_size != nullptr &&
               ops_->save_state != nullptr && ops_->restore_state != nullptr;
  setup_site_ = instance_.call_site("setup");
  advance_site_ = instance_.call_site("advance");
  save_site_ = instance_.call_site("save_state");
  restore_site_ = instance_.call_site("restore_state");
}

void GasSolver::setup(const hsdpm_gas_grid& grid) {
  ErrorBuffer error;
  hsdpm_status status;
  {
    const InFlight call(setup_site_);
    status = ops_->setup(instance_.get(), &grid, &error.err);
  }
  if (status < 0) fail(instance_, "setup", status, error);
}

hsdpm_status GasSolver::advance(double t, double dt, const hsdpm_gas_grid& grid, hsdpm_gas_fields& fields,
                                const hsdpm_gas_coupling& coupling, const hsdpm_gas_boundary& boundary,
                                hsdpm_gas_step_report& report) {
  ErrorBuffer error;
  report = hsdpm_gas_step_report{};
  report.hdr = HSDPM_HEADER_INIT(hsdpm_gas_step_report, HSDPM_TYPE_GAS_STEP_REPORT);
  hsdpm_status status;
  {
    const InFlight call(advance_site_);
    status = ops_->advance(instance_.get(), t, dt, &grid, &fields, &coupling, &boundary, &report, &error.err);
  }
  if (status < 0) fail(instance_, "advance", status, error);
  return status;
}

void GasSolver::save_state(std::vector<unsigned char>& blob) const {
  if (!has_state_) throw RunError(instance_.label() + ": has no state entry to save");
  ErrorBuffer error;
  size_t size = 0;
  hsdpm_status status;
  {
    const InFlight call(save_site_);
    status = ops_->state_size(instance_.get(), &size, &error.err);
  }
  if (status < 0) fail(instance_, "state_size", status, error);
  blob.resize(size);
  {
    const InFlight call(save_site_);
    status = ops_->save_state(instance_.get(), blob.data(), blob.size(), &error.err);
  }
  if (status < 0) fail(instance_, "save_state", status, error);
}

void GasSolver::restore_state(const std::vector<unsigned char>& blob) {
  if (!has_state_) throw RunError(instance_.label() + ": has no state entry to restore");
  ErrorBuffer error;
  hsdpm_status status;
  {
    const InFlight call(restore_site_);
    status = ops_->restore_state(instance_.get(), blob.data(), blob.size(), &error.err);
  }
  if (status < 0) fail(instance_, "restore_state", status, error);
}

}  // namespace hsdpm::plugin
