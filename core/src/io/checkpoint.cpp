// checkpoint.h5 (see hsdpm/io/checkpoint.hpp), with the HDF5 C library.
#include "hsdpm/io/checkpoint.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "hsdpm/error.hpp"
#include "hdf5_handle.hpp"

namespace hsdpm::io {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

using Handle = detail::Hdf5Handle;

[[noreturn]] void write_failed(const fs::path& file, const std::string& what) {
  throw RunError("cannot write the checkpoint " + file.string() + ": HDF5 failed to " + what);
}

// A one-dimensional dataset with a checksum (Fletcher-32 needs a chunked layout: one chunk).
void write_array(const fs::path& file, hid_t where, const std::string& name, hid_t file_type, hid_t memory_type,
                 const void* values, hsize_t n) {
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle create(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  Handle link(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  if (!space.ok() || !create.ok() || !link.ok() || H5Pset_create_intermediate_group(link.get(), 1) < 0)
    write_failed(file, "lay out " + name);
  if (n > 0 && (H5Pset_chunk(create.get(), 1, &n) < 0 || H5Pset_fletcher32(create.get()) < 0))
    write_failed(file, "lay out " + name);
  Handle set(H5Dcreate2(where, name.c_str(), file_type, space.get(), link.get(), create.get(), H5P_DEFAULT), H5Dclose);
  if (!set.ok() || (n > 0 && H5Dwrite(set.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values) < 0))
    write_failed(file, "write " + name);
}

// The checkpoint written to `tmp` and closed (HDF5's own writes; fsync follows).
void write_file(const fs::path& file, const fs::path& tmp, const CheckpointData& data) {
  Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  // The 1.10 format: object headers and the superblock with checksums of their own.
  if (!access.ok() || H5Pset_libver_bounds(access.get(), H5F_LIBVER_V110, H5F_LIBVER_LATEST) < 0)
    write_failed(file, "set up the file format");
  Handle id(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()), H5Fclose);
  if (!id.ok()) write_failed(file, "create " + tmp.string());
  {
    const int version = kCheckpointFormatVersion;
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle attribute(H5Acreate2(id.get(), "format_version", H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                     H5Aclose);
    if (!attribute.ok() || H5Awrite(attribute.get(), H5T_NATIVE_INT, &version) < 0)
      write_failed(file, "write the format version");
  }
  json state = data.state;
  state["format_version"] = kCheckpointFormatVersion;
  state["arrays"] = json::object();
  for (const auto& [name, values] : data.doubles) state["arrays"][name] = "f64";
  for (const auto& [name, values] : data.counts) state["arrays"][name] = "u64";
  for (const auto& [name, values] : data.bytes) state["arrays"][name] = "u8";
  const std::string text = state.dump();
  write_array(file, id.get(), "state", H5T_STD_U8LE, H5T_NATIVE_UCHAR, text.data(), text.size());
  for (const auto& [name, values] : data.doubles)
    write_array(file, id.get(), "arrays/" + name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.data(), values.size());
  for (const auto& [name, values] : data.counts)
    write_array(file, id.get(), "arrays/" + name, H5T_STD_U64LE, H5T_NATIVE_UINT64, values.data(), values.size());
  for (const auto& [name, values] : data.bytes)
    write_array(file, id.get(), "arrays/" + name, H5T_STD_U8LE, H5T_NATIVE_UCHAR, values.data(), values.size());
  if (H5Fflush(id.get(), H5F_SCOPE_GLOBAL) < 0) write_failed(file, "flush the file");
}

[[noreturn]] void system_failed(const std::string& what, const fs::path& file, int error) {
  throw RunError("cannot " + what + " " + file.string() + ": " + std::strerror(error));
}

double test_pause_seconds() {
  const char* pause = std::getenv("HSDPM_TEST_CHECKPOINT_PAUSE");
  return pause != nullptr ? std::atof(pause) : 0.0;
}

[[noreturn]] void read_failed(const fs::path& file, const std::string& why) {
  throw InputError("the checkpoint " + file.string() + " cannot be read: " + why);
}

template <class T>
std::vector<T> read_array(const fs::path& file, hid_t id, const std::string& name, hid_t memory_type) {
  Handle set(H5Dopen2(id, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.ok()) read_failed(file, "it has no dataset " + name + " (truncated or damaged)");
  Handle space(H5Dget_space(set.get()), H5Sclose);
  hsize_t n = 0;
  if (!space.ok() || H5Sget_simple_extent_ndims(space.get()) != 1 ||
      H5Sget_simple_extent_dims(space.get(), &n, nullptr) < 0)
    read_failed(file, "the dataset " + name + " is not one-dimensional (damaged)");
  std::vector<T> values(n);
  if (n > 0 && H5Dread(set.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    read_failed(file, "the dataset " + name + " fails its checksum (truncated or damaged)");
  return values;
}

}  // namespace

const std::vector<double>& CheckpointData::doubles_at(const std::string& name) const {
  const auto it = doubles.find(name);
  if (it == doubles.end()) throw RunError("the checkpoint has no array " + name);
  return it->second;
}

const std::vector<uint64_t>& CheckpointData::counts_at(const std::string& name) const {
  const auto it = counts.find(name);
  if (it == counts.end()) throw RunError("the checkpoint has no array " + name);
  return it->second;
}

void write_checkpoint(const fs::path& file, const CheckpointData& data) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // failures are reported as errors, not printed
  const fs::path tmp = file.string() + ".tmp", prev = file.string() + ".prev";
  write_file(file, tmp, data);
  {
    const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) system_failed("open", tmp, errno);
    const int synced = ::fsync(fd);
    const int error = errno;
    ::close(fd);
    if (synced != 0) system_failed("flush", tmp, error);
  }
  if (const double pause = test_pause_seconds(); pause > 0.0)
    std::this_thread::sleep_for(std::chrono::duration<double>(pause));
  // The complete checkpoint before this one stays as PATH.prev: linked under a temporary name and
  // renamed over the older PATH.prev, so that PATH.prev too is always whole.
  std::error_code error;
  if (fs::exists(file, error)) {
    const fs::path link = file.string() + ".prev.tmp";
    fs::remove(link, error);
    fs::create_hard_link(file, link, error);
    if (error) throw RunError("cannot keep the previous checkpoint as " + link.string() + ": " + error.message());
    fs::rename(link, prev, error);
    if (error) throw RunError("cannot rename " + link.string() + " to " + prev.string() + ": " + error.message());
  }
  fs::rename(tmp, file, error);
  if (error) throw RunError("cannot rename " + tmp.string() + " to " + file.string() + ": " + error.message());
  // The renames themselves reach the disk with the folder.
  const int dir = ::open(file.parent_path().empty() ? "." : file.parent_path().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

CheckpointData read_checkpoint(const fs::path& file) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::error_code error;
  if (!fs::exists(file, error)) throw InputError("there is no checkpoint " + file.string());
  if (H5Fis_hdf5(file.c_str()) <= 0) read_failed(file, "it is not an HDF5 file (truncated or damaged)");
  Handle id(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!id.ok()) read_failed(file, "HDF5 cannot open it (truncated or damaged)");
  int version = 0;
  {
    Handle attribute(H5Aopen(id.get(), "format_version", H5P_DEFAULT), H5Aclose);
    if (!attribute.ok() || H5Aread(attribute.get(), H5T_NATIVE_INT, &version) < 0)
      read_failed(file, "it has no format_version (not a checkpoint, or damaged)");
  }
  if (version != kCheckpointFormatVersion)
    throw InputError("the checkpoint " + file.string() + " has format version " + std::to_string(version) +
                     "; this hsdpm reads version " + std::to_string(kCheckpointFormatVersion) +
                     " only (resume it with the hsdpm that wrote it)");
  const std::vector<unsigned char> text = read_array<unsigned char>(file, id.get(), "state", H5T_NATIVE_UCHAR);
  CheckpointData data;
  try {
    data.state = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    read_failed(file, std::string("its state is not JSON (damaged): ") + e.what());
  }
  for (const auto& [name, type] : data.state.at("arrays").items()) {
    if (type == "f64") data.doubles[name] = read_array<double>(file, id.get(), "arrays/" + name, H5T_NATIVE_DOUBLE);
    else if (type == "u64") data.counts[name] = read_array<uint64_t>(file, id.get(), "arrays/" + name, H5T_NATIVE_UINT64);
    else if (type == "u8") data.bytes[name] = read_array<unsigned char>(file, id.get(), "arrays/" + name, H5T_NATIVE_UCHAR);
    else read_failed(file, "its array " + name + " has the unknown type " + type.dump() + " (damaged)");
  }
  return data;
}

}  // namespace hsdpm::io
