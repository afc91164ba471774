// Registry of the tasks: the one place that lists them.

#include "ppos/envs/task_registry.hpp"

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>

namespace ppos::envs {

// Each task's .cpp defines make_<Name>(); adding a task = its file + one line here.
#define PPOS_ENVS_TASK_LIST(X)       \
  X(HalfCheetah, "half_cheetah.xml") \
  X(Ant, "ant.xml")                  \
  X(Humanoid, "humanoid.xml")        \
  X(Swimmer, "swimmer.xml")          \
  X(Reacher, "reacher.xml")          \
  X(Hopper, "hopper.xml")            \
  X(Walker2d, "walker2d.xml")        \
  X(InvertedPendulum, "inverted_pendulum.xml")

#define PPOS_ENVS_DECLARE_FACTORY(Name, file) \
  std::unique_ptr<Task> make_##Name(const LoadedModel& model, const TaskOptions& options);
PPOS_ENVS_TASK_LIST(PPOS_ENVS_DECLARE_FACTORY)
#undef PPOS_ENVS_DECLARE_FACTORY

namespace {

struct Entry {
  const char* name;
  const char* model_file;
  std::unique_ptr<Task> (*factory)(const LoadedModel&, const TaskOptions&);
};

#define PPOS_ENVS_ENTRY(Name, file) Entry{#Name, file, &make_##Name},
const Entry kTasks[] = {PPOS_ENVS_TASK_LIST(PPOS_ENVS_ENTRY)};
#undef PPOS_ENVS_ENTRY

std::mutex loader_mutex;
TaskFileLoader& installed_loader() {
  static TaskFileLoader loader;
  return loader;
}

const Entry* entry_named(const std::string& name) {
  for (const Entry& e : kTasks) {
    if (name == e.name) return &e;
  }
  return nullptr;
}

[[noreturn]] void unknown_task(const std::string& name) {
  std::string known;
  for (const Entry& e : kTasks) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw std::invalid_argument("ppos::envs: unknown task '" + name + "' (known tasks: " + known +
                              "; task files need a loader: ppos::taskfile::"
                              "install_task_file_loader())");
}

}  // namespace

std::vector<std::string> task_names() {
  std::vector<std::string> names;
  for (const Entry& e : kTasks) names.emplace_back(e.name);
  return names;
}

void set_task_file_loader(TaskFileLoader loader) {
  std::lock_guard<std::mutex> lock(loader_mutex);
  installed_loader() = std::move(loader);
}

TaskSource find_task(const std::string& task, const std::string& model_dir) {
  if (const Entry* e = entry_named(task)) {
    const std::string dir = model_dir.empty() ? default_model_dir() : model_dir;
    TaskSource source;
    source.reference = e->name;
    source.name = e->name;
    source.model_path = (std::filesystem::path(dir) / e->model_file).string();
    source.build = e->factory;
    return source;
  }
  TaskFileLoader loader;
  {
    std::lock_guard<std::mutex> lock(loader_mutex);
    loader = installed_loader();
  }
  if (!loader) unknown_task(task);
  return loader(task);
}

std::string default_model_dir() {
  if (const char* env = std::getenv("PPOS_MODEL_DIR"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  if (std::filesystem::is_directory(PPOS_SOURCE_MODEL_DIR, ec)) return PPOS_SOURCE_MODEL_DIR;
  return PPOS_INSTALL_MODEL_DIR;
}

std::string task_model_path(const std::string& name, const std::string& model_dir) {
  return find_task(name, model_dir).model_path;
}

LoadedModel load_model(const std::string& path) {
  // The MJCF parser and compiler keep global state; serialise loads.
  static std::mutex load_mutex;
  char error[1024] = "";
  mjModel* m = nullptr;
  {
    std::lock_guard<std::mutex> lock(load_mutex);
    m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  }
  if (m == nullptr) {
    throw std::runtime_error("ppos::envs: cannot load model '" + path +
                             "': " + (error[0] != '\0' ? error : "unknown MuJoCo error"));
  }
  return LoadedModel{std::shared_ptr<const mjModel>(
                         m, [](const mjModel* p) { mj_deleteModel(const_cast<mjModel*>(p)); }),
                     path};
}

std::unique_ptr<Task> make_task(const std::string& name, const std::string& model_dir,
                                const TaskOptions& options) {
  const TaskSource source = find_task(name, model_dir);  // checks the name before loading
  return source.build(load_model(source.model_path), options);
}

std::unique_ptr<Task> make_task(const std::string& name, const LoadedModel& model,
                                const TaskOptions& options) {
  if (const Entry* e = entry_named(name)) return e->factory(model, options);
  return find_task(name).build(model, options);
}

}  // namespace ppos::envs
