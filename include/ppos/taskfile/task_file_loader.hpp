#pragma once

/// @file
/// The task file loader of the task registry: installed by the executables' mains, it makes
/// every place that builds a task by name (EnvPool, make_task, the nodes, ppos_train,
/// ppos_render) accept a task file path or the name of a file in the task search path.

#include <string>

#include "ppos/envs/task_registry.hpp"

namespace ppos::taskfile {

/// The TaskSource of a task file (find_task_file(), read_task_file()): reference = the name as
/// given for a file found in the search path, else the file's absolute path; instances are
/// DescribedTasks, their plan compiled once per model. Throws std::invalid_argument as
/// find_task_file() and read_task_file() do.
envs::TaskSource load_task_file(const std::string& task);

/// envs::set_task_file_loader(load_task_file).
void install_task_file_loader();

}  // namespace ppos::taskfile
