// study_mpi.cpp - the runs of a study handed out over MPI ranks (`mpirun -n R hsdpm study ...`;
// docs/studies.md, "Over MPI"). Built when CMake finds MPI (Debian's OpenMPI); hsdpm builds and
// works without it.
//
// Every rank runs one run at a time, each as a child process as on one machine (a run that
// crashes takes no rank down). Rank 0 validates the study, hands out the run indices one by one
// as ranks ask for them (so a slow run does not hold up a static share), gathers the results and
// writes the report. The only messages are a rank's request, which carries the result of its
// previous run, and rank 0's answer: the next run, or none.
#include "study_mpi.hpp"

#include <cstdlib>
#include <iostream>
#include <thread>

#include "hsdpm/error.hpp"
#include "hsdpm/control/interrupt.hpp"

#ifdef HSDPM_HAVE_MPI
#include <mpi.h>
#endif

namespace hsdpm::app {

namespace {

int mpi_world_size_from_environment() {
  // What OpenMPI's, MPICH's and PMIx launchers put in every rank's environment.
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}) {
    if (const char* value = std::getenv(name)) return std::atoi(value);
  }
  return 0;
}

}  // namespace

bool launched_by_mpi() {
  const int size = mpi_world_size_from_environment();
  if (size <= 1) return false;
#ifndef HSDPM_HAVE_MPI
  throw InputError("hsdpm study: started by an MPI launcher with " + std::to_string(size) +
                   " ranks, but this hsdpm was built without MPI (every rank would run the whole study); "
                   "rebuild with Debian's libopenmpi-dev installed, or run without mpirun (--jobs N)");
#else
  return true;
#endif
}

#ifdef HSDPM_HAVE_MPI

namespace {

constexpr int kTagRequest = 1;  // rank -> 0: a JSON text, the previous run's result or {}
constexpr int kTagAnswer = 2;   // 0 -> rank: the next run's index, or -1

nlohmann::json result_json(size_t index, const study::RunResult& r) {
  return {{"index", index},         {"status", r.status},   {"exit_code", r.exit_code}, {"signal", r.signal},
          {"wall_seconds", r.wall_seconds}, {"message", r.message}};
}

study::RunResult result_from(const nlohmann::json& j) {
  study::RunResult r;
  r.status = j["status"].get<std::string>();
  r.exit_code = j["exit_code"].get<int>();
  r.signal = j["signal"].get<int>();
  r.wall_seconds = j["wall_seconds"].get<double>();
  r.message = j["message"].get<std::string>();
  return r;
}

void send_text(const std::string& text, int to, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

std::string receive_text(MPI_Status& status) {
  int length = 0;
  MPI_Get_count(&status, MPI_CHAR, &length);
  std::string text(static_cast<size_t>(length), '\0');
  MPI_Recv(text.data(), length, MPI_CHAR, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return text;
}

// Ranks other than 0: ask, run, report, until rank 0 has nothing left.
void work(const study::Study& s, const study::LocalRunnerOptions& options) {
  study::RunProcesses processes(s, options);
  std::string previous = "{}";
  while (true) {
    send_text(previous, 0, kTagRequest);
    long long index = -1;
    MPI_Recv(&index, 1, MPI_LONG_LONG, 0, kTagAnswer, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (index < 0) return;
    processes.start(static_cast<size_t>(index));
    std::vector<std::pair<size_t, study::RunResult>> ended;
    while ((ended = processes.poll()).empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    previous = result_json(ended.front().first, ended.front().second).dump();
  }
}

}  // namespace

// The study folder comes with plan.options (LocalRunnerOptions::out), so `out` is not read here.
int run_all_mpi(const study::Study& s, const std::filesystem::path& /*out*/, const MpiPlan& plan) {
  MPI_Init(nullptr, nullptr);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const control::InterruptGuard interrupts;

  // Rank 0 checks the study first; the others wait for its word.
  int prepared = 0;
  std::vector<size_t> todo;
  if (rank == 0) {
    try {
      todo = plan.prepare();
      prepared = 1;
    } catch (const InputError& e) {
      std::cerr << "hsdpm: error: " << e.what() << "\n";
    }
  }
  MPI_Bcast(&prepared, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (prepared == 0) {
    MPI_Finalize();
    return kExitBadInput;
  }
  if (rank != 0) {
    work(s, plan.options);
    MPI_Finalize();
    return kExitOk;
  }

  std::cerr << "hsdpm study: " << todo.size() << " runs over " << size << " MPI ranks\n";
  study::RunProcesses processes(s, plan.options);
  size_t next = 0, finished = 0;
  int ranks_busy = size - 1;  // ranks that have not yet been told to stop
  double finished_seconds = 0.0;
  bool interrupted = false;
  const auto record = [&](size_t index, const study::RunResult& result) {
    ++finished;
    finished_seconds += result.wall_seconds;
    plan.on_finished(index, result, finished, todo.size(),
                     study::eta_seconds(finished_seconds, finished, todo.size(), static_cast<unsigned>(size)));
  };
  while (true) {
    interrupted = interrupted || control::InterruptGuard::requested();
    bool busy = false;
    if (!interrupted && processes.running() == 0 && next < todo.size()) processes.start(todo[next++]);
    for (const auto& [index, result] : processes.poll()) {
      record(index, result);
      busy = true;
    }
    int waiting = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &waiting, &status);
    if (waiting != 0) {
      busy = true;
      const nlohmann::json previous = nlohmann::json::parse(receive_text(status));
      if (previous.contains("index")) record(previous["index"].get<size_t>(), result_from(previous));
      long long answer = -1;
      if (!interrupted && next < todo.size()) answer = static_cast<long long>(todo[next++]);
      else --ranks_busy;
      MPI_Send(&answer, 1, MPI_LONG_LONG, status.MPI_SOURCE, kTagAnswer, MPI_COMM_WORLD);
    }
    if (ranks_busy == 0 && processes.running() == 0 && (interrupted || next == todo.size())) break;
    if (!busy) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const int status = plan.report(interrupted);
  MPI_Finalize();
  return status;
}

#else

int run_all_mpi(const study::Study&, const std::filesystem::path&, const MpiPlan&) {
  throw RunError("hsdpm study: this hsdpm was built without MPI");
}

#endif

}  // namespace hsdpm::app
