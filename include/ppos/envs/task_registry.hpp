#pragma once

/// @file
/// Creating tasks by name, and loading their MJCF models once for many instances.

#include <memory>
#include <string>
#include <vector>

#include "ppos/envs/task.hpp"

namespace ppos::envs {

/// Names of all registered tasks, in registry order: HalfCheetah, Ant, Humanoid, Swimmer, Reacher,
/// Hopper, Walker2d, InvertedPendulum.
std::vector<std::string> task_names();

/// Directory holding the MJCF files: $PPOS_MODEL_DIR if set (used as given, even if missing, so a
/// wrong setting is reported by name), else the source tree's models/ (PPOS_SOURCE_MODEL_DIR) if it
/// exists, else the installed share/ppos/models (PPOS_INSTALL_MODEL_DIR).
std::string default_model_dir();

/// The MJCF file of task `name` in `model_dir` ("" = default_model_dir()), e.g.
/// "<dir>/half_cheetah.xml". Unknown name -> std::invalid_argument listing the known names.
std::string task_model_path(const std::string& name, const std::string& model_dir = "");

/// Compiles the MJCF file at `path` (thread-safe). Throws std::runtime_error
/// "ppos::envs: cannot load model '<path>': <MuJoCo's message>" on failure.
LoadedModel load_model(const std::string& path);

/// Loads the model of task `name` from `model_dir` ("" = default_model_dir()) and builds the task.
/// Unknown name -> std::invalid_argument listing the known names; a model that fails to load or
/// whose nq/nv/nu differ from the task's -> std::runtime_error naming the file.
std::unique_ptr<Task> make_task(const std::string& name, const std::string& model_dir = "",
                                const TaskOptions& options = {});

/// Builds task `name` on an already loaded model (shared, not copied), so that N instances
/// parse the XML once. Same errors as above.
std::unique_ptr<Task> make_task(const std::string& name, const LoadedModel& model,
                                const TaskOptions& options = {});

}  // namespace ppos::envs
