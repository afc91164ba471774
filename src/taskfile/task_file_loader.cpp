// load_task_file: a task file as the registry's TaskSource, its plan compiled once per model.

#include "ppos/taskfile/task_file_loader.hpp"

#include <filesystem>
#include <memory>
#include <mutex>

#include "ppos/envs/described_task.hpp"
#include "ppos/taskfile/task_file.hpp"
#include "ppos/taskfile/task_search.hpp"

namespace ppos::taskfile {

namespace {

/// The description and its plan for the last model it was built on.
class PlanCache {
 public:
  explicit PlanCache(envs::TaskDescription description) : description_(std::move(description)) {}

  std::shared_ptr<const envs::TaskPlan> plan_for(const envs::LoadedModel& model) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (model.model != model_ || plan_ == nullptr) {
      plan_ = envs::compile_task_plan(description_, model.model.get(), model.path);
      model_ = model.model;
    }
    return plan_;
  }

 private:
  envs::TaskDescription description_;
  std::mutex mutex_;
  std::shared_ptr<const mjModel> model_;  // kept alive, so that its address is not reused
  std::shared_ptr<const envs::TaskPlan> plan_;
};

}  // namespace

envs::TaskSource load_task_file(const std::string& task) {
  const std::string path = find_task_file(task);
  envs::TaskDescription description = read_task_file(path);
  envs::TaskSource source;
  source.reference =
      is_task_file_path(task) ? std::filesystem::absolute(path).lexically_normal().string() : task;
  source.name = description.name;
  source.model_path = description.model_path;
  auto cache = std::make_shared<PlanCache>(std::move(description));
  source.build = [cache](const envs::LoadedModel& model, const envs::TaskOptions& options) {
    return std::unique_ptr<envs::Task>(
        std::make_unique<envs::DescribedTask>(cache->plan_for(model), model, options));
  };
  return source;
}

void install_task_file_loader() {
  envs::set_task_file_loader(&load_task_file);
}

}  // namespace ppos::taskfile
