// interrupt.cpp - a signal handler that only sets a flag (see interrupt.hpp).
#include "hsdpm/control/interrupt.hpp"

#include <utility>

namespace hsdpm::control {

namespace {

using WatchClock = std::chrono::steady_clock;
WatchClock::time_point g_step_started;
WatchClock::time_point g_next_report;
StepWatch::Reporter g_reporter;

// Written by the handler, read by the loop: the only type the C++ standard promises is safe here.
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int signal_number) { g_signal = signal_number; }

// Guards alive (made and destroyed on the main thread): only the outermost installs the handler
// and clears the flag, so that a signal that came while an outer guard covered a run's set-up
// is still seen by the run's own guard.
int g_depth = 0;

}  // namespace

InterruptGuard::InterruptGuard() {
  if (g_depth++ > 0) return;
  g_signal = 0;
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  // A second signal is not caught (it ends the process); interrupted system calls resume.
  action.sa_flags = SA_RESETHAND | SA_RESTART;
  sigaction(SIGINT, &action, &old_int_);
  sigaction(SIGTERM, &action, &old_term_);
}

InterruptGuard::~InterruptGuard() {
  if (--g_depth > 0) return;
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

bool InterruptGuard::requested() { return g_signal != 0; }

int InterruptGuard::signal_number() { return static_cast<int>(g_signal); }

const char* InterruptGuard::signal_name(int signal_number) {
  switch (signal_number) {
    case SIGINT: return "SIGINT";
    case SIGTERM: return "SIGTERM";
    default: return "a signal";
  }
}

std::string InterruptGuard::interruption_message(int signal_number, uint64_t steps, bool inside_step) {
  if (inside_step)
    return std::string("interrupted by ") + signal_name(signal_number) + " inside step " + std::to_string(steps + 1) +
           ", which was abandoned: the state saved is that of " +
           (steps == 0 ? std::string("the start") : "the end of step " + std::to_string(steps));
  return std::string("interrupted by ") + signal_name(signal_number) +
         (steps == 0 ? std::string(" before the first step") : " at the end of step " + std::to_string(steps));
}

void StepWatch::start_step() {
  g_step_started = WatchClock::now();
  g_next_report = g_step_started + std::chrono::duration_cast<WatchClock::duration>(std::chrono::duration<double>(kReportAfter));
}

void StepWatch::set_reporter(Reporter reporter) { g_reporter = std::move(reporter); }

void StepWatch::report_if_due(uint64_t collisions_in_step) {
  if (!g_reporter) return;
  const WatchClock::time_point now = WatchClock::now();
  if (now < g_next_report) return;
  g_next_report = now + std::chrono::duration_cast<WatchClock::duration>(std::chrono::duration<double>(kReportEvery));
  g_reporter(std::chrono::duration<double>(now - g_step_started).count(), collisions_in_step);
}

}  // namespace hsdpm::control
