// run_driver.cpp - the time loop, the stages and the stopping paths of every run (see
// run_driver.hpp).
#include "run_driver.hpp"

#include <cmath>
#include <cstdio>
#include <exception>
#include <optional>

#include "hsdpm/analysis/run_analysis.hpp"
#include "hsdpm/error.hpp"
#include "hsdpm/io/progress.hpp"
#include "hsdpm/io/output_schedule.hpp"
#include "hsdpm/plugin/models.hpp"
#include "hsdpm/control/interrupt.hpp"
#include "hsdpm/version.h"
#include "crash_report.hpp"

namespace hsdpm::simulation::detail {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const char* const kSettleStage = "while settling (initialization.settle)";
const char* const kCheckpoint = "checkpoint.h5";

// checkpoint.h5 at output.checkpoint_interval of the current stage's clock (not at its t = 0),
// and when the run stops; count and wall time for summary.json.
class Checkpoints {
 public:
  Checkpoints(const config::LoadedCase& loaded, const fs::path& out_dir, double dt, Clock::time_point started)
      : loaded_(loaded), file_(out_dir / kCheckpoint), dt_(dt), started_(started),
        interval_(loaded.resolved["output"]["checkpoint_interval"]) {
    start_stage(dt);
  }
  // A new stage's clock starts at 0 (the run proper after settling), with the stage's time step.
  void start_stage(double dt) {
    dt_ = dt;
    if (!interval_.is_number()) return;
    schedule_.emplace(interval_.get<double>(), dt_);
    schedule_->wrote(0.0);
  }
  void restore(const json& state) {
    if (schedule_ && !state.is_null()) schedule_->restore({state.at("written").get<bool>(), io::exact(state.at("last_time"))});
    count_ = 0;
  }
  void at_step_end(const RunSystem& system, const Outputs* outputs) {
    if (schedule_ && schedule_->due(system.time())) write(system, outputs);
  }
  // When the run stops (completed or interrupted), unless the last checkpoint is of this step.
  void at_stop(const RunSystem& system, const Outputs* outputs) {
    if (!written_ || last_time_ != system.time() || last_steps_ != system.steps() || last_settling_ != system.settling())
      write(system, outputs);
  }
  json summary() const {
    return {{"file", kCheckpoint}, {"written", count_}, {"seconds", seconds_},
            {"simulated_time", written_ ? json(last_time_) : json(nullptr)},
            {"stage", written_ ? json(last_settling_ ? "settle" : "run") : json(nullptr)}};
  }
  // The settled bed: the state when the run proper begins, before its first step and outputs (a
  // checkpoint of stage "run" at t = 0 with neither outputs nor a checkpoint schedule to continue).
  void save_settled(const RunSystem& system, const fs::path& file) const {
    io::CheckpointData data = state_of(system, nullptr);
    data.state["wall_seconds"] = io::exact(0.0);
    io::write_checkpoint(file, data);
  }

 private:
  io::CheckpointData state_of(const RunSystem& system, const Outputs* outputs) const {
    io::CheckpointData data;
    data.state["hsdpm_version"] = HSDPM_VERSION_STRING;
    data.state["case"] = loaded_.resolved;
    data.state["base_dir"] = loaded_.base_dir.string();
    data.state["stage"] = system.settling() ? "settle" : "run";
    data.state["checkpoint_time"] = io::exact(system.time());
    data.state["steps"] = system.steps();
    data.state["wall_seconds"] = io::exact(seconds_since(started_));
    data.state["outputs"] = outputs != nullptr ? outputs->state() : json(nullptr);
    system.save(data);
    return data;
  }
  void write(const RunSystem& system, const Outputs* outputs) {
    const auto start = Clock::now();
    io::CheckpointData data = state_of(system, outputs);
    if (schedule_) {
      schedule_->wrote(system.time());
      const io::OutputSchedule::State s = schedule_->state();
      data.state["checkpoint_schedule"] = {{"written", s.written}, {"last_time", io::exact(s.last_time)}};
    }
    io::write_checkpoint(file_, data);
    written_ = true;
    last_time_ = system.time();
    last_steps_ = system.steps();
    last_settling_ = system.settling();
    ++count_;
    seconds_ += seconds_since(start);
  }
  const config::LoadedCase& loaded_;
  fs::path file_;
  double dt_;
  Clock::time_point started_;
  json interval_;
  std::optional<io::OutputSchedule> schedule_;
  bool written_ = false, last_settling_ = false;
  double last_time_ = 0.0;
  uint64_t last_steps_ = 0;
  uint64_t count_ = 0;
  double seconds_ = 0.0;
};

// Steps from system.time() to `end`: step k ends at exactly k dt, so times do not drift by summing
// dt; when end is no multiple of dt the last step is shorter and ends at end. An end that is a
// multiple (within 1e-9 dt) is reached at n dt, not at the double nearest to end: so a run that
// stopped there and is resumed with a later end takes the steps an uninterrupted run takes. Returns
// false when a signal stopped the loop: at the end of the step in progress, before the first step
// if it came earlier, or inside a step that runs long (the collision engine polls the signal): that
// step is abandoned and the system put back to the end of the last completed one (*abandoned).
// With until_rest the loop also ends (completed) at the end of the first step after which the
// system says its bed is at rest (the settling stage's rest criterion).
bool time_loop(RunSystem& system, double dt, double end, Outputs* outputs, Checkpoints& checkpoints,
               io::Progress* progress, bool* abandoned, bool until_rest = false) {
  const auto n_steps = static_cast<uint64_t>(std::ceil(end / dt * (1 - 1e-12)));
  const bool on_grid = std::abs(static_cast<double>(n_steps) * dt - end) <= 1e-9 * dt;
  for (uint64_t k = system.steps() + 1; k <= n_steps; ++k) {
    if (control::InterruptGuard::requested()) return false;
    CrashReport::at_step(system.time(), k, system.settling());
    control::StepWatch::start_step();
    try {
      system.step(k == n_steps && !on_grid ? end : static_cast<double>(k) * dt);
    } catch (const control::StepInterrupted&) {
      if (!system.rewind_failed_step())
        throw RunError("interrupted inside step " + std::to_string(k) + ", which could not be put back");
      *abandoned = true;
      return false;
    }
    if (outputs != nullptr) outputs->at_step_end(system.time());  // 7. outputs
    checkpoints.at_step_end(system, outputs);
    if (progress != nullptr) progress->update(system.time(), system.steps(), system.collisions());
    if (until_rest && system.settled_at_rest()) break;
  }
  return true;
}

// The progress line of a stage to `end`, its rates counted from where the system is (a resumed
// run's rates are of its own steps). Inside a step that runs long, a line of its own every few
// seconds (control::StepWatch): a step that never ends is seen, not silent.
std::optional<io::Progress> progress_to(double end, bool shown, const RunSystem& system) {
  std::optional<io::Progress> progress;
  control::StepWatch::set_reporter({});
  if (!shown) return progress;
  progress.emplace(io::Progress::on_stderr(end));
  progress->starts_at(system.time(), system.steps(), system.collisions());
  control::StepWatch::set_reporter([&system](double wall, uint64_t collisions) {
    std::fprintf(stderr, "\nstep %llu (from t = %.6g s) still running after %.0f s: %llu collisions in it so far%s\n",
                 static_cast<unsigned long long>(system.steps() + 1), system.time(), wall,
                 static_cast<unsigned long long>(collisions),
                 collisions > 100000000ull ? " (SIGINT or SIGTERM stops the run at the last completed step)" : "");
  });
  return progress;
}

// A run's end, whatever it is, ends the in-step reports (they refer to the system).
struct ReporterReset {
  ~ReporterReset() { control::StepWatch::set_reporter({}); }
};

}  // namespace

void remove_run_files(const fs::path& out_dir) {
  for (const char* file : {"summary.json", "settled.csv", "particles_final.csv"}) fs::remove(out_dir / file);
  for (const char* suffix : {"", ".prev", ".tmp", ".prev.tmp", ".damaged"})
    fs::remove(out_dir / (std::string(kCheckpoint) + suffix));
  remove_output_files(out_dir);
  // An earlier run's analysis (written after it completed) must not be read as this run's.
  for (const char* file : analysis::analysis_files()) fs::remove(out_dir / file);
}

RunOutcome drive(const config::LoadedCase& loaded, const RunOptions& options,
                 const std::function<std::unique_ptr<RunSystem>()>& make) {
  const json& resolved = loaded.resolved;
  // A resumed run's wall time goes on from its checkpoint's (the summary's times are the run's,
  // like its counters; what a kill lost after the checkpoint is not in them).
  const io::CheckpointData* resume = options.resume;
  const auto started =
      Clock::now() - std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                         resume != nullptr ? io::exact(resume->state.value("wall_seconds", io::exact(0.0))) : 0.0));
  // From here on a signal only sets a flag (also while the particles are placed): the loop sees
  // it before its next step, and the run ends with summary.json "interrupted".
  const control::InterruptGuard interrupts;
  const ReporterReset reporter_reset;
  fs::create_directories(options.out_dir);
  // A crash (a plugin's, most often) still writes summary.json.
  const CrashReport crash_report(options.out_dir);
  if (resume == nullptr) {
    remove_run_files(options.out_dir);
  } else {
    // What a kill left half-written; checkpoint.h5 and its predecessor stay.
    for (const char* suffix : {".tmp", ".prev.tmp"}) fs::remove(options.out_dir / (std::string(kCheckpoint) + suffix));
  }
  std::unique_ptr<RunSystem> system;
  try {
    system = make();
    // Only once the checkpoint has been taken up (a resume can still be refused while the system
    // is made, e.g. a gas solver state that does not fit) does the old summary go: a refused
    // resume leaves the directory as it was.
    if (resume != nullptr) fs::remove(options.out_dir / "summary.json");
  } catch (const plugin::PluginFault& e) {
    // A plugin's fault before the first step (a size distribution's diameters at placement): there
    // is no system to summarize, nor state to save.
    detail::write_summary(options.out_dir, {{"status", "failed"}, {"message", e.what()}, {"fault", e.details()},
                                            {"steps", 0}, {"hsdpm_version", HSDPM_VERSION_STRING}});
    throw RunError(std::string(e.what()) + " (while setting up the run; saved summary.json with status \"failed\" in " +
                   options.out_dir.string() + ")");
  }
  const double dt = resolved["time"]["step"].get<double>();
  const double end = resolved["time"]["end"].get<double>();
  Checkpoints checkpoints(loaded, options.out_dir, system->settling() ? system->settle_step() : dt, started);
  if (resume != nullptr && resume->state.at("stage") == (system->settling() ? "settle" : "run"))
    checkpoints.restore(resume->state.value("checkpoint_schedule", json()));
  std::optional<Outputs> outputs;
  const auto write_summary = [&](const std::string& status, const std::string& message, const json& fault = json()) {
    json summary = system->summary(status, started);
    if (!message.empty()) summary["message"] = message;
    if (!fault.is_null()) summary["fault"] = fault;
    summary["checkpoint"] = checkpoints.summary();
    if (options.settled != nullptr) summary["settled_bed"] = options.settled_file.string();
    detail::write_summary(options.out_dir, summary);
    return summary;
  };
  bool settling = false;
  bool abandoned = false;  // a signal inside a step: the step abandoned
  try {
    bool completed = true;
    if (system->settling()) {
      settling = true;
      auto progress = progress_to(system->settle_duration(), options.progress, *system);
      // A bed resumed at rest (its checkpoint written at the step that ended the stage) takes no
      // further step.
      completed = system->settled_at_rest() ||
                  time_loop(*system, system->settle_step(), system->settle_duration(), nullptr, checkpoints,
                            progress ? &*progress : nullptr, &abandoned, true);
      if (progress) progress->finish(system->time(), system->steps(), system->collisions());
      system->end_settling(completed, options.out_dir);
      settling = !completed;
      if (completed) checkpoints.start_stage(dt);
      if (completed && !options.save_settled.empty()) checkpoints.save_settled(*system, options.save_settled);
    }
    if (completed) {
      const OutputContext context{options.out_dir, resolved, dt, system->view()};
      const json* resumed_outputs = nullptr;
      if (resume != nullptr && resume->state.at("stage") == "run") resumed_outputs = &resume->state.at("outputs");
      outputs.emplace(context, resumed_outputs);
      if (resumed_outputs == nullptr) outputs->at_step_end(0.0);  // the initial state
      auto progress = progress_to(end, options.progress, *system);
      completed = time_loop(*system, dt, end, &*outputs, checkpoints, progress ? &*progress : nullptr, &abandoned);
      // Before the final rows: a run resumed from here writes what an uninterrupted run would.
      checkpoints.at_stop(*system, &*outputs);
      outputs->at_end(system->time());
      if (progress) progress->finish(system->time(), system->steps(), system->collisions());
    } else {
      checkpoints.at_stop(*system, nullptr);
    }
    system->at_run_end(options.out_dir);
    const int signal = control::InterruptGuard::signal_number();
    RunOutcome outcome;
    outcome.status = completed ? "completed" : "interrupted";
    outcome.signal = completed ? 0 : signal;
    const std::string message =
        completed ? std::string()
                  : control::InterruptGuard::interruption_message(signal, system->steps(), abandoned) +
                        (outputs ? std::string() : std::string(" ") + kSettleStage);
    outcome.summary = write_summary(outcome.status, message);
    return outcome;
  } catch (const RunError& e) {
    // A failure that left the state of the failed step's start: saved, so that nothing is lost if
    // its cause lies outside the case (the state is the one this run started the step from): a run
    // resumed from it with a fixed plugin goes on from there.
    const auto* fault = dynamic_cast<const plugin::PluginFault*>(&e);
    json fault_details;
    if (fault != nullptr) {
      fault_details = fault->details();
      fault_details["step"] = system->steps() + 1;
      fault_details["step_start_time"] = system->time();
      fault_details["stage"] = settling ? "settle" : "run";
    }
    std::string checkpointed;
    if (system->rewind_failed_step()) {
      try {
        checkpoints.at_stop(*system, outputs ? &*outputs : nullptr);
        checkpointed = "; checkpoint.h5 holds the state at the start of the failed step";
      } catch (const std::exception&) {
        // the failure itself is what the message reports
      }
    }
    write_summary("failed", e.what(), fault_details);
    throw RunError(std::string(e.what()) + " (in step " + std::to_string(system->steps() + 1) +
                   (settling ? std::string(" ") + kSettleStage : std::string()) + ", after t = " +
                   number_text(system->time()) + " s; saved " +
                   (outputs ? outputs->saved_text() : detail::saved_text({})) + " with status \"failed\" in " +
                   options.out_dir.string() + checkpointed + ")");
  } catch (const std::exception& e) {
    write_summary("failed", e.what());
    throw;
  }
}

}  // namespace hsdpm::simulation::detail
