// atomic_file.cpp - write PATH.tmp, fsync, rename onto PATH (see atomic_file.hpp).
#include "hsdpm/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

#include "hsdpm/error.hpp"

namespace hsdpm::io {

namespace {

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& file, int error) {
  throw RunError("cannot " + what + " " + file.string() + ": " + std::strerror(error));
}

// Closes the descriptor on every path out of write_file_atomically (RAII, no leak on a throw).
struct FileDescriptor {
  int fd = -1;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

void write_file_atomically(const std::filesystem::path& path, const std::string& content) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    FileDescriptor file;
    file.fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (file.fd < 0) fail("create", tmp, errno);
    const char* data = content.data();
    size_t left = content.size();
    while (left > 0) {
      const ssize_t n = ::write(file.fd, data, left);
      if (n < 0) {
        if (errno == EINTR) continue;  // a signal (e.g. the SIGINT that ends a run) is no error
        fail("write", tmp, errno);
      }
      data += n;
      left -= static_cast<size_t>(n);
    }
    if (::fsync(file.fd) != 0 && errno != EINVAL) fail("flush", tmp, errno);  // EINVAL: pipes etc.
    const int fd = file.fd;
    file.fd = -1;
    if (::close(fd) != 0) fail("close", tmp, errno);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw RunError("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
}

}  // namespace hsdpm::io
