// hsdpm/simulation/interrupt.hpp - clean shutdown on SIGINT and SIGTERM.
//
// While an InterruptGuard lives, the first SIGINT or SIGTERM only sets a flag: the time loop polls
// it at the end of every step, stops there and saves what it has (summary.json status
// "interrupted"). The handler is installed with SA_RESETHAND, so a second signal ends the process
// the ordinary way (for a user who does not want to wait for the step to finish). The previous
// handlers come back when the guard is destroyed.
#pragma once

#include <csignal>
#include <cstdint>
#include <string>

namespace hsdpm::simulation {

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
  // "interrupted by SIGINT at the end of step 120".
  static std::string interruption_message(int signal_number, uint64_t steps);

 private:
  struct sigaction old_int_{};
  struct sigaction old_term_{};
};

}  // namespace hsdpm::simulation
