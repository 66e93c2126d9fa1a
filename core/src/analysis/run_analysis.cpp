// The analysis of a finished run directory (see hsdpm/analysis/run_analysis.hpp; docs/analysis.md
// defines every file and column written here).
#include "hsdpm/analysis/run_analysis.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "hsdpm/analysis/bubbles.hpp"
#include "hsdpm/analysis/fine_grid.hpp"
#include "hsdpm/analysis/snapshots.hpp"
#include "hsdpm/analysis/tracking.hpp"
#include "hsdpm/config/case.hpp"
#include "hsdpm/schema/schema.hpp"
#include "hsdpm/coupling/void_fraction.hpp"
#include "hsdpm/error.hpp"
#include "hsdpm/gas/grid.hpp"
#include "hsdpm/io/atomic_file.hpp"
#include "hsdpm/io/csv_writer.hpp"
#include "hsdpm/sdk/constants.hpp"

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace hsdpm::analysis {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", x);
  return buffer;
}

json read_json(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError("cannot read " + file.string() + " (is " + file.parent_path().string() + " a run directory?)");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw InputError(file.string() + ": not valid JSON: " + e.what());
  }
}

io::CsvValue flag(bool b) { return io::CsvValue(static_cast<uint64_t>(b ? 1 : 0)); }

// The horizontal mean of each row of a field.
std::vector<double> row_means(const CellField& f) {
  std::vector<double> mean(f.ny, 0.0);
  for (uint32_t j = 0; j < f.ny; ++j) {
    double sum = 0.0;
    for (uint32_t i = 0; i < f.nx; ++i) sum += f.at(i, j);
    mean[j] = sum / f.nx;
  }
  return mean;
}

json grid_json(const gas::GasGrid& g) {
  return {{"cells", {g.nx(), g.ny()}}, {"cell_size", {g.dx(), g.dy()}}};
}

// Mean, min and max of a series in analysis.json.
json series_summary(const std::vector<double>& x) {
  if (x.empty()) return nullptr;
  double sum = 0.0;
  for (double v : x) sum += v;
  return {{"mean", sum / static_cast<double>(x.size())},
          {"min", *std::min_element(x.begin(), x.end())},
          {"max", *std::max_element(x.begin(), x.end())}};
}

// Bubbles of one snapshot in analysis.json: counts, and the largest region (the main bubble).
json snapshot_summary(const BubbleField& b) {
  size_t jet = 0, main = b.bubbles.size();
  for (size_t k = 0; k < b.bubbles.size(); ++k) {
    if (b.bubbles[k].touches_jet) ++jet;
    if (main == b.bubbles.size() || b.bubbles[k].area > b.bubbles[main].area) main = k;
  }
  json out = {{"bubbles", b.bubbles.size() - jet}, {"jet_regions", jet}, {"small_regions", b.small_regions}};
  if (main < b.bubbles.size()) {
    const Bubble& m = b.bubbles[main];
    size_t others = 0;
    for (size_t k = 0; k < b.bubbles.size(); ++k)
      if (k != main && !b.bubbles[k].touches_jet) ++others;
    out["main"] = {{"equivalent_diameter", m.equivalent_diameter}, {"area", m.area}, {"x", m.x}, {"y", m.y},
                   {"touches_jet", m.touches_jet}};
    out["others"] = others;
  } else {
    out["main"] = nullptr;
    out["others"] = 0;
  }
  return out;
}

// Time sums per cell of the field grid: void fraction, and sum |v - v_cell|^2 with the particle
// count it is over (cells of fewer than two particles in a snapshot add nothing: no spread).
struct MeanFields {
  std::vector<double> eps, spread, count;
  size_t snapshots = 0;
  void add(const CellField& f, const Particles& p) {
    const size_t n = static_cast<size_t>(f.nx) * f.ny;
    if (eps.empty()) {
      eps.assign(n, 0.0);
      spread.assign(n, 0.0);
      count.assign(n, 0.0);
    }
    for (size_t c = 0; c < n; ++c) eps[c] += f.value[c];
    std::vector<std::array<double, 3>> sums(n, {0.0, 0.0, 0.0});  // vx, vy, particles
    std::vector<size_t> cell(p.size());
    for (size_t a = 0; a < p.size(); ++a) {
      const double si = std::floor((p.r[0][a] - f.x0) / f.dx), sj = std::floor((p.r[1][a] - f.y0) / f.dy);
      const size_t i = static_cast<size_t>(std::clamp(si, 0.0, f.nx - 1.0));
      const size_t j = static_cast<size_t>(std::clamp(sj, 0.0, f.ny - 1.0));
      cell[a] = j * f.nx + i;
      sums[cell[a]][0] += p.v[0][a];
      sums[cell[a]][1] += p.v[1][a];
      sums[cell[a]][2] += 1.0;
    }
    for (size_t a = 0; a < p.size(); ++a) {
      const auto& s = sums[cell[a]];
      if (s[2] < 2.0) continue;
      const double ux = p.v[0][a] - s[0] / s[2], uy = p.v[1][a] - s[1] / s[2];
      spread[cell[a]] += ux * ux + uy * uy;
    }
    for (size_t c = 0; c < n; ++c)
      if (sums[c][2] >= 2.0) count[c] += sums[c][2];
    ++snapshots;
  }
};

// A NumPy .npy file (format 1.0) of little-endian int32 of the given shape: what numpy.load reads,
// without HDF5 on either side.
std::string npy_int32(const std::vector<int32_t>& values, const std::vector<size_t>& shape) {
  static_assert(sizeof(int32_t) == 4, "int32");
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "bubble_labels.npy declares little-endian values and stores the host's bytes"
#endif
  std::string dims;
  for (size_t d : shape) dims += std::to_string(d) + ", ";
  std::string header = "{'descr': '<i4', 'fortran_order': False, 'shape': (" + dims + "), }";
  // The magic (6), the version (2), the header length (2) and the header, newline-terminated and
  // padded with spaces to a multiple of 64 bytes.
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string out = std::string("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xff);
  out += static_cast<char>(header.size() >> 8);
  out += header;
  out.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(int32_t));
  return out;
}

void remove_outputs(const fs::path& dir) {
  for (const char* name : analysis_files()) fs::remove(dir / name);
}

}  // namespace

const std::vector<const char*>& analysis_files() {
  static const std::vector<const char*> files = {"analysis.json", "spectra.csv", "bubbles.csv", "bubble_tracks.csv",
                                                 "bed_height.csv", "mean_fields.csv", "bubble_labels.npy"};
  return files;
}

AnalysisOptions analysis_options(const json& resolved) {
  AnalysisOptions o;
  // Validated here too: `hsdpm analyze` reads a case.resolved.json a researcher may have edited.
  json a = resolved.value("analysis", json::object());
  schema::validate(config::case_schema().at("properties").at("analysis"), a, "analysis");
  o.enabled = a.value("enabled", o.enabled);
  o.bubble_threshold = a.value("bubble_threshold", o.bubble_threshold);
  o.gas_grid = a.value("grid", std::string("fine")) == "gas";
  o.cell_size = a.value("cell_size", o.cell_size);
  o.min_bubble_diameter = a.value("min_bubble_diameter", o.min_bubble_diameter);
  o.match_distance = a.value("match_distance", o.match_distance);
  o.bed_void_fraction = a.value("bed_void_fraction", o.bed_void_fraction);
  if (a.value("spectrum_segment", json()).is_number()) o.spectrum_segment = a["spectrum_segment"].get<double>();
  o.settings = a;
  const json windows = a.value("windows", json());
  const double end = resolved.contains("time") ? resolved["time"].value("end", kNaN) : kNaN;
  if (windows.is_array()) {
    for (size_t k = 0; k < windows.size(); ++k) {
      const Window w{windows[k].at(0).get<double>(), windows[k].at(1).get<double>()};
      const std::string name = "analysis.windows[" + std::to_string(k) + "] = [" + number(w.begin) + ", " + number(w.end) + "] s";
      if (!(w.begin < w.end)) throw InputError(name + ": the window must begin before it ends");
      if (w.begin < 0.0 || (std::isfinite(end) && w.end > end))
        throw InputError(name + ": outside the run's time span [0, " + number(end) + "] s (time.end)");
      o.windows.push_back(w);
    }
  }
  return o;
}

double quantile(std::vector<double>& values, double q) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const double at = q * static_cast<double>(values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(at)), hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (at - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

double bed_height_from_profile(const std::vector<double>& profile, double y0, double dy, double threshold) {
  const size_t ny = profile.size();
  size_t j = ny;
  while (j > 0 && !(profile[j - 1] < threshold)) --j;
  if (j == 0) return y0;  // no bed: void everywhere
  const size_t below = j - 1;
  if (below + 1 == ny) return y0 + static_cast<double>(ny) * dy;  // the bed reaches the top
  const double e0 = profile[below], e1 = profile[below + 1];
  return y0 + (static_cast<double>(below) + 0.5 + (threshold - e0) / (e1 - e0)) * dy;
}

namespace {

// probes.csv: the statistics per window (returned) and spectra.csv. `windows` becomes the windows
// used (the whole run when none are given).
json analyze_probe_file(const fs::path& dir, std::vector<Window>& windows, double segment, json& files) {
  if (!fs::exists(dir / "probes.csv")) return json::object();
  const ProbeTable table = read_probes_csv(dir / "probes.csv");
  if (table.time.empty()) return json::object();
  if (windows.empty()) windows.push_back({table.time.front(), table.time.back()});
  const auto results = analyze_probes(table, windows, segment);
  std::vector<std::string> columns = {"window", "frequency"};
  columns.insert(columns.end(), table.names.begin(), table.names.end());
  io::CsvWriter spectra(dir / "spectra.csv", columns);
  // The probes of one window share its rows, so their spectra share the bins.
  for (size_t w = 0; w < windows.size(); ++w) {
    if (table.names.empty() || results[0][w].spectrum.psd.empty()) continue;
    const Spectrum& first = results[0][w].spectrum;
    for (size_t k = 0; k < first.psd.size(); ++k) {
      std::vector<io::CsvValue> row = {static_cast<uint64_t>(w), first.frequency[k]};
      for (size_t p = 0; p < table.names.size(); ++p) row.emplace_back(results[p][w].spectrum.psd[k]);
      spectra.write_row(row);
    }
  }
  files.push_back("spectra.csv");
  return probe_statistics_json(table, windows, results);
}

void write_bubbles_csv(const fs::path& file, const BubbleTracker& tracker) {
  io::CsvWriter rows(file, {"time", "snapshot", "track", "area", "equivalent_diameter", "x", "y", "x_min", "x_max",
                            "y_min", "y_max", "vx", "vy", "touches_wall", "touches_surface", "touches_jet"});
  for (const TrackedBubble& r : tracker.rows()) {
    const Bubble& b = r.bubble;
    rows.write_row({r.time, static_cast<uint64_t>(r.snapshot), r.track, b.area, b.equivalent_diameter, b.x, b.y, b.x_min,
                    b.x_max, b.y_min, b.y_max, r.vx, r.vy, flag(b.touches_wall), flag(b.touches_surface),
                    flag(b.touches_jet)});
  }
}

// bubble_tracks.csv; returns the number of isolated tracks.
size_t write_tracks_csv(const fs::path& file, const BubbleTracker& tracker) {
  io::CsvWriter rows(file, {"track", "first_time", "last_time", "snapshots", "x_first", "y_first", "x_last", "y_last",
                            "mean_equivalent_diameter", "max_equivalent_diameter", "rise_velocity", "growth_rate",
                            "split_from", "merged_into", "merges_received", "splits_given", "touched_wall",
                            "touched_surface", "touched_jet", "isolated"});
  size_t isolated = 0;
  for (const Track& tr : tracker.tracks()) {
    std::vector<double> t, y, area;
    double sum = 0.0, largest = 0.0;
    for (const size_t r : tr.rows) {
      const TrackedBubble& row = tracker.rows()[r];
      t.push_back(row.time);
      y.push_back(row.bubble.y);
      area.push_back(row.bubble.area);
      sum += row.bubble.equivalent_diameter;
      largest = std::max(largest, row.bubble.equivalent_diameter);
    }
    const TrackedBubble& first = tracker.rows()[tr.rows.front()];
    const TrackedBubble& last = tracker.rows()[tr.rows.back()];
    if (tr.isolated()) ++isolated;
    rows.write_row({tr.id, first.time, last.time, static_cast<uint64_t>(tr.rows.size()), first.bubble.x, first.bubble.y,
                    last.bubble.x, last.bubble.y, sum / static_cast<double>(tr.rows.size()), largest, slope(t, y),
                    slope(t, area), tr.split_from, tr.merged_into, static_cast<uint64_t>(tr.merges_received),
                    static_cast<uint64_t>(tr.splits_given), flag(tr.touched_wall), flag(tr.touched_surface),
                    flag(tr.touched_jet), flag(tr.isolated())});
  }
  return isolated;
}

// mean_fields.csv on the grid of `shape` (its geometry; no values).
void write_mean_fields(const fs::path& file, const CellField& shape, const MeanFields& mean) {
  io::CsvWriter fields(file, {"i", "j", "x", "y", "void_fraction", "granular_temperature"});
  for (uint32_t j = 0; j < shape.ny; ++j)
    for (uint32_t i = 0; i < shape.nx; ++i) {
      const size_t c = static_cast<size_t>(j) * shape.nx + i;
      fields.write_row({static_cast<uint64_t>(i), static_cast<uint64_t>(j), shape.x0 + (i + 0.5) * shape.dx,
                        shape.y0 + (j + 0.5) * shape.dy, mean.eps[c] / static_cast<double>(mean.snapshots),
                        mean.count[c] > 0.0 ? mean.spread[c] / (2.0 * mean.count[c]) : kNaN});
    }
}

// The particle snapshots: bubbles on both grids, their tracks, bed height and mean fields, into
// `out` (keys bubbles and bed_height) and their files. `p` holds snapshot 0 on entry.
void analyze_snapshots(const fs::path& dir, const json& resolved, const AnalysisOptions& options,
                       SnapshotReader& reader, Particles& p, json& out, json& files) {
  const size_t snapshots = reader.size();
  double sum_d = 0.0;
  for (double d : p.d) sum_d += d;
  const double d_mean = sum_d / static_cast<double>(p.size());
  const json& domain = resolved.at("domain");
  const double width = domain.at("width").get<double>(), height = domain.at("height").get<double>();
  const double depth = gas::case_depth(resolved, p.largest_diameter());
  const auto model = coupling::void_fraction_model(
      resolved.value("coupling", json::object()).value("void_fraction", std::string("hoomans")));
  const bool has_gas = resolved.value("gas", json()).is_object();
  FineVoidFraction fine(width, height, depth, options.cell_size * d_mean, model);
  std::unique_ptr<FineVoidFraction> coarse;
  if (has_gas) coarse = std::make_unique<FineVoidFraction>(gas::grid_from_case(resolved, p.largest_diameter()), model);

  BubbleOptions bubble_options;
  bubble_options.threshold = options.bubble_threshold;
  const double min_d = options.min_bubble_diameter * d_mean;
  bubble_options.min_area = 0.25 * kPi * min_d * min_d;
  if (has_gas)
    for (const auto& jet : resolved["gas"].value("inlet", json::object()).value("jets", json::array()))
      bubble_options.jets.push_back({jet.at("x").at(0).get<double>(), jet.at("x").at(1).get<double>()});
  const bool track_gas_grid = options.gas_grid && coarse;
  BubbleTracker tracker(options.match_distance);
  std::vector<int32_t> labels;  // bubble_labels.npy: per snapshot, per cell of the tracked grid
  size_t label_nx = 0, label_ny = 0;
  MeanFields mean;
  CellField mean_shape;  // the geometry of the mean fields' grid
  json per_snapshot = json::array();
  std::vector<std::string> height_columns = {"time", "particles_p99", "void_fraction_fine"};
  if (coarse) height_columns.push_back("void_fraction_gas");
  io::CsvWriter heights(dir / "bed_height.csv", height_columns);
  std::vector<double> p99_series, fine_series, gas_series;
  for (size_t k = 0; k < snapshots; ++k) {
    if (k > 0) reader.read(k, p);
    const double t = reader.time(k);
    const CellField f = fine.compute(p);
    const BubbleField b = find_bubbles(f, bubble_options);
    json entry = {{"time", t}, {"fine", snapshot_summary(b)}};
    std::optional<CellField> g;
    std::optional<BubbleField> gb;
    if (coarse) {
      g = coarse->compute(p);
      gb = find_bubbles(*g, bubble_options);
      entry["gas"] = snapshot_summary(*gb);
    }
    per_snapshot.push_back(entry);
    const BubbleField& tracked = track_gas_grid ? *gb : b;
    tracker.add(t, tracked);
    // Cells by the track of their bubble (the snapshot's rows are the last ones, in bubble order).
    const size_t first_row = tracker.rows().size() - tracked.bubbles.size();
    for (const int32_t l : tracked.label)
      labels.push_back(l >= 0 ? static_cast<int32_t>(tracker.rows()[first_row + static_cast<size_t>(l)].track)
                       : l == BubbleField::kDense ? 0 : l == BubbleField::kFreeboard ? -1 : -2);
    label_nx = track_gas_grid ? g->nx : f.nx;
    label_ny = track_gas_grid ? g->ny : f.ny;

    std::vector<double> y = p.r[1];
    p99_series.push_back(quantile(y, 0.99));
    fine_series.push_back(bed_height_from_profile(row_means(f), f.y0, f.dy, options.bed_void_fraction));
    std::vector<io::CsvValue> row = {t, p99_series.back(), fine_series.back()};
    if (g) {
      gas_series.push_back(bed_height_from_profile(row_means(*g), g->y0, g->dy, options.bed_void_fraction));
      row.emplace_back(gas_series.back());
    }
    heights.write_row(row);

    mean.add(g ? *g : f, p);
    if (k == 0) {
      mean_shape = g ? *g : f;
      mean_shape.value.clear();
    }
  }
  files.push_back("bed_height.csv");
  write_bubbles_csv(dir / "bubbles.csv", tracker);
  files.push_back("bubbles.csv");
  const size_t isolated = write_tracks_csv(dir / "bubble_tracks.csv", tracker);
  files.push_back("bubble_tracks.csv");
  write_mean_fields(dir / "mean_fields.csv", mean_shape, mean);
  files.push_back("mean_fields.csv");
  io::write_file_atomically(dir / "bubble_labels.npy", npy_int32(labels, {snapshots, label_ny, label_nx}));
  files.push_back("bubble_labels.npy");

  out["bubbles"] = {{"threshold", options.bubble_threshold},
                    {"min_equivalent_diameter", min_d},
                    {"mean_particle_diameter", d_mean},
                    {"fine_grid", grid_json(fine.grid())},
                    {"gas_grid", coarse ? grid_json(coarse->grid()) : json()},
                    {"tracked_grid", track_gas_grid ? "gas" : "fine"},
                    {"tracks", tracker.tracks().size()},
                    {"isolated_tracks", isolated},
                    {"coalescences", tracker.coalescences()},
                    {"splits", tracker.splits()},
                    {"per_snapshot", per_snapshot}};
  out["bed_height"] = {{"particles_p99", series_summary(p99_series)},
                       {"void_fraction_fine", series_summary(fine_series)},
                       {"void_fraction_gas", series_summary(gas_series)}};
}

// summary.json carries the probe statistics too, so that one file answers "how did the run go".
void record_in_summary(const fs::path& file, const json& analysis) {
  if (!fs::exists(file)) return;
  json summary = read_json(file);
  summary["analysis"] = {{"file", "analysis.json"}, {"probes", analysis["probes"]},
                         {"snapshots", analysis["snapshots"]["count"]}};
  if (analysis.contains("bubbles") && !analysis["bubbles"]["per_snapshot"].empty())
    summary["analysis"]["bubbles_at_end"] = analysis["bubbles"]["per_snapshot"].back();
  io::write_file_atomically(file, summary.dump(2) + "\n");
}

}  // namespace

json analyze_run_dir(const fs::path& dir, const std::vector<std::string>& overrides) {
  json resolved = read_json(dir / "case.resolved.json");
  for (const std::string& o : overrides) {
    if (o.rfind("analysis.", 0) != 0)
      throw InputError("--set " + o + ": hsdpm analyze changes only the analysis block (analysis.KEY=VALUE); the run is "
                       "done");
    config::apply_override(resolved, o);
  }
  const AnalysisOptions options = analysis_options(resolved);
  remove_outputs(dir);
  json out = json::object();
  out["settings"] = options.settings;
  json files = json::array({"analysis.json"});
  std::vector<Window> windows = options.windows;
  out["probes"] = analyze_probe_file(dir, windows, options.spectrum_segment, files);
  json window_list = json::array();
  for (const Window& w : windows) window_list.push_back({w.begin, w.end});
  out["windows"] = window_list;

  std::unique_ptr<SnapshotReader> reader = SnapshotReader::open(dir);
  const size_t snapshots = reader ? reader->size() : 0;
  out["snapshots"] = {{"source", reader ? json(reader->source()) : json()}, {"count", snapshots}};
  Particles p;
  if (snapshots > 0) reader->read(0, p);
  // A gas-only run's snapshots hold no particles: nothing to find bubbles in.
  if (p.size() > 0) analyze_snapshots(dir, resolved, options, *reader, p, out, files);
  out["files"] = files;
  io::write_file_atomically(dir / "analysis.json", out.dump(2) + "\n");
  record_in_summary(dir / "summary.json", out);
  return out;
}

}  // namespace hsdpm::analysis
