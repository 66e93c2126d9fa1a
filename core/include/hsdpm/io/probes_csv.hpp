// hsdpm/io/probes_csv.hpp - probes.csv: header `time,<probe names>`, a row per probe interval.
//
// Rows at the times of io::OutputSchedule (the same rule as energy.csv, docs/running.md). Each row
// is flushed when written (io::CsvWriter), so an interrupted or killed run keeps every complete row.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "hsdpm/io/csv_writer.hpp"
#include "hsdpm/io/output_schedule.hpp"

namespace hsdpm::io {

class ProbesCsv {
 public:
  // names: the probe columns after "time". dt: the time step (times within 1e-6 dt of a multiple of
  // the interval count as on it). Throws RunError when the file cannot be created.
  ProbesCsv(const std::filesystem::path& file, const std::vector<std::string>& names, double interval,
            double dt);

  // Whether a row is due at the end of a step ending at t.
  bool due(double t) const { return schedule_.due(t); }
  // Writes the row of time t (values: one per probe) if due(t).
  void at_step_end(double t, const std::vector<double>& values);
  // Writes the final row at t unless the last row already has this time.
  void at_end(double t, const std::vector<double>& values);

  size_t rows() const { return csv_.rows(); }
  double last_time() const { return schedule_.last_time(); }

 private:
  void write(double t, const std::vector<double>& values);
  CsvWriter csv_;
  OutputSchedule schedule_;
};

}  // namespace hsdpm::io
