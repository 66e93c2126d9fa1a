// study_command.cpp - `hsdpm study`: expand, check, run and report a study (docs/studies.md).
//
// The runs of a study go each into a process of its own (`hsdpm study FILE --out OUT --case NAME`,
// the same command a batch scheduler's array job runs), so that one that fails or crashes cannot
// take the others down.
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <optional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "study_mpi.hpp"
#include "hsdpm/control/interrupt.hpp"
#include "hsdpm/error.hpp"
#include "hsdpm/io/atomic_file.hpp"
#include "hsdpm/plugin/registry.hpp"
#include "hsdpm/study/confounds.hpp"
#include "hsdpm/study/report.hpp"
#include "hsdpm/study/runner.hpp"
#include "hsdpm/study/study.hpp"

namespace hsdpm::app {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

std::string duration_text(double seconds) {
  char buffer[48];
  if (seconds < 60) std::snprintf(buffer, sizeof buffer, "%.1f s", seconds);
  else if (seconds < 3600) std::snprintf(buffer, sizeof buffer, "%d min %02d s", int(seconds / 60), int(seconds) % 60);
  else std::snprintf(buffer, sizeof buffer, "%d h %02d min", int(seconds / 3600), int(seconds / 60) % 60);
  return buffer;
}

std::string figure_text(const json& figures, const char* key, double scale) {
  if (!figures.contains(key)) return "-";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", figures[key].get<double>() * scale);
  return buffer;
}

fs::path study_out(const study::Study& s, const StudyArgs& args) {
  return fs::absolute(args.out.empty() ? fs::path("runs") / s.name : fs::path(args.out)).lexically_normal();
}

void print_derived(const json& confounds, std::ostream& out) {
  int width = 6;
  for (const auto& [group, f] : confounds["derived"].items()) width = std::max(width, static_cast<int>(group.size()) + 2);
  out << "Derived figures (first replicate of each case):\n";
  out << "  " << std::left << std::setw(width) << "case" << std::right << std::setw(10) << "particles" << std::setw(12)
      << "mass [kg]" << std::setw(13) << "W/A [Pa]" << std::setw(11) << "d10 [mm]" << std::setw(11) << "d32 [mm]"
      << std::setw(12) << "depth [mm]" << std::setw(13) << "u_mf [m/s]" << "\n";
  for (const auto& [group, f] : confounds["derived"].items()) {
    out << "  " << std::left << std::setw(width) << group << std::right << std::setw(10) << f.value("particles", 0)
        << std::setw(12) << figure_text(f, "bed_mass", 1) << std::setw(13) << figure_text(f, "weight_per_area", 1)
        << std::setw(11) << figure_text(f, "mean_diameter", 1e3) << std::setw(11)
        << figure_text(f, "sauter_diameter", 1e3) << std::setw(12) << figure_text(f, "depth", 1e3) << std::setw(13)
        << figure_text(f, "u_mf_wen_yu", 1) << "\n";
  }
}

std::string shape_text(const study::Study& s) {
  std::set<std::string> groups, cases;
  for (const auto& r : s.runs) {
    groups.insert(r.group);
    cases.insert(r.case_name);
  }
  const size_t replicates = s.runs.empty() ? 0 : s.runs.size() / groups.size();
  std::ostringstream text;
  text << s.runs.size() << (s.runs.size() == 1 ? " run" : " runs") << " (" << groups.size()
       << (groups.size() == 1 ? " case" : " cases") << " x " << replicates
       << (replicates == 1 ? " replicate)" : " replicates)");
  return text.str();
}

int dry_run(const study::Study& s, const fs::path& out) {
  plugin::Registry registry;
  const auto cases = study::resolve_all(s, registry);
  std::cout << "study '" << s.name << "' (" << s.file.string() << "): " << shape_text(s) << ", base "
            << s.base_source << ", output " << out.string() << "\n";
  for (const auto& run : s.runs) {
    std::cout << "  " << std::setw(4) << run.index << "  " << run.name << "\n";
    for (const auto& o : run.overrides) std::cout << "          --set " << study::override_text(o) << "\n";
  }
  std::cout << "every run is a valid case\n\n";
  const json confounds = study::confound_report(s, cases, registry);
  std::cout << study::confound_text(confounds);
  print_derived(confounds, std::cout);
  return kExitOk;
}

// Whether a run that has not completed continues from its checkpoint (hsdpm run --resume) rather
// than starting again: it was started from the case the study gives it now and stopped (a signal)
// or failed with a checkpoint left.
bool resumes(const fs::path& out, const study::StudyRun& run, const study::RunResult& now) {
  return (now.status == "interrupted" || now.status == "failed") && fs::exists(study::run_dir(out, run) / "checkpoint.h5");
}

// BED.lock while a run saves the settled bed BED, so that a run started meanwhile (an array job,
// another MPI rank) settles by itself rather than writing the same file; removed when the run ends,
// whichever way (a study removes those left by a killed run before it starts its runs).
class BedLock {
 public:
  static bool take(const fs::path& bed) {
    const int fd = ::open(lock_of(bed).c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0) return false;
    ::close(fd);
    return true;
  }
  explicit BedLock(fs::path bed) : bed_(std::move(bed)) {}
  ~BedLock() {
    std::error_code ignored;
    fs::remove(lock_of(bed_), ignored);
  }
  BedLock(const BedLock&) = delete;
  BedLock& operator=(const BedLock&) = delete;
  static std::string lock_of(const fs::path& bed) { return bed.string() + ".lock"; }

 private:
  fs::path bed_;
};

int run_one(const study::Study& s, const fs::path& out, const std::string& which) {
  // From the start: the study passes a signal on to a run that may still be writing its case, and
  // a run ended by it then would leave no summary.
  const control::InterruptGuard interrupts;
  plugin::Registry registry;
  const study::StudyRun& run = study::find_run(s, which);
  const config::LoadedCase loaded = study::resolve_run(s, run, registry);
  const json document = study::run_document(s, run);
  const study::RunResult now = study::existing_result(out, run, document);
  if (now.status == "completed") {
    std::cout << "hsdpm study: run '" << run.name << "' has completed already (" << study::run_dir(out, run).string()
              << ")\n";
    return kExitOk;
  }
  fs::create_directories(study::case_file(out, run).parent_path());
  io::write_file_atomically(study::case_file(out, run), loaded.resolved.dump(2) + "\n");
  io::write_file_atomically(study::request_file(out, run), document.dump(2) + "\n");
  RunArgs args;
  args.file = study::case_file(out, run).string();
  args.out = study::run_dir(out, run).string();
  args.resume = resumes(out, run, now);
  args.overwrite = !args.resume;
  if (args.resume) std::cout << "hsdpm study: run '" << run.name << "' resumes from its checkpoint.h5\n";
  // Settle once per settling inputs: start from the shared bed if it is there, else settle and
  // save it, unless another run is saving it now (its lock file exists): then settle alone.
  const fs::path bed = args.resume ? fs::path() : study::shared_bed(out, s, loaded.resolved);
  std::optional<BedLock> saving;
  if (!bed.empty()) {
    fs::create_directories(bed.parent_path());
    if (fs::exists(bed)) {
      args.settled_bed = bed.string();
      std::cout << "hsdpm study: run '" << run.name << "' starts from the settled bed " << bed.string() << "\n";
    } else if (BedLock::take(bed)) {
      saving.emplace(bed);
      args.save_settled = bed.string();
    }
  }
  return cmd_run(args);
}

// How every run stands, with the resolved cases.
std::vector<study::RunResult> current_results(const study::Study& s, const fs::path& out) {
  std::vector<study::RunResult> results;
  for (size_t k = 0; k < s.runs.size(); ++k)
    results.push_back(study::existing_result(out, s.runs[k], study::run_document(s, s.runs[k])));
  return results;
}

void print_tally(const std::vector<study::RunResult>& results, const study::ReportFiles& files) {
  std::map<std::string, size_t> counts;
  for (const auto& r : results) ++counts[r.status];
  std::cout << "hsdpm study:";
  bool first = true;
  for (const auto& [status, n] : counts) {
    std::cout << (first ? " " : ", ") << n << " " << status;
    first = false;
  }
  std::cout << "; report " << files.report_md.string() << " (with " << files.summary_csv.filename().string() << ", "
            << files.stats_csv.filename().string() << " and " << files.study_json.filename().string() << ")\n";
}

int report_only(const study::Study& s, const fs::path& out) {
  plugin::Registry registry;
  const auto cases = study::resolve_all(s, registry);
  const json confounds = study::confound_report(s, cases, registry);
  const auto results = current_results(s, out);
  const auto files = study::write_report(s, out, cases, results, confounds);
  study::write_size_distributions(s, out, cases, registry);
  print_tally(results, files);
  return kExitOk;
}

// The study's runs, started where they have not completed, on this machine or over MPI ranks.
int run_all(const study::Study& s, const fs::path& out, unsigned jobs) {
  plugin::Registry registry;
  std::vector<config::LoadedCase> cases;
  json confounds;
  std::vector<study::RunResult> results;

  std::vector<fs::path> bed_of;  // the shared settled bed of each run (empty: none)
  std::set<size_t> ended;         // runs that have ended in this invocation

  MpiPlan plan;
  plan.options.exe = fs::read_symlink("/proc/self/exe");
  plan.options.study_file = s.file;
  plan.options.out = out;
  plan.options.jobs = jobs;
  plan.prepare = [&] {
    cases = study::resolve_all(s, registry);
    confounds = study::confound_report(s, cases, registry);
    std::cerr << "hsdpm study: '" << s.name << "': " << shape_text(s) << " into " << out.string() << "\n"
              << study::confound_text(confounds);
    results = current_results(s, out);
    std::vector<size_t> todo;
    for (size_t k = 0; k < results.size(); ++k) {
      if (results[k].status == "completed") results[k].skipped = true;
      else todo.push_back(k);
    }
    if (todo.size() < results.size())
      std::cerr << "hsdpm study: " << results.size() - todo.size() << " of " << results.size()
                << " runs have completed already (skipped)\n";
    // Settled beds shared by more than one run; a lock left by a run that died is stale now.
    std::map<fs::path, size_t> sharing;
    for (size_t k = 0; k < s.runs.size(); ++k) {
      const fs::path bed = study::shared_bed(out, s, cases[k].resolved);
      bed_of.push_back(bed);
      if (!bed.empty()) ++sharing[bed];
    }
    size_t shared = 0;
    for (const auto& [bed, n] : sharing) {
      fs::remove(BedLock::lock_of(bed));
      shared += n > 1 ? 1 : 0;
    }
    if (shared > 0)
      std::cerr << "hsdpm study: runs with the same settling inputs settle once: " << sharing.size()
                << " settled beds for " << s.runs.size() << " runs (in " << (out / "settled").string() << ")\n";
    size_t resuming = 0;
    for (size_t k : todo) resuming += resumes(out, s.runs[k], results[k]) ? 1 : 0;
    if (resuming > 0)
      std::cerr << "hsdpm study: " << resuming << (resuming == 1 ? " run resumes" : " runs resume")
                << " from its checkpoint (checkpoint.h5 of an interrupted or failed run)\n";
    // study.json first, so the confounds and the plan are on record while the runs go on.
    study::write_report(s, out, cases, results, confounds);
    study::write_size_distributions(s, out, cases, registry);
    return todo;
  };
  plan.on_finished = [&](size_t index, const study::RunResult& r, size_t finished, size_t total, double eta) {
    ended.insert(index);
    results[index] = r;
    results[index].name = s.runs[index].name;
    std::cerr << "hsdpm study: [" << finished << "/" << total << "] " << s.runs[index].name << " " << r.status
              << " in " << duration_text(r.wall_seconds);
    if (r.status != "completed" && !r.message.empty()) std::cerr << ": " << r.message;
    if (finished < total) std::cerr << "; about " << duration_text(eta) << " to go";
    std::cerr << std::endl;
  };
  plan.report = [&](bool interrupted) {
    const auto files = study::write_report(s, out, cases, results, confounds);
    print_tally(results, files);
    if (interrupted) {
      std::cerr << "hsdpm study: interrupted; run the same command again to continue\n";
      return kExitRunFailure;
    }
    for (const auto& r : results)
      if (r.status != "completed") return kExitRunFailure;
    return kExitOk;
  };

  if (launched_by_mpi()) return run_all_mpi(s, out, plan);
  const std::vector<size_t> todo = plan.prepare();
  study::LocalRunnerOptions local = plan.options;
  // A run that shares a settled bed waits until the bed is saved, or until the first run to settle
  // it has ended (without saving it: then it settles itself).
  std::map<fs::path, size_t> first_of_bed;
  for (size_t k : todo)
    if (!bed_of[k].empty()) first_of_bed.emplace(bed_of[k], k);
  local.ready = [&](size_t k) {
    if (bed_of[k].empty() || fs::exists(bed_of[k])) return true;
    const size_t first = first_of_bed.at(bed_of[k]);
    return first == k || ended.count(first) != 0;
  };
  local.on_finished = [&](const study::RunResult& r, size_t finished, size_t total, double eta) {
    plan.on_finished(study::find_run(s, r.name).index, r, finished, total, eta);
  };
  bool interrupted = false;
  study::run_local(s, todo, local, interrupted);
  return plan.report(interrupted);
}

}  // namespace

void add_study_options(CLI::App& command, StudyArgs& args) {
  command.add_option("STUDY", args.file, "study file (JSON)")->required();
  command.add_option("--out", args.out, "study folder (default runs/<study name>)");
  command.add_option("--jobs", args.jobs, "runs at once (default: one per core)")->check(CLI::Range(1u, 4096u));
  auto* dry = command.add_flag("--dry-run", args.dry_run, "list the runs with their overrides and the confounds; run nothing");
  auto* list = command.add_flag("--list", args.list, "print the runs' indices and names (for array jobs)");
  auto* one = command.add_option("--case", args.run, "run one run, by name or 0-based index (array jobs)");
  auto* report = command.add_flag("--report", args.report, "write the report from the runs that have finished");
  dry->excludes(list)->excludes(one)->excludes(report);
  list->excludes(one)->excludes(report);
  one->excludes(report);
}

int cmd_study(const StudyArgs& args) {
  const study::Study s = study::load_study(args.file);
  const fs::path out = study_out(s, args);
  if (args.list) {
    for (const auto& run : s.runs) std::cout << run.index << "\t" << run.name << "\n";
    return kExitOk;
  }
  if (args.dry_run) return dry_run(s, out);
  if (!args.run.empty()) return run_one(s, out, args.run);
  if (args.report) return report_only(s, out);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  return run_all(s, out, args.jobs == 0 ? cores : args.jobs);
}

}  // namespace hsdpm::app
