// tests/physics/engine_bed.hpp - a small bed of particles with collision models from the built
// plugins, for the engine tests.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "hsdpm/collisions/engine.hpp"
#include "hsdpm/plugin/registry.hpp"

namespace engine_test {

using hsdpm::CollisionEngine;
using hsdpm::EngineSettings;
using hsdpm::Particles;
using json = nlohmann::json;


inline hsdpm::plugin::Registry& registry() {
  static hsdpm::plugin::Registry r({HSDPM_TEST_PLUGIN_DIR});
  return r;
}

inline std::unique_ptr<hsdpm::plugin::CollisionModel> model(const char* name, const json& params) {
  const auto* entry = registry().find(HSDPM_KIND_COLLISION, name);
  if (entry == nullptr) throw std::runtime_error(std::string("no collision model ") + name);
  return std::make_unique<hsdpm::plugin::CollisionModel>(*entry, params);
}

struct Bed {
  Particles p;
  EngineSettings settings;
  std::unique_ptr<hsdpm::plugin::CollisionModel> pp, pw;
  std::unique_ptr<CollisionEngine> engine;

  Bed(double width, double height, const char* name, const json& params) {
    settings.box = {width, height};
    pp = model(name, params);
    pw = model(name, params);
  }
  void add(double x, double y, double vx, double vy, double d, double density = 2700.0) {
    const size_t i = p.size();
    p.resize(i + 1);
    p.set_size(i, d, density);
    p.r[0][i] = x;
    p.r[1][i] = y;
    p.v[0][i] = vx;
    p.v[1][i] = vy;
  }
  CollisionEngine& start() {
    settings.check_invariants = true;
    engine = std::make_unique<CollisionEngine>(p, settings, *pp, *pw);
    return *engine;
  }
  double kinetic() const { return p.kinetic_energy_translational() + p.kinetic_energy_rotational(); }
};

}  // namespace engine_test
