#pragma once
/// @file
/// Every setting of a PPO/PPORB/PPOS learner, with the paper's values as defaults.

#include <cstdint>
#include <string>
#include <vector>

#include "ppos/core/clip.hpp"
#include "ppos/core/mlp.hpp"

namespace ppos::core {

/// What PpoConfig::total_steps counts.
enum class BudgetUnit {
  kEnvSteps,       ///< environment steps, all environments together (the usual meaning)
  kGradientSteps,  ///< minibatch updates (Tianshou 0.2/0.3's step_per_epoch: the paper's)
};
/// "env_steps" or "gradient_steps".
std::string to_string(BudgetUnit unit);

/// How PpoAgent initialises its networks' weights (orthogonal, biases 0).
enum class WeightInit {
  kScaled,  ///< gains sqrt 2 on hidden layers, 0.01 on the actor's output, 1 on the critic's
  kUnit,    ///< gain 1 on every layer (torch.nn.init.orthogonal_'s default)
};
/// "scaled" or "unit".
std::string to_string(WeightInit init);
/// Parses to_string()'s output; throws std::invalid_argument naming the value otherwise.
WeightInit parse_weight_init(const std::string& text);
/// Parses to_string()'s output; throws std::invalid_argument naming the value otherwise.
BudgetUnit parse_budget_unit(const std::string& text);

/// The one list of PpoConfig's fields: X(type, name, default, codec, doc) per field, in the
/// order to_text() writes them. The struct's members, keys(), set(), to_text() and fields()
/// (the documentation) are all generated from it; a new field is one line here. `codec` names
/// the text parser and printer of the field (ppo_config.cpp). Defaults follow the paper
/// (Tables 2 and 3) where it gives a value, and Tianshou's MuJoCo PPO otherwise.
#define PPOS_CORE_PPO_CONFIG_FIELDS(X)                                                             \
  /* --- objective */                                                                              \
  X(ClipMethod, method, ClipMethod::kPpos, clip_method,                                            \
    "clipping function F of the surrogate: ppo, pporb or ppos")                                    \
  X(double, eps, 0.2, real, "clip range: F(r) = r for 1 - eps < r < 1 + eps (paper: 0.2)")         \
  X(std::string, alpha, "auto", alpha,                                                             \
    "PPORB/PPOS coefficient: auto (0.3333 exp(-0.0048 obs_dim)) or a number; unused by ppo")       \
  X(double, vf_coef, 0.25, real, "weight of the value loss in the total loss (Tianshou)")          \
  X(double, ent_coef, 0.0, real, "weight of the entropy bonus (Tianshou)")                         \
  X(bool, value_clip, false, boolean,                                                              \
    "clip value predictions to the old value +- eps, take the larger error (Tianshou: off)")       \
  /* --- networks */                                                                               \
  X(std::vector<int>, actor_hidden, {128}, sizes,                                                  \
    "hidden layer widths of the actor (policy mean), comma separated; empty: linear (paper: 128)") \
  X(std::vector<int>, critic_hidden, {128}, sizes,                                                 \
    "hidden layer widths of the critic, comma separated; empty: linear (paper: 128)")              \
  X(Activation, activation, Activation::kRelu, activation,                                         \
    "nonlinearity of the hidden layers: relu or tanh (paper: relu)")                               \
  X(double, initial_log_std, -0.5, real,                                                           \
    "initial log standard deviation of every action component (Tianshou)")                         \
  X(bool, action_scaling, true, boolean,                                                           \
    "the policy acts in [-1, 1], mapped onto [low, high]; false: actions clipped to the bounds")   \
  /* --- optimisation */                                                                           \
  X(double, learning_rate, 3e-4, real, "Adam's initial learning rate (paper: 3e-4)")               \
  X(bool, lr_decay, true, boolean, "decay the learning rate linearly to 0 over total_steps")       \
  X(double, max_grad_norm, 0.5, real,                                                              \
    "global gradient-norm clip; <= 0 disables it (Tianshou: 0.5)")                                 \
  X(int, minibatch_size, 128, integer, "samples per gradient step (paper: 128)")                   \
  X(int, repeat, 2, integer, "passes of minibatches over each rollout (paper: 2)")                 \
  X(bool, norm_adv, true, boolean, "normalise advantages to mean 0 and std 1 per minibatch")       \
  X(bool, recompute_adv, true, boolean, "recompute values and advantages before each pass")        \
  /* --- returns */                                                                                \
  X(double, gamma, 0.99, real, "discount factor (paper: 0.99)")                                    \
  X(double, gae_lambda, 0.95, real, "GAE lambda (paper: 0.95)")                                    \
  /* --- data */                                                                                   \
  X(int, num_envs, 8, integer, "environments stepped together (paper: 8)")                         \
  X(int, rollout_steps, 1250, integer,                                                             \
    "steps per environment per update: 8 x 1250 = 10,000 (the paper's 10 episodes)")               \
  X(long, total_steps, 250000, long_integer,                                                       \
    "the budget, in budget_unit (sets the learning-rate schedule and the end of the run)")         \
  X(bool, obs_norm, true, boolean,                                                                 \
    "normalise observations by their running mean and variance (saved in checkpoints)")            \
  X(double, obs_clip, 10.0, real, "clip normalised observations to [-obs_clip, obs_clip]")         \
  X(bool, reward_scale, true, boolean,                                                             \
    "divide rewards by the running std of the discounted return")                                  \
  X(std::uint64_t, seed, 0, unsigned_integer,                                                      \
    "seed of the learner's random stream (initialisation, sampling, minibatch order)")             \
  /* --- added after format 1: at the end, so that older texts keep their order */                 \
  X(BudgetUnit, budget_unit, BudgetUnit::kEnvSteps, budget_unit,                                   \
    "unit of total_steps: env_steps (of all environments together) or gradient_steps "             \
    "(minibatch updates, as the paper's Tianshou 0.2/0.3 trainer counted step_per_epoch)")         \
  X(int, rollout_episodes, 0, integer,                                                             \
    "0: rollouts of rollout_steps per environment; N > 0: update once N episodes have ended, "     \
    "learning from whole episodes (running ones carry over; rollout_steps is then the initial "    \
    "capacity per environment)")                                                                   \
  /* --- added for the paper's trainer (Tianshou 0.3.0, docs/reproduction.md): the defaults        \
     keep every earlier configuration's numbers */                                                 \
  X(WeightInit, weight_init, WeightInit::kScaled, weight_init,                                     \
    "orthogonal initialisation gains: scaled (hidden sqrt 2, actor output 0.01, critic output "    \
    "1: Tianshou's MuJoCo PPO) or unit (1 everywhere: Tianshou 0.3 test_ppo.py); biases 0")        \
  X(bool, mean_squash, false, boolean,                                                             \
    "policy mean = high * tanh(network output) per action (Tianshou 0.3 ActorProb); needs "        \
    "action_scaling false")                                                                        \
  X(bool, clip_actions, true, boolean,                                                             \
    "with action_scaling false: clip the sampled actions to the bounds before sending them; "      \
    "false: send the raw samples (the simulator's clamp_actions decides, as Gym's MuJoCo does)")   \
  X(bool, rew_norm, false, boolean,                                                                \
    "Tianshou 0.3's reward_normalization: standardise each batch's rewards before GAE, its "       \
    "returns after, and its advantages (returns - V) over the whole batch")                        \
  X(bool, merge_last_minibatch, false, boolean,                                                    \
    "merge a short last minibatch into the one before it (Tianshou's split(merge_last=True))")     \
  X(bool, bootstrap_truncated, true, boolean,                                                      \
    "bootstrap the value of time-limit ends; false: treat them as terminal (Gym's TimeLimit "      \
    "done under Tianshou 0.3)")

/// One field of PpoConfig as the documentation shows it.
struct PpoConfigField {
  std::string name;           ///< key of set() and to_text()
  std::string default_value;  ///< the default as to_text() writes it
  std::string doc;            ///< one line: what it is, its unit or choices, its source
};

/// Settings of a PpoAgent: one member per line of PPOS_CORE_PPO_CONFIG_FIELDS (read it there,
/// with its default and documentation).
struct PpoConfig {
#define PPOS_CORE_PPO_CONFIG_MEMBER(type, name, default_value, codec, doc) \
  type name = default_value;
  PPOS_CORE_PPO_CONFIG_FIELDS(PPOS_CORE_PPO_CONFIG_MEMBER)
#undef PPOS_CORE_PPO_CONFIG_MEMBER

  /// Throws std::invalid_argument naming the first field with an invalid value (out of its
  /// range, or above the bounds below), or two fields that do not go together.
  void validate() const;
  /// alpha as a number for observations of `obs_dim` values.
  double resolved_alpha(int obs_dim) const;
  /// Upper bounds that validate() enforces (see there).
  static constexpr long kMaxHiddenLayers = 64;
  static constexpr long kMaxLayerWidth = 65536;
  static constexpr long kMaxEnvs = 65536;
  static constexpr long kMaxRolloutSamples = 1L << 24;
  static constexpr long kMaxRepeat = 10000;

  /// Gradient steps of one pass over `samples` (minibatch_size each; a short last one counts
  /// as one, or not at all with merge_last_minibatch).
  long minibatches_per_pass(long samples) const;
  /// Number of updates the budget allows (the learning-rate schedule's horizon), for
  /// fixed-length rollouts; 0 with rollout_episodes > 0, where it is not known in advance (the
  /// learning rate then decays with the budget used: initial * (1 - used / total_steps)).
  long total_updates() const;

  /// `key = value` lines, one per field, in the table's order (stored in checkpoints and bags).
  std::string to_text() const;
  /// The canonical text of field `key` (its line of to_text(), after " = "); throws as set()
  /// for an unknown key.
  std::string text_of(const std::string& key) const;
  /// Sets one field from text; throws std::invalid_argument naming a bad value, or an unknown
  /// key together with the closest known one ("unknown config field 'learnig_rate' (did you
  /// mean 'learning_rate'?)").
  void set(const std::string& key, const std::string& value);
  /// Parses to_text() output (blank lines and '#' comments allowed).
  static PpoConfig from_text(const std::string& text);
  /// The names of every field, as set() accepts them, in the table's order.
  static std::vector<std::string> keys();
  /// The known key nearest to `key` by edit distance (Levenshtein: insertions, deletions and
  /// substitutions of one character); the first in the table's order among equally near ones.
  static std::string closest_key(const std::string& key);
  /// Every field with its default and one-line documentation, in the table's order.
  static std::vector<PpoConfigField> fields();
};

}  // namespace ppos::core
