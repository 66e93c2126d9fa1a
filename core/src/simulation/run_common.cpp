// run_common.cpp - shared pieces of the runs (see run_common.hpp).
#include "run_common.hpp"

#include <cmath>
#include <cstdio>

#include "hsdpm/io/atomic_file.hpp"

namespace hsdpm::simulation::detail {

namespace {

// The energy.csv columns (contract: ARCHITECTURE.md "a run directory").
const std::vector<std::string> kEnergyColumns = {
    "time", "kinetic_translational", "kinetic_rotational", "granular_temperature",
    "collisions_particle_particle", "collisions_particle_wall"};

}  // namespace

std::string number_text(double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6g", x);
  return buffer;
}

std::string saved_series(const std::string& name, double last_time) {
  return name + " (t = 0 to " + number_text(last_time) + " s)";
}

std::string joined(const std::vector<std::string>& items) {
  std::string text;
  for (size_t k = 0; k < items.size(); ++k) text += (k == 0 ? "" : k + 1 < items.size() ? ", " : " and ") + items[k];
  return text;
}

std::string saved_text(std::vector<std::string> files) {
  files.push_back("summary.json");
  return joined(files);
}

bool has_format(const nlohmann::json& resolved, const char* format) {
  for (const auto& f : resolved["output"]["formats"])
    if (f == format) return true;
  return false;
}

void write_summary(const std::filesystem::path& out_dir, const nlohmann::json& summary) {
  io::write_file_atomically(out_dir / "summary.json", summary.dump(2) + "\n");
}

EnergyOutput::EnergyOutput(const std::filesystem::path& file, double interval, double dt)
    : csv_(file, kEnergyColumns), schedule_(interval, dt) {}

void EnergyOutput::at_step_end(double t, const Particles& p, const EngineCounters& c) {
  if (schedule_.due(t)) write(t, p, c);
}

void EnergyOutput::at_end(double t, const Particles& p, const EngineCounters& c) {
  if (schedule_.final_due(t)) write(t, p, c);
}

void EnergyOutput::write(double t, const Particles& p, const EngineCounters& c) {
  csv_.write_row({t, p.kinetic_energy_translational(), p.kinetic_energy_rotational(), p.granular_temperature(),
                  c.collisions_particle_particle, c.collisions_particle_wall});
  schedule_.wrote(t);
}

namespace {

// The snapshot files' names (docs/running.md), for writing them and for removing a previous run's.
const char* const kParticleSeries = "particles";
const char* const kGasSeries = "gas";
const char* const kHdf5File = "snapshots.h5";

}  // namespace

bool SnapshotOutput::wanted(const nlohmann::json& resolved) {
  return resolved["output"]["snapshot_interval"].is_number() &&
         (has_format(resolved, "vtk") || has_format(resolved, "hdf5"));
}

void SnapshotOutput::remove_stale(const std::filesystem::path& out_dir) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::is_directory(out_dir, error)) return;
  const auto numbered = [](const std::string& name, const std::string& prefix, const std::string& suffix) {
    if (name.size() != prefix.size() + 6 + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      return false;
    for (size_t k = prefix.size(); k < prefix.size() + 6; ++k)
      if (name[k] < '0' || name[k] > '9') return false;
    return true;
  };
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(out_dir)) {
    const std::string name = entry.path().filename().string();
    const std::string particles = kParticleSeries, gas = kGasSeries;
    if (name == particles + ".pvd" || name == gas + ".pvd" || name == kHdf5File ||
        numbered(name, particles + "_", ".vtp") || numbered(name, gas + "_", ".vtr"))
      stale.push_back(entry.path());
  }
  for (const auto& path : stale) fs::remove(path);
}

SnapshotOutput::SnapshotOutput(const std::filesystem::path& out_dir, const nlohmann::json& resolved, double dt,
                               Source source)
    : source_(source), schedule_(resolved["output"]["snapshot_interval"].get<double>(), dt) {
  const bool gas = source_.grid != nullptr && source_.fields != nullptr;
  if (has_format(resolved, "vtk")) {
    if (source_.particles != nullptr) particles_.emplace(out_dir, kParticleSeries, "vtp");
    if (gas) gas_.emplace(out_dir, kGasSeries, "vtr");
  }
  if (has_format(resolved, "hdf5")) hdf5_.emplace(out_dir / kHdf5File, source_.particles, gas ? source_.grid : nullptr);
}

void SnapshotOutput::at_step_end(double t) {
  if (schedule_.due(t)) write(t);
}

void SnapshotOutput::at_end(double t) {
  if (schedule_.final_due(t)) write(t);
}

void SnapshotOutput::write(double t) {
  if (particles_) particles_->write(t, io::particles_vtp(*source_.particles));
  // The gas cells' values once for both formats.
  std::optional<gas::CellValues> cells;
  if ((gas_ || hdf5_) && source_.grid != nullptr && source_.fields != nullptr)
    cells = gas::interior_cell_values(*source_.grid, *source_.fields, source_.outlet_pressure);
  if (gas_) gas_->write(t, io::gas_vtr(*source_.grid, *cells));
  if (hdf5_) hdf5_->write(t, source_.particles, cells ? &*cells : nullptr);
  ++written_;
  schedule_.wrote(t);
}

std::string SnapshotOutput::saved_text() const {
  std::vector<std::string> names;
  if (particles_) names.push_back(std::string(kParticleSeries) + ".pvd");
  if (gas_) names.push_back(std::string(kGasSeries) + ".pvd");
  if (hdf5_) names.push_back(kHdf5File);
  return joined(names) + " (" + std::to_string(written_) + (written_ == 1 ? " snapshot" : " snapshots") + ", t = 0 to " +
         number_text(schedule_.last_time()) + " s)";
}

std::vector<double> probe_values(const gas::GasGrid& grid, const gas::GasFields& fields,
                                 const std::vector<gas::Probe>& probes, double outlet_pressure) {
  std::vector<double> values;
  values.reserve(probes.size());
  for (const auto& p : probes) values.push_back(gas::sample(grid, fields, p, outlet_pressure));
  return values;
}


nlohmann::json engine_summary(const CollisionEngine& engine, double engine_seconds) {
  const EngineCounters& c = engine.counters();
  const uint64_t collisions = c.collisions_particle_particle + c.collisions_particle_wall;
  const auto per_engine_second = [&](double n) { return engine_seconds > 0 ? n / engine_seconds : 0.0; };
  return {
      {"engine_seconds", engine_seconds},
      {"collisions", collisions},
      {"collisions_per_second", per_engine_second(static_cast<double>(collisions))},
      {"collisions_particle_particle", c.collisions_particle_particle},
      {"collisions_particle_wall", c.collisions_particle_wall},
      {"events_per_second", per_engine_second(static_cast<double>(c.events_scheduled))},
      {"tc_elastic", c.tc_elastic},
      {"tc_fraction", collisions > 0 ? static_cast<double>(c.tc_elastic) / static_cast<double>(collisions) : 0.0},
      {"max_collisions_per_particle_step", c.max_collisions_per_particle_step},
      {"neighbor_rebuilds", c.neighbor_rebuilds},
      {"steps_repeated", c.steps_repeated},
      {"jams_resolved", c.jams_resolved},
      {"energy_dissipated", c.energy_dissipated},
      {"engine_split",
       {{"lists", c.seconds.lists},
        {"sweep", c.seconds.sweep},
        {"collisions", c.seconds.collisions},
        {"load_store", c.seconds.load_store}}},
  };
}


nlohmann::json gas_summary(const GasStepStats& stats, const gas::GasGrid& grid) {
  const nlohmann::json residual =
      std::isfinite(stats.max_mass_residual) ? nlohmann::json(stats.max_mass_residual) : nlohmann::json(nullptr);
  return {
      {"gas_seconds", stats.seconds},
      {"gas_outer_iterations", stats.outer_iterations},
      {"gas_linear_iterations", stats.linear_iterations},
      {"max_mass_residual", residual},
      {"gas_sub_steps", stats.sub_steps},
      {"gas_retries", stats.retries},
      {"gas_cells", nlohmann::json::array({grid.nx(), grid.ny()})},
      {"depth", grid.depth()},
  };
}

}  // namespace hsdpm::simulation::detail
