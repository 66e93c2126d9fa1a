// checkpoint_state.cpp - the systems' state in a checkpoint (see checkpoint_state.hpp).
#include "checkpoint_state.hpp"

#include <string>
#include <utility>
#include <vector>

#include "hsdpm/error.hpp"

namespace hsdpm::simulation::detail {

namespace {

using json = nlohmann::json;
using io::exact;

// The arrays of Particles by their checkpoint names, for saving and restoring alike.
template <class P>
auto particle_doubles(P& p) {
  return std::vector<std::pair<const char*, decltype(&p.d)>>{
      {"particles/x", &p.r[0]},           {"particles/y", &p.r[1]},           {"particles/vx", &p.v[0]},
      {"particles/vy", &p.v[1]},          {"particles/omega", &p.w[0]},       {"particles/d", &p.d},
      {"particles/radius", &p.radius},    {"particles/mass", &p.mass},        {"particles/inv_mass", &p.inv_mass},
      {"particles/inv_inertia", &p.inv_inertia}, {"particles/t_local", &p.t_local},
      {"particles/t_last_collision", &p.t_last_collision}};
}
static_assert(kDim == 2 && kSpin == 1, "the particle arrays are named for 2D");

template <class F>
auto field_arrays(F& f) {
  return std::vector<std::pair<const char*, decltype(&f.p)>>{
      {"gas/p", &f.p},     {"gas/rho_g", &f.rho_g}, {"gas/eps", &f.eps}, {"gas/eps_old", &f.eps_old},
      {"gas/u", &f.u},     {"gas/v", &f.v},         {"gas/k_x", &f.k_x}, {"gas/s_x", &f.s_x},
      {"gas/k_y", &f.k_y}, {"gas/s_y", &f.s_y}};
}

std::vector<uint64_t> widened(const std::vector<uint32_t>& v) { return std::vector<uint64_t>(v.begin(), v.end()); }
std::vector<uint32_t> narrowed(const std::vector<uint64_t>& v) { return std::vector<uint32_t>(v.begin(), v.end()); }

json counters_state(const EngineCounters& c) {
  return {{"collisions_particle_particle", c.collisions_particle_particle},
          {"collisions_particle_wall", c.collisions_particle_wall},
          {"tc_elastic", c.tc_elastic},
          {"events_scheduled", c.events_scheduled},
          {"events_stale", c.events_stale},
          {"neighbor_rebuilds", c.neighbor_rebuilds},
          {"steps", c.steps},
          {"jams_resolved", c.jams_resolved},
          {"steps_repeated", c.steps_repeated},
          {"seconds", {exact(c.seconds.lists), exact(c.seconds.sweep), exact(c.seconds.collisions),
                       exact(c.seconds.load_store)}},
          {"max_collisions_per_particle_step", c.max_collisions_per_particle_step},
          {"energy_dissipated", exact(c.energy_dissipated)},
          {"wall_impulse", {exact(c.wall_impulse[0]), exact(c.wall_impulse[1])}}};
}

EngineCounters counters_from(const json& j) {
  EngineCounters c;
  c.collisions_particle_particle = j.at("collisions_particle_particle").get<uint64_t>();
  c.collisions_particle_wall = j.at("collisions_particle_wall").get<uint64_t>();
  c.tc_elastic = j.at("tc_elastic").get<uint64_t>();
  c.events_scheduled = j.at("events_scheduled").get<uint64_t>();
  c.events_stale = j.at("events_stale").get<uint64_t>();
  c.neighbor_rebuilds = j.at("neighbor_rebuilds").get<uint64_t>();
  c.steps = j.at("steps").get<uint64_t>();
  c.jams_resolved = j.at("jams_resolved").get<uint64_t>();
  c.steps_repeated = j.at("steps_repeated").get<uint64_t>();
  const json& s = j.at("seconds");
  c.seconds = {exact(s.at(0)), exact(s.at(1)), exact(s.at(2)), exact(s.at(3))};
  c.max_collisions_per_particle_step = j.at("max_collisions_per_particle_step").get<uint64_t>();
  c.energy_dissipated = exact(j.at("energy_dissipated"));
  for (int k = 0; k < kDim; ++k) c.wall_impulse[k] = exact(j.at("wall_impulse").at(k));
  return c;
}

}  // namespace

void save_particles(io::CheckpointData& data, const Particles& particles) {
  for (const auto& [name, array] : particle_doubles(particles)) data.doubles[name] = *array;
  data.counts["particles/collisions"] = particles.collisions;
}

void restore_particles(const io::CheckpointData& data, Particles& particles) {
  const size_t n = data.doubles_at("particles/d").size();
  particles.resize(n);
  for (const auto& [name, array] : particle_doubles(particles)) {
    *array = data.doubles_at(name);
    if (array->size() != n) throw RunError(std::string("the checkpoint's ") + name + " does not have one value a particle");
  }
  particles.collisions = data.counts_at("particles/collisions");
  if (particles.collisions.size() != n) throw RunError("the checkpoint's particles/collisions does not have one value a particle");
}

void save_engine(io::CheckpointData& data, const CollisionEngine& engine) {
  const EngineState s = engine.state();
  data.counts["engine/order"] = widened(s.order);
  data.counts["engine/nbr_start"] = widened(s.nbr_start);
  data.counts["engine/nbr"] = widened(s.nbr);
  data.counts["engine/half_start"] = widened(s.half_start);
  data.counts["engine/half_nbr"] = widened(s.half_nbr);
  data.counts["engine/half_owner"] = widened(s.half_owner);
  data.doubles["engine/build_x"] = s.build_x;
  data.doubles["engine/build_y"] = s.build_y;
  data.state["engine"] = {{"list_skin", exact(s.list_skin)},
                          {"lists_valid", s.lists_valid},
                          {"time", exact(engine.time())},
                          {"counters", counters_state(engine.counters())}};
}

void restore_engine(const io::CheckpointData& data, CollisionEngine& engine) {
  const json& j = data.state.at("engine");
  EngineState s;
  s.order = narrowed(data.counts_at("engine/order"));
  s.nbr_start = narrowed(data.counts_at("engine/nbr_start"));
  s.nbr = narrowed(data.counts_at("engine/nbr"));
  s.half_start = narrowed(data.counts_at("engine/half_start"));
  s.half_nbr = narrowed(data.counts_at("engine/half_nbr"));
  s.half_owner = narrowed(data.counts_at("engine/half_owner"));
  s.build_x = data.doubles_at("engine/build_x");
  s.build_y = data.doubles_at("engine/build_y");
  s.list_skin = exact(j.at("list_skin"));
  s.lists_valid = j.at("lists_valid").get<bool>();
  engine.restore(s);
  engine.set_counters(counters_from(j.at("counters")));
  engine.set_time(exact(j.at("time")));
}

void save_fields(io::CheckpointData& data, const gas::GasFields& fields) {
  for (const auto& [name, array] : field_arrays(fields)) data.doubles[name] = *array;
}

void restore_fields(const io::CheckpointData& data, gas::GasFields& fields) {
  for (const auto& [name, array] : field_arrays(fields)) {
    const std::vector<double>& saved = data.doubles_at(name);
    if (saved.size() != array->size())
      throw RunError(std::string("the checkpoint's ") + name + " has " + std::to_string(saved.size()) +
                     " values, the grid " + std::to_string(array->size()));
    *array = saved;
  }
}

namespace {

constexpr const char* kSolverState = "gas/solver_state";

// "gas solver 'kinsol' (library 'kinsol_gas' 1.1.0)", of a checkpoint's gas_solver or of a solver.
std::string solver_text(const json& identity) {
  return "gas solver '" + identity.value("model", "") + "' (library '" + identity.value("library", "") + "' " +
         identity.value("version", "") + ")";
}

}  // namespace

void save_gas_solver(io::CheckpointData& data, const plugin::GasSolver& solver) {
  json identity = solver.instance().identity_json();
  identity.erase("kind");
  identity["state"] = solver.has_state();
  data.state["gas_solver"] = identity;
  if (solver.has_state()) solver.save_state(data.bytes[kSolverState]);
}

void restore_gas_solver(const io::CheckpointData& data, plugin::GasSolver& solver) {
  const json saved = data.state.value("gas_solver", json());
  if (!saved.is_object() || !saved.value("state", json()).is_boolean())
    throw InputError("the checkpoint has no gas_solver record (damaged)");
  const json now = solver.instance().identity_json();
  const bool saved_state = saved["state"].get<bool>();
  const std::string then_text = solver_text(saved), now_text = solver_text(now);
  if (!saved_state && !solver.has_state()) return;  // every step a function of the fields alone
  if (saved_state && !solver.has_state())
    throw InputError("the checkpoint holds the state of " + then_text + " across steps, which this run's " + now_text +
                     " cannot restore (it has no state entry, plugin ABI 1.2): the resumed run would differ from an "
                     "uninterrupted one; resume with the plugin that wrote the checkpoint");
  if (!saved_state)
    throw InputError("the checkpoint was written with " + then_text +
                     ", which saved no state (no state entry, plugin ABI 1.2), but this run's " + now_text +
                     " keeps state across steps: it would start afresh and the resumed run differ from an "
                     "uninterrupted one; resume with the plugin that wrote the checkpoint");
  if (saved.value("model", "") != now["model"] || saved.value("library", "") != now["library"])
    throw InputError("the checkpoint holds the state of " + then_text + ", not of this run's " + now_text +
                     "; resume with the plugin that wrote the checkpoint");
  const auto it = data.bytes.find(kSolverState);
  if (it == data.bytes.end())
    throw InputError(std::string("the checkpoint has no arrays/") + kSolverState + " for " + then_text + " (damaged)");
  try {
    solver.restore_state(it->second);
  } catch (const RunError& e) {
    throw InputError("the gas solver state in the checkpoint (" + std::to_string(it->second.size()) +
                     " bytes, written by " + then_text + ") is refused by this run's " + now_text + ": " + e.what());
  }
}

json gas_stats_state(const GasStepStats& s) {
  return {{"solver_calls", s.solver_calls},
          {"sub_steps", s.sub_steps},
          {"retries", s.retries},
          {"outer_iterations", s.outer_iterations},
          {"linear_iterations", s.linear_iterations},
          {"max_mass_residual", exact(s.max_mass_residual)},
          {"seconds", exact(s.seconds)}};
}

GasStepStats gas_stats_from(const json& j) {
  GasStepStats s;
  s.solver_calls = j.at("solver_calls").get<uint64_t>();
  s.sub_steps = j.at("sub_steps").get<uint64_t>();
  s.retries = j.at("retries").get<uint64_t>();
  s.outer_iterations = j.at("outer_iterations").get<uint64_t>();
  s.linear_iterations = j.at("linear_iterations").get<uint64_t>();
  s.max_mass_residual = exact(j.at("max_mass_residual"));
  s.seconds = exact(j.at("seconds"));
  return s;
}

}  // namespace hsdpm::simulation::detail
