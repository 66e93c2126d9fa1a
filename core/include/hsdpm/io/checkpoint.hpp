// hsdpm/io/checkpoint.hpp - checkpoint.h5: everything a run needs to continue bit for bit
// (docs/running.md, "Checkpoints", describes the layout).
//
// A checkpoint is one HDF5 file: the attribute `format_version`, a JSON document `/state` (the
// resolved case, clocks, counters, output schedules; every double in it stored as its 64 bits, so
// NaN and infinities survive and nothing is rounded) and one dataset per array under `/arrays`.
// Every dataset carries HDF5's Fletcher-32 checksum and the metadata its own (file format 1.10+),
// so a truncated or damaged file is refused on reading, not half read.
//
// Writing is crash-safe: the file is written to PATH.tmp, flushed to the disk (fsync), the previous
// PATH is kept as PATH.prev (a hard link), and PATH.tmp is renamed onto PATH.
// At every moment PATH is a complete checkpoint (the new one or the old one), and PATH.prev the
// one before it.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hsdpm::io {

// The version of the layout; a reader refuses any other. Bump it for any change a reader of the
// previous version would misread. 2: the gas solver's state (`gas_solver` in the state and
// arrays/gas/solver_state), which a reader of version 1 would ignore and resume differently.
constexpr int kCheckpointFormatVersion = 2;

struct CheckpointData {
  nlohmann::json state = nlohmann::json::object();
  std::map<std::string, std::vector<double>> doubles;
  std::map<std::string, std::vector<uint64_t>> counts;
  std::map<std::string, std::vector<unsigned char>> bytes;  // opaque blobs (a plugin's state)

  // The arrays by name; throw RunError naming the checkpoint's array when it is missing.
  const std::vector<double>& doubles_at(const std::string& name) const;
  const std::vector<uint64_t>& counts_at(const std::string& name) const;
};

// A double in the JSON state, exactly: its bit pattern as an unsigned integer.
inline nlohmann::json exact(double x) {
  uint64_t bits = 0;
  static_assert(sizeof bits == sizeof x, "IEEE double");
  std::memcpy(&bits, &x, sizeof x);
  return bits;
}
inline double exact(const nlohmann::json& j) {
  const uint64_t bits = j.get<uint64_t>();
  double x = 0.0;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

// Writes `data` to `file` as described above. Throws RunError naming the file.
//
// Test hook: with HSDPM_TEST_CHECKPOINT_PAUSE=SECONDS in the environment, the writer stops for
// that long with PATH.tmp written and PATH not yet replaced, so that a test can kill it there.
void write_checkpoint(const std::filesystem::path& file, const CheckpointData& data);

// Reads a checkpoint. Throws InputError naming the file when it is missing, truncated, damaged
// (a checksum failed) or of another format version.
CheckpointData read_checkpoint(const std::filesystem::path& file);

}  // namespace hsdpm::io
