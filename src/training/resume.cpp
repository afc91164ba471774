#include "ppos/training/resume.hpp"

#include <stdexcept>

#include "ppos/core/checkpoint.hpp"

namespace ppos::training {

std::vector<std::string> resume_conflicts(const core::PpoConfig& saved,
                                          const std::map<std::string, std::string>& given,
                                          int obs_dim) {
  const auto field = [](const core::PpoConfig& c, const std::string& key) {
    return c.text_of(key);  // the field's canonical text
  };
  std::vector<std::string> conflicts;
  for (const auto& [key, value] : given) {
    if (key == "total_steps" || key == "num_envs") continue;
    if (key == "alpha" && value == "default") continue;
    core::PpoConfig asked = saved;
    asked.set(key, value);
    const bool same = key == "alpha"
                          ? asked.resolved_alpha(obs_dim) == saved.resolved_alpha(obs_dim)
                          : field(asked, key) == field(saved, key);
    if (!same) {
      conflicts.push_back(key + ": checkpoint " + field(saved, key) + ", parameter " +
                          field(asked, key));
    }
  }
  return conflicts;
}

ResumedAgent resume_agent(const std::string& path, const std::string& task, int obs_dim,
                          int act_dim, int num_envs,
                          const std::map<std::string, std::string>& given, const LogSink& log,
                          const std::string& log_name) {
  core::LoadedCheckpoint loaded = [&] {
    try {
      return core::load_checkpoint(path);
    } catch (const std::runtime_error& e) {
      throw UnreadableCheckpoint(e.what());  // names the file and what is wrong
    }
  }();
  const auto saved_task = loaded.metadata.find("task");
  if (saved_task == loaded.metadata.end() || saved_task->second != task) {
    throw std::runtime_error("checkpoint '" + path + "' is for task '" +
                             (saved_task == loaded.metadata.end() ? "?" : saved_task->second) +
                             "', the simulator runs '" + task + "'");
  }
  if (loaded.agent.obs_dim() != obs_dim || loaded.agent.act_dim() != act_dim ||
      (num_envs > 0 && loaded.agent.num_envs() != num_envs)) {
    throw std::runtime_error(
        "checkpoint '" + path + "' was trained with obs " + std::to_string(loaded.agent.obs_dim()) +
        ", act " + std::to_string(loaded.agent.act_dim()) + ", " +
        std::to_string(loaded.agent.num_envs()) + " environments; asked: obs " +
        std::to_string(obs_dim) + ", act " + std::to_string(act_dim) + ", " +
        (num_envs > 0 ? std::to_string(num_envs) : std::string("any number of")) + " environments");
  }
  // The checkpoint's configuration is the run's: a setting that asks for another value
  // (method, seed, alpha, any other field) is refused rather than silently dropped or applied.
  const std::vector<std::string> conflicts =
      resume_conflicts(loaded.agent.config(), given, obs_dim);
  if (!conflicts.empty()) {
    std::string list;
    for (const std::string& c : conflicts) list += (list.empty() ? "" : "; ") + c;
    throw std::runtime_error("checkpoint '" + path + "' cannot be resumed with other settings (" +
                             list +
                             "): give the checkpoint's values (alpha:=default keeps its alpha), "
                             "or start a new run with resume:=false");
  }
  // The budget is the checkpoint's unless total_steps is given (train.launch sets it only when
  // total_steps:= is on its command line).
  const long saved_budget = loaded.agent.config().total_steps;
  const auto budget = given.find("total_steps");
  long asked_budget = saved_budget;
  if (budget != given.end()) {
    core::PpoConfig parsed = loaded.agent.config();
    parsed.set("total_steps", budget->second);  // throws naming the key
    asked_budget = parsed.total_steps;
  }
  if (asked_budget != saved_budget) {
    log(LogLevel::kWarn,
        log_name + ": resuming with a new budget: " + std::to_string(asked_budget) +
            " steps (total_steps given), the checkpoint's was " + std::to_string(saved_budget));
    loaded.agent.set_total_steps(asked_budget);
  } else {
    log(LogLevel::kInfo, log_name + ": resuming with the checkpoint's budget of " +
                             std::to_string(saved_budget) + " steps");
  }
  ResumedAgent out{std::move(loaded.agent), "", {}};
  out.alpha_setting = loaded.metadata.count("alpha_setting") ? loaded.metadata["alpha_setting"]
                                                             : out.agent.config().alpha;
  out.metadata = loaded.metadata;
  log(LogLevel::kInfo, log_name + ": resuming '" + path + "' at " +
                           std::to_string(out.agent.env_steps()) + " steps, " +
                           std::to_string(out.agent.updates()) + " updates");
  return out;
}

}  // namespace ppos::training
