// The conformance suite every plugin of the build must pass, whatever its kind (after SUNDIALS'
// test_nvector): its schema is valid and its example parameters validate; an instance can be
// created and destroyed through the ABI (destroy(NULL) is a no-op); out-of-range and mistyped
// parameters are refused with a message (and nothing leaks: the asan preset runs this suite);
// evaluation in one batch equals evaluation one by one, n = 0 and n = 1 work, and no NaN or Inf
// comes out anywhere in the declared validity range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "hsdpm/config/schema.hpp"
#include "hsdpm/plugin/models.hpp"
#include "hsdpm/plugin/registry.hpp"
#include "../physics/gas_harness.hpp"

using hsdpm::plugin::ModelEntry;
using hsdpm::plugin::Registry;
using json = nlohmann::json;

namespace {

Registry& registry() {
  static Registry r({HSDPM_TEST_PLUGIN_DIR});
  return r;
}

std::vector<std::string> all_models() {
  std::vector<std::string> names;
  for (const auto& e : registry().models())
    names.push_back(std::string(hsdpm::plugin::kind_name(e.model->kind)) + "__" + e.model->name);
  return names;
}

const ModelEntry& entry_for(const std::string& qualified) {
  for (const auto& e : registry().models())
    if (std::string(hsdpm::plugin::kind_name(e.model->kind)) + "__" + e.model->name == qualified) return e;
  throw std::runtime_error("no model " + qualified);
}

json schema_of(const ModelEntry& e) { return json::parse(e.model->params_schema); }

// The parameters to test with: the schema's first example if it has one, else {} (the defaults);
// validated and completed exactly as the core does for a case file.
json example_params(const ModelEntry& e) {
  const json schema = schema_of(e);
  json params = schema.contains("examples") ? schema["examples"][0] : json::object();
  hsdpm::config::validate(schema, params, "params");
  return params;
}

hsdpm_status raw_create(const ModelEntry& e, const json& params, std::string* message) {
  char text[512] = {0};
  hsdpm_error err{text, sizeof(text), 0};
  hsdpm_instance* instance = nullptr;
  const std::string s = params.dump();
  const hsdpm_status status = e.model->create(hsdpm::plugin::host_services(), s.c_str(), s.size(), &instance, &err);
  if (status >= 0) {
    EXPECT_NE(instance, nullptr);
    e.model->destroy(instance);
  } else {
    EXPECT_EQ(instance, nullptr) << "a refused create must leave *out NULL";
  }
  *message = text;
  return status;
}

class Conformance : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(Conformance, SchemaIsValidAndExampleValidates) {
  const auto& e = entry_for(GetParam());
  EXPECT_NO_THROW(hsdpm::config::check_schema(schema_of(e)));
  EXPECT_NO_THROW(example_params(e));
  EXPECT_NE(e.model->summary, nullptr);
  EXPECT_GT(std::string(e.model->summary).size(), 0u);
}

TEST_P(Conformance, CreateDestroyAndNullDestroy) {
  const auto& e = entry_for(GetParam());
  std::string message;
  EXPECT_EQ(raw_create(e, example_params(e), &message), HSDPM_OK) << message;
  e.model->destroy(nullptr);
}

TEST_P(Conformance, OutOfRangeAndMistypedParametersAreRefusedWithAMessage) {
  const auto& e = entry_for(GetParam());
  const json schema = schema_of(e);
  const json good = example_params(e);
  int checked = 0;
  const json properties = schema.value("properties", json::object());
  for (const auto& [key, p] : properties.items()) {
    if (p.value("type", "") != "number" && p.value("type", "") != "integer") continue;
    std::vector<double> bad;
    if (p.contains("minimum")) bad.push_back(p["minimum"].get<double>() - 1.0);
    if (p.contains("exclusiveMinimum")) bad.push_back(p["exclusiveMinimum"].get<double>());
    if (p.contains("maximum")) bad.push_back(p["maximum"].get<double>() + 1.0);
    if (p.contains("exclusiveMaximum")) bad.push_back(p["exclusiveMaximum"].get<double>());
    for (double value : bad) {
      json params = good;
      params[key] = value;
      std::string message;
      EXPECT_LT(raw_create(e, params, &message), 0) << key << " = " << value << " was accepted";
      EXPECT_FALSE(message.empty()) << key << " = " << value;
      json for_core = params;
      EXPECT_THROW(hsdpm::config::validate(schema, for_core, "params"), hsdpm::InputError);
      ++checked;
    }
    json mistyped = good;
    mistyped[key] = "not a number";
    std::string message;
    EXPECT_LT(raw_create(e, mistyped, &message), 0) << key << " as a string was accepted";
    EXPECT_FALSE(message.empty());
  }
  RecordProperty("range_checks", checked);
}

TEST_P(Conformance, EvaluationIsBatchInvariantFiniteAndHandlesSmallBatches) {
  const auto& e = entry_for(GetParam());
  const json params = example_params(e);
  switch (e.model->kind) {
    case HSDPM_KIND_DRAG: {
      hsdpm::plugin::DragLaw law(e, params);
      // A grid over the declared validity range of every built-in law: eps 0.3 .. 1, Re 0 .. 2e4.
      std::vector<double> d, rho, mu, eps, slip, sauter, phi;
      for (int i = 0; i < 4097; ++i) {
        d.push_back(1e-4 + 5e-3 * ((i * 37) % 101) / 100.0);
        rho.push_back(1.2);
        mu.push_back(1.8e-5);
        eps.push_back(0.3 + 0.7 * ((i * 13) % 97) / 96.0);
        slip.push_back(i % 5 == 0 ? 0.0 : 20.0 * ((i * 7) % 89) / 88.0);
        sauter.push_back(d.back() * (0.8 + 0.4 * ((i * 3) % 11) / 10.0));
        phi.push_back(1.0 - eps.back());
      }
      const size_t n = d.size();
      std::vector<double> f_batch(n), k_batch(n), b_batch(n);
      hsdpm_drag_batch in{HSDPM_HEADER_INIT(hsdpm_drag_batch, HSDPM_TYPE_DRAG_BATCH), n, d.data(),
                          rho.data(), mu.data(), eps.data(), slip.data(), sauter.data(), phi.data()};
      hsdpm_drag_result out{HSDPM_HEADER_INIT(hsdpm_drag_result, HSDPM_TYPE_DRAG_RESULT), f_batch.data(),
                            k_batch.data(), b_batch.data(), 0};
      EXPECT_GE(law.evaluate(in, out), 0);
      for (size_t i = 0; i < n; ++i) {
        ASSERT_TRUE(std::isfinite(f_batch[i]) && std::isfinite(k_batch[i]) && std::isfinite(b_batch[i]))
            << "eps " << eps[i] << " slip " << slip[i];
        EXPECT_GT(f_batch[i], 0.0);
        hsdpm_drag_batch one = in;
        one.n = 1;
        one.d_p += i; one.rho_g += i; one.mu_g += i; one.eps += i; one.u_slip += i;
        one.d_sauter += i; one.phi_s += i;
        double f1, k1, b1;
        hsdpm_drag_result r1{HSDPM_HEADER_INIT(hsdpm_drag_result, HSDPM_TYPE_DRAG_RESULT), &f1, &k1, &b1, 0};
        law.evaluate(one, r1);
        ASSERT_EQ(f1, f_batch[i]);
        ASSERT_EQ(k1, k_batch[i]);
        ASSERT_EQ(b1, b_batch[i]);
      }
      in.n = 0;
      EXPECT_GE(law.evaluate(in, out), 0);
      break;
    }
    case HSDPM_KIND_SIZE_DISTRIBUTION: {
      hsdpm::plugin::SizeDistribution dist(e, params);
      const auto whole = dist.sample(7, 3, 100, 1000);
      const auto [d_min, d_max] = dist.support();
      ASSERT_TRUE(std::isfinite(d_min) && std::isfinite(d_max));
      ASSERT_LE(d_min, d_max);
      for (size_t i = 0; i < whole.size(); ++i) {
        ASSERT_EQ(dist.sample(7, 3, 100 + i, 1).at(0), whole[i]) << "index " << i;
        ASSERT_TRUE(whole[i] >= d_min && whole[i] <= d_max) << whole[i];
      }
      EXPECT_TRUE(dist.sample(7, 3, 0, 0).empty());
      for (double m : dist.moments(6)) EXPECT_TRUE(std::isfinite(m) && m > 0.0);
      if (dist.has_density()) {
        for (double v : dist.pdf({d_min, 0.5 * (d_min + d_max), d_max})) EXPECT_TRUE(std::isfinite(v));
        const auto c = dist.cdf({d_min, d_max});
        EXPECT_NEAR(c[1], 1.0, 1e-12);
      }
      break;
    }
    case HSDPM_KIND_COLLISION: {
      hsdpm::plugin::CollisionModel model(e, params);
      hsdpm_collision_input in{};
      in.hdr = HSDPM_HEADER_INIT(hsdpm_collision_input, HSDPM_TYPE_COLLISION_INPUT);
      hsdpm_collision_output out{};
      out.hdr = HSDPM_HEADER_INIT(hsdpm_collision_output, HSDPM_TYPE_COLLISION_OUTPUT);
      for (int i = 0; i < 1000; ++i) {
        const double angle = 0.0063 * i;
        in.n[0] = std::cos(angle);
        in.n[1] = std::sin(angle);
        const bool wall = i % 4 == 0;
        in.flags = wall ? HSDPM_COLLISION_WALL : 0u;
        in.a = {1.0 / 0.09, 1.0 / (0.4 * 0.09 * 4e-6), 2e-3, {-1.0 + 0.001 * i, 0.5, 0}, {0, 0, 30.0 - 0.06 * i}, 1.0};
        in.b = wall ? hsdpm_collision_body{0, 0, 0, {0, 0, 0}, {0, 0, 0}, 1.0}
                    : hsdpm_collision_body{1.0 / 0.05, 1.0 / (0.4 * 0.05 * 1e-6), 1e-3, {1.0, -0.2, 0}, {0, 0, -5.0}, 1.0};
        model.resolve(in, out);
        ASSERT_TRUE(std::isfinite(out.impulse[0]) && std::isfinite(out.impulse[1]) && std::isfinite(out.impulse[2]));
      }
      break;
    }
    case HSDPM_KIND_GAS_SOLVER: {
      // A small bed (eps 0.45 below, 1 above) with a jet: setup and one step of 1e-4 s must
      // succeed and leave every field finite (ghosts included), p > 0; an enum parameter outside
      // its list is refused at create.
      hsdpm::plugin::GasSolver solver(e, params);
      hsdpm::test::GasCase gc(6, 10, 0.06, 0.1);
      for (int j = -1; j <= gc.ny(); ++j)
        for (int i = -1; i <= gc.nx(); ++i) gc.eps[gc.c(i, j)] = j < 5 ? 0.45 : 1.0;
      gc.eps_old = gc.eps;
      std::fill(gc.k_x.begin(), gc.k_x.end(), 1e4);
      std::fill(gc.k_y.begin(), gc.k_y.end(), 1e4);
      gc.set_inlet(0.5);
      gc.inlet_v[2] = gc.inlet_v[3] = 2.5;
      solver.setup(gc.grid);
      hsdpm_gas_fields f = gc.fields();
      const hsdpm_gas_coupling c = gc.coupling();
      const hsdpm_gas_boundary b = gc.bound();
      hsdpm_gas_step_report report{};
      report.hdr = HSDPM_HEADER_INIT(hsdpm_gas_step_report, HSDPM_TYPE_GAS_STEP_REPORT);
      ASSERT_EQ(solver.advance(0.0, 1e-4, gc.grid, f, c, b, report), HSDPM_OK);
      EXPECT_TRUE(std::isfinite(report.mass_residual));
      for (const auto* field : {&gc.p, &gc.rho_g, &gc.u, &gc.v})
        for (double x : *field) ASSERT_TRUE(std::isfinite(x));
      for (double x : gc.p) EXPECT_GT(x, 0.0);
      double speed = 0.0;
      for (double x : gc.v) speed = std::max(speed, std::fabs(x));
      EXPECT_GT(speed, 0.0);
      const json properties = schema_of(e).value("properties", json::object());
      for (const auto& [key, p] : properties.items()) {
        if (!p.contains("enum")) continue;
        json bad = params;
        bad[key] = "not-an-option";
        std::string message;
        EXPECT_LT(raw_create(e, bad, &message), 0) << key;
        EXPECT_NE(message.find(key), std::string::npos) << message;
      }
      break;
    }
    default:
      GTEST_SKIP() << "no evaluation checks for this kind yet";
  }
}

INSTANTIATE_TEST_SUITE_P(EveryPlugin, Conformance, ::testing::ValuesIn(all_models()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });
