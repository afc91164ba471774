#pragma once
/// @file
/// Every setting of a PPO/PPORB/PPOS learner, with the paper's values as defaults.

#include <string>
#include <vector>

#include "ppos/core/clip.hpp"
#include "ppos/core/mlp.hpp"

namespace ppos::core {

/// Settings of a PpoAgent. Defaults follow the paper (Tables 2 and 3) where it gives a value,
/// and Tianshou's MuJoCo PPO otherwise (noted per field).
struct PpoConfig {
  // --- objective
  ClipMethod method = ClipMethod::kPpos;
  double eps = 0.2;            ///< clip range
  std::string alpha = "auto";  ///< "auto" (alpha_auto(obs_dim)) or a number
  double vf_coef = 0.25;       ///< value-loss weight (Tianshou)
  double ent_coef = 0.0;       ///< entropy bonus weight (Tianshou)
  bool value_clip = false;     ///< clip value predictions to old +- eps (Tianshou default: off)

  // --- networks
  std::vector<int> actor_hidden{128};
  std::vector<int> critic_hidden{128};
  Activation activation = Activation::kRelu;
  double initial_log_std = -0.5;  ///< Tianshou
  bool action_scaling = true;     ///< policy acts in [-1, 1], mapped onto [low, high]

  // --- optimisation
  double learning_rate = 3e-4;
  bool lr_decay = true;        ///< linear decay to 0 over total_steps (Tianshou)
  double max_grad_norm = 0.5;  ///< global gradient-norm clip, <= 0 disables (Tianshou)
  int minibatch_size = 128;
  int repeat = 2;             ///< passes over each rollout
  bool norm_adv = true;       ///< normalise advantages per minibatch
  bool recompute_adv = true;  ///< recompute values and advantages before each pass

  // --- returns
  double gamma = 0.99;
  double gae_lambda = 0.95;

  // --- data
  int num_envs = 8;
  int rollout_steps =
      1250;  ///< steps per environment per update: 8 x 1250 = 10,000 (the paper's 10 episodes)
  long total_steps = 250000;  ///< environment-step budget (sets the learning-rate schedule)
  bool obs_norm = true;
  double obs_clip = 10.0;
  bool reward_scale = true;

  std::uint64_t seed = 0;

  /// Throws std::invalid_argument naming the first field with an invalid value.
  void validate() const;
  /// alpha as a number for observations of `obs_dim` values.
  double resolved_alpha(int obs_dim) const;
  /// Number of updates the budget allows (the learning-rate schedule's horizon).
  long total_updates() const;

  /// `key = value` lines, one per field, in a fixed order (stored in checkpoints).
  std::string to_text() const;
  /// Sets one field from text; throws std::invalid_argument naming an unknown key or bad value.
  void set(const std::string& key, const std::string& value);
  /// Parses to_text() output (blank lines and '#' comments allowed).
  static PpoConfig from_text(const std::string& text);
  /// The names of every field, as set() accepts them.
  static std::vector<std::string> keys();
};

}  // namespace ppos::core
