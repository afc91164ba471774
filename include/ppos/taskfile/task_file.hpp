#pragma once

/// @file
/// Task files: a YAML file that describes a task completely against an MJCF model (the schema
/// and its reference table: docs/task_files.md). read_task_file() checks the YAML's shape (keys,
/// types, ranges; errors name the file, the line and the column, and the closest key);
/// compile_task_plan() then checks every name against the model (the closest model name).

#include <string>

#include "ppos/envs/task_description.hpp"

namespace ppos::taskfile {

/// Parses the task file at `path` into a description. The model path is taken relative to the
/// file's directory and must exist; `name` defaults to the file's stem. Throws
/// std::invalid_argument "PATH:LINE:COLUMN: ..." on any error.
envs::TaskDescription read_task_file(const std::string& path);

}  // namespace ppos::taskfile
