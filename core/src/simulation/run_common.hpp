// run_common.hpp - the pieces every kind of run shares (granular, gas-only, coupled): the closures
// of a case, energy.csv, summary.json, the wall clock and number formatting of messages.
// Private to core/src/simulation.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hsdpm/collisions/engine.hpp"
#include "hsdpm/config/case.hpp"
#include "hsdpm/gas/fields.hpp"
#include "hsdpm/gas/grid.hpp"
#include "hsdpm/gas/probes.hpp"
#include "hsdpm/io/csv_writer.hpp"
#include "hsdpm/io/hdf5_snapshots.hpp"
#include "hsdpm/io/output_schedule.hpp"
#include "hsdpm/io/vtk.hpp"
#include "hsdpm/particles/particles.hpp"
#include "hsdpm/plugin/registry.hpp"
#include "hsdpm/simulation/gas_run.hpp"

namespace hsdpm::simulation::detail {

using Clock = std::chrono::steady_clock;

inline double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// "%.6g" for messages.
std::string number_text(double x);

// "a", "a and b", "a, b and c".
std::string joined(const std::vector<std::string>& items);
// "NAME (t = 0 to T s)", and the files a run saved followed by summary.json ("a, b and
// summary.json"), for the messages of a run that stopped.
std::string saved_series(const std::string& name, double last_time);
std::string saved_text(std::vector<std::string> files);

// Whether output.formats has `format` ("csv", "vtk", "hdf5").
bool has_format(const nlohmann::json& resolved, const char* format);

// summary.json, written atomically.
void write_summary(const std::filesystem::path& out_dir, const nlohmann::json& summary);

// A closure of the case, created from its resolved slot {plugin, params} at a dotted path such as
// "collisions.particle_particle". load_case has resolved and validated the slot already, against
// the same registry; resolving it again gives the same model.
template <class Model>
Model make_closure(const config::LoadedCase& loaded, plugin::Registry& registry, hsdpm_kind kind,
                   const std::string& path) {
  std::string pointer = "/" + path;
  for (char& c : pointer) c = c == '.' ? '/' : c;
  const nlohmann::json& slot = loaded.resolved.at(nlohmann::json::json_pointer(pointer));
  const plugin::ModelEntry entry =
      registry.resolve(kind, slot.at("plugin").get<std::string>(), loaded.base_dir, path + ".plugin");
  return Model(entry, slot.value("params", nlohmann::json::object()));
}

// energy.csv (contract: ARCHITECTURE.md "a run directory"): rows at the times of io::OutputSchedule.
class EnergyOutput {
 public:
  EnergyOutput(const std::filesystem::path& file, double interval, double dt);

  // Writes a row if t reached the next multiple of the interval.
  void at_step_end(double t, const Particles& p, const EngineCounters& c);
  // The final row when the run ends between two multiples of the interval.
  void at_end(double t, const Particles& p, const EngineCounters& c);
  double last_time() const { return schedule_.last_time(); }

 private:
  void write(double t, const Particles& p, const EngineCounters& c);
  io::CsvWriter csv_;
  io::OutputSchedule schedule_;
};

// The snapshots of a run when output.snapshot_interval is a number, at the times of
// io::OutputSchedule: ParaView files (io/vtk.hpp) when output.formats has "vtk", snapshots.h5
// (io/hdf5_snapshots.hpp) when it has "hdf5". Each snapshot holds the particles if the run has them
// and the gas if it has one.
class SnapshotOutput {
 public:
  struct Source {
    const Particles* particles = nullptr;  // null: a gas-only run
    const gas::GasGrid* grid = nullptr;    // null (with fields): a granular run
    const gas::GasFields* fields = nullptr;
    double outlet_pressure = 0.0;          // [Pa], for the gauge pressure
  };
  // Whether the resolved case asks for snapshots.
  static bool wanted(const nlohmann::json& resolved);
  // Removes the snapshot files, collections and snapshots.h5 a previous run left in out_dir (a new
  // run must not be listed beside an old one's files).
  static void remove_stale(const std::filesystem::path& out_dir);

  // The formats of output.formats in `resolved`.
  SnapshotOutput(const std::filesystem::path& out_dir, const nlohmann::json& resolved, double dt, Source source);
  // The snapshot due at the end of a step at t, if any.
  void at_step_end(double t);
  // The last snapshot when the run stops between two multiples of the interval.
  void at_end(double t);
  // "particles.pvd, gas.pvd and snapshots.h5 (4 snapshots, t = 0 to 0.15 s)" for messages.
  std::string saved_text() const;

 private:
  void write(double t);
  Source source_;
  std::optional<io::VtkSeries> particles_, gas_;
  std::optional<io::Hdf5Snapshots> hdf5_;
  io::OutputSchedule schedule_;
  size_t written_ = 0;
};

// The probes' values, one per probe (gas/probes.hpp).
std::vector<double> probe_values(const gas::GasGrid& grid, const gas::GasFields& fields,
                                 const std::vector<gas::Probe>& probes, double outlet_pressure);

// The collision part of summary.json: engine_seconds, collisions, collisions_per_second (per
// second inside the engine), the per-kind counts, events_per_second, tc_elastic, tc_fraction,
// max_collisions_per_particle_step, neighbor_rebuilds, energy_dissipated.
nlohmann::json engine_summary(const CollisionEngine& engine, double engine_seconds);

// The gas part of summary.json: gas_seconds, gas_outer_iterations, gas_linear_iterations,
// max_mass_residual (null when not finite), gas_sub_steps, gas_retries, gas_cells, depth.
nlohmann::json gas_summary(const GasStepStats& stats, const gas::GasGrid& grid);

}  // namespace hsdpm::simulation::detail
