#pragma once
/// @file
/// Going on with a run from its checkpoint: the checks that the checkpoint is the run's and
/// that no setting given asks for another value than it holds.

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/core/ppo_agent.hpp"
#include "ppos/training/log_sink.hpp"

namespace ppos::training {

/// On resume, the PpoConfig fields given (`given`: key -> value as text, as PpoConfig::set()
/// takes it) that differ from the checkpoint's configuration `saved`, one
/// "key: checkpoint V1, parameter V2" entry each. `alpha` is compared as the number it stands
/// for with `obs_dim` observations, and "default" means the checkpoint's; `total_steps` (a new
/// budget may be given) and `num_envs` (the simulator's) are not compared. Throws
/// std::invalid_argument for a value that does not parse.
std::vector<std::string> resume_conflicts(const core::PpoConfig& saved,
                                          const std::map<std::string, std::string>& given,
                                          int obs_dim);

/// What the run the checkpoint holds needs to go on.
struct ResumedAgent {
  core::PpoAgent agent;
  std::string alpha_setting;  ///< as the run was first given it (metadata "alpha_setting")
  /// The checkpoint's metadata (RunSettings::resumed_metadata takes it).
  std::map<std::string, std::string> metadata;
};

/// The checkpoint to resume cannot be read at all (missing, truncated, corrupted, not a
/// checkpoint): unlike a checkpoint of another run, no setting makes it usable. ppos_train
/// exits with kUnreadableCheckpointStatus for it, so that a sweep can set the file aside.
struct UnreadableCheckpoint : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// ppos_train's exit status when the checkpoint given to --resume cannot be read.
inline constexpr int kUnreadableCheckpointStatus = 3;

/// The learner of checkpoint `path`, to go on training `task` with `obs_dim` observations,
/// `act_dim` actions and `num_envs` environments (<= 0: the checkpoint's, whatever it is: a
/// learner fed by blocks of any sizes, whose rollout width is its own). Throws std::runtime_error
/// naming the file when it is another task's, has other dimensions, or when `given` (the PpoConfig
/// keys the user gave, as text) asks for other settings (see resume_conflicts()). A `total_steps`
/// in `given` replaces the checkpoint's budget (with a warning to `log`); `log_name` prefixes the
/// lines.
ResumedAgent resume_agent(const std::string& path, const std::string& task, int obs_dim,
                          int act_dim, int num_envs,
                          const std::map<std::string, std::string>& given, const LogSink& log,
                          const std::string& log_name);

}  // namespace ppos::training
