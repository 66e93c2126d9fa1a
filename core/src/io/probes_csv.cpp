// probes_csv.cpp - probes.csv rows at the probe interval (see probes_csv.hpp).
#include "hsdpm/io/probes_csv.hpp"

namespace hsdpm::io {

namespace {

std::vector<std::string> columns_of(const std::vector<std::string>& names) {
  std::vector<std::string> columns{"time"};
  columns.insert(columns.end(), names.begin(), names.end());
  return columns;
}

}  // namespace

ProbesCsv::ProbesCsv(const std::filesystem::path& file, const std::vector<std::string>& names, double interval,
                     double dt)
    : csv_(file, columns_of(names)), schedule_(interval, dt) {}

void ProbesCsv::at_step_end(double t, const std::vector<double>& values) {
  if (schedule_.due(t)) write(t, values);
}

void ProbesCsv::at_end(double t, const std::vector<double>& values) {
  if (schedule_.final_due(t)) write(t, values);
}

void ProbesCsv::write(double t, const std::vector<double>& values) {
  std::vector<CsvValue> row{t};
  row.insert(row.end(), values.begin(), values.end());
  csv_.write_row(row);
  schedule_.wrote(t);
}

}  // namespace hsdpm::io
