// hsdpm/control/interrupt.hpp - clean shutdown on SIGINT and SIGTERM.
//
// While an InterruptGuard lives, the first SIGINT or SIGTERM only sets a flag: the time loop polls
// it at the end of every step, stops there and saves what it has (summary.json status
// "interrupted"). Inside a step the collision engine polls it too, every StepWatch::kPollEvents
// collisions (StepWatch::poll): a step that runs long (a drag law far too strong) is then
// abandoned, the system put back to the end of the last completed step and that state saved, so
// that a resumed run takes the steps an uninterrupted one takes. The handler is installed with
// SA_RESETHAND, so a second signal ends the process the ordinary way (for a user who does not want
// to wait, e.g. while a plugin call hangs). The previous handlers come back when the guard is
// destroyed. Guards nest: an inner one (the run driver's, inside `hsdpm run`'s own that covers
// loading the case) neither clears the flag nor replaces the handler.
#pragma once

#include <chrono>
#include <csignal>
#include <cstdint>
#include <functional>
#include <string>

namespace hsdpm::control {

class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

  // Whether a signal arrived since the guard was made.
  static bool requested();
  // The signal that arrived (SIGINT or SIGTERM), 0 if none.
  static int signal_number();
  // "SIGINT", "SIGTERM".
  static const char* signal_name(int signal_number);
  // The summary message of a run stopped by a signal after `steps` steps:
  // "interrupted by SIGINT at the end of step 120"; inside_step: the signal came inside step
  // steps + 1, which was abandoned.
  static std::string interruption_message(int signal_number, uint64_t steps, bool inside_step = false);

 private:
  struct sigaction old_int_{};
  struct sigaction old_term_{};
};

// Thrown by StepWatch::poll when a signal arrived inside a step. Not a std::exception: no handler
// of errors may take it for one; the run driver catches it.
struct StepInterrupted {};

// The watch over the step in progress: the time loop marks each step's start; the collision engine
// calls poll() every kPollEvents collisions of the step, which throws StepInterrupted when a signal
// arrived and, once the step has run kReportAfter seconds and then every kReportEvery seconds,
// calls the reporter (the run driver's progress line inside a long step).
class StepWatch {
 public:
  static constexpr uint64_t kPollEvents = 4096;  // a clock read per 4096 collisions: < 1e-4 of their cost
  static constexpr double kReportAfter = 5.0, kReportEvery = 10.0;  // [s] of wall time
  using Reporter = std::function<void(double wall_seconds, uint64_t collisions_in_step)>;

  // Called before each step (one clock read).
  static void start_step();
  // What to call inside a long step (empty: nothing). The driver sets it for the run.
  static void set_reporter(Reporter reporter);
  // collisions_in_step: the collisions processed in the step so far.
  static void poll(uint64_t collisions_in_step) {
    if (InterruptGuard::requested()) throw StepInterrupted{};
    report_if_due(collisions_in_step);
  }

 private:
  static void report_if_due(uint64_t collisions_in_step);
};

}  // namespace hsdpm::control
