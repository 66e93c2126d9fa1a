// runner.cpp - the runs of a study, each in its own process (see study/runner.hpp).
#include "hsdpm/study/runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "hsdpm/error.hpp"
#include "hsdpm/control/interrupt.hpp"
#include "hsdpm/simulation/resume.hpp"

extern char** environ;

namespace hsdpm::study {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

json read_json_or_null(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return nullptr;
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return json::parse(text.str());
  } catch (const json::exception&) {
    return nullptr;
  }
}

double eta_seconds(double finished_seconds, size_t finished, size_t total, unsigned parallel) {
  if (finished == 0 || finished >= total) return 0.0;
  return finished_seconds / static_cast<double>(finished) * static_cast<double>(total - finished) /
         static_cast<double>(parallel == 0 ? 1 : parallel);
}

fs::path shared_bed(const fs::path& out, const Study& study, const json& resolved) {
  if (!study.share_settling || !resolved["gas"].is_object() || resolved["particles"]["count"].get<uint64_t>() == 0 ||
      !resolved["initialization"].contains("settle"))
    return {};
  // FNV-1a (64 bits) of the settling inputs as text: the same inputs give the same file name on
  // every machine.
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : simulation::settling_inputs(resolved).dump()) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char name[32];
  std::snprintf(name, sizeof name, "%016llx.h5", static_cast<unsigned long long>(h));
  return out / "settled" / name;
}

fs::path run_dir(const fs::path& out, const StudyRun& run) { return out / run.name; }
fs::path case_file(const fs::path& out, const StudyRun& run) { return out / "cases" / (run.name + ".json"); }
fs::path log_file(const fs::path& out, const StudyRun& run) { return out / "logs" / (run.name + ".log"); }

fs::path request_file(const fs::path& out, const StudyRun& run) {
  return out / "cases" / (run.name + ".study.json");
}

RunResult existing_result(const fs::path& out, const StudyRun& run, const json& document) {
  RunResult result;
  result.name = run.name;
  result.status = "not_run";
  result.exit_code = -1;
  const json summary = read_json_or_null(run_dir(out, run) / "summary.json");
  if (!summary.is_object() || !summary.contains("status")) return result;
  if (read_json_or_null(request_file(out, run)) != document) {
    result.status = "stale";
    result.message = "its folder holds a run of another case than the study asks for now";
    return result;
  }
  result.status = summary["status"].get<std::string>();
  result.message = summary.value("message", std::string());
  result.wall_seconds = summary.value("wall_seconds", 0.0);
  return result;
}

std::string signal_text(int signal_number) {
  switch (signal_number) {
    case SIGSEGV: return "SIGSEGV";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGABRT: return "SIGABRT";
    case SIGILL: return "SIGILL";
    case SIGKILL: return "SIGKILL";
    case SIGTERM: return "SIGTERM";
    case SIGINT: return "SIGINT";
    default: return "signal " + std::to_string(signal_number);
  }
}

RunProcesses::RunProcesses(const Study& study, const LocalRunnerOptions& options) : study_(study), options_(options) {
  fs::create_directories(options_.out / "logs");
}

RunProcesses::~RunProcesses() {
  // Runs still going when the owner gives up (an exception) are ended with it.
  for (const auto& [pid, r] : running_) {
    kill(pid, SIGTERM);
    waitpid(pid, nullptr, 0);
  }
}

void RunProcesses::start(size_t run_index) {
  const StudyRun& run = study_.runs.at(run_index);
  std::vector<std::string> args = {options_.exe.string(), "study", options_.study_file.string(), "--out",
                                   options_.out.string(), "--case", run.name};
  args.insert(args.end(), options_.extra_args.begin(), options_.extra_args.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log = log_file(options_.out, run).string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  // Each run in a process group of its own: a Ctrl-C at the terminal reaches the study alone,
  // which passes it on once (a second SIGINT would end a run without its summary).
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  pid_t pid = -1;
  const int error = posix_spawn(&pid, args[0].c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  if (error != 0)
    throw RunError("cannot start " + args[0] + " for study run '" + run.name + "': " + std::strerror(error));
  running_[pid] = {run_index, Clock::now()};
}

RunResult RunProcesses::result_of(size_t run_index, int wait_status, double wall_seconds) const {
  const StudyRun& run = study_.runs[run_index];
  RunResult result;
  result.name = run.name;
  result.wall_seconds = wall_seconds;
  const json summary = read_json_or_null(run_dir(options_.out, run) / "summary.json");
  const std::string log = log_file(options_.out, run).string();
  if (WIFSIGNALED(wait_status)) {
    result.status = "crashed";
    result.signal = WTERMSIG(wait_status);
    result.exit_code = -1;
    result.message = "ended by " + signal_text(result.signal) + " (see " + log + ")";
    return result;
  }
  result.exit_code = WEXITSTATUS(wait_status);
  const std::string recorded = summary.is_object() ? summary.value("status", std::string("failed")) : "failed";
  if (result.exit_code == 2) result.status = "bad_input";
  else if (result.exit_code == 0 && recorded == "completed") result.status = "completed";
  else result.status = recorded == "completed" ? "failed" : recorded;
  if (summary.is_object() && result.exit_code != 2) result.message = summary.value("message", std::string());
  if (result.exit_code != 0 && result.message.empty())
    result.message = "exit code " + std::to_string(result.exit_code) + " (see " + log + ")";
  return result;
}

std::vector<std::pair<size_t, RunResult>> RunProcesses::poll() {
  if (control::InterruptGuard::requested()) {
    const int sig = control::InterruptGuard::signal_number();
    if (forwarded_ != sig) {
      for (const auto& [pid, r] : running_) kill(pid, sig);
      forwarded_ = sig;
    }
  }
  std::vector<std::pair<size_t, RunResult>> ended;
  int wait_status = 0;
  pid_t pid;
  while ((pid = waitpid(-1, &wait_status, WNOHANG)) > 0) {
    const auto it = running_.find(pid);
    if (it == running_.end()) continue;
    const double wall = std::chrono::duration<double>(Clock::now() - it->second.started).count();
    const size_t index = it->second.run_index;
    running_.erase(it);
    ended.emplace_back(index, result_of(index, wait_status, wall));
  }
  return ended;
}

std::vector<RunResult> run_local(const Study& study, const std::vector<size_t>& todo, const LocalRunnerOptions& options,
                                 bool& interrupted) {
  interrupted = false;
  std::vector<RunResult> results(todo.size());
  for (size_t k = 0; k < todo.size(); ++k) {
    results[k].name = study.runs[todo[k]].name;
    results[k].status = "not_run";
    results[k].exit_code = -1;
  }
  if (todo.empty()) return results;
  const unsigned jobs = options.jobs == 0 ? 1 : options.jobs;
  const control::InterruptGuard interrupts;
  RunProcesses processes(study, options);
  std::map<size_t, size_t> slot_of;  // run index -> position in todo
  size_t finished = 0;
  double finished_seconds = 0.0;
  // Runs not yet started, in order; one that may not start yet is passed over for the next.
  std::vector<size_t> waiting(todo.begin(), todo.end());
  for (size_t k = 0; k < todo.size(); ++k) slot_of[todo[k]] = k;
  while (!waiting.empty() || processes.running() > 0) {
    interrupted = interrupted || control::InterruptGuard::requested();
    while (!interrupted && !waiting.empty() && processes.running() < jobs) {
      auto it = waiting.begin();
      if (options.ready)
        while (it != waiting.end() && !options.ready(*it)) ++it;
      if (it == waiting.end()) {
        if (processes.running() > 0) break;  // wait for what runs
        it = waiting.begin();                 // nothing runs that could make one ready
      }
      processes.start(*it);
      waiting.erase(it);
    }
    const auto ended = processes.poll();
    for (const auto& [index, result] : ended) {
      results[slot_of[index]] = result;
      ++finished;
      finished_seconds += result.wall_seconds;
      if (options.on_finished)
        options.on_finished(result, finished, todo.size(), eta_seconds(finished_seconds, finished, todo.size(), jobs));
    }
    if (processes.running() == 0 && (interrupted || waiting.empty())) break;
    // Polling rather than a blocking wait: a signal must be seen while the runs go on.
    if (ended.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return results;
}

}  // namespace hsdpm::study
