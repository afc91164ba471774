#include "ppos/core/durable_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace ppos::core {

namespace {

std::atomic<unsigned long> g_temporary_counter{0};

std::runtime_error failure(const std::string& path, const std::string& step, int error) {
  return std::runtime_error("'" + path + "': " + step + ": " + std::strerror(error));
}

/// The directory that holds `path` ("." for a bare file name).
std::string parent_directory(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

void write_all(int fd, const std::string& bytes, const std::string& path, const std::string& tmp) {
  const char* data = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw failure(path, "writing '" + tmp + "'", errno);
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
}

}  // namespace

void write_file_durably(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid()) + "." +
                          std::to_string(g_temporary_counter.fetch_add(1));
  // O_EXCL: a stale file of that name (a pid reused after a crash) is not written through, and
  // a symbolic link planted under the name is not followed.
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw failure(path, "cannot create '" + tmp + "'", errno);
  try {
    write_all(fd, bytes, path, tmp);
    if (::fsync(fd) != 0) throw failure(path, "syncing '" + tmp + "'", errno);
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  // close() reports what a network file system deferred (a full quota, say).
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(tmp.c_str());
    throw failure(path, "closing '" + tmp + "'", error);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    ::unlink(tmp.c_str());
    throw failure(path, "renaming '" + tmp + "' into place", error);
  }
  const std::string dir = parent_directory(path);
  const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd < 0) throw failure(path, "opening its directory '" + dir + "' to sync it", errno);
  const int synced = ::fsync(dir_fd);
  const int error = errno;
  ::close(dir_fd);
  // The new content is in place; only its durability across a power cut is in doubt.
  if (synced != 0 && error != EINVAL)
    throw failure(path, "syncing its directory '" + dir + "'", error);
}

}  // namespace ppos::core
