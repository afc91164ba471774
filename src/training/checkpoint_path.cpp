#include "ppos/training/checkpoint_path.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace ppos::training {

std::string default_checkpoint_path(const std::string& task, const std::string& method,
                                    std::uint64_t seed) {
  const char* ros_home = std::getenv("ROS_HOME");
  const char* home = std::getenv("HOME");
  const std::string dir = ros_home ? ros_home : std::string(home ? home : ".") + "/.ros";
  return dir + "/ppos_" + task + "_" + method + "_" + std::to_string(seed) + ".ckpt";
}

void check_writable_file(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  const auto fail = [&](const std::string& why) {
    throw std::invalid_argument(what + ": '" + path + "' " + why);
  };
  if (path.empty()) fail("is empty");
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::is_directory(status)) fail("is a directory, not a file");
  if (fs::exists(status) && !fs::is_regular_file(status)) fail("is not a regular file");
  const fs::path dir = fs::path(path).parent_path();
  if (!dir.empty()) {
    fs::create_directories(dir, ec);
    if (!fs::is_directory(dir)) {
      fail("cannot be written: its directory cannot be created (" + ec.message() + ")");
    }
  }
  // The checkpoint is written to a temporary file next to it and renamed: try exactly that.
  const std::string probe = path + ".write_test." + std::to_string(::getpid());
  if (!std::ofstream(probe, std::ios::binary | std::ios::trunc).good()) {
    fail("cannot be written: no file can be created in its directory");
  }
  fs::remove(probe, ec);
}

}  // namespace ppos::training
