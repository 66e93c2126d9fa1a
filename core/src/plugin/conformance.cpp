// The conformance battery (hsdpm/plugin/conformance.hpp): every check of every kind, in one place.
// docs/writing-a-plugin.md ("Test it") states what each check asks; the numbers are here.
#include "hsdpm/plugin/conformance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "hsdpm/plugin/models.hpp"
#include "hsdpm/schema/schema.hpp"
#include "hsdpm/sdk/gas_grid_index.hpp"
#include "hsdpm/text.hpp"

namespace hsdpm::plugin::conformance {

namespace {

using json = nlohmann::json;

std::string num(double x) { return number_text(x); }

std::string vec(const double* v, int n = 3) {
  std::string out = "(";
  for (int i = 0; i < n; ++i) out += (i ? ", " : "") + num(v[i]);
  return out + ")";
}

Verdict fail(std::string reason) {
  Verdict v;
  v.passed = false;
  v.reason = std::move(reason);
  return v;
}

json schema_of(const ModelEntry& e) { return json::parse(e.model->params_schema); }

// A property's type as one word: "number" also for ["number", "null"] and the like.
std::string type_of(const json& property) {
  const auto it = property.find("type");
  if (it == property.end()) return "";
  if (it->is_string()) return it->get<std::string>();
  if (it->is_array())
    for (const char* t : {"number", "integer", "string", "boolean", "array", "object"})
      for (const auto& item : *it)
        if (item == t) return t;
  return "";
}

// A deterministic generator for the random inputs (splitmix64): the battery gives the same verdict
// on every run and machine, so a failure can be reproduced from its message.
struct Rng {
  uint64_t state;
  explicit Rng(uint64_t seed) : state(seed) {}
  uint64_t next() {
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
};

// create() called directly through the ABI, bypassing the core's validation: a plugin must refuse
// bad parameters itself (the core's validation is a convenience, not its contract).
struct RawCreate {
  hsdpm_status status = HSDPM_OK;
  bool out_set = false;  // *out was non-NULL
  std::string message;
};

RawCreate raw_create(const ModelEntry& e, const json& params) {
  ErrorBuffer error;
  hsdpm_instance* instance = nullptr;
  const std::string text = params.dump();
  RawCreate r;
  r.status = e.model->create(host_services(), text.c_str(), text.size(), &instance, &error.err);
  r.out_set = instance != nullptr;
  r.message = error.message();
  if (instance != nullptr) e.model->destroy(instance);
  return r;
}

// ---- common checks -----------------------------------------------------------------------------

Verdict check_schema(const ModelEntry& e, const json&) {
  const json schema = schema_of(e);
  schema::check_schema(schema);  // throws with the reason
  if (e.model->summary == nullptr || e.model->summary[0] == '\0') return fail("the model has no summary");
  Verdict v;
  if (schema.contains("examples")) {
    for (size_t i = 0; i < schema["examples"].size(); ++i) {
      json example = schema["examples"][i];
      try {
        schema::validate(schema, example, "params");
      } catch (const InputError& err) {
        return fail("example #" + std::to_string(i) + " of the schema is not valid: " + err.what());
      }
    }
  }
  const json required = schema.value("required", json::array());
  const json properties = schema.value("properties", json::object());
  for (const auto& [key, p] : properties.items()) {
    if (!p.contains("description")) v.notes.push_back("parameter '" + key + "' has no description");
    if ((type_of(p) == "number" || type_of(p) == "integer") && !p.contains("x-units"))
      v.notes.push_back("parameter '" + key + "' has no x-units");
    if (!p.contains("default") && std::find(required.begin(), required.end(), key) == required.end())
      v.notes.push_back("parameter '" + key + "' has neither a default nor is it required");
  }
  return v;
}

Verdict check_create_destroy(const ModelEntry& e, const json& params) {
  const RawCreate r = raw_create(e, params);
  if (r.status < 0)
    return fail("create refused the parameters " + params.dump() + ": " +
                (r.message.empty() ? hsdpm_status_message(r.status) : r.message));
  if (!r.out_set) return fail("create returned " + std::to_string(r.status) + " but no instance");
  e.model->destroy(nullptr);  // must be a no-op (a crash here is reported with this check's name)
  return {};
}

Verdict check_defaults(const ModelEntry& e, const json&) {
  const json schema = schema_of(e);
  const json required = schema.value("required", json::array());
  Verdict v;
  json defaults = json::object();
  const json properties = schema.value("properties", json::object());
  for (const auto& key : required) {
    if (properties.contains(key.get<std::string>()) && !properties[key.get<std::string>()].contains("default")) {
      v.notes.push_back("parameter '" + key.get<std::string>() +
                        "' is required and has no default: the defaults are checked only through the example");
      return v;
    }
  }
  schema::validate(schema, defaults, "params");
  const RawCreate r = raw_create(e, defaults);
  if (r.status < 0 || !r.out_set)
    return fail("create refused its own defaults " + defaults.dump() + ": " +
                (r.message.empty() ? hsdpm_status_message(r.status) : r.message));
  return v;
}

Verdict check_refused_parameters(const ModelEntry& e, const json& params) {
  const json schema = schema_of(e);
  int checked = 0;
  auto expect_refused = [&](const std::string& key, const json& value, const std::string& why,
                            bool message_names_key) -> std::string {
    json bad = params;
    bad[key] = value;
    const RawCreate r = raw_create(e, bad);
    ++checked;
    if (r.status >= 0)
      return "create accepted " + key + " = " + value.dump() + " (" + why + "): the plugin must refuse it "
             "itself, with HSDPM_E_BAD_PARAMS and a message";
    if (r.out_set) return "create refused " + key + " = " + value.dump() + " but left *out non-NULL";
    if (r.message.empty()) return "create refused " + key + " = " + value.dump() + " without a message";
    if (message_names_key && r.message.find(key) == std::string::npos)
      return "create refused " + key + " = " + value.dump() + " with a message that does not name '" + key +
             "': " + r.message;
    return "";
  };
  const json properties = schema.value("properties", json::object());
  for (const auto& [key, p] : properties.items()) {
    const std::string type = type_of(p);
    if (type == "number" || type == "integer") {
      std::vector<std::pair<double, std::string>> bad;
      if (p.contains("minimum")) bad.push_back({p["minimum"].get<double>() - 1.0, "below minimum"});
      if (p.contains("exclusiveMinimum")) bad.push_back({p["exclusiveMinimum"].get<double>(), "at the exclusive minimum"});
      if (p.contains("maximum")) bad.push_back({p["maximum"].get<double>() + 1.0, "above maximum"});
      if (p.contains("exclusiveMaximum")) bad.push_back({p["exclusiveMaximum"].get<double>(), "at the exclusive maximum"});
      for (const auto& [value, why] : bad) {
        const json v = type == "integer" ? json(static_cast<int64_t>(std::floor(value))) : json(value);
        if (auto reason = expect_refused(key, v, why, false); !reason.empty()) return fail(reason);
      }
      if (auto reason = expect_refused(key, "not a number", "a string for a number", false); !reason.empty())
        return fail(reason);
    }
    if (p.contains("enum"))
      if (auto reason = expect_refused(key, "not-an-option", "not one of its choices", true); !reason.empty())
        return fail(reason);
  }
  Verdict v;
  v.notes.push_back(checked == 0 ? std::string("no numeric or enum parameters to refuse")
                                  : std::to_string(checked) + " bad values refused");
  return v;
}

// ---- drag laws -----------------------------------------------------------------------------------

// Points of a drag batch, structure of arrays as the ABI takes them.
struct DragPoints {
  std::vector<double> d, rho, mu, eps, slip, sauter, phi, re;
  void add(double d_p, double e, double reynolds) {
    const double rho_g = 1.2, mu_g = 1.8e-5;  // air at room conditions
    d.push_back(d_p);
    rho.push_back(rho_g);
    mu.push_back(mu_g);
    eps.push_back(e);
    // Re = eps rho_g u_slip d_p / mu_g (hsdpm/abi/hsdpm_drag.h), so the interstitial slip is:
    slip.push_back(reynolds * mu_g / (e * rho_g * d_p));
    sauter.push_back(d_p);
    phi.push_back(1.0 - e);
    re.push_back(reynolds);
  }
  size_t size() const { return d.size(); }
  std::string at(size_t i) const {
    return "eps = " + num(eps[i]) + ", Re = " + num(re[i]) + " (d_p = " + num(d[i]) + " m, rho_g = " +
           num(rho[i]) + " kg/m^3, mu_g = " + num(mu[i]) + " Pa s, u_slip = " + num(slip[i]) + " m/s)";
  }
  hsdpm_drag_batch batch(size_t first, size_t n) const {
    return {HSDPM_HEADER_INIT(hsdpm_drag_batch, HSDPM_TYPE_DRAG_BATCH), n, d.data() + first,
            rho.data() + first, mu.data() + first, eps.data() + first, slip.data() + first,
            sauter.data() + first, phi.data() + first};
  }
};

struct DragOut {
  std::vector<double> f, k, b;
  uint64_t clamped = 0;
  explicit DragOut(size_t n, double fill = 0.0) : f(n, fill), k(n, fill), b(n, fill) {}
};

DragOut evaluate(const DragLaw& law, const DragPoints& pts, size_t first, size_t n) {
  DragOut out(n);
  const hsdpm_drag_batch in = pts.batch(first, n);
  hsdpm_drag_result r{HSDPM_HEADER_INIT(hsdpm_drag_result, HSDPM_TYPE_DRAG_RESULT), out.f.data(),
                      out.k.data(), out.b.data(), 0};
  law.evaluate(in, r);
  out.clamped = r.n_clamped;
  return out;
}

// The sweep over the declared range: eps from kSweepEpsMin to 1, Re 0 and log-spaced up to
// kSweepReMax, three particle sizes.
DragPoints sweep_points() {
  DragPoints pts;
  for (double d : {1e-4, 1e-3, 5e-3})
    for (int i = 0; i <= 70; ++i) {
      const double e = kSweepEpsMin + (kSweepEpsMax - kSweepEpsMin) * i / 70.0;
      pts.add(d, e, 0.0);
      for (int j = 0; j < 60; ++j) pts.add(d, e, std::pow(10.0, -3.0 + (std::log10(kSweepReMax) + 3.0) * j / 59.0));
    }
  return pts;
}

// The model's declared validity range (x-validity at the top of its schema), else the sweep's.
struct Validity {
  double eps_lo = kSweepEpsMin, eps_hi = kSweepEpsMax, re_lo = 0.0, re_hi = kSweepReMax;
  bool declared = false;
  bool holds(double eps, double re) const { return eps >= eps_lo && eps <= eps_hi && re >= re_lo && re <= re_hi; }
  std::string text() const {
    return "eps in [" + num(eps_lo) + ", " + num(eps_hi) + "], Re in [" + num(re_lo) + ", " + num(re_hi) + "]";
  }
};

Validity validity_of(const ModelEntry& e) {
  Validity v;
  const json schema = schema_of(e);
  if (!schema.contains("x-validity")) return v;
  const json& x = schema["x-validity"];
  v.declared = true;
  if (x.contains("eps")) {
    v.eps_lo = x["eps"][0].get<double>();
    v.eps_hi = x["eps"][1].get<double>();
  }
  if (x.contains("re")) {
    v.re_lo = x["re"][0].get<double>();
    v.re_hi = x["re"][1].get<double>();
  }
  return v;
}

Verdict check_drag_sweep(const ModelEntry& e, const json& params) {
  const DragLaw law(e, params);
  const DragPoints pts = sweep_points();
  const DragOut out = evaluate(law, pts, 0, pts.size());
  const Validity validity = validity_of(e);
  Verdict v;
  size_t negative_outside = 0, zero = 0;
  std::string first_negative_outside, first_zero;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double f = out.f[i], k = out.k[i], b = out.b[i];
    // Finite everywhere in the sweep: the core evaluates a law as written outside its validity range.
    if (!std::isfinite(f) || !std::isfinite(k) || !std::isfinite(b))
      return fail("non-finite result at " + pts.at(i) + ": F_d = " + num(f) + ", k_p = " + num(k) + ", beta = " + num(b));
    if (f < 0.0) {
      if (validity.holds(pts.eps[i], pts.re[i]))
        return fail("negative drag F_d = " + num(f) + " at " + pts.at(i) + ", inside the " +
                    (validity.declared ? "declared validity range " : "swept range ") + validity.text());
      if (negative_outside++ == 0) first_negative_outside = "F_d = " + num(f) + " at " + pts.at(i);
    }
    if (f == 0.0 && zero++ == 0) first_zero = pts.at(i);
    // k_p and beta follow from F_d (hsdpm/abi/hsdpm_drag.h); a law that computes them itself must agree.
    const double k_expected = 3.0 * M_PI * pts.mu[i] * pts.d[i] * pts.eps[i] * f;
    const double b_expected = 18.0 * pts.mu[i] * pts.eps[i] * (1.0 - pts.eps[i]) * f / (pts.d[i] * pts.d[i]);
    if (std::fabs(k - k_expected) > 1e-9 * std::fabs(k_expected))
      return fail("k_p = " + num(k) + " kg/s disagrees with 3 pi mu_g d_p eps F_d = " + num(k_expected) + " at " + pts.at(i));
    if (std::fabs(b - b_expected) > 1e-9 * 18.0 * pts.mu[i] * std::fabs(f) / (pts.d[i] * pts.d[i]))
      return fail("beta = " + num(b) + " kg/(m^3 s) disagrees with 18 mu_g eps (1 - eps) F_d / d_p^2 = " +
                  num(b_expected) + " at " + pts.at(i));
  }
  v.notes.push_back(std::to_string(pts.size()) + " points, eps in [" + num(kSweepEpsMin) + ", " + num(kSweepEpsMax) +
                    "], Re in [0, " + num(kSweepReMax) + "]; F_d > 0 required in " +
                    (validity.declared ? "the declared validity range " : "all of it: ") + validity.text());
  if (negative_outside > 0)
    v.notes.push_back("negative drag outside the declared validity range at " + std::to_string(negative_outside) +
                      " points, first " + first_negative_outside + ": a run that gets there stops");
  if (zero > 0) v.notes.push_back("F_d = 0 at " + std::to_string(zero) + " points, first at " + first_zero);
  if (out.clamped > 0) v.notes.push_back(std::to_string(out.clamped) + " points reported as clamped (outside the law's validity range)");
  return v;
}

Verdict check_drag_batch(const ModelEntry& e, const json& params) {
  const DragLaw law(e, params);
  const DragPoints pts = sweep_points();
  const size_t n = pts.size();
  const DragOut whole = evaluate(law, pts, 0, n);
  // One point at a time: the same bits (a law's result may not depend on its batch neighbours).
  for (size_t i = 0; i < n; ++i) {
    const DragOut one = evaluate(law, pts, i, 1);
    if (std::memcmp(&one.f[0], &whole.f[i], sizeof(double)) != 0 || std::memcmp(&one.k[0], &whole.k[i], sizeof(double)) != 0 ||
        std::memcmp(&one.b[0], &whole.b[i], sizeof(double)) != 0)
      return fail("a batch of 1 differs from the batch of " + std::to_string(n) + " at " + pts.at(i) + ": F_d " +
                  num(one.f[0]) + " vs " + num(whole.f[i]));
  }
  // n = 0: a valid call that writes nothing.
  {
    DragOut sentinel(1, -123.0);
    const hsdpm_drag_batch in = pts.batch(0, 0);
    hsdpm_drag_result r{HSDPM_HEADER_INIT(hsdpm_drag_result, HSDPM_TYPE_DRAG_RESULT), sentinel.f.data(),
                        sentinel.k.data(), sentinel.b.data(), 0};
    law.evaluate(in, r);
    if (sentinel.f[0] != -123.0 || sentinel.k[0] != -123.0 || sentinel.b[0] != -123.0)
      return fail("a batch of n = 0 wrote into the output arrays");
  }
  // Only F_d wanted (k_p and beta NULL): the law must not write through NULL, and F_d is unchanged.
  {
    std::vector<double> f(n);
    const hsdpm_drag_batch in = pts.batch(0, n);
    hsdpm_drag_result r{HSDPM_HEADER_INIT(hsdpm_drag_result, HSDPM_TYPE_DRAG_RESULT), f.data(), nullptr, nullptr, 0};
    law.evaluate(in, r);
    for (size_t i = 0; i < n; ++i)
      if (std::memcmp(&f[i], &whole.f[i], sizeof(double)) != 0)
        return fail("F_d with k_p and beta not requested differs at " + pts.at(i));
  }
  // n large: the sweep repeated to kLargeBatch points in one call gives the same values.
  DragPoints large;
  for (size_t i = 0; i < kLargeBatch; ++i) {
    const size_t j = i % n;
    large.d.push_back(pts.d[j]); large.rho.push_back(pts.rho[j]); large.mu.push_back(pts.mu[j]);
    large.eps.push_back(pts.eps[j]); large.slip.push_back(pts.slip[j]); large.sauter.push_back(pts.sauter[j]);
    large.phi.push_back(pts.phi[j]); large.re.push_back(pts.re[j]);
  }
  const DragOut big = evaluate(law, large, 0, kLargeBatch);
  for (size_t i = 0; i < kLargeBatch; ++i)
    if (std::memcmp(&big.f[i], &whole.f[i % n], sizeof(double)) != 0)
      return fail("in a batch of " + std::to_string(kLargeBatch) + ", entry " + std::to_string(i) +
                  " differs from the same point in a batch of " + std::to_string(n) + " at " + large.at(i));
  Verdict v;
  v.notes.push_back("batches of 0, 1, " + std::to_string(n) + " and " + std::to_string(kLargeBatch) + " agree bit for bit");
  return v;
}

// A jump: the step between neighbouring points far larger than the steps on either side (a smooth
// function's steps change slowly on a fine grid) and large in itself.
struct Jump {
  size_t at;
  double from, to;
};

std::vector<Jump> jumps(const std::vector<double>& f) {
  std::vector<Jump> out;
  for (size_t i = 1; i + 2 < f.size(); ++i) {
    const double step = std::fabs(f[i + 1] - f[i]);
    const double around = std::max(std::fabs(f[i] - f[i - 1]), std::fabs(f[i + 2] - f[i + 1]));
    if (step > 20.0 * around && step > 1e-3 * std::max(std::fabs(f[i]), std::fabs(f[i + 1])))
      out.push_back({i, f[i], f[i + 1]});
  }
  return out;
}

std::string jump_text(double from, double to) {
  char pct[32];
  std::snprintf(pct, sizeof(pct), "%+.3g%%", 100.0 * (to - from) / from);
  return std::string("F_d jumps by ") + pct + " (from " + num(from) + " to " + num(to) + ")";
}

Verdict check_drag_continuity(const ModelEntry& e, const json& params) {
  const DragLaw law(e, params);
  Verdict v;
  size_t found = 0;
  constexpr size_t kShown = 4;
  // Along eps at fixed Re, step 1e-4.
  for (double re : {0.1, 1.0, 10.0, 100.0, 500.0, 1000.0, 5000.0}) {
    DragPoints pts;
    for (int i = 0; i <= 7000; ++i) pts.add(1e-3, kSweepEpsMin + (kSweepEpsMax - kSweepEpsMin) * i / 7000.0, re);
    const DragOut out = evaluate(law, pts, 0, pts.size());
    for (const Jump& j : jumps(out.f))
      if (found++ < kShown)
        v.notes.push_back("discontinuity: " + jump_text(j.from, j.to) + " between eps = " + num(pts.eps[j.at]) +
                          " and " + num(pts.eps[j.at + 1]) + " at Re = " + num(re));
  }
  // Along Re at fixed eps, log-spaced (ratio 1.0008).
  for (double eps : {0.4, 0.6, 0.8, 0.95}) {
    DragPoints pts;
    for (int i = 0; i <= 20000; ++i) pts.add(1e-3, eps, std::pow(10.0, -3.0 + (std::log10(kSweepReMax) + 3.0) * i / 20000.0));
    const DragOut out = evaluate(law, pts, 0, pts.size());
    for (const Jump& j : jumps(out.f))
      if (found++ < kShown)
        v.notes.push_back("discontinuity: " + jump_text(j.from, j.to) + " between Re = " + num(pts.re[j.at]) + " and " +
                          num(pts.re[j.at + 1]) + " at eps = " + num(eps));
  }
  if (found > kShown) v.notes.push_back(std::to_string(found - kShown) + " more discontinuities along the sweep lines");
  if (found == 0) v.notes.push_back("no discontinuity along eps (step 1e-4) or Re (ratio 1.0008)");
  return v;
}

// ---- collision models ------------------------------------------------------------------------------

void cross(const double* a, const double* b, double* out) {
  out[0] = a[1] * b[2] - a[2] * b[1];
  out[1] = a[2] * b[0] - a[0] * b[2];
  out[2] = a[0] * b[1] - a[1] * b[0];
}
double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

double kinetic_energy(const hsdpm_collision_body& b) {
  if (b.inv_m == 0.0) return 0.0;  // a wall
  return 0.5 * dot(b.v, b.v) / b.inv_m + (b.inv_i > 0.0 ? 0.5 * dot(b.w, b.w) / b.inv_i : 0.0);
}

// Applies an impulse as the engine does (hsdpm/abi/hsdpm_collision.h).
void apply(hsdpm_collision_input& in, const double* J) {
  double arm_a[3], arm_b[3], t[3];
  for (int c = 0; c < 3; ++c) {
    arm_a[c] = -in.a.radius * in.n[c];
    arm_b[c] = -in.b.radius * in.n[c];
  }
  for (int c = 0; c < 3; ++c) {
    in.a.v[c] += in.a.inv_m * J[c];
    in.b.v[c] -= in.b.inv_m * J[c];
  }
  cross(arm_a, J, t);
  for (int c = 0; c < 3; ++c) in.a.w[c] += in.a.inv_i * t[c];
  cross(arm_b, J, t);
  for (int c = 0; c < 3; ++c) in.b.w[c] += in.b.inv_i * t[c];
}

hsdpm_collision_body random_body(Rng& rng, bool planar) {
  hsdpm_collision_body b{};
  const double r = rng.uniform(0.25e-3, 3e-3), rho = rng.uniform(1000.0, 8000.0);
  const double m = 4.0 / 3.0 * M_PI * r * r * r * rho;
  b.inv_m = 1.0 / m;
  b.inv_i = 1.0 / (0.4 * m * r * r);
  b.radius = r;
  for (int c = 0; c < 3; ++c) {
    b.v[c] = planar && c == 2 ? 0.0 : rng.uniform(-2.0, 2.0);
    b.w[c] = planar && c != 2 ? 0.0 : rng.uniform(-3.0, 3.0) / r;  // contact speeds of up to 3 m/s
  }
  b.since_last = rng.uniform() < 0.1 ? INFINITY : rng.uniform(1e-6, 1e-2);
  return b;
}

// A random impact of approaching bodies: a pair or a wall, planar (the 2D convention of the ABI)
// or 3D.
hsdpm_collision_input random_impact(Rng& rng, uint32_t extra_flags, std::string* kind) {
  hsdpm_collision_input in{};
  in.hdr = HSDPM_HEADER_INIT(hsdpm_collision_input, HSDPM_TYPE_COLLISION_INPUT);
  const bool wall = rng.uniform() < 0.25, planar = rng.uniform() < 0.5;
  in.flags = (wall ? HSDPM_COLLISION_WALL : 0u) | extra_flags;
  const double phi = rng.uniform(0.0, 2.0 * M_PI), z = planar ? 0.0 : rng.uniform(-1.0, 1.0);
  const double s = std::sqrt(1.0 - z * z);
  in.n[0] = s * std::cos(phi);
  in.n[1] = s * std::sin(phi);
  in.n[2] = z;
  in.a = random_body(rng, planar);
  in.b = wall ? hsdpm_collision_body{0, 0, 0, {0, 0, 0}, {0, 0, 0}, INFINITY} : random_body(rng, planar);
  // Approaching: n . (v_a - v_b) < 0 (spins add nothing along n).
  double rel[3];
  for (int c = 0; c < 3; ++c) rel[c] = in.a.v[c] - in.b.v[c];
  const double vn = dot(in.n, rel);
  if (vn > -1e-3) {
    const double shift = vn + rng.uniform(0.01, 2.0);
    for (int c = 0; c < 3; ++c) in.a.v[c] -= shift * in.n[c];
  }
  *kind = std::string(wall ? "wall" : "pair") + ", " + (planar ? "2D" : "3D");
  return in;
}

std::string impact_text(int index, const std::string& kind, const hsdpm_collision_input& in, const double* J) {
  std::string s = "impact #" + std::to_string(index) + " (" + kind + "): n = " + vec(in.n) + ", v_a = " + vec(in.a.v) +
                  " m/s, w_a = " + vec(in.a.w) + " rad/s, m_a = " + num(1.0 / in.a.inv_m) + " kg, r_a = " +
                  num(in.a.radius) + " m";
  if (in.b.inv_m > 0.0)
    s += ", v_b = " + vec(in.b.v) + " m/s, w_b = " + vec(in.b.w) + " rad/s, m_b = " + num(1.0 / in.b.inv_m) +
         " kg, r_b = " + num(in.b.radius) + " m";
  return s + "; impulse on a = " + vec(J) + " N s";
}

Verdict impacts(const ModelEntry& e, const json& params, bool dissipation_off) {
  const CollisionModel model(e, params);
  Rng rng(dissipation_off ? 0xd155u : 0x1a9ac7u);
  const int count = dissipation_off ? kImpacts / 10 : kImpacts;
  double worst_gain = 0.0;
  for (int i = 0; i < count; ++i) {
    std::string kind;
    const hsdpm_collision_input before = random_impact(rng, dissipation_off ? HSDPM_COLLISION_DISSIPATION_OFF : 0u, &kind);
    hsdpm_collision_output out{};
    out.hdr = HSDPM_HEADER_INIT(hsdpm_collision_output, HSDPM_TYPE_COLLISION_OUTPUT);
    model.resolve(before, out);
    const double* J = out.impulse;
    if (!std::isfinite(J[0]) || !std::isfinite(J[1]) || !std::isfinite(J[2]))
      return fail("non-finite impulse in " + impact_text(i, kind, before, J));
    if (out.regime > HSDPM_COLLISION_REGIME_SLIDING)
      return fail("unknown regime " + std::to_string(out.regime) + " in " + impact_text(i, kind, before, J));
    hsdpm_collision_input after = before;
    apply(after, J);
    const double e0 = kinetic_energy(before.a) + kinetic_energy(before.b);
    const double e1 = kinetic_energy(after.a) + kinetic_energy(after.b);
    // Round-off of the energy sums is ~1e-15 relative; 1e-9 leaves room for any sane formula.
    if (e1 > e0 * (1.0 + 1e-9))
      return fail("kinetic energy rose by " + num(100.0 * (e1 - e0) / e0) + "% (" + num(e0) + " J -> " + num(e1) +
                  " J) in " + impact_text(i, kind, before, J));
    worst_gain = std::max(worst_gain, (e1 - e0) / e0);
    double rel0[3], rel1[3];
    for (int c = 0; c < 3; ++c) {
      rel0[c] = before.a.v[c] - before.b.v[c];
      rel1[c] = after.a.v[c] - after.b.v[c];
    }
    const double vn0 = dot(before.n, rel0), vn1 = dot(after.n, rel1);
    if (vn1 < 1e-9 * vn0)  // vn0 < 0: the bodies must not approach any more
      return fail("the bodies still approach after the collision (normal relative velocity " + num(vn0) + " -> " +
                  num(vn1) + " m/s) in " + impact_text(i, kind, before, J));
    if (before.b.inv_m > 0.0) {
      // Linear momentum: conserved by construction of the ABI (b receives -J); checked as a guard of
      // the application formulas above, which the energy and separation checks rely on.
      for (int c = 0; c < 3; ++c) {
        const double p0 = before.a.v[c] / before.a.inv_m + before.b.v[c] / before.b.inv_m;
        const double p1 = after.a.v[c] / after.a.inv_m + after.b.v[c] / after.b.inv_m;
        const double scale = std::fabs(before.a.v[c] / before.a.inv_m) + std::fabs(before.b.v[c] / before.b.inv_m) +
                             std::sqrt(dot(J, J));
        if (std::fabs(p1 - p0) > 1e-12 * scale)
          return fail("momentum not conserved in " + impact_text(i, kind, before, J));
      }
    }
    if (dissipation_off) {
      // HSDPM_COLLISION_DISSIPATION_OFF asks for e = 1 and mu = 0: energy kept, impulse along n only.
      if (std::fabs(e1 - e0) > 1e-9 * e0)
        return fail("with HSDPM_COLLISION_DISSIPATION_OFF the kinetic energy changed by " + num(100.0 * (e1 - e0) / e0) +
                    "% (the flag asks for an elastic, frictionless collision) in " + impact_text(i, kind, before, J));
      const double jn = dot(J, before.n);
      double jt[3];
      for (int c = 0; c < 3; ++c) jt[c] = J[c] - jn * before.n[c];
      if (std::sqrt(dot(jt, jt)) > 1e-9 * std::fabs(jn))
        return fail("with HSDPM_COLLISION_DISSIPATION_OFF the impulse has a tangential part " + vec(jt) +
                    " N s (the flag asks for a frictionless collision) in " + impact_text(i, kind, before, J));
    }
  }
  Verdict v;
  v.notes.push_back(std::to_string(count) + " random impacts (pairs and walls, 2D and 3D)" +
                    (dissipation_off ? std::string(" with dissipation off") : std::string()) +
                    "; largest relative energy change upwards " + num(worst_gain));
  return v;
}

Verdict check_collision_impacts(const ModelEntry& e, const json& params) { return impacts(e, params, false); }
Verdict check_collision_dissipation_off(const ModelEntry& e, const json& params) { return impacts(e, params, true); }

// ---- size distributions -----------------------------------------------------------------------------

constexpr uint64_t kSeed = 7, kStream = 3, kFirst = 100;

Verdict check_size_sample(const ModelEntry& e, const json& params) {
  const SizeDistribution dist(e, params);
  const auto [d_min, d_max] = dist.support();
  if (!std::isfinite(d_min) || !std::isfinite(d_max) || !(d_min >= 0.0) || !(d_max > 0.0) || d_min > d_max)
    return fail("the declared window [" + num(d_min) + ", " + num(d_max) + "] m is not 0 <= d_min <= d_max, d_max > 0, finite");
  const auto all = dist.sample(kSeed, kStream, kFirst, kLargeBatch);
  for (size_t i = 0; i < all.size(); ++i)
    if (!std::isfinite(all[i]) || !(all[i] > 0.0) || all[i] < d_min || all[i] > d_max)
      return fail("diameter index " + std::to_string(kFirst + i) + " (seed " + std::to_string(kSeed) + ", stream " +
                  std::to_string(kStream) + ") = " + num(all[i]) + " m is outside the declared window [" + num(d_min) +
                  ", " + num(d_max) + "] m");
  // A diameter is a function of (seed, stream, index) alone: the batch it is drawn in does not matter.
  for (size_t i = 0; i < 1000; ++i) {
    const double one = dist.sample(kSeed, kStream, kFirst + i, 1).at(0);
    if (std::memcmp(&one, &all[i], sizeof(double)) != 0)
      return fail("diameter index " + std::to_string(kFirst + i) + " drawn alone (" + num(one) +
                  " m) differs from the same index in a batch of " + std::to_string(kLargeBatch) + " (" + num(all[i]) + " m)");
  }
  const auto middle = dist.sample(kSeed, kStream, kFirst + 5000, 1000);
  for (size_t i = 0; i < middle.size(); ++i)
    if (std::memcmp(&middle[i], &all[5000 + i], sizeof(double)) != 0)
      return fail("diameter index " + std::to_string(kFirst + 5000 + i) + " differs between a batch starting there and the large batch");
  if (!dist.sample(kSeed, kStream, 0, 0).empty()) return fail("a batch of n = 0 returned diameters");
  const auto far = dist.sample(kSeed, kStream, uint64_t(1) << 40, 1);
  if (!std::isfinite(far[0]) || !(far[0] > 0.0) || far[0] < d_min || far[0] > d_max)
    return fail("diameter index 2^40 = " + num(far[0]) + " m is outside the declared window");
  Verdict v;
  v.notes.push_back(std::to_string(kLargeBatch) + " diameters inside [" + num(d_min) + ", " + num(d_max) +
                    "] m; batches of 0, 1, 1000 and " + std::to_string(kLargeBatch) + " agree bit for bit");
  return v;
}

Verdict check_size_moments(const ModelEntry& e, const json& params) {
  const SizeDistribution dist(e, params);
  const auto m = dist.moments(6);
  for (size_t k = 0; k < m.size(); ++k)
    if (!std::isfinite(m[k]) || !(m[k] > 0.0)) return fail("moment E[d^" + std::to_string(k) + "] = " + num(m[k]) + " is not finite and > 0");
  if (std::fabs(m[0] - 1.0) > 1e-12) return fail("E[d^0] = " + num(m[0]) + ", expected 1 (number moments)");
  // The declared moments against the sample's: within 6 standard errors (a chance failure has a
  // probability below 1e-8; the seed is fixed, so the verdict is too).
  const auto d = dist.sample(kSeed, kStream, kFirst, kLargeBatch);
  const double n = static_cast<double>(d.size());
  Verdict v;
  for (int k = 1; k <= 3; ++k) {
    double sum = 0.0, sum2 = 0.0;
    for (double x : d) {
      const double p = std::pow(x, k);
      sum += p;
      sum2 += p * p;
    }
    const double mean = sum / n, var = std::max(0.0, sum2 / n - mean * mean);
    const double se = std::sqrt(var / n);
    if (std::fabs(mean - m[k]) > 6.0 * se + 1e-9 * m[k])
      return fail("the declared E[d^" + std::to_string(k) + "] = " + num(m[k]) + " m^" + std::to_string(k) +
                  " disagrees with the mean of " + std::to_string(d.size()) + " samples, " + num(mean) + " +- " + num(se) +
                  " (more than 6 standard errors)");
  }
  v.notes.push_back("E[d], E[d^2], E[d^3] agree with " + std::to_string(d.size()) + " samples within 6 standard errors");
  return v;
}

Verdict check_size_density(const ModelEntry& e, const json& params) {
  const SizeDistribution dist(e, params);
  Verdict v;
  if (!dist.has_density()) {
    v.notes.push_back("no pdf/cdf: the KS test and the density checks do not apply");
    return v;
  }
  const auto [d_min, d_max] = dist.support();
  const double width = d_max - d_min, pad = width > 0.0 ? 0.05 * width : 0.05 * d_min;
  std::vector<double> grid;
  constexpr int kGrid = 20000;
  for (int i = 0; i <= kGrid; ++i) grid.push_back(d_min - pad + (width + 2.0 * pad) * i / kGrid);
  const auto pdf = dist.pdf(grid), cdf = dist.cdf(grid);
  for (size_t i = 0; i < grid.size(); ++i) {
    if (!std::isfinite(pdf[i]) || pdf[i] < 0.0) return fail("pdf(" + num(grid[i]) + " m) = " + num(pdf[i]) + " is not finite and >= 0");
    if (!std::isfinite(cdf[i]) || cdf[i] < 0.0 || cdf[i] > 1.0) return fail("cdf(" + num(grid[i]) + " m) = " + num(cdf[i]) + " is not in [0, 1]");
    if (i > 0 && cdf[i] < cdf[i - 1]) return fail("cdf decreases between " + num(grid[i - 1]) + " and " + num(grid[i]) + " m");
    if (grid[i] < d_min && (cdf[i] != 0.0 || pdf[i] != 0.0))
      return fail("below the window (d = " + num(grid[i]) + " m < d_min = " + num(d_min) + " m) pdf = " + num(pdf[i]) +
                  ", cdf = " + num(cdf[i]) + ": the window must hold every diameter");
  }
  if (std::fabs(dist.cdf({d_max})[0] - 1.0) > 1e-12) return fail("cdf(d_max) = " + num(dist.cdf({d_max})[0]) + ", expected 1");
  // The pdf against the cdf (trapezoids over the window): the cdf grows at least by the pdf's mass
  // everywhere, and by exactly that when the distribution has no discrete diameters. One of discrete
  // diameters (an atom, the ABI's convention) has pdf 0 and steps in the cdf; a mixture may have both.
  double integral = 0.0;
  for (size_t i = 1; i < grid.size(); ++i) {
    integral += 0.5 * (pdf[i] + pdf[i - 1]) * (grid[i] - grid[i - 1]);
    if (integral > cdf[i] - cdf[0] + 2e-3)
      return fail("the pdf holds more than the cdf: its integral up to d = " + num(grid[i]) + " m is " + num(integral) +
                  ", the cdf grew by " + num(cdf[i] - cdf[0]));
  }
  if (std::fabs(integral - 1.0) <= 2e-3) {
    double running = 0.0;
    for (size_t i = 1; i < grid.size(); ++i) {
      running += 0.5 * (pdf[i] + pdf[i - 1]) * (grid[i] - grid[i - 1]);
      if (std::fabs(running - (cdf[i] - cdf[0])) > 2e-3)
        return fail("the integral of the pdf up to d = " + num(grid[i]) + " m is " + num(running) + ", the cdf there " + num(cdf[i]));
    }
  } else if (integral > 1.0) {
    return fail("the pdf integrates to " + num(integral) + " over the window; at most 1");
  } else if (integral > 2e-3) {
    v.notes.push_back("the pdf integrates to " + num(integral) + ": the rest is in discrete diameters (steps of the cdf)");
  } else {
    v.notes.push_back("pdf 0: a distribution of discrete diameters (step cdf)");
  }
  // Kolmogorov-Smirnov: the samples against the declared cdf. Ties (discrete diameters) are compared
  // at both sides of each step, with the cdf just below the value for the left side; the test is
  // then conservative.
  auto d = dist.sample(kSeed + 1, kStream, 0, kKsSamples);
  std::sort(d.begin(), d.end());
  std::vector<double> distinct, below;
  for (size_t i = 0; i < d.size(); ++i)
    if (i == 0 || d[i] != d[i - 1]) distinct.push_back(d[i]);
  for (double x : distinct) below.push_back(std::nextafter(x, -INFINITY));
  const auto f_at = dist.cdf(distinct), f_below = dist.cdf(below);
  const double n = static_cast<double>(d.size());
  double ks = 0.0, ks_at = d.front();
  size_t count_below = 0;
  for (size_t k = 0; k < distinct.size(); ++k) {
    const size_t count_at = static_cast<size_t>(std::upper_bound(d.begin(), d.end(), distinct[k]) - d.begin());
    const double gap = std::max(std::fabs(count_at / n - f_at[k]), std::fabs(count_below / n - f_below[k]));
    if (gap > ks) {
      ks = gap;
      ks_at = distinct[k];
    }
    count_below = count_at;
  }
  // Asymptotic Kolmogorov critical value: sqrt(-ln(alpha / 2) / 2) / sqrt(n).
  const double critical = std::sqrt(-0.5 * std::log(kKsSignificance / 2.0)) / std::sqrt(n);
  if (ks > critical)
    return fail("the samples disagree with the declared cdf (Kolmogorov-Smirnov D = " + num(ks) + " at d = " + num(ks_at) +
                " m, critical value " + num(critical) + " for " + std::to_string(d.size()) + " samples at significance " +
                num(kKsSignificance) + ")");
  v.notes.push_back("Kolmogorov-Smirnov D = " + num(ks) + " < " + num(critical) + " (" + std::to_string(d.size()) +
                    " samples, significance " + num(kKsSignificance) + ")");
  return v;
}

// ---- gas solvers ------------------------------------------------------------------------------------

// A small 2D grid with its fields in the layout of hsdpm/abi/hsdpm_gas_solver.h (ghosts included).
struct GasBox {
  static constexpr double kR = 8.314462618;  // J mol^-1 K^-1
  hsdpm_gas_grid grid{};
  hsdpm_gas_boundary boundary{};
  std::vector<double> p, rho_g, eps, eps_old, u, v, k_x, k_y, s_x, s_y, inlet_v;
  GasBox(unsigned nx, unsigned ny, double width, double height) {
    grid.hdr = HSDPM_HEADER_INIT(hsdpm_gas_grid, HSDPM_TYPE_GAS_GRID);
    grid.nx = nx;
    grid.ny = ny;
    grid.dx = width / nx;
    grid.dy = height / ny;
    grid.depth = 0.004;
    const size_t cells = size_t(nx + 2) * (ny + 2), xf = size_t(nx + 1) * (ny + 2), yf = size_t(nx + 2) * (ny + 1);
    for (auto* a : {&p, &rho_g, &eps, &eps_old}) a->assign(cells, 1.0);
    for (auto* a : {&u, &k_x, &s_x}) a->assign(xf, 0.0);
    for (auto* a : {&v, &k_y, &s_y}) a->assign(yf, 0.0);
    inlet_v.assign(nx, 0.0);
    boundary.hdr = HSDPM_HEADER_INIT(hsdpm_gas_boundary, HSDPM_TYPE_GAS_BOUNDARY);
    boundary.walls = HSDPM_GAS_WALL_NO_SLIP;
    boundary.outlet_pressure = 101325.0;
    boundary.viscosity = 1.8e-5;
    boundary.molar_mass = 0.028965;  // air
    boundary.temperature = 293.15;
    std::fill(p.begin(), p.end(), boundary.outlet_pressure);
    for (auto& r : rho_g) r = boundary.outlet_pressure * boundary.molar_mass / (kR * boundary.temperature);
  }
  int nx() const { return int(grid.nx); }
  int ny() const { return int(grid.ny); }
  size_t c(int i, int j) const { return size_t(sdk::cell_index(nx(), i, j)); }
  size_t fy(int i, int j) const { return size_t(sdk::y_face_index(nx(), i, j)); }
  hsdpm_gas_fields fields() {
    return {HSDPM_HEADER_INIT(hsdpm_gas_fields, HSDPM_TYPE_GAS_FIELDS), p.data(), rho_g.data(), eps.data(),
            eps_old.data(), u.data(), v.data()};
  }
  hsdpm_gas_coupling coupling() const {
    return {HSDPM_HEADER_INIT(hsdpm_gas_coupling, HSDPM_TYPE_GAS_COUPLING), k_x.data(), k_y.data(), s_x.data(), s_y.data()};
  }
  hsdpm_gas_boundary bound() {
    hsdpm_gas_boundary b = boundary;
    b.inlet_v = inlet_v.data();
    return b;
  }
  // A bed at rest in the lower half (eps 0.45, the particles' drag coefficient on every face).
  void bed() {
    for (int j = -1; j <= ny(); ++j)
      for (int i = -1; i <= nx(); ++i) eps[c(i, j)] = j < ny() / 2 ? 0.45 : 1.0;
    eps_old = eps;
    std::fill(k_x.begin(), k_x.end(), 1e4);
    std::fill(k_y.begin(), k_y.end(), 1e4);
  }
};

hsdpm_gas_step_report fresh_report() {
  hsdpm_gas_step_report r{};
  r.hdr = HSDPM_HEADER_INIT(hsdpm_gas_step_report, HSDPM_TYPE_GAS_STEP_REPORT);
  return r;
}

std::string non_finite_field(const GasBox& box) {
  const std::pair<const char*, const std::vector<double>*> fields[] = {
      {"p", &box.p}, {"rho_g", &box.rho_g}, {"u", &box.u}, {"v", &box.v}};
  for (const auto& [name, f] : fields)
    for (size_t i = 0; i < f->size(); ++i)
      if (!std::isfinite((*f)[i])) return std::string(name) + "[" + std::to_string(i) + "] = " + num((*f)[i]);
  for (size_t i = 0; i < box.p.size(); ++i)
    if (!(box.p[i] > 0.0) || !(box.rho_g[i] > 0.0))
      return "cell " + std::to_string(i) + ": p = " + num(box.p[i]) + " Pa, rho_g = " + num(box.rho_g[i]) + " kg/m^3 (must be > 0)";
  return "";
}

// Steps `box` on with `solver`, steps first .. first + count - 1 of dt each; "" or what went wrong
// (`what`: the field, for the message). `last`: the last step's report.
std::string advance_steps(GasSolver& solver, GasBox& box, int first, int count, double dt, const std::string& what,
                          hsdpm_gas_step_report* last = nullptr) {
  for (int step = first; step < first + count; ++step) {
    hsdpm_gas_fields f = box.fields();
    const hsdpm_gas_coupling c = box.coupling();
    const hsdpm_gas_boundary b = box.bound();
    hsdpm_gas_step_report report = fresh_report();
    const hsdpm_status status = solver.advance(step * dt, dt, box.grid, f, c, b, report);
    if (status != HSDPM_OK)
      return "step " + std::to_string(step) + " of " + num(dt) + " s of " + what + " returned status " +
             std::to_string(status) + " (" + hsdpm_status_message(status) + ")";
    if (last != nullptr) *last = report;
  }
  return "";
}

Verdict check_gas_quiescent(const ModelEntry& e, const json& params) {
  // Gas at rest, uniform pressure, no gravity, no inflow, a bed of particles at rest: nothing drives
  // a flow, so every step must leave the gas at rest and the pressure where it was.
  GasSolver solver(e, params);
  GasBox box(6, 10, 0.06, 0.1);
  box.bed();
  box.boundary.gravity[0] = box.boundary.gravity[1] = 0.0;
  solver.setup(box.grid);
  const double p0 = box.boundary.outlet_pressure;
  constexpr int kSteps = 20;
  constexpr double kDt = 1e-4, kSpeed = 1e-9, kPressure = 1e-9;
  for (int step = 0; step < kSteps; ++step) {
    if (std::string bad = advance_steps(solver, box, step, 1, kDt, "a quiescent field"); !bad.empty()) return fail(bad);
    if (const std::string bad = non_finite_field(box); !bad.empty())
      return fail("after step " + std::to_string(step) + " of a quiescent field: " + bad);
    double speed = 0.0, dp = 0.0;
    for (double x : box.u) speed = std::max(speed, std::fabs(x));
    for (double x : box.v) speed = std::max(speed, std::fabs(x));
    for (int j = 0; j < box.ny(); ++j)
      for (int i = 0; i < box.nx(); ++i) dp = std::max(dp, std::fabs(box.p[box.c(i, j)] - p0));
    if (speed > kSpeed || dp > kPressure * p0)
      return fail("a quiescent field did not stay at rest: after step " + std::to_string(step + 1) + " of " + num(kDt) +
                  " s the largest gas speed is " + num(speed) + " m/s and the pressure moved by " + num(dp) +
                  " Pa (no gravity, no inflow, particles at rest; allowed " + num(kSpeed) + " m/s, " + num(kPressure * p0) + " Pa)");
  }
  Verdict v;
  v.notes.push_back(std::to_string(kSteps) + " steps of " + num(kDt) + " s: gas stays at rest (within " + num(kSpeed) + " m/s, " +
                    num(kPressure * p0) + " Pa)");
  return v;
}

// A bed (eps 0.45 below, 1 above) under gravity with a jet of 2.5 m/s into a background of 0.5 m/s.
GasBox jet_into_bed() {
  GasBox box(6, 10, 0.06, 0.1);
  box.bed();
  box.boundary.gravity[1] = -9.81;
  std::fill(box.inlet_v.begin(), box.inlet_v.end(), 0.5);
  box.inlet_v[2] = box.inlet_v[3] = 2.5;
  for (int i = 0; i < box.nx(); ++i) box.v[box.fy(i, 0)] = box.inlet_v[i] / box.eps[box.c(i, 0)];
  return box;
}

Verdict check_gas_jet_step(const ModelEntry& e, const json& params) {
  // One step of 1e-4 s with a jet into a bed succeeds, every field stays finite (ghosts included)
  // with p, rho_g > 0, and the gas moves.
  GasSolver solver(e, params);
  GasBox box = jet_into_bed();
  solver.setup(box.grid);
  hsdpm_gas_step_report report = fresh_report();
  if (std::string bad = advance_steps(solver, box, 0, 1, 1e-4, "a jet into a bed", &report); !bad.empty()) return fail(bad);
  if (!std::isfinite(report.mass_residual)) return fail("the step report's mass residual is " + num(report.mass_residual));
  if (const std::string bad = non_finite_field(box); !bad.empty()) return fail("after a step with a jet: " + bad);
  double speed = 0.0;
  for (double x : box.v) speed = std::max(speed, std::fabs(x));
  if (!(speed > 0.0)) return fail("after a step with a jet the gas does not move");
  Verdict v;
  v.notes.push_back("one step with a jet: " + std::to_string(report.outer_iterations) + " iterations, mass residual " +
                    num(report.mass_residual));
  return v;
}

Verdict check_gas_state(const ModelEntry& e, const json& params) {
  // What a resumed run relies on (docs/running.md, "Checkpoints and resuming"): a fresh instance
  // given the state an instance saved, and the same fields, continues as that instance does, bit
  // for bit; saving does not change the instance; a truncated state is refused, not half-used.
  GasSolver first(e, params);
  Verdict v;
  if (!first.has_state()) {
    v.notes.push_back("no state entry: each step depends on its arguments alone (nothing to check)");
    return v;
  }
  constexpr int kBefore = 3, kAfter = 3;
  constexpr double kDt = 1e-4;
  GasBox box = jet_into_bed();
  first.setup(box.grid);
  if (std::string bad = advance_steps(first, box, 0, kBefore, kDt, "a jet into a bed"); !bad.empty()) return fail(bad);
  std::vector<unsigned char> state, again;
  first.save_state(state);
  first.save_state(again);
  if (again != state)
    return fail("two saves of one state differ (" + std::to_string(state.size()) + " and " + std::to_string(again.size()) +
                " bytes): a save must not change the instance, nor depend on anything but its state");
  GasBox resumed = box;
  if (std::string bad = advance_steps(first, box, kBefore, kAfter, kDt, "a jet into a bed"); !bad.empty()) return fail(bad);
  GasSolver second(e, params);
  second.setup(resumed.grid);
  try {
    second.restore_state(state);
  } catch (const std::exception& error) {
    return fail("a fresh instance refused the state an instance of the same parameters and grid saved: " +
                std::string(error.what()));
  }
  if (std::string bad = advance_steps(second, resumed, kBefore, kAfter, kDt, "a jet into a bed"); !bad.empty()) return fail(bad);
  const std::pair<const char*, const std::vector<double>*> fields[][2] = {
      {{"p", &box.p}, {"p", &resumed.p}}, {{"rho_g", &box.rho_g}, {"rho_g", &resumed.rho_g}},
      {{"u", &box.u}, {"u", &resumed.u}}, {{"v", &box.v}, {"v", &resumed.v}}};
  for (const auto& [ran, restored] : fields)
    for (size_t i = 0; i < ran.second->size(); ++i)
      if (std::memcmp(&(*ran.second)[i], &(*restored.second)[i], sizeof(double)) != 0)
        return fail(std::to_string(kAfter) + " steps after a save, a fresh instance given that state (" +
                    std::to_string(state.size()) + " bytes) and the same fields differs from the instance that saved it: " +
                    ran.first + "[" + std::to_string(i) + "] = " + exact_number_text((*restored.second)[i]) +
                    " instead of " + exact_number_text((*ran.second)[i]) + " (the state leaves out something the steps depend on)");
  if (!state.empty()) {
    GasSolver third(e, params);
    third.setup(box.grid);
    const std::vector<unsigned char> truncated(state.begin(), state.begin() + std::ptrdiff_t(state.size() / 2));
    bool refused = false;
    try {
      third.restore_state(truncated);
    } catch (const std::exception&) {
      refused = true;
    }
    if (!refused)
      return fail("a truncated state (" + std::to_string(truncated.size()) + " of its " + std::to_string(state.size()) +
                  " bytes) was accepted; it must be refused with a message");
  }
  v.notes.push_back("a state of " + std::to_string(state.size()) + " bytes after " + std::to_string(kBefore) +
                    " steps: a fresh instance given it continues bit for bit over " + std::to_string(kAfter) +
                    " steps; a truncated one is refused");
  return v;
}

std::vector<Check> common_checks() {
  return {
      {"schema", "the parameter schema is valid, its examples validate, the model has a summary", check_schema},
      {"create_destroy", "create and destroy work with the parameters; destroy(NULL) is a no-op", check_create_destroy},
      {"defaults", "create accepts the schema's own defaults", check_defaults},
      {"refused_parameters",
       "create itself refuses out-of-range, mistyped and unknown-choice parameters, with a message", check_refused_parameters},
  };
}

std::vector<Check> with_common(std::vector<Check> own) {
  std::vector<Check> all = common_checks();
  all.insert(all.end(), own.begin(), own.end());
  return all;
}

}  // namespace

const std::vector<Check>& checks_for(hsdpm_kind kind) {
  static const std::vector<Check> drag = with_common({
      {"drag_sweep", "F_d finite over eps in [0.3, 1] and Re in [0, 2e4], > 0 in the declared validity range, k_p and beta consistent with it", check_drag_sweep},
      {"drag_batch", "a batch equals its points one by one, bit for bit; n = 0, 1 and large work", check_drag_batch},
      {"drag_continuity", "discontinuities of F_d along eps and along Re (reported, not failed)", check_drag_continuity},
  });
  static const std::vector<Check> collision = with_common({
      {"collision_impacts", "random impacts: finite impulse, no energy gain, the bodies separate, momentum conserved",
       check_collision_impacts},
      {"collision_dissipation_off", "HSDPM_COLLISION_DISSIPATION_OFF gives an elastic, frictionless collision",
       check_collision_dissipation_off},
  });
  static const std::vector<Check> size = with_common({
      {"size_sample", "samples inside the declared window, a function of (seed, stream, index) only; n = 0, 1 and large work",
       check_size_sample},
      {"size_moments", "the declared moments are finite, E[d^0] = 1, and agree with the samples", check_size_moments},
      {"size_density", "pdf and cdf consistent with each other and with the samples (Kolmogorov-Smirnov test)", check_size_density},
  });
  static const std::vector<Check> gas = with_common({
      {"gas_quiescent", "a quiescent field stays quiescent", check_gas_quiescent},
      {"gas_jet_step", "a step with a jet into a bed succeeds and leaves every field finite, p > 0", check_gas_jet_step},
      {"gas_state", "a saved state continues bit for bit in a fresh instance; saving changes nothing; a truncated state is refused",
       check_gas_state},
  });
  static const std::vector<Check> none = common_checks();
  switch (kind) {
    case HSDPM_KIND_DRAG: return drag;
    case HSDPM_KIND_COLLISION: return collision;
    case HSDPM_KIND_SIZE_DISTRIBUTION: return size;
    case HSDPM_KIND_GAS_SOLVER: return gas;
    default: return none;
  }
}

json parameters_for(const ModelEntry& entry, const json& given) {
  const json schema = schema_of(entry);
  json params = !given.is_null() ? given : schema.contains("examples") ? schema["examples"][0] : json::object();
  schema::validate(schema, params, "params");
  return params;
}

Verdict run_check(const Check& check, const ModelEntry& entry, const json& params) {
  // The battery judges the plugin's raw results and says what is wrong in its own terms; the
  // checks a run makes (docs/plugin-faults.md) would stop it at the first bad value.
  const UncheckedResults raw;
  try {
    return check.run(entry, params);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

}  // namespace hsdpm::plugin::conformance
