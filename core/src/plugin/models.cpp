// Typed wrappers: the only place the core calls into plugin function tables.
#include "hsdpm/plugin/models.hpp"

#include <utility>

#include "hsdpm/config/schema.hpp"

namespace hsdpm::plugin {

namespace {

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

Instance::Instance(ModelEntry entry, const nlohmann::json& params) : entry_(std::move(entry)) {
  label_ = std::string(kind_name(entry_.model->kind)) + " '" + entry_.model->name + "' from [" +
           entry_.library->path().string() + "]";
  // Parameters are validated and completed against the model's schema here too, so that every
  // instance, from a case file or not, is created from normalised parameters (idempotent for a
  // resolved case).
  nlohmann::json normalized = params.is_null() ? nlohmann::json::object() : params;
  config::validate(nlohmann::json::parse(entry_.model->params_schema), normalized, label_ + " params");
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
    : entry_(std::move(other.entry_)), instance_(other.instance_), label_(std::move(other.label_)) {
  other.instance_ = nullptr;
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
      ops_(checked_ops<hsdpm_drag_ops>(instance_.model(), HSDPM_TYPE_DRAG_OPS, sizeof(hsdpm_drag_ops))) {}

hsdpm_status DragLaw::evaluate(const hsdpm_drag_batch& in, hsdpm_drag_result& out) const {
  ErrorBuffer error;
  const hsdpm_status status = ops_->evaluate(instance_.get(), &in, &out, &error.err);
  if (status < 0) fail(instance_, "evaluate", status, error);
  return status;
}

CollisionModel::CollisionModel(ModelEntry entry, const nlohmann::json& params)
    : instance_(std::move(entry), params),
      ops_(checked_ops<hsdpm_collision_ops>(instance_.model(), HSDPM_TYPE_COLLISION_OPS,
                                            sizeof(hsdpm_collision_ops))) {}

void CollisionModel::resolve(const hsdpm_collision_input& in, hsdpm_collision_output& out) const {
  ErrorBuffer error;
  const hsdpm_status status = ops_->resolve(instance_.get(), &in, &out, &error.err);
  if (status < 0) fail(instance_, "resolve", status, error);
}

SizeDistribution::SizeDistribution(ModelEntry entry, const nlohmann::json& params)
    : instance_(std::move(entry), params),
      ops_(checked_ops<hsdpm_size_distribution_ops>(instance_.model(), HSDPM_TYPE_SIZE_DISTRIBUTION_OPS,
                                                    sizeof(hsdpm_size_distribution_ops))) {}

std::vector<double> SizeDistribution::sample(uint64_t seed, uint64_t stream, uint64_t first_index,
                                             size_t n) const {
  std::vector<double> d(n);
  ErrorBuffer error;
  const hsdpm_status status = ops_->sample(instance_.get(), seed, stream, first_index, n, d.data(), &error.err);
  if (status < 0) fail(instance_, "sample", status, error);
  return d;
}

std::vector<double> SizeDistribution::moments(uint32_t k_max) const {
  std::vector<double> m(k_max + 1);
  ErrorBuffer error;
  const hsdpm_status status = ops_->moments(instance_.get(), k_max, m.data(), &error.err);
  if (status < 0) fail(instance_, "moments", status, error);
  return m;
}

std::pair<double, double> SizeDistribution::support() const {
  std::pair<double, double> range{0.0, 0.0};
  ErrorBuffer error;
  const hsdpm_status status = ops_->support(instance_.get(), &range.first, &range.second, &error.err);
  if (status < 0) fail(instance_, "support", status, error);
  return range;
}

std::vector<double> SizeDistribution::pdf(const std::vector<double>& d) const { return density(false, d); }

std::vector<double> SizeDistribution::cdf(const std::vector<double>& d) const { return density(true, d); }

std::vector<double> SizeDistribution::density(bool cumulative, const std::vector<double>& d) const {
  const auto fn = cumulative ? ops_->cdf : ops_->pdf;
  if (fn == nullptr) throw RunError(instance_.label() + ": has no " + (cumulative ? "cdf" : "pdf"));
  std::vector<double> out(d.size());
  ErrorBuffer error;
  const hsdpm_status status = fn(instance_.get(), d.size(), d.data(), out.data(), &error.err);
  if (status < 0) fail(instance_, cumulative ? "cdf" : "pdf", status, error);
  return out;
}

GasSolver::GasSolver(ModelEntry entry, const nlohmann::json& params)
    : instance_(std::move(entry), params),
      ops_(checked_ops<hsdpm_gas_solver_ops>(instance_.model(), HSDPM_TYPE_GAS_SOLVER_OPS,
                                             sizeof(hsdpm_gas_solver_ops))) {
  if (ops_->setup == nullptr || ops_->advance == nullptr)
    throw PluginError(instance_.label() + ": function table lacks setup or advance");
}

void GasSolver::setup(const hsdpm_gas_grid& grid) {
  ErrorBuffer error;
  const hsdpm_status status = ops_->setup(instance_.get(), &grid, &error.err);
  if (status < 0) fail(instance_, "setup", status, error);
}

hsdpm_status GasSolver::advance(double t, double dt, const hsdpm_gas_grid& grid, hsdpm_gas_fields& fields,
                                const hsdpm_gas_coupling& coupling, const hsdpm_gas_boundary& boundary,
                                hsdpm_gas_step_report& report) {
  ErrorBuffer error;
  report = hsdpm_gas_step_report{};
  report.hdr = HSDPM_HEADER_INIT(hsdpm_gas_step_report, HSDPM_TYPE_GAS_STEP_REPORT);
  const hsdpm_status status =
      ops_->advance(instance_.get(), t, dt, &grid, &fields, &coupling, &boundary, &report, &error.err);
  if (status < 0) fail(instance_, "advance", status, error);
  return status;
}

}  // namespace hsdpm::plugin
