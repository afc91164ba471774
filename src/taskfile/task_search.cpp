// The task search path: $PPOS_TASK_PATH, then the package's tasks/ directory.

#include "ppos/taskfile/task_search.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "ppos/core/closest_name.hpp"
#include "ppos/envs/task_registry.hpp"

namespace ppos::taskfile {

namespace fs = std::filesystem;

namespace {
bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

bool is_task_file_path(const std::string& task) {
  return ends_with(task, ".yaml") || ends_with(task, ".yml") || task.find('/') != std::string::npos;
}

std::vector<std::string> task_search_path() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("PPOS_TASK_PATH"); env != nullptr) {
    std::stringstream list(env);
    for (std::string dir; std::getline(list, dir, ':');) {
      if (!dir.empty()) dirs.push_back(dir);
    }
  }
  std::error_code ec;
  dirs.push_back(fs::is_directory(PPOS_SOURCE_TASK_DIR, ec) ? PPOS_SOURCE_TASK_DIR
                                                            : PPOS_INSTALL_TASK_DIR);
  return dirs;
}

std::vector<std::string> task_file_names() {
  std::vector<std::string> names;
  for (const std::string& dir : task_search_path()) {
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      if (it->path().extension() == ".yaml") names.push_back(it->path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  names.erase(std::unique(names.begin(), names.end()), names.end());
  return names;
}

std::string find_task_file(const std::string& task) {
  std::error_code ec;
  if (is_task_file_path(task)) {
    if (!fs::is_regular_file(task, ec)) {
      throw std::invalid_argument("task file '" + task + "' not found (working directory '" +
                                  fs::current_path(ec).string() + "')");
    }
    return task;
  }
  const std::vector<std::string> dirs = task_search_path();
  for (const std::string& dir : dirs) {
    const fs::path candidate = fs::path(dir) / (task + ".yaml");
    if (fs::is_regular_file(candidate, ec)) return candidate.string();
  }
  const std::vector<std::string> registered = envs::task_names();
  const std::vector<std::string> files = task_file_names();
  std::vector<std::string> all = registered;
  all.insert(all.end(), files.begin(), files.end());
  const auto join = [](const std::vector<std::string>& items) {
    std::string out;
    for (const std::string& s : items) out += (out.empty() ? "" : ", ") + s;
    return out.empty() ? std::string("none") : out;
  };
  const char* env = std::getenv("PPOS_TASK_PATH");
  throw std::invalid_argument(
      "unknown task '" + task + "' (did you mean '" + core::closest_name(task, all) +
      "'?) known tasks: " + join(registered) + "; task files: " + join(files) + " (searched " +
      join(dirs) + (env == nullptr || *env == '\0' ? "; $PPOS_TASK_PATH is not set)" : ")"));
}

}  // namespace ppos::taskfile
