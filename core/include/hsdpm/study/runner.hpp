// hsdpm/study/runner.hpp - running the runs of a study, each in its own process, and knowing
// which have finished. docs/studies.md, "Running a study".
//
// A run's folder is <out>/<run name>; its case as the study resolved it is <out>/cases/<run>.json
// and what its process printed is <out>/logs/<run>.log. A run counts as done when its
// summary.json says "completed" and it was started from the case document the study gives it now
// (<out>/cases/<run>.study.json): rerunning a study skips it, a changed study (or base case)
// reruns it. A newer hsdpm whose defaults differ does not make a finished run stale.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hsdpm/config/case.hpp"
#include "hsdpm/study/study.hpp"

namespace hsdpm::study {

// A JSON file's content, or null when it is missing or not JSON (a run that has not written it yet,
// or was killed while writing it).
nlohmann::json read_json_or_null(const std::filesystem::path& file);

// The seconds still to go when `finished` of `total` runs took `finished_seconds` in all and
// `parallel` run at once: the mean so far times what is left, shared out.
double eta_seconds(double finished_seconds, size_t finished, size_t total, unsigned parallel);

// How a run of the study stands or ended.
struct RunResult {
  std::string name;
  // "completed", "failed" (exit 1 with status failed), "interrupted", "bad_input" (exit 2),
  // "crashed" (ended by a signal), "not_run" (no result yet), "stale" (a result of another case).
  std::string status;
  int exit_code = 0;       // the process's exit code (-1: none)
  int signal = 0;          // the signal that ended it (crashed), else 0
  double wall_seconds = 0.0;  // of the process (0 for a run found finished)
  std::string message;     // summary.json's message, or why it is stale
  bool skipped = false;    // found finished, not run again
};

// The settled bed a run of the study shares with the runs whose settling has the same inputs
// (simulation::settling_inputs): <out>/settled/<hash of those inputs>.h5; empty when the run has no
// settling stage or the study does not share settling.
std::filesystem::path shared_bed(const std::filesystem::path& out, const Study& study, const nlohmann::json& resolved);

// The folders of a study's output.
std::filesystem::path run_dir(const std::filesystem::path& out, const StudyRun& run);
std::filesystem::path case_file(const std::filesystem::path& out, const StudyRun& run);
std::filesystem::path log_file(const std::filesystem::path& out, const StudyRun& run);

// The case document a run was started with (run_document: the base with the run's overrides), kept
// to tell whether the run in its folder is the one the study asks for now.
std::filesystem::path request_file(const std::filesystem::path& out, const StudyRun& run);

// How a run stands in `out` against the case document the study gives it now (run_document):
// "completed" (done, same document), "interrupted" or "failed" (summary.json says so; same
// document), "stale" (a run of another document), "not_run".
RunResult existing_result(const std::filesystem::path& out, const StudyRun& run, const nlohmann::json& document);

struct LocalRunnerOptions {
  std::filesystem::path exe;       // the hsdpm command to start (usually this process's own)
  std::filesystem::path study_file;
  std::filesystem::path out;
  unsigned jobs = 1;               // processes at once
  // Extra arguments for every child, after "study FILE --out OUT --case NAME".
  std::vector<std::string> extra_args;
  // Called after each run ends (in the order they end).
  std::function<void(const RunResult&, size_t finished, size_t total, double eta_seconds)> on_finished;
  // Whether a run may start now (null: any may); a run held back starts once it may, or when
  // nothing else runs.
  std::function<bool(size_t run_index)> ready;
};

// The runs of a study going on as child processes, each `exe study STUDY --out OUT --case NAME`
// in a process group of its own, with stdin from /dev/null and its output in its log file.
class RunProcesses {
 public:
  RunProcesses(const Study& study, const LocalRunnerOptions& options);
  ~RunProcesses();  // ends (SIGTERM) and reaps what still runs
  RunProcesses(const RunProcesses&) = delete;
  RunProcesses& operator=(const RunProcesses&) = delete;

  // Starts run study.runs[run_index]. Throws RunError when the process cannot be started.
  void start(size_t run_index);
  size_t running() const { return running_.size(); }
  // Passes a SIGINT or SIGTERM that reached this process (control::InterruptGuard) on to the runs, once,
  // and reaps the runs that have ended: their indices and results.
  std::vector<std::pair<size_t, RunResult>> poll();

 private:
  struct Running {
    size_t run_index = 0;
    std::chrono::steady_clock::time_point started;
  };
  RunResult result_of(size_t run_index, int wait_status, double wall_seconds) const;
  const Study& study_;
  LocalRunnerOptions options_;
  std::map<int, Running> running_;  // by process id
  int forwarded_ = 0;
};

// Runs `todo` (indices into study.runs), up to options.jobs at once, each as
// `exe study STUDY --out OUT --case NAME` with its output in its log file. A run that fails,
// exits 2 or is killed by a signal is reported and the others go on. On SIGINT or SIGTERM no
// further run starts, the signal is passed to the running ones and their ends are awaited.
// Returns the results in the order of `todo`; `interrupted` tells whether a signal stopped it.
std::vector<RunResult> run_local(const Study& study, const std::vector<size_t>& todo,
                                 const LocalRunnerOptions& options, bool& interrupted);

// "SIGSEGV", "SIGABRT", ... for messages.
std::string signal_text(int signal_number);

}  // namespace hsdpm::study
