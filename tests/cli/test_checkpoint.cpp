// tests/cli/test_checkpoint.cpp - checkpoints and `hsdpm run --resume` (docs/running.md,
// "Checkpoints and resuming"): a run stopped anywhere (at an earlier time.end, by SIGINT in the
// middle or while settling, by SIGKILL, also in the middle of a checkpoint write) and resumed ends
// with the files of an uninterrupted run, bit for bit: every output row, snapshot and the final
// particles and gas. A damaged checkpoint, one of another format version and a changed case are
// refused with exit 2 (or the one before the damaged one is used).
#include <fcntl.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "hdf5_content.hpp"
#include "run_dir.hpp"

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using cli_test::slurp;
using cli_test::without_wall_time;

const std::string kEveryFormat = R"(["csv", "vtk", "hdf5"])";

// Granular: a polydisperse bed falling and colliding in a closed box.
json granular_case(double end) {
  json c = json::parse(R"({
    "name": "ckpt_granular",
    "domain": {"width": 0.06, "height": 0.08},
    "time": {"step": 1e-4},
    "particles": {"count": 150, "density": 2700, "seed": 11,
                  "size_distribution": {"plugin": "lognormal", "params": {"count_median_diameter": 0.003, "sigma": 0.0004}},
                  "initial_velocity": {"std": 0.2}},
    "collisions": {
      "particle_particle": {"plugin": "wang_mason", "params": {"restitution": 0.9, "friction": 0.3}},
      "particle_wall": {"plugin": "wang_mason", "params": {"restitution": 0.9, "friction": 0.3}},
      "contact_duration": 1e-5
    },
    "gas": null,
    "output": {"energy_interval": 0.002, "snapshot_interval": 0.004}
  })");
  c["time"]["end"] = end;
  c["output"]["formats"] = json::parse(kEveryFormat);
  return c;
}

// Gas only: a column with a jet, pressure waves travelling up and down.
json gas_case(double end) {
  json c = json::parse(R"({
    "name": "ckpt_gas",
    "domain": {"width": 0.06, "height": 0.2},
    "time": {"step": 1e-4},
    "particles": {"count": 0, "density": 2700, "size_distribution": {"plugin": "uniform", "params": {"diameter": 0.004}}},
    "collisions": {
      "particle_particle": {"plugin": "wang_mason", "params": {"restitution": 0.9, "friction": 0.3}},
      "particle_wall": {"plugin": "wang_mason", "params": {"restitution": 0.9, "friction": 0.3}}
    },
    "drag": {"plugin": "gidaspow"},
    "gas": {"solver": {"plugin": "implicit_pressure"}, "cells": [6, 20],
            "inlet": {"velocity": 0.5, "jets": [{"x": [0.02, 0.04], "velocity": [[0, 0.5], [0.002, 3.0]]}]}},
    "output": {"probes": [{"name": "p", "quantity": "pressure", "position": [0.03, 0.01]},
                          {"name": "vy", "quantity": "gas_velocity_y", "position": [0.03, 0.15]}],
               "probe_interval": 0.0005, "snapshot_interval": 0.002}
  })");
  c["time"]["end"] = end;
  c["output"]["formats"] = json::parse(kEveryFormat);
  return c;
}

// Coupled: a polydisperse bed with a jet, settled first.
json coupled_case(double end) {
  json c = json::parse(R"({
    "name": "ckpt_coupled",
    "domain": {"width": 0.04, "height": 0.08, "depth": 0.0035},
    "time": {"step": 1e-4},
    "particles": {"count": 80, "density": 2700, "seed": 5,
                  "size_distribution": {"plugin": "lognormal", "params": {"count_median_diameter": 0.003, "sigma": 0.0005}},
                  "placement": {"method": "random", "region": [[0, 0], [0.04, 0.05]]}},
    "collisions": {
      "particle_particle": {"plugin": "wang_mason", "params": {"restitution": 0.9, "friction": 0.3}},
      "particle_wall": {"plugin": "wang_mason", "params": {"restitution": 0.9, "friction": 0.3}}
    },
    "gas": {"solver": {"plugin": "implicit_pressure"}, "cells": [4, 8],
            "inlet": {"velocity": 1.0, "jets": [{"x": [0.015, 0.025], "velocity": 6.0}]}},
    "drag": {"plugin": "gidaspow"},
    "initialization": {"settle": {"gas_velocity": 0.5, "duration": 0.01}},
    "output": {"probes": [{"name": "p", "quantity": "pressure", "position": [0.02, 0.01]},
                          {"name": "eps", "quantity": "void_fraction", "position": [0.02, 0.02]}],
               "probe_interval": 0.001, "energy_interval": 0.002, "snapshot_interval": 0.004}
  })");
  c["time"]["end"] = end;
  c["output"]["formats"] = json::parse(kEveryFormat);
  return c;
}

// The coupled case with the gas solver kinsol at its default parameters (preconditioner_reuse 10).
json kinsol_case(double end) {
  json c = coupled_case(end);
  c["gas"]["solver"] = {{"plugin", "kinsol"}};
  return c;
}

// A dataset of an HDF5 file as its bytes.
std::string read_dataset(const fs::path& file, const std::string& name) {
  const hid_t id = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t set = H5Dopen2(id, name.c_str(), H5P_DEFAULT), space = H5Dget_space(set);
  std::string data(static_cast<size_t>(std::max<hssize_t>(H5Sget_simple_extent_npoints(space), 0)), '\0');
  if (!data.empty()) H5Dread(set, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  H5Sclose(space);
  H5Dclose(set);
  H5Fclose(id);
  return data;
}

// Replaces a byte dataset of an HDF5 file by `data` (a new dataset: its checksum is right, so
// what the reader sees is the content).
void rewrite_dataset(const fs::path& file, const std::string& name, const std::string& data) {
  const hid_t id = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(id, 0);
  ASSERT_GE(H5Ldelete(id, name.c_str(), H5P_DEFAULT), 0);
  const hsize_t n = data.size();
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t set = H5Dcreate2(id, name.c_str(), H5T_STD_U8LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(set, 0);
  H5Dwrite(set, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data());
  H5Dclose(set);
  H5Sclose(space);
  H5Fclose(id);
}

// The JSON state of a checkpoint.
json checkpoint_state(const fs::path& file) { return json::parse(read_dataset(file, "state")); }

class CheckpointTest : public cli_test::RunDirTest {
 protected:
  fs::path out(const std::string& name) const { return dir_ / name; }
  int run(const json& c, const std::string& name, const std::string& extra = "") {
    return hsdpm("run '" + write_case(c).string() + "' --out '" + out(name).string() + "' " + extra);
  }
  int resume(const std::string& name, const std::string& extra = "") {
    return hsdpm("run --resume --out '" + out(name).string() + "' " + extra);
  }
  json summary(const std::string& name) const { return json::parse(slurp(out(name) / "summary.json")); }
  std::string summary_status(const std::string& name) const {
    return fs::exists(out(name) / "summary.json") ? summary(name).value("status", "") : "";
  }

  // Every file of the uninterrupted run `a` is in `b` with the same content (HDF5 files: the same
  // datasets; summary.json: the same keys but the wall-clock ones and the checkpoints' count).
  void expect_same_run(const std::string& a, const std::string& b) {
    size_t compared = 0;
    for (const auto& entry : fs::directory_iterator(out(a))) {
      const std::string name = entry.path().filename().string();
      if (name == "case.resolved.json" || name.rfind("checkpoint.h5", 0) == 0) continue;
      SCOPED_TRACE(name);
      ASSERT_TRUE(fs::exists(out(b) / name)) << name << " is missing from the resumed run";
      if (name == "summary.json") {
        EXPECT_EQ(without_wall_time(summary(a)), without_wall_time(summary(b)))
            << json::diff(without_wall_time(summary(a)), without_wall_time(summary(b))).dump(1);
      } else if (entry.path().extension() == ".h5") {
        EXPECT_TRUE(cli_test::hdf5_content(entry.path()) == cli_test::hdf5_content(out(b) / name));
      } else {
        EXPECT_TRUE(slurp(entry.path()) == slurp(out(b) / name)) << "differs: " << name;
      }
      ++compared;
    }
    for (const auto& entry : fs::directory_iterator(out(b))) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("checkpoint.h5", 0) == 0) continue;
      EXPECT_TRUE(fs::exists(out(a) / name)) << "the resumed run has " << name << ", the uninterrupted one not";
    }
    EXPECT_GE(compared, 2u) << "at least an output series and summary.json";
  }

  // 0 -> end in one run, 0 -> half and then resumed to end: the same files.
  void expect_split_run_exact(json (*make)(double), double half, double end) {
    ASSERT_EQ(run(make(end), "whole"), 0) << err();
    ASSERT_EQ(run(make(half), "split"), 0) << err();
    EXPECT_TRUE(fs::exists(out("split") / "checkpoint.h5"));
    ASSERT_EQ(resume("split", "--end-time " + std::to_string(end)), 0) << err();
    expect_same_run("whole", "split");
  }

  // Runs `c` once to its end and once stopped by `sig` `delay` after `first_file` appeared (in the
  // stage `stage`), then resumes the stopped one: the two end with the same files.
  void interrupt_and_resume(const json& c, const char* first_file, std::chrono::milliseconds delay,
                            const std::string& stage, int sig = SIGINT) {
    ASSERT_EQ(run(c, "whole"), 0) << err();
    const fs::path file = write_case(c);
    const pid_t pid = spawn({"run", file.string(), "--out", out("split").string()});
    ASSERT_TRUE(wait_for(out("split") / first_file, std::chrono::seconds(30)));
    std::this_thread::sleep_for(delay);
    ::kill(pid, sig);
    const int status = finish(pid);
    ASSERT_TRUE(WIFEXITED(status)) << err();
    if (WEXITSTATUS(status) == 0) GTEST_SKIP() << "the run ended before the signal came";
    ASSERT_EQ(WEXITSTATUS(status), 1) << err();
    const json s = summary("split");
    EXPECT_EQ(s["status"], "interrupted");
    ASSERT_EQ(s["checkpoint"]["stage"], stage) << "the signal came in another stage; make the delay fit";
    if (stage == "run") {
      EXPECT_EQ(s["checkpoint"]["simulated_time"], s["simulated_time"]) << "the checkpoint is of the last step";
    }
    EXPECT_NE(err().find("--resume --out"), std::string::npos) << err();
    if (stage == "settle") {
      EXPECT_NE(err().find("of the settling stage"), std::string::npos) << err();
    }
    ASSERT_EQ(resume("split"), 0) << err();
    expect_same_run("whole", "split");
  }

  // hsdpm with `args` in the background (stdout and stderr to the test folder), with the
  // NAME=VALUE of `env` set.
  pid_t spawn(const std::vector<std::string>& args, const std::vector<std::string>& env = {}) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      std::freopen((dir_ / "stdout").c_str(), "a", stdout);
      std::freopen((dir_ / "stderr").c_str(), "a", stderr);
      for (const auto& e : env) ::putenv(const_cast<char*>(e.c_str()));
      std::vector<char*> argv{const_cast<char*>(HSDPM_EXE)};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(HSDPM_EXE, argv.data());
      std::_Exit(127);
    }
    return pid;
  }
  static bool wait_for(const fs::path& file, std::chrono::milliseconds limit) {
    const auto start = std::chrono::steady_clock::now();
    while (!fs::exists(file)) {
      if (std::chrono::steady_clock::now() - start > limit) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }
  // Waits until the test folder's stderr holds `text`.
  bool wait_for_text(const std::string& text, std::chrono::milliseconds limit) const {
    const auto start = std::chrono::steady_clock::now();
    while (err().find(text) == std::string::npos) {
      if (std::chrono::steady_clock::now() - start > limit) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }
  // The snapshots an HDF5 snapshots.h5 holds along /time, opening it as HDF5 allows a file that a
  // killed SWMR writer left (-1: unreadable).
  static long snapshots_in(const fs::path& file) {
    hid_t id = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (id < 0) {
      const hid_t access = H5Pcreate(H5P_FILE_ACCESS);
      H5Pset_metadata_read_attempts(access, 1);  // no writer to wait for
      id = H5Fopen(file.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, access);
      H5Pclose(access);
    }
    if (id < 0) return -1;
    const hid_t set = H5Dopen2(id, "time", H5P_DEFAULT), space = H5Dget_space(set);
    const long n = set < 0 ? -1 : static_cast<long>(H5Sget_simple_extent_npoints(space));
    H5Sclose(space);
    H5Dclose(set);
    H5Fclose(id);
    return n;
  }
  static int finish(pid_t pid) {
    int status = 0;
    ::waitpid(pid, &status, 0);
    return status;
  }
};

TEST_F(CheckpointTest, GranularRunResumedFromAnEarlierEndIsBitIdentical) {
  expect_split_run_exact(granular_case, 0.0052, 0.012);
}

TEST_F(CheckpointTest, GasRunResumedFromAnEarlierEndIsBitIdentical) {
  expect_split_run_exact(gas_case, 0.0043, 0.01);
}

TEST_F(CheckpointTest, CoupledRunWithAJetResumedFromAnEarlierEndIsBitIdentical) {
  expect_split_run_exact(coupled_case, 0.0061, 0.014);
}

// The gas solver kinsol reuses its preconditioner across steps (preconditioner_reuse Newton
// iterations, default 10): the checkpoint holds it (the solver's state entry, ABI 1.2), and the
// resumed run reuses the very same one. With the restore left out (the resumed run setting up a
// fresh preconditioner) this test fails: probes, energy rows, snapshots and particles differ.
TEST_F(CheckpointTest, CoupledRunWithKinsolResumedFromAnEarlierEndIsBitIdentical) {
  expect_split_run_exact(kinsol_case, 0.0061, 0.014);
  const json saved = checkpoint_state(out("split") / "checkpoint.h5");
  EXPECT_EQ(saved["gas_solver"]["model"], "kinsol");
  EXPECT_EQ(saved["gas_solver"]["library"], "kinsol_gas");
  EXPECT_EQ(saved["gas_solver"]["state"], true);
  EXPECT_EQ(saved["arrays"]["gas/solver_state"], "u8");
}

// The same after SIGTERM in the middle of the run.
TEST_F(CheckpointTest, CoupledRunWithKinsolInterruptedBySigtermAndResumedIsBitIdentical) {
  json c = kinsol_case(0.15);
  c["output"]["formats"] = json::array({"csv"});
  interrupt_and_resume(c, "energy.csv", std::chrono::milliseconds(40), "run", SIGTERM);
}

// A gas solver state the plugin cannot read (another plugin's or layout, truncated) is refused with
// the plugin's reason, exit 2; the checkpoint stays for a resume with the right plugin.
TEST_F(CheckpointTest, ADamagedOrForeignGasSolverStateIsRefused) {
  ASSERT_EQ(run(kinsol_case(0.004), "split"), 0) << err();
  const fs::path file = out("split") / "checkpoint.h5";
  const std::string blob = read_dataset(file, "arrays/gas/solver_state");
  ASSERT_GT(blob.size(), 1000u) << "the preconditioner's matrices";
  const fs::path kept = dir_ / "checkpoint.kept.h5";
  fs::copy_file(file, kept);
  const std::string summary_before = slurp(out("split") / "summary.json");

  std::string other = blob;
  other[0] = 'X';  // the magic of another plugin
  rewrite_dataset(file, "arrays/gas/solver_state", other);
  EXPECT_EQ(resume("split", "--end-time 0.006"), 2) << err();
  // A refused resume leaves the run directory as it found it: the run can still be resumed by
  // the right solver, and its summary still says how it ended.
  EXPECT_EQ(slurp(out("split") / "summary.json"), summary_before);
  EXPECT_NE(err().find("the gas solver state in the checkpoint (" + std::to_string(blob.size()) +
                       " bytes, written by gas solver 'kinsol' (library 'kinsol_gas' "),
            std::string::npos)
      << err();
  EXPECT_NE(err().find("the saved state is not one of the kinsol gas solver (another plugin's, or damaged)"),
            std::string::npos)
      << err();

  fs::copy_file(kept, file, fs::copy_options::overwrite_existing);
  std::string newer = blob;
  newer[8] = 7;  // layout version 7
  rewrite_dataset(file, "arrays/gas/solver_state", newer);
  EXPECT_EQ(resume("split", "--end-time 0.006"), 2) << err();
  EXPECT_NE(err().find("the saved state has kinsol's layout version 7; this kinsol reads version 1 only"),
            std::string::npos)
      << err();

  fs::copy_file(kept, file, fs::copy_options::overwrite_existing);
  rewrite_dataset(file, "arrays/gas/solver_state", blob.substr(0, blob.size() / 2));
  EXPECT_EQ(resume("split", "--end-time 0.006"), 2) << err();
  EXPECT_NE(err().find("restore_state: the saved state is truncated"), std::string::npos) << err();

  // The state of another library, per the checkpoint's record.
  fs::copy_file(kept, file, fs::copy_options::overwrite_existing);
  json state = checkpoint_state(file);
  state["gas_solver"]["library"] = "other_gas";
  rewrite_dataset(file, "state", state.dump());
  EXPECT_EQ(resume("split", "--end-time 0.006"), 2) << err();
  EXPECT_NE(err().find("the checkpoint holds the state of gas solver 'kinsol' (library 'other_gas' 1.1.0), not of "
                       "this run's gas solver 'kinsol' (library 'kinsol_gas' 1.1.0)"),
            std::string::npos)
      << err();

  // A checkpoint whose solver saved no state, resumed by one that keeps state: refused, not
  // silently a fresh preconditioner.
  fs::copy_file(kept, file, fs::copy_options::overwrite_existing);
  state = checkpoint_state(file);
  state["gas_solver"]["state"] = false;
  rewrite_dataset(file, "state", state.dump());
  EXPECT_EQ(resume("split", "--end-time 0.006"), 2) << err();
  EXPECT_NE(err().find("which saved no state (no state entry, plugin ABI 1.2), but this run's gas solver 'kinsol'"),
            std::string::npos)
      << err();

  // The checkpoint as written resumes.
  fs::copy_file(kept, file, fs::copy_options::overwrite_existing);
  EXPECT_EQ(resume("split", "--end-time 0.006"), 0) << err();
}

// A gas solver of plugin ABI 1.1 (the fake fixture: no state entry, its table ends at advance)
// loads, runs, and resumes bit for bit; its checkpoint records that it has no state. A checkpoint
// that claims a state for it is refused.
TEST_F(CheckpointTest, AGasSolverOfAbi11WithoutStateResumesBitIdentical) {
  expect_split_run_exact(
      [](double end) {
        json c = gas_case(end);
        c["gas"]["solver"] = {{"plugin", std::string(HSDPM_TEST_FIXTURE_DIR) + "/hsdpm_fixture_fake_gas_solver.so"},
                              {"params", {{"pressure_rate", 100.0}}}};
        return c;
      },
      0.0043, 0.01);
  const fs::path file = out("split") / "checkpoint.h5";
  json state = checkpoint_state(file);
  EXPECT_EQ(state["gas_solver"]["model"], "fake_gas_solver");
  EXPECT_EQ(state["gas_solver"]["state"], false);
  EXPECT_FALSE(state["arrays"].contains("gas/solver_state"));
  state["gas_solver"]["state"] = true;
  rewrite_dataset(file, "state", state.dump());
  EXPECT_EQ(resume("split", "--end-time 0.012"), 2) << err();
  EXPECT_NE(err().find("which this run's gas solver 'fake_gas_solver' (library 'fake_gas_solver' 0.0.1) cannot "
                       "restore (it has no state entry, plugin ABI 1.2)"),
            std::string::npos)
      << err();
}

// Periodic checkpoints change nothing in the results, and the summary names the last one.
TEST_F(CheckpointTest, PeriodicCheckpointsLeaveTheResultsAlone) {
  ASSERT_EQ(run(coupled_case(0.01), "plain"), 0) << err();
  ASSERT_EQ(run(coupled_case(0.01), "checkpointed", "--set output.checkpoint_interval=0.002"), 0) << err();
  expect_same_run("plain", "checkpointed");
  const json c = summary("checkpointed")["checkpoint"];
  EXPECT_EQ(c["written"], 5 + 5 + 0) << "0.002 .. 0.01 while settling and in the run; the end coincides";
  EXPECT_DOUBLE_EQ(c["simulated_time"].get<double>(), 0.01);
  EXPECT_TRUE(fs::exists(out("checkpointed") / "checkpoint.h5.prev")) << "the one before the last stays";
}

// SIGINT in the middle of the run proper: the run saves a checkpoint after the step in progress,
// says so, and the resumed run ends as an uninterrupted one.
TEST_F(CheckpointTest, GranularRunInterruptedBySigintAndResumedIsBitIdentical) {
  json c = granular_case(0.2);
  c["particles"]["count"] = 400;
  c["domain"] = {{"width", 0.12}, {"height", 0.1}};
  c["output"]["formats"] = json::array({"csv"});
  interrupt_and_resume(c, "energy.csv", std::chrono::milliseconds(40), "run");
}

// SIGTERM (a batch scheduler's time limit) the same way.
TEST_F(CheckpointTest, CoupledRunInterruptedBySigtermAndResumedIsBitIdentical) {
  json c = coupled_case(0.15);
  c["output"]["formats"] = json::array({"csv", "vtk"});
  interrupt_and_resume(c, "energy.csv", std::chrono::milliseconds(40), "run", SIGTERM);
}

// SIGINT while settling: the checkpoint is of the settling stage, and the resume settles on.
TEST_F(CheckpointTest, InterruptedWhileSettlingAndResumedIsBitIdentical) {
  json c = coupled_case(0.004);
  c["initialization"]["settle"]["duration"] = 0.6;
  c["output"]["formats"] = json::array({"csv"});
  interrupt_and_resume(c, "case.resolved.json", std::chrono::milliseconds(30), "settle");
}

// The same with the TC contact duration of the damped steps raised (damping.contact_duration): the
// resumed steps take it up again from the time, and the undamped end the case's.
TEST_F(CheckpointTest, InterruptedWhileSettlingWithLongContactsAndResumedIsBitIdentical) {
  json c = coupled_case(0.004);
  c["initialization"]["settle"]["duration"] = 0.6;
  c["initialization"]["settle"]["damping"] = {{"time", 0.05}, {"release", 0.1}, {"contact_duration", 1e-4}};
  c["output"]["formats"] = json::array({"csv"});
  interrupt_and_resume(c, "case.resolved.json", std::chrono::milliseconds(30), "settle");
}

// SIGINT while settling with the rest criterion (a bed without gas flow, which comes to rest
// within about 0.3 s; a window of 2 s, so that the signal most likely comes while the bed's energy
// is below the threshold and the checkpoint carries when that began: with the restore left out,
// this test failed two times in three) and a settle step of its own: the resumed stage ends at
// rest at the same step as the uninterrupted one.
TEST_F(CheckpointTest, InterruptedWhileSettlingToRestAndResumedIsBitIdentical) {
  json c = coupled_case(0.004);
  c["initialization"]["settle"] = {{"gas_velocity", 0.0}, {"duration", 5.0}, {"time_step", 2e-4},
                                   {"rest", {{"kinetic_energy", 0.01}, {"window", 2.0}}}};
  c["output"]["formats"] = json::array({"csv"});
  interrupt_and_resume(c, "case.resolved.json", std::chrono::milliseconds(30), "settle");
  const json whole = summary("whole");
  EXPECT_EQ(whole["settle"]["at_rest"], true);
  EXPECT_LT(whole["settle"]["simulated_time"].get<double>(), 5.0) << "the bed came to rest";
}

// SIGKILL at several moments (also before the first checkpoint, and with checkpoints every few
// steps, so that some kills land inside a write), each time resumed, until the run completes.
TEST_F(CheckpointTest, KilledRepeatedlyAndResumedIsBitIdentical) {
  json c = granular_case(0.15);
  c["particles"]["count"] = 400;
  c["domain"] = {{"width", 0.12}, {"height", 0.1}};
  c["output"]["formats"] = json::array({"csv", "vtk"});
  c["output"]["checkpoint_interval"] = 0.002;
  ASSERT_EQ(run(c, "whole"), 0) << err();
  const fs::path file = write_case(c);
  std::mt19937 random(7);
  int kills = 0;
  for (int attempt = 0; attempt < 25; ++attempt) {
    const bool first = !fs::exists(out("split") / "checkpoint.h5");
    std::vector<std::string> args = {"run", "--out", out("split").string()};
    if (first) args = {"run", file.string(), "--out", out("split").string(), "--overwrite"};
    else args.push_back("--resume");
    const pid_t pid = spawn(args);
    std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(5, 60)(random)));
    ::kill(pid, SIGKILL);
    const int status = finish(pid);
    if (WIFEXITED(status)) {
      ASSERT_EQ(WEXITSTATUS(status), 0) << err();
      break;  // it completed before the kill
    }
    ++kills;
  }
  EXPECT_GE(kills, 3) << "the run was too short to be killed";
  const bool completed =
      fs::exists(out("split") / "summary.json") && summary("split").value("status", "") == "completed";
  if (!completed && fs::exists(out("split") / "checkpoint.h5")) {
    ASSERT_EQ(resume("split"), 0) << err();
  }
  if (!completed && !fs::exists(out("split") / "checkpoint.h5")) {  // the last kill came before the first checkpoint
    ASSERT_EQ(hsdpm("run '" + file.string() + "' --out '" + out("split").string() + "' --overwrite"), 0) << err();
  }
  expect_same_run("whole", "split");
}

// A kill inside a checkpoint write (the test hook pauses there) leaves the previous checkpoint
// whole under its name; the resume continues from it.
TEST_F(CheckpointTest, KilledInsideACheckpointWriteKeepsThePreviousOne) {
  json c = granular_case(0.01);
  c["output"]["checkpoint_interval"] = 0.002;
  ASSERT_EQ(run(c, "whole"), 0) << err();
  const fs::path file = write_case(c);
  const pid_t pid = spawn({"run", file.string(), "--out", out("split").string()}, {"HSDPM_TEST_CHECKPOINT_PAUSE=5"});
  ASSERT_TRUE(wait_for(out("split") / "checkpoint.h5.tmp", std::chrono::seconds(30)));
  ::kill(pid, SIGKILL);
  finish(pid);
  EXPECT_FALSE(fs::exists(out("split") / "checkpoint.h5")) << "the first checkpoint was still being written";
  // Now one complete checkpoint and a kill in the second one's write.
  ASSERT_EQ(hsdpm("run '" + file.string() + "' --out '" + out("split").string() + "' --overwrite --end-time 0.002"), 0)
      << err();
  const pid_t again =
      spawn({"run", "--resume", "--out", out("split").string(), "--end-time", "0.01"}, {"HSDPM_TEST_CHECKPOINT_PAUSE=5"});
  ASSERT_TRUE(wait_for(out("split") / "checkpoint.h5.tmp", std::chrono::seconds(30)));
  ::kill(again, SIGKILL);
  finish(again);
  ASSERT_TRUE(fs::exists(out("split") / "checkpoint.h5"));
  EXPECT_EQ(resume("split", "--end-time 0.01"), 0) << err();
  expect_same_run("whole", "split");
}

// A truncated checkpoint.h5 is detected; the one before it (checkpoint.h5.prev) is used, said so,
// and the run still ends bit for bit as an uninterrupted one.
TEST_F(CheckpointTest, ATruncatedCheckpointFallsBackToThePreviousOne) {
  json c = granular_case(0.01);
  c["output"]["checkpoint_interval"] = 0.002;
  ASSERT_EQ(run(c, "whole"), 0) << err();
  ASSERT_EQ(run(c, "split", "--end-time 0.006"), 0) << err();
  ASSERT_TRUE(fs::exists(out("split") / "checkpoint.h5.prev"));
  const fs::path file = out("split") / "checkpoint.h5";
  fs::resize_file(file, fs::file_size(file) / 2);
  ASSERT_EQ(resume("split", "--end-time 0.01"), 0) << err();
  EXPECT_NE(err().find("cannot be read"), std::string::npos) << err();
  EXPECT_NE(err().find("resuming from the one before it, checkpoint.h5.prev (t = 0.004 s)"), std::string::npos) << err();
  EXPECT_TRUE(fs::exists(out("split") / "checkpoint.h5.damaged"));
  expect_same_run("whole", "split");
}

// A kill in the middle of a snapshot (the test hook pauses there, with the snapshot half written
// and flushed) leaves snapshots.h5 readable with every snapshot of the checkpoint; the resume
// keeps them, drops the half one, and ends with the file of an uninterrupted run.
TEST_F(CheckpointTest, KilledInsideASnapshotWriteKeepsTheSnapshotsOfTheCheckpoint) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  json c = coupled_case(0.014);
  c["output"]["checkpoint_interval"] = 0.002;
  ASSERT_EQ(run(c, "whole"), 0) << err();
  const pid_t pid = spawn({"run", write_case(c).string(), "--out", out("split").string()}, {"HSDPM_TEST_SNAPSHOT_PAUSE=1.5"});
  // Snapshot 2 (t = 0.008 s): the checkpoint of 0.006 s counts the snapshots of 0 and 0.004 s.
  ASSERT_TRUE(wait_for_text("pausing inside snapshot 2", std::chrono::seconds(60))) << err();
  ::kill(pid, SIGKILL);
  finish(pid);
  EXPECT_EQ(snapshots_in(out("split") / "snapshots.h5"), 3) << "readable, /time with the half-written snapshot";
  ASSERT_EQ(resume("split"), 0) << err();
  EXPECT_EQ(err().find("damaged"), std::string::npos) << err();
  EXPECT_FALSE(fs::exists(out("split") / "snapshots.h5.tmp"));
  expect_same_run("whole", "split");
}

// SIGKILL at random moments of a run that mostly writes snapshots (one every step): after every
// kill snapshots.h5 is readable, and the run resumed after each ends with the files of an
// uninterrupted one.
TEST_F(CheckpointTest, KilledRepeatedlyWhileWritingSnapshotsLosesNoSnapshot) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  json c = granular_case(0.08);
  c["particles"]["count"] = 2000;
  c["domain"] = {{"width", 0.3}, {"height", 0.2}};
  c["output"] = {{"snapshot_interval", 1e-4}, {"formats", {"hdf5"}}, {"checkpoint_interval", 0.005}};
  const auto started = std::chrono::steady_clock::now();
  ASSERT_EQ(run(c, "whole"), 0) << err();
  // Kill after 5 to 15% of an uninterrupted run's time, so that the run is killed several times
  // on a fast machine as on a loaded one.
  const double whole_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  const fs::path file = write_case(c);
  std::mt19937 random(3);
  std::uniform_real_distribution<double> kill_after(0.05 * whole_ms, 0.15 * whole_ms);
  int kills = 0;
  for (int attempt = 0; attempt < 30; ++attempt) {
    const bool first = !fs::exists(out("split") / "checkpoint.h5");
    std::vector<std::string> args = {"run", "--out", out("split").string()};
    if (first) args = {"run", file.string(), "--out", out("split").string(), "--overwrite"};
    else args.push_back("--resume");
    const pid_t pid = spawn(args);
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(kill_after(random)));
    ::kill(pid, SIGKILL);
    const int status = finish(pid);
    if (WIFEXITED(status)) {
      ASSERT_EQ(WEXITSTATUS(status), 0) << err();
      break;  // it completed before the kill
    }
    ++kills;
    if (fs::exists(out("split") / "checkpoint.h5")) {
      EXPECT_GE(snapshots_in(out("split") / "snapshots.h5"), 1) << "after kill " << kills;
    }
  }
  EXPECT_GE(kills, 5) << "the run was too short to be killed";
  if (summary_status("split") != "completed") {
    if (fs::exists(out("split") / "checkpoint.h5")) {
      ASSERT_EQ(resume("split"), 0) << err();
    } else {
      ASSERT_EQ(hsdpm("run '" + file.string() + "' --out '" + out("split").string() + "' --overwrite"), 0) << err();
    }
  }
  EXPECT_EQ(err().find("damaged"), std::string::npos) << err();
  expect_same_run("whole", "split");
}

// SIGKILL at each of the writes HDF5 makes into snapshots.h5 over a few snapshots and a checkpoint
// (kill_at_write.c, preloaded: before the write, or after its first page for every other one), so
// also inside HDF5's metadata flushes: the file is readable with the checkpoint's snapshots and the
// resume ends with the files of an uninterrupted run. (The file's earlier scheme, flushed after
// every snapshot without SWMR, passed these kills too on Linux with HDF5 1.10.8: they check the
// outcome, not that SWMR is what keeps it.)
TEST_F(CheckpointTest, KilledAtEveryWriteIntoTheSnapshotsFileLosesNoSnapshot) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  json c = granular_case(0.012);
  c["output"] = {{"snapshot_interval", 0.001}, {"formats", {"hdf5"}}, {"checkpoint_interval", 0.002}};
  ASSERT_EQ(run(c, "whole"), 0) << err();
  const fs::path file = write_case(c);
  int resumed = 0;
  // About 22 writes a snapshot: from the first checkpoint (after the third snapshot) 50 writes on.
  for (int write = 40; resumed < 50; ++write) {
    SCOPED_TRACE("killed at write " + std::to_string(write));
    const pid_t pid = spawn({"run", file.string(), "--out", out("split").string(), "--overwrite"},
                            {"LD_PRELOAD=" HSDPM_TEST_KILL_AT_WRITE_LIB, "HSDPM_TEST_KILL_AT_WRITE=" + std::to_string(write),
                             std::string("HSDPM_TEST_KILL_TEAR=") + (write % 2 == 0 ? "1" : "0"),
                             "ASAN_OPTIONS=verify_asan_link_order=0"});
    const int status = finish(pid);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "the run ended before write " << write;
    if (!fs::exists(out("split") / "checkpoint.h5")) {
      ASSERT_LT(write, 100) << "no checkpoint";
      continue;
    }
    EXPECT_GE(snapshots_in(out("split") / "snapshots.h5"), 2) << "unreadable";
    ASSERT_EQ(resume("split"), 0) << err();
    expect_same_run("whole", "split");
    ++resumed;
  }
  EXPECT_EQ(err().find("damaged"), std::string::npos) << err();
}

// snapshots.h5 made unreadable by other means than a kill (which leaves it readable) does not stop
// the resume: it is kept aside and a new one holds the snapshots from the checkpoint on.
TEST_F(CheckpointTest, AnUnreadableSnapshotsFileIsKeptAsideOnResume) {
  ASSERT_EQ(run(granular_case(0.006), "split"), 0) << err();
  const fs::path snapshots = out("split") / "snapshots.h5";
  fs::resize_file(snapshots, 100);
  ASSERT_EQ(resume("split", "--end-time 0.012"), 0) << err();
  EXPECT_NE(err().find("kept it as snapshots.h5.damaged"), std::string::npos) << err();
  EXPECT_TRUE(fs::exists(out("split") / "snapshots.h5.damaged"));
  const hid_t id = H5Fopen(snapshots.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(id, 0);
  const hid_t set = H5Dopen2(id, "time", H5P_DEFAULT), space = H5Dget_space(set);
  EXPECT_EQ(H5Sget_simple_extent_npoints(space), 2) << "the snapshots at 0.008 and 0.012";
  H5Sclose(space);
  H5Dclose(set);
  H5Fclose(id);
}

// Damage inside the data (not a truncation) fails a checksum: with no earlier checkpoint, exit 2.
TEST_F(CheckpointTest, ADamagedCheckpointWithoutAPreviousOneIsRefused) {
  ASSERT_EQ(run(granular_case(0.003), "split"), 0) << err();
  const fs::path file = out("split") / "checkpoint.h5";
  ASSERT_FALSE(fs::exists(out("split") / "checkpoint.h5.prev"));
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    const auto size = static_cast<std::streamoff>(fs::file_size(file));
    for (std::streamoff at = size / 4; at < size * 3 / 4; at += size / 16) {
      f.seekp(at);
      f.put('\x5a');
    }
  }
  EXPECT_EQ(resume("split", "--end-time 0.005"), 2);
  EXPECT_NE(err().find("checkpoint.h5 cannot be read"), std::string::npos) << err();
}

TEST_F(CheckpointTest, ACheckpointOfAnotherFormatVersionIsRefused) {
  ASSERT_EQ(run(granular_case(0.003), "split"), 0) << err();
  {
    const hid_t id = H5Fopen((out("split") / "checkpoint.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(id, 0);
    const hid_t attribute = H5Aopen(id, "format_version", H5P_DEFAULT);
    const int version = 999;
    H5Awrite(attribute, H5T_NATIVE_INT, &version);
    H5Aclose(attribute);
    H5Fclose(id);
  }
  EXPECT_EQ(resume("split", "--end-time 0.005"), 2);
  EXPECT_NE(err().find("has format version 999"), std::string::npos) << err();
}

// Only time.end and the output intervals may change: anything else would not continue the same
// run. The case file may be given again (it must match) or left out.
TEST_F(CheckpointTest, ACaseThatDiffersInMoreThanTimeAndIntervalsIsRefused) {
  const json c = granular_case(0.003);
  ASSERT_EQ(run(c, "split"), 0) << err();
  EXPECT_EQ(resume("split", "--set collisions.contact_duration=2e-5"), 2);
  EXPECT_NE(err().find("collisions.contact_duration: 1e-05 in the checkpoint, 2e-05 now"), std::string::npos) << err();
  json other = c;
  other["particles"]["seed"] = 12;
  EXPECT_EQ(hsdpm("run '" + write_case(other).string() + "' --resume --out '" + out("split").string() + "'"), 2);
  EXPECT_NE(err().find("particles.seed"), std::string::npos) << err();
  EXPECT_EQ(hsdpm("run '" + write_case(c).string() + "' --resume --out '" + out("split").string() +
                  "' --end-time 0.004 --set output.energy_interval=0.001"),
            0)
      << err();
  EXPECT_DOUBLE_EQ(summary("split")["simulated_time"].get<double>(), 0.004);
}

// A --set given to a resume without a case file holds paths relative to the working directory, as
// on every command line, not to the first run's case folder: here it names the first run's plugin
// folder from another directory, so the case is the same and the run continues.
TEST_F(CheckpointTest, PathsInASetOfAResumeAreRelativeToTheWorkingDirectory) {
  const fs::path elsewhere = dir_ / "elsewhere";
  fs::create_directories(elsewhere / "my_plugins");
  json c = granular_case(0.003);
  c["plugin_paths"] = {(elsewhere / "my_plugins").string()};
  ASSERT_EQ(run(c, "split", "--end-time 0.002"), 0) << err();
  const fs::path working_dir = fs::current_path();
  fs::current_path(elsewhere);
  const int status = resume("split", "--end-time 0.003 --set 'plugin_paths=[\"my_plugins\"]'");
  fs::current_path(working_dir);
  EXPECT_EQ(status, 0) << err();
  EXPECT_DOUBLE_EQ(summary("split")["simulated_time"].get<double>(), 0.003);
}

// A gas solver that fails outright leaves the gas at the start of the failed step: that state is
// saved, and a resume starts the same step again from it (here failing again at the same step).
TEST_F(CheckpointTest, APluginFailureSavesTheStateAtTheStartOfTheFailedStep) {
  json c = gas_case(0.01);
  c["gas"]["solver"] = {{"plugin", std::string(HSDPM_TEST_FIXTURE_DIR) + "/hsdpm_fixture_fake_gas_solver.so"},
                        {"params", {{"fail_after", 0.00505}}}};
  EXPECT_EQ(run(c, "failed"), 1) << err();
  EXPECT_NE(err().find("(in step 51, after t = 0.005 s;"), std::string::npos) << err();
  EXPECT_NE(err().find("checkpoint.h5 holds the state at the start of the failed step"), std::string::npos) << err();
  const json s = summary("failed");
  EXPECT_EQ(s["status"], "failed");
  EXPECT_NEAR(s["checkpoint"]["simulated_time"].get<double>(), 0.005, 1e-15);
  EXPECT_EQ(resume("failed"), 1) << err();
  EXPECT_NE(err().find("(in step 51, after t = 0.005 s;"), std::string::npos) << err();
}

TEST_F(CheckpointTest, ResumeNeedsARunDirectoryWithACheckpoint) {
  EXPECT_EQ(hsdpm("run --resume"), 2);
  EXPECT_NE(err().find("--resume: name the run directory to continue with --out DIR"), std::string::npos) << err();
  EXPECT_EQ(hsdpm("run --resume --overwrite --out '" + out("empty").string() + "'"), 2);
  EXPECT_NE(err().find("pass one of them"), std::string::npos) << err();
  fs::create_directories(out("empty"));
  EXPECT_EQ(resume("empty"), 2);
  EXPECT_NE(err().find("has no checkpoint.h5"), std::string::npos) << err();
}

}  // namespace
