#pragma once

/// @file
/// Where task files are found: a path given as such, or a name looked up in the task search
/// path ($PPOS_TASK_PATH, then the package's tasks/ directory).

#include <string>
#include <vector>

namespace ppos::taskfile {

/// Whether `task` is written as a file (it ends in .yaml or .yml, or holds a '/') rather than
/// as a name.
bool is_task_file_path(const std::string& task);

/// The directories searched for `<name>.yaml`, in order: each entry of $PPOS_TASK_PATH
/// (':'-separated), then the source tree's tasks/ (PPOS_SOURCE_TASK_DIR) if it exists, else the
/// installed share/ppos/tasks (PPOS_INSTALL_TASK_DIR).
std::vector<std::string> task_search_path();

/// The names of the task files in the search path (file stems, first of equals), sorted.
std::vector<std::string> task_file_names();

/// The file of `task`: the path itself when is_task_file_path() (it must exist), else the first
/// `<task>.yaml` in the search path. Throws std::invalid_argument naming the task, the
/// registered names, the task files found and the closest of them all.
std::string find_task_file(const std::string& task);

}  // namespace ppos::taskfile
