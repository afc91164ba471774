#include "ppos/render/checkpoint_rollout.hpp"

#include <cctype>
#include <stdexcept>

#include "ppos/core/checkpoint.hpp"
#include "ppos/core/deterministic_policy.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ppos/evaluation/policy_evaluator.hpp"

namespace ppos::render {

namespace {

/// 250000 -> "250,000".
std::string with_thousands(long n) {
  std::string digits = std::to_string(n), out;
  for (std::size_t k = 0; k < digits.size(); ++k) {
    if (k > 0 && (digits.size() - k) % 3 == 0) out += ',';
    out += digits[k];
  }
  return out;
}

}  // namespace

std::vector<RecordedEpisode> roll_out_checkpoint(const std::string& checkpoint,
                                                 const std::string& task, int episodes,
                                                 std::uint64_t seed, const std::string& model_dir) {
  envs::task_model_path(task, model_dir);  // unknown task: std::invalid_argument with the names
  if (episodes < 1) {
    throw std::invalid_argument("roll_out_checkpoint: episodes must be >= 1, got " +
                                std::to_string(episodes));
  }
  const core::LoadedCheckpoint loaded = core::load_checkpoint(checkpoint);
  const auto trained_on = loaded.metadata.find("task");
  if (trained_on != loaded.metadata.end() && trained_on->second != task) {
    throw std::runtime_error("checkpoint '" + checkpoint + "' was trained on " +
                             trained_on->second + ", not " + task);
  }
  core::DeterministicPolicy policy(loaded.agent);
  // Who the policy is: its method, seed and training, as the label and detail of its panels.
  std::string method = core::to_string(loaded.agent.config().method);
  for (char& c : method) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const std::string detail = "seed " + std::to_string(loaded.agent.config().seed) + ", " +
                             with_thousands(loaded.agent.env_steps()) + " training steps";
  std::vector<RecordedEpisode> out;
  for (int k = 0; k < episodes; ++k) {
    evaluation::PolicyEvaluator evaluator(task, 1, 1, seed + static_cast<std::uint64_t>(k),
                                          model_dir);
    RecordedEpisode episode;
    episode.task = task;
    episode.label = method;
    episode.detail = detail + (episodes > 1 ? ", episode " + std::to_string(k) : "");
    try {
      evaluator.evaluate(policy, [&](int, const envs::Task& t, const double*, const double*,
                                     double reward, bool terminated, bool truncated) {
        // On the last step the pool has reset the environment already: that state is not ours.
        if (terminated || truncated) return;
        episode.qpos.emplace_back(t.data()->qpos, t.data()->qpos + t.model()->nq);
        episode.qvel.emplace_back(t.data()->qvel, t.data()->qvel + t.model()->nv);
        episode.rewards.push_back(reward);
      });
    } catch (const std::invalid_argument& e) {  // the policy's dimensions are another task's
      throw std::runtime_error("checkpoint '" + checkpoint + "': " + e.what());
    }
    out.push_back(std::move(episode));
  }
  return out;
}

}  // namespace ppos::render
