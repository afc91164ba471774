#pragma once

/// @file
/// Creating tasks by name or from task files, and loading their MJCF models once for many
/// instances. The registered tasks are C++ classes; every other name goes to the task file
/// loader, which a layer above (ppos_taskfile) installs, so that every place that builds a task
/// by name also takes a task file.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ppos/envs/task.hpp"

namespace ppos::envs {

/// Names of all registered tasks, in registry order: HalfCheetah, Ant, Humanoid, Swimmer, Reacher,
/// Hopper, Walker2d, InvertedPendulum.
std::vector<std::string> task_names();

/// Everything needed to build instances of one task: what find_task() returns.
struct TaskSource {
  /// The task as another process names it: a registered name, a task file's name found in the
  /// task search path, or the absolute path of a task file.
  std::string reference;
  std::string name;        ///< Task::name() of its instances
  std::string model_path;  ///< its MJCF file
  /// Builds one instance on `model` (loaded from model_path once, shared by the instances).
  std::function<std::unique_ptr<Task>(const LoadedModel& model, const TaskOptions& options)> build;
};

/// Turns a task reference that is not a registered name into a TaskSource (parsing its file);
/// throws std::invalid_argument for an unknown name or a bad file, naming it.
using TaskFileLoader = std::function<TaskSource(const std::string& task)>;

/// Installs the loader of task files (ppos::taskfile::install_task_file_loader() installs
/// ppos_taskfile's); an empty function removes it. Thread-safe; install it before building
/// tasks from several threads.
void set_task_file_loader(TaskFileLoader loader);

/// The source of `task`: a registered name (model file in `model_dir`, "" =
/// default_model_dir()), else whatever the task file loader makes of it (`model_dir` unused: a
/// task file names its model). Unknown name without a loader -> std::invalid_argument listing
/// the registered names.
TaskSource find_task(const std::string& task, const std::string& model_dir = "");

/// Directory holding the MJCF files: $PPOS_MODEL_DIR if set (used as given, even if missing, so a
/// wrong setting is reported by name), else the source tree's models/ (PPOS_SOURCE_MODEL_DIR) if it
/// exists, else the installed share/ppos/models (PPOS_INSTALL_MODEL_DIR).
std::string default_model_dir();

/// The MJCF file of task `name` in `model_dir` ("" = default_model_dir()), e.g.
/// "<dir>/half_cheetah.xml", or the model a task file names. Unknown name -> std::invalid_argument
/// listing the known names.
std::string task_model_path(const std::string& name, const std::string& model_dir = "");

/// Compiles the MJCF file at `path` (thread-safe). Throws std::runtime_error
/// "ppos::envs: cannot load model '<path>': <MuJoCo's message>" on failure.
LoadedModel load_model(const std::string& path);

/// Loads the model of task `name` (a registered name from `model_dir`, "" = default_model_dir(),
/// or a task file) and builds the task. Unknown name -> std::invalid_argument listing the known
/// names; a model that fails to load or whose nq/nv/nu differ from the task's ->
/// std::runtime_error naming the file.
std::unique_ptr<Task> make_task(const std::string& name, const std::string& model_dir = "",
                                const TaskOptions& options = {});

/// Builds task `name` on an already loaded model (shared, not copied), so that N instances
/// parse the XML once. Same errors as above.
std::unique_ptr<Task> make_task(const std::string& name, const LoadedModel& model,
                                const TaskOptions& options = {});

}  // namespace ppos::envs
