// tests/cli/signal_run.hpp - starts `hsdpm run` as a child process, sends it a signal once its
// first output file exists, and waits for it to stop (the clean-shutdown tests of runs).
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

namespace cli_test {

struct SignalledRun {
  bool stopped = false;  // false: it did not stop within 60 s of the signal and was killed
  int raw_status = 0;    // as from waitpid
};

// Runs `hsdpm run CASE --out OUT` with stdout and stderr in log_dir/stdout and log_dir/stderr,
// waits until `first_output` exists, lets it run `delay` longer, sends `sig` and waits.
inline SignalledRun run_and_signal(const std::string& case_file, const std::filesystem::path& out,
                                   const std::filesystem::path& log_dir, const std::filesystem::path& first_output,
                                   int sig, std::chrono::milliseconds delay) {
  SignalledRun result;
  const pid_t pid = ::fork();
  if (pid < 0) return result;
  if (pid == 0) {
    std::freopen((log_dir / "stdout").c_str(), "w", stdout);
    std::freopen((log_dir / "stderr").c_str(), "w", stderr);
    ::execl(HSDPM_EXE, HSDPM_EXE, "run", case_file.c_str(), "--out", out.c_str(), static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  const auto started = std::chrono::steady_clock::now();
  while (!std::filesystem::exists(first_output) && std::chrono::steady_clock::now() - started < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(delay);
  ::kill(pid, sig);
  pid_t done = 0;
  const auto signalled = std::chrono::steady_clock::now();
  while ((done = ::waitpid(pid, &result.raw_status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() - signalled < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (done == 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &result.raw_status, 0);
    return result;
  }
  result.stopped = true;
  return result;
}

}  // namespace cli_test
