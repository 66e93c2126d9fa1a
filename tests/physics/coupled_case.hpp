// tests/physics/coupled_case.hpp - test helper: a coupled case (gas and particles) in memory, with
// the particles given explicitly (written to a placement file), resolved against the built-in
// plugins and turned into a simulation::CoupledSystem.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hsdpm/config/case.hpp"
#include "hsdpm/particles/particles.hpp"
#include "hsdpm/particles/placement.hpp"
#include "hsdpm/plugin/registry.hpp"
#include "hsdpm/simulation/coupled_run.hpp"

namespace hsdpm::test {

inline plugin::Registry& coupled_registry() {
  static plugin::Registry r({HSDPM_TEST_PLUGIN_DIR});
  return r;
}

// Air at 293.15 K with the given density at the outlet pressure (molar mass from the ideal gas law).
inline double molar_mass_for(double rho_g, double p_out = 101325.0, double temperature = 293.15) {
  return rho_g * 8.314462618 * temperature / p_out;
}

// A case on a width x height bed with nx x ny cells; gas inflow u_in, the given drag law, gas walls.
inline nlohmann::json coupled_case(double width, double height, int nx, int ny, double u_in, const std::string& drag,
                                   const std::string& walls = "free_slip") {
  nlohmann::json c = nlohmann::json::parse(R"({
    "name": "coupled_test",
    "time": {"step": 1e-4, "end": 1},
    "particles": {"count": 1, "density": 2700,
                  "size_distribution": {"plugin": "uniform", "params": {"diameter": 0.004}}},
    "collisions": {
      "particle_particle": {"plugin": "wang_mason", "params": {"restitution": 0.9, "friction": 0.3}},
      "particle_wall": {"plugin": "wang_mason", "params": {"restitution": 0.9, "friction": 0.3}}
    },
    "gas": {"solver": {"plugin": "implicit_pressure"}, "viscosity": 1.8e-5},
    "output": {"formats": []}
  })");
  c["domain"] = {{"width", width}, {"height", height}};
  c["gas"]["cells"] = {nx, ny};
  c["gas"]["inlet"] = {{"velocity", u_in}};
  c["gas"]["walls"] = walls;
  c["drag"] = {{"plugin", drag}};
  return c;
}

// The case with exactly these particles (placement method "file" in a scratch folder).
class CoupledFixture {
 public:
  CoupledFixture(nlohmann::json c, const Particles& particles, const std::string& tag) {
    dir_ = std::filesystem::temp_directory_path() / ("hsdpm_coupled_" + tag + "_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    write_placement_csv(particles, dir_ / "particles.csv");
    c["particles"]["count"] = particles.size();
    c["particles"]["placement"] = {{"method", "file"}, {"path", "particles.csv"}};
    loaded_ = config::resolve_case(c, dir_, coupled_registry());
    system_ = std::make_unique<simulation::CoupledSystem>(loaded_, coupled_registry());
  }
  ~CoupledFixture() { std::filesystem::remove_all(dir_); }
  simulation::CoupledSystem& system() { return *system_; }
  const config::LoadedCase& loaded() const { return loaded_; }

 private:
  std::filesystem::path dir_;
  config::LoadedCase loaded_;
  std::unique_ptr<simulation::CoupledSystem> system_;
};

// Particles of one diameter and density at the given centres, at rest.
inline Particles particles_at(const std::vector<std::pair<double, double>>& centres, double d, double density) {
  Particles p;
  p.resize(centres.size());
  for (size_t a = 0; a < centres.size(); ++a) {
    p.set_size(a, d, density);
    p.r[0][a] = centres[a].first;
    p.r[1][a] = centres[a].second;
  }
  return p;
}

}  // namespace hsdpm::test
