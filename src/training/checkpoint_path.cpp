#include "ppos/training/checkpoint_path.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include "ppos/taskfile/task_search.hpp"

namespace ppos::training {

std::string task_label(const std::string& task) {
  return taskfile::is_task_file_path(task) ? std::filesystem::path(task).stem().string() : task;
}

std::string default_checkpoint_path(const std::string& task, const std::string& method,
                                    std::uint64_t seed, const std::string& preset,
                                    const std::string& alpha) {
  const char* ros_home = std::getenv("ROS_HOME");
  const char* home = std::getenv("HOME");
  const std::string dir =
      ros_home && *ros_home ? ros_home : std::string(home ? home : ".") + "/.ros";
  std::string name = "ppos_" + task_label(task) + "_" + method + "_" + std::to_string(seed);
  if (preset != "default") name += "_" + preset;
  if (alpha != "default" && method != "ppo") name += "_a" + alpha;
  return dir + "/" + name + ".ckpt";
}

std::string outside_directory(const std::string& path, const std::string& directory) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = fs::weakly_canonical(fs::absolute(directory), ec);
  if (ec) return "the directory '" + directory + "' cannot be resolved (" + ec.message() + ")";
  // The file's directory resolved, then its name: a link at the name itself is replaced by the
  // rename, not followed.
  const fs::path target = fs::absolute(path);
  const fs::path parent = fs::weakly_canonical(target.parent_path(), ec);
  if (ec) return "its directory cannot be resolved (" + ec.message() + ")";
  if (target.filename().empty() || target.filename() == "." || target.filename() == "..") {
    return "it names no file";
  }
  const auto mismatch = std::mismatch(dir.begin(), dir.end(), parent.begin(), parent.end());
  if (mismatch.first != dir.end()) {
    return "it is outside the checkpoint directory '" + dir.string() + "'";
  }
  return "";
}

std::string progress_path_beside(const std::string& checkpoint_path) {
  const std::string suffix = ".ckpt";
  const bool has_suffix =
      checkpoint_path.size() > suffix.size() &&
      checkpoint_path.compare(checkpoint_path.size() - suffix.size(), suffix.size(), suffix) == 0;
  return (has_suffix ? checkpoint_path.substr(0, checkpoint_path.size() - suffix.size())
                     : checkpoint_path) +
         ".progress.csv";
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
