// plugins/size_distribution/basic/mixture.hpp - a weighted mixture of other distributions of this
// library, e.g. a binary bed of two uniform sizes.
//
// Components i = 1..M, each a distribution F_i (uniform, lognormal, normal, rosin_rammler, table)
// with a weight w_i >= 0; the weights are relative (divided by their sum). With "basis": "number"
// they are number (count) fractions: n_i = w_i / sum w. With "basis": "mass" they are mass
// fractions (all particles of one density): the mass of component i is proportional to
// n_i E_i[d^3], so n_i = (w_i / E_i[d^3]) / sum_j (w_j / E_j[d^3]), exactly, from each component's
// closed-form third moment. The mixture is then, by number,
//   pdf(d) = sum_i n_i pdf_i(d),  cdf(d) = sum_i n_i cdf_i(d),  E[d^k] = sum_i n_i E_i[d^k],
// support [min d_min_i, max d_max_i] over the components of nonzero weight. A uniform component is
// an atom: it adds a step to the cdf and nothing to the pdf (the ABI's convention), so the pdf of a
// mixture with atoms integrates to the number fraction of its continuous components.
// Sampling: one uniform of the particle's counter-based generator picks the component from the
// cumulative n_i; that component then draws from the same generator, so the bed is still a pure
// function of (seed, stream, index).
// Component params are completed with the defaults of the component's schema and checked for
// unknown keys here (the core validates only the mixture's own schema); messages name the full
// pointer, e.g. "/components/1/params/diameter: must be > 0 m, got -1".
#pragma once

#include <algorithm>
#include <string>
#include <variant>
#include <vector>

#include "hsdpm/sdk/plugin.hpp"
#include "size_distribution/basic/common.hpp"
#include "size_distribution/basic/lognormal.hpp"
#include "size_distribution/basic/normal.hpp"
#include "size_distribution/basic/rosin_rammler.hpp"
#include "size_distribution/basic/table.hpp"
#include "size_distribution/basic/uniform.hpp"

namespace hsdpm::size_distribution_basic {

class Mixture : public sdk::SizeDistribution {
 public:
  using Component = std::variant<Uniform, Lognormal, Normal, RosinRammler, Table>;

  static constexpr const char* name = "mixture";
  static constexpr const char* summary =
      "weighted mixture of other distributions of this library (e.g. a binary bed), weights by "
      "number or by mass (basis)";
  static constexpr const char* reference =
      "B.P.B. Hoomans, J.A.M. Kuipers and W.P.M. van Swaaij, The influence of a particle size "
      "distribution on the granular dynamics of dense gas-fluidized beds: a computer simulation "
      "study (binary and polydisperse beds)";
  static constexpr const char* schema = R"json({
  "type": "object",
  "properties": {
    "components": {
      "type": "array",
      "minItems": 1,
      "description": "the component distributions, each {weight: relative weight >= 0 (by number or mass as basis says), plugin: uniform | lognormal | normal | rosin_rammler | table, params: that plugin's parameters (its defaults apply)}",
      "items": {
        "type": "object",
        "properties": {
          "weight": {
            "type": "number",
            "minimum": 0,
            "x-units": "1",
            "description": "relative weight of the component (divided by the sum of the weights), by number or by mass as basis says"
          },
          "plugin": {
            "type": "string",
            "enum": ["uniform", "lognormal", "normal", "rosin_rammler", "table"],
            "description": "a size distribution of this library (not mixture)"
          },
          "params": {
            "type": "object",
            "default": {},
            "description": "parameters of that distribution (hsdpm plugins describe NAME); its defaults apply"
          }
        },
        "required": ["weight", "plugin"],
        "additionalProperties": false
      }
    },
    "basis": {
      "type": "string",
      "enum": ["number", "mass"],
      "description": "'number': weights are number (count) fractions; 'mass': mass fractions, converted to number fractions with each component's exact E[d^3]"
    }
  },
  "required": ["components", "basis"],
  "additionalProperties": false,
  "examples": [{"basis": "mass", "components": [
    {"weight": 0.5, "plugin": "uniform", "params": {"diameter": 0.0015}},
    {"weight": 0.5, "plugin": "uniform", "params": {"diameter": 0.0025}}]}]
})json";
  static constexpr bool has_density = true;

  explicit Mixture(const sdk::json& params) {
    const std::string basis = choice(params, "basis", {"number", "mass"});
    const auto list = params.find("components");
    if (list == params.end() || !list->is_array() || list->empty())
      throw sdk::ParamError("/components: expected a non-empty array of {weight, plugin, params}");
    std::vector<double> n;
    for (size_t i = 0; i < list->size(); ++i) {
      const std::string at = "/components/" + std::to_string(i);
      const sdk::json& c = (*list)[i];
      if (!c.is_object()) throw sdk::ParamError(at + ": expected an object {weight, plugin, params}");
      for (auto it = c.begin(); it != c.end(); ++it)
        if (it.key() != "weight" && it.key() != "plugin" && it.key() != "params")
          throw sdk::ParamError(at + "/" + it.key() + ": unknown key (allowed: weight, plugin, params)");
      if (!c.contains("weight") || !c["weight"].is_number())
        throw sdk::ParamError(at + "/weight: expected a number");
      const double w = c["weight"].get<double>();
      if (!(std::isfinite(w) && w >= 0.0))
        throw sdk::ParamError(at + "/weight: must be >= 0, got " + sdk::format_number(w));
      if (!c.contains("plugin") || !c["plugin"].is_string())
        throw sdk::ParamError(at + "/plugin: expected the name of a size distribution");
      const sdk::json p = c.contains("params") ? c["params"] : sdk::json::object();
      components_.push_back(make_component(c["plugin"].get<std::string>(), p, at));
      n.push_back(w);
    }
    double total_weight = 0.0;
    for (double w : n) total_weight += w;
    if (!(total_weight > 0.0)) throw sdk::ParamError("/components: the weights sum to 0");
    if (basis == "mass") {
      for (size_t i = 0; i < n.size(); ++i)
        n[i] /= std::visit([](const auto& m) { return m.moment(3); }, components_[i]);
    }
    double total = 0.0;
    for (double v : n) total += v;
    number_fraction_.resize(n.size());
    cumulative_.assign(n.size() + 1, 0.0);
    lo_ = std::numeric_limits<double>::infinity();
    hi_ = 0.0;
    for (size_t i = 0; i < n.size(); ++i) {
      number_fraction_[i] = n[i] / total;
      cumulative_[i + 1] = cumulative_[i] + number_fraction_[i];
      if (number_fraction_[i] > 0.0) {
        lo_ = std::min(lo_, std::visit([](const auto& m) { return m.d_min(); }, components_[i]));
        hi_ = std::max(hi_, std::visit([](const auto& m) { return m.d_max(); }, components_[i]));
      }
    }
    cumulative_.back() = 1.0;
  }

  double draw(sdk::CounterRng& rng) const {
    const size_t i = select_class(cumulative_, rng.uniform());
    return std::visit([&rng](const auto& m) { return m.draw(rng); }, components_[i]);
  }

  double moment(unsigned k) const {
    double m = 0.0;
    for (size_t i = 0; i < components_.size(); ++i)
      if (number_fraction_[i] > 0.0)
        m += number_fraction_[i] * std::visit([k](const auto& c) { return c.moment(k); }, components_[i]);
    return m;
  }

  double d_min() const { return lo_; }
  double d_max() const { return hi_; }

  double pdf(double d) const {
    double f = 0.0;
    for (size_t i = 0; i < components_.size(); ++i)
      if (number_fraction_[i] > 0.0)
        f += number_fraction_[i] * std::visit([d](const auto& c) { return c.pdf(d); }, components_[i]);
    return f;
  }

  double cdf(double d) const {
    if (d >= hi_) return 1.0;
    double f = 0.0;
    for (size_t i = 0; i < components_.size(); ++i)
      if (number_fraction_[i] > 0.0)
        f += number_fraction_[i] * std::visit([d](const auto& c) { return c.cdf(d); }, components_[i]);
    return std::clamp(f, 0.0, 1.0);
  }

  // Number fraction of component i after any mass-to-number conversion [-].
  double number_fraction(size_t i) const { return number_fraction_.at(i); }

 private:
  template <class Model>
  static Component build(const sdk::json& params, const std::string& at) {
    const sdk::json schema = sdk::json::parse(Model::schema);
    const sdk::json& properties = schema.at("properties");
    if (!params.is_object()) throw sdk::ParamError(at + "/params: expected an object");
    sdk::json full = params;
    for (auto it = params.begin(); it != params.end(); ++it) {
      if (properties.contains(it.key())) continue;
      std::string allowed;
      for (auto p = properties.begin(); p != properties.end(); ++p)
        allowed += (allowed.empty() ? "" : ", ") + p.key();
      throw sdk::ParamError(at + "/params/" + it.key() + ": unknown key of " + Model::name +
                            " (allowed: " + allowed + ")");
    }
    for (auto p = properties.begin(); p != properties.end(); ++p)
      if (!full.contains(p.key()) && p->contains("default")) full[p.key()] = (*p)["default"];
    try {
      return Component(std::in_place_type<Model>, full);
    } catch (const sdk::ParamError& e) {
      throw sdk::ParamError(at + "/params" + e.what());
    }
  }

  static Component make_component(const std::string& plugin, const sdk::json& params,
                                  const std::string& at) {
    if (plugin == Uniform::name) return build<Uniform>(params, at);
    if (plugin == Lognormal::name) return build<Lognormal>(params, at);
    if (plugin == Normal::name) return build<Normal>(params, at);
    if (plugin == RosinRammler::name) return build<RosinRammler>(params, at);
    if (plugin == Table::name) return build<Table>(params, at);
    throw sdk::ParamError(at + "/plugin: must be one of \"uniform\", \"lognormal\", \"normal\", "
                          "\"rosin_rammler\", \"table\" (a mixture of mixtures is not supported), "
                          "got \"" + plugin + "\"");
  }

  std::vector<Component> components_;
  std::vector<double> number_fraction_;
  std::vector<double> cumulative_;  // cumulative_[i] = n_0 + ... + n_(i-1)
  double lo_ = 0.0, hi_ = 0.0;
};

}  // namespace hsdpm::size_distribution_basic
