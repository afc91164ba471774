#include "ppos/core/ppo_agent.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#include "ppos/core/gae.hpp"

namespace ppos::core {

namespace {

constexpr double kSqrt2 = 1.4142135623730950488;

// Templates, so that a Vector is checked in place (a `const Matrix&` would copy it).
template <typename Derived>
void require_shape(const char* what, const Eigen::MatrixBase<Derived>& m, Eigen::Index rows,
                   Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) {
    throw std::invalid_argument(std::string("PpoAgent: ") + what + " is " +
                                std::to_string(m.rows()) + "x" + std::to_string(m.cols()) +
                                ", expected " + std::to_string(rows) + "x" + std::to_string(cols));
  }
}

template <typename Derived>
void require_finite(const char* what, const Eigen::MatrixBase<Derived>& m) {
  if (!m.allFinite()) {
    Eigen::Index row = 0, col = 0;
    for (col = 0; col < m.cols(); ++col)
      for (row = 0; row < m.rows(); ++row)
        if (!std::isfinite(m(row, col))) {
          throw std::invalid_argument(std::string("PpoAgent: ") + what +
                                      " has a non-finite value at [" + std::to_string(row) + ", " +
                                      std::to_string(col) + "]");
        }
  }
}

std::vector<double> layer_gains(WeightInit init, std::size_t hidden_layers, double output_gain) {
  if (init == WeightInit::kUnit) return std::vector<double>(hidden_layers + 1, 1.0);
  std::vector<double> gains(hidden_layers, kSqrt2);
  gains.push_back(output_gain);
  return gains;
}

}  // namespace

void LearnerConstants::validate() const {
  const auto require = [](bool ok, const std::string& what, double value) {
    if (!ok) {
      std::ostringstream text;
      text.precision(17);
      text << "learner constant " << what << " is " << value;
      throw std::invalid_argument(text.str());
    }
  };
  require(obs_norm_epsilon > 0.0 && std::isfinite(obs_norm_epsilon), "obs_norm_epsilon",
          obs_norm_epsilon);
  require(reward_scale_epsilon > 0.0 && std::isfinite(reward_scale_epsilon), "reward_scale_epsilon",
          reward_scale_epsilon);
  require(adam.beta1 >= 0.0 && adam.beta1 < 1.0, "adam beta1 (expected in [0, 1))", adam.beta1);
  require(adam.beta2 >= 0.0 && adam.beta2 < 1.0, "adam beta2 (expected in [0, 1))", adam.beta2);
  require(adam.epsilon > 0.0 && std::isfinite(adam.epsilon), "adam epsilon", adam.epsilon);
}

PpoAgent::PpoAgent(const PpoConfig& config, int obs_dim, int act_dim, const Vector& action_low,
                   const Vector& action_high, const LearnerConstants& constants)
    : config_(config),
      obs_dim_(obs_dim),
      act_dim_(act_dim),
      action_low_(action_low),
      action_high_(action_high),
      constants_(constants),
      rng_(config.seed),
      learning_rate_(config.learning_rate) {
  config_.validate();
  constants_.validate();
  if (obs_dim <= 0 || act_dim <= 0) {
    throw std::invalid_argument("PpoAgent: obs_dim and act_dim must be positive, got " +
                                std::to_string(obs_dim) + " and " + std::to_string(act_dim));
  }
  if (action_low.size() != act_dim || action_high.size() != act_dim) {
    throw std::invalid_argument(
        "PpoAgent: action bounds have " + std::to_string(action_low.size()) + "/" +
        std::to_string(action_high.size()) + " values, expected " + std::to_string(act_dim));
  }
  if (!action_low.allFinite() || !action_high.allFinite() ||
      (action_high.array() <= action_low.array()).any()) {
    throw std::invalid_argument("PpoAgent: action bounds must be finite with low < high");
  }
  loss_settings_.clip = {config_.method, config_.eps, config_.resolved_alpha(obs_dim)};
  loss_settings_.vf_coef = config_.vf_coef;
  loss_settings_.ent_coef = config_.ent_coef;
  loss_settings_.value_clip = config_.value_clip;

  Mlp actor(obs_dim, config_.actor_hidden, act_dim, config_.activation);
  actor.init_orthogonal(rng_, layer_gains(config_.weight_init, config_.actor_hidden.size(), 0.01));
  policy_ = GaussianPolicy(std::move(actor), config_.initial_log_std,
                           config_.mean_squash ? action_high_.cwiseAbs() : Vector());
  critic_ = Mlp(obs_dim, config_.critic_hidden, 1, config_.activation);
  critic_.init_orthogonal(rng_,
                          layer_gains(config_.weight_init, config_.critic_hidden.size(), 1.0));
  adam_ = Adam({policy_.mean_net().num_params(), act_dim, critic_.num_params()}, constants_.adam);
  obs_norm_ = ObservationNormalizer(obs_dim, config_.obs_norm, config_.obs_clip,
                                    constants_.obs_norm_epsilon);
  reward_scaler_ = RewardScaler(config_.num_envs, config_.gamma, config_.reward_scale,
                                constants_.reward_scale_epsilon);
  if (by_episodes()) {
    // rollout_steps per environment is the caches' starting capacity; they grow as needed.
    episodes_ = EpisodeRolloutBuffer(config_.num_envs, obs_dim, act_dim, config_.rollout_steps);
    episode_batch_ = RolloutBuffer(config_.rollout_steps * config_.num_envs, 1, obs_dim, act_dim);
  } else {
    buffer_ = RolloutBuffer(config_.rollout_steps, config_.num_envs, obs_dim, act_dim);
  }
  half_range_ = 0.5 * (action_high_ - action_low_).array();
  blocks_.emplace_back(config_.num_envs, 0, obs_dim);  // block 0: the lockstep stream
}

PpoAgent::Block::Block(int n, int slot, int obs_dim)
    : num_envs(n),
      first_slot(slot),
      obs(obs_dim, n),
      next_obs(obs_dim, n),
      bootstrap_obs(obs_dim, n),
      done(n),
      scaled_rewards(n),
      terminated(n),
      truncated(n) {}

void PpoAgent::to_env_actions(const Matrix& policy_actions, Matrix& env_actions) const {
  if (config_.action_scaling) {
    // [-1, 1] -> [low, high], after clipping to [-1, 1].
    env_actions =
        ((policy_actions.array().cwiseMax(-1.0).cwiseMin(1.0) + 1.0).colwise() * half_range_)
            .colwise() +
        action_low_.array();
  } else if (config_.clip_actions) {
    const Eigen::Index n = policy_actions.cols();
    env_actions =
        policy_actions.cwiseMax(action_low_.replicate(1, n)).cwiseMin(action_high_.replicate(1, n));
  } else {
    env_actions = policy_actions;  // the raw samples: the environment decides what it clamps
  }
}

void PpoAgent::sample_actions(const Matrix& obs, Matrix& mean, MlpCache& cache,
                              PolicyScratch& scratch, Matrix& sampled, Vector& log_prob,
                              Matrix& env_actions) {
  policy_.mean(obs, mean, cache);
  policy_.sample(mean, rng_, sampled, scratch);
  policy_.log_prob(mean, sampled, log_prob, scratch);
  to_env_actions(sampled, env_actions);
}

void PpoAgent::check_step(const Vector& rewards, const Vector& terminated, const Vector& truncated,
                          const Matrix& raw_next_obs, const Matrix& raw_final_obs, int n,
                          Vector& done) const {
  require_shape("rewards", rewards, n, 1);
  require_shape("terminated", terminated, n, 1);
  require_shape("truncated", truncated, n, 1);
  require_shape("next observation", raw_next_obs, obs_dim_, n);
  require_shape("final observation", raw_final_obs, obs_dim_, n);
  require_finite("rewards", rewards);
  require_finite("next observation", raw_next_obs);
  for (int i = 0; i < n; ++i) {
    done(i) = (terminated(i) > 0.5 || truncated(i) > 0.5) ? 1.0 : 0.0;
    if (done(i) > 0.5 && !raw_final_obs.col(i).allFinite()) {
      throw std::invalid_argument("PpoAgent: final observation of env " + std::to_string(i) +
                                  " is not finite");
    }
  }
}

void PpoAgent::normalize_step(const Matrix& raw_next_obs, const Matrix& raw_final_obs,
                              const Vector& done, Matrix& next_obs, Matrix& bootstrap_obs) {
  obs_norm_.update(raw_next_obs);
  obs_norm_.normalize(raw_next_obs, next_obs);
  bootstrap_obs = next_obs;
  for (Eigen::Index i = 0; i < done.size(); ++i) {
    if (done(i) > 0.5) obs_norm_.normalize(raw_final_obs.col(i), bootstrap_obs.col(i));
  }
}

const PpoAgent::Block& PpoAgent::block_at(int block) const {
  if (block < 0 || block >= num_blocks()) {
    throw std::out_of_range("PpoAgent: no block " + std::to_string(block) + " (" +
                            std::to_string(num_blocks()) + " blocks)");
  }
  return blocks_[static_cast<std::size_t>(block)];
}

PpoAgent::Block& PpoAgent::block_at(int block) {
  return const_cast<Block&>(static_cast<const PpoAgent&>(*this).block_at(block));
}

int PpoAgent::add_block(int num_envs) {
  if (num_envs < 1) {
    throw std::invalid_argument("PpoAgent::add_block: a block of " + std::to_string(num_envs) +
                                " environments");
  }
  if (by_episodes()) {
    throw std::invalid_argument(
        "PpoAgent::add_block: blocks need fixed-length rollouts (rollout_episodes is " +
        std::to_string(config_.rollout_episodes) + ")");
  }
  const long target = static_cast<long>(config_.rollout_steps) * config_.num_envs;
  const long slots = (multi_block() ? samples_.num_slots() : 0) + static_cast<long>(num_envs);
  if (slots > target) {
    throw std::invalid_argument("PpoAgent::add_block: " + std::to_string(slots) +
                                " environments in blocks, more than the " + std::to_string(target) +
                                " samples of a rollout");
  }
  if (!multi_block()) {
    if (blocks_.front().has_obs) {
      throw std::logic_error("PpoAgent::add_block: block 0's stream has started (reset(0, obs))");
    }
    // The sample-count rollout and its one-environment batch replace the lockstep buffer, and
    // the added blocks block 0; its running returns belong to no block.
    buffer_ = RolloutBuffer();
    samples_ = SampleRolloutBuffer(target, obs_dim_, act_dim_, config_.rollout_steps);
    episode_batch_ = RolloutBuffer(static_cast<int>(target), 1, obs_dim_, act_dim_);
    reward_scaler_.discounted_returns().resize(0);
    blocks_.clear();
    sample_rollout_ = true;
  }
  const int first_slot = samples_.add_slots(num_envs);
  if (reward_scaler_.add_envs(num_envs) != first_slot) {
    throw std::logic_error("PpoAgent::add_block: slots and running returns disagree");
  }
  blocks_.emplace_back(num_envs, first_slot, obs_dim_);
  return num_blocks() - 1;
}

void PpoAgent::cut(const Block& b) {
  if (multi_block()) {
    samples_.cut(b.first_slot, b.num_envs);
  } else if (by_episodes()) {
    episodes_.truncate_last();
  } else {
    buffer_.truncate_last();
  }
  reward_scaler_.discounted_returns().segment(b.first_slot, b.num_envs).setZero();
}

void PpoAgent::reset(int block, const Matrix& raw_obs) {
  Block& b = block_at(block);
  require_shape("reset observation", raw_obs, obs_dim_, b.num_envs);
  require_finite("reset observation", raw_obs);
  obs_norm_.update(raw_obs);
  obs_norm_.normalize(raw_obs, b.obs);
  // The block's episodes in progress end here as far as the learner is concerned.
  cut(b);
  b.has_obs = true;
  b.pending = false;
}

const Matrix& PpoAgent::act(int block) {
  Block& b = block_at(block);
  if (!b.has_obs) {
    throw std::logic_error("PpoAgent::act: call reset(" + std::to_string(block) +
                           ", obs) with block " + std::to_string(block) + "'s first observations");
  }
  if (b.pending) {
    throw std::logic_error("PpoAgent::act: block " + std::to_string(block) +
                           "'s previous actions await observe()");
  }
  if (ready_to_update()) {
    throw std::logic_error("PpoAgent::act: the rollout is complete; call update()");
  }
  sample_actions(b.obs, b.mean, b.act_cache, b.policy_scratch, b.sampled_actions,
                 b.sampled_log_prob, b.env_actions);
  b.pending = true;
  return b.env_actions;
}

void PpoAgent::observe(int block, const Vector& rewards, const Vector& terminated,
                       const Vector& truncated, const Matrix& raw_next_obs,
                       const Matrix& raw_final_obs) {
  Block& b = block_at(block);
  if (!b.pending) {
    throw std::logic_error("PpoAgent::observe: no actions of block " + std::to_string(block) +
                           " are pending; call act(" + std::to_string(block) + ")");
  }
  const int n = b.num_envs;
  check_step(rewards, terminated, truncated, raw_next_obs, raw_final_obs, n, b.done);
  // Nothing above changed the learner; from here on the step is stored.
  normalize_step(raw_next_obs, raw_final_obs, b.done, b.next_obs, b.bootstrap_obs);
  b.scaled_rewards = rewards;
  reward_scaler_.scale(b.first_slot, b.scaled_rewards, b.done);
  b.terminated = terminated.cwiseMin(1.0);
  b.truncated = truncated.cwiseMin(1.0);
  if (multi_block()) {
    samples_.add(b.first_slot, b.obs, b.sampled_actions, b.sampled_log_prob, b.scaled_rewards,
                 b.terminated, b.truncated, b.bootstrap_obs);
  } else if (by_episodes()) {
    episodes_.add(b.obs, b.sampled_actions, b.sampled_log_prob, b.scaled_rewards, b.terminated,
                  b.truncated, b.bootstrap_obs);
  } else {
    buffer_.add(b.obs, b.sampled_actions, b.sampled_log_prob, b.scaled_rewards, b.terminated,
                b.truncated, b.bootstrap_obs);
  }
  b.obs.swap(b.next_obs);
  b.pending = false;
  env_steps_ += n;
}

void PpoAgent::drop(int block) {
  Block& b = block_at(block);
  cut(b);
  b.has_obs = false;
  b.pending = false;
}

void PpoAgent::set_update_threads(int threads) {
  if (threads < 1) {
    throw std::invalid_argument("PpoAgent::set_update_threads: threads must be >= 1, got " +
                                std::to_string(threads));
  }
  if (threads != update_team_.size()) update_team_ = ThreadTeam(threads);
}

void PpoAgent::critic_values(const ConstMatrixRef& obs, Matrix& values) {
  const Eigen::Index samples = obs.cols();
  values.resize(1, samples);
  const int pieces = static_cast<int>((samples + kValueChunkSamples - 1) / kValueChunkSamples);
  if (static_cast<int>(value_caches_.size()) < pieces) value_caches_.resize(pieces);
  update_team_.run(pieces, [&](int p) {
    const Eigen::Index begin = static_cast<Eigen::Index>(p) * kValueChunkSamples;
    const Eigen::Index count = std::min<Eigen::Index>(kValueChunkSamples, samples - begin);
    critic_.forward_into(obs.middleCols(begin, count), values.middleCols(begin, count),
                         value_caches_[static_cast<std::size_t>(p)]);
  });
}

void PpoAgent::compute_advantages(Vector& values, Vector& advantages, Vector& returns) {
  // A batch of whole episodes is one environment's stream: every episode ends in a terminated or
  // truncated step, so GAE over it is GAE per episode.
  const RolloutBuffer& batch = learner_batch();
  const Eigen::Index samples = batch.num_samples();
  Matrix v, next_v;  // [1 x samples]: the same order as the buffer's samples
  critic_values(batch.obs().leftCols(samples), v);
  critic_values(batch.next_obs().leftCols(samples), next_v);
  values = v.transpose();
  BatchTargetRules rules;
  rules.rew_norm = config_.rew_norm;
  rules.bootstrap_truncated = config_.bootstrap_truncated;
  compute_batch_targets(rules, batch.rewards().head(samples), values,
                        ConstVectorMap(next_v.data(), samples), batch.terminated().head(samples),
                        batch.truncated().head(samples), batch.num_envs(), config_.gamma,
                        config_.gae_lambda, advantages, returns);
}

void PpoAgent::gather(const std::vector<Eigen::Index>& index, std::size_t begin, std::size_t end,
                      const Vector& advantages, const Vector& returns, const Vector& values) {
  const Eigen::Index b = static_cast<Eigen::Index>(end - begin);
  minibatch_.obs.resize(obs_dim_, b);
  minibatch_.actions.resize(act_dim_, b);
  minibatch_.old_log_prob.resize(b);
  minibatch_.advantages.resize(b);
  minibatch_.returns.resize(b);
  minibatch_.old_values.resize(b);
  const RolloutBuffer& batch = learner_batch();
  for (Eigen::Index k = 0; k < b; ++k) {
    const Eigen::Index j = index[begin + static_cast<std::size_t>(k)];
    minibatch_.obs.col(k) = batch.obs().col(j);
    minibatch_.actions.col(k) = batch.actions().col(j);
    minibatch_.old_log_prob(k) = batch.log_prob()(j);
    minibatch_.advantages(k) = advantages(j);
    minibatch_.returns(k) = returns(j);
    minibatch_.old_values(k) = values(j);
  }
  if (config_.norm_adv && b > 1) normalize_advantages(minibatch_.advantages);
}

UpdateStats PpoAgent::update() {
  if (learnable_samples() == 0) throw std::logic_error("PpoAgent::update: the rollout is empty");
  if (!multi_block() && blocks_.front().pending) {
    throw std::logic_error("PpoAgent::update: actions await observe()");
  }
  if (by_episodes()) episodes_.take_finished(episode_batch_);
  if (multi_block()) samples_.take(episode_batch_);
  const std::size_t samples = static_cast<std::size_t>(learner_batch().num_samples());
  UpdateStats stats;
  stats.update_index = updates_ + 1;
  stats.samples = static_cast<long>(samples);
  stats.learning_rate = learning_rate_;

  Vector values, advantages, returns;
  compute_advantages(values, advantages, returns);
  {
    const double var_returns = (returns.array() - returns.mean()).square().mean();
    const Vector residual = returns - values;
    const double var_residual = (residual.array() - residual.mean()).square().mean();
    stats.explained_variance = var_returns > 0.0 ? 1.0 - var_residual / var_returns : 0.0;
  }

  std::vector<Eigen::Index> index(samples);
  const std::size_t batch = static_cast<std::size_t>(config_.minibatch_size);
  std::vector<Vector*> params{&policy_.mean_net().params(), &policy_.log_std(), &critic_.params()};
  std::vector<Vector*> grads{&grads_.actor, &grads_.log_std, &grads_.critic};
  std::vector<const Vector*> const_grads(grads.begin(), grads.end());

  for (int pass = 0; pass < config_.repeat; ++pass) {
    if (pass > 0 && config_.recompute_adv) compute_advantages(values, advantages, returns);
    std::iota(index.begin(), index.end(), Eigen::Index{0});
    for (std::size_t k = samples; k > 1; --k) {  // Fisher-Yates
      std::swap(index[k - 1], index[rng_.uniform_index(k)]);
    }
    // Tianshou's split(merge_last=True): the short last minibatch joins the one before it.
    const bool merge = config_.merge_last_minibatch && samples % batch != 0;
    for (std::size_t begin = 0, end = 0; begin < samples; begin = end) {
      end = merge && begin + 2 * batch >= samples ? samples : std::min(samples, begin + batch);
      gather(index, begin, end, advantages, returns, values);
      const LossTerms terms = ppo_loss(policy_, critic_, loss_settings_, minibatch_, &grads_,
                                       workspace_, &update_team_);
      stats.grad_norm += clip_grad_norm(grads, config_.max_grad_norm);
      adam_.step(params, const_grads, learning_rate_);
      stats.policy_loss += terms.policy_loss;
      stats.value_loss += terms.value_loss;
      stats.approx_kl += terms.approx_kl;
      stats.clip_fraction += terms.clip_fraction;
      stats.max_ratio_deviation = std::max(stats.max_ratio_deviation, terms.max_ratio_deviation);
      ++stats.minibatches;
    }
  }
  const double m = stats.minibatches;
  stats.policy_loss /= m;
  stats.value_loss /= m;
  stats.approx_kl /= m;
  stats.clip_fraction /= m;
  stats.grad_norm /= m;
  stats.entropy = policy_.entropy();

  buffer_.clear();
  episode_batch_.clear();
  ++updates_;
  stats.env_steps = env_steps_;
  stats.gradient_steps = gradient_steps();
  if (config_.lr_decay && by_episodes()) {
    // Updates of whole episodes differ in size: the schedule follows the budget itself.
    const double left =
        1.0 - static_cast<double>(budget_used()) / static_cast<double>(config_.total_steps);
    learning_rate_ = config_.learning_rate * std::max(0.0, left);
  } else if (config_.lr_decay) {
    learning_rate_ = linear_decay(config_.learning_rate, updates_, config_.total_updates());
  }
  return stats;
}

long PpoAgent::budget_used() const {
  return config_.budget_unit == BudgetUnit::kGradientSteps ? gradient_steps() : env_steps_;
}

void PpoAgent::set_total_steps(long total_steps) {
  PpoConfig changed = config_;
  changed.total_steps = total_steps;
  changed.validate();
  config_ = changed;
}

// The layout is the checkpoint payload documented in checkpoint.hpp (format version 2).
void PpoAgent::serialize(BinaryWriter& out) const {
  out.str(config_.to_text());
  out.i64(obs_dim_);
  out.i64(act_dim_);
  out.vec(action_low_);
  out.vec(action_high_);
  out.f64(constants_.obs_norm_epsilon);
  out.f64(constants_.reward_scale_epsilon);
  out.f64(constants_.adam.beta1);
  out.f64(constants_.adam.beta2);
  out.f64(constants_.adam.epsilon);
  out.vec(policy_.mean_net().params());
  out.vec(policy_.log_std());
  out.vec(critic_.params());
  out.f64(obs_norm_.stats().count());
  out.vec(obs_norm_.stats().mean());
  out.vec(obs_norm_.stats().var());
  out.f64(reward_scaler_.stats().count());
  out.vec(reward_scaler_.stats().mean());
  out.vec(reward_scaler_.stats().var());
  // With blocks the running returns are per slot, and every block restarts them at its reset.
  if (multi_block()) {
    out.vec(Vector::Zero(config_.num_envs));
  } else {
    out.vec(reward_scaler_.discounted_returns());
  }
  out.i64(adam_.step_count());
  for (std::size_t k = 0; k < adam_.first_moments().size(); ++k) {
    out.vec(adam_.first_moments()[k]);
    out.vec(adam_.second_moments()[k]);
  }
  out.i64(env_steps_);
  out.i64(updates_);
  out.f64(learning_rate_);
  for (std::uint64_t word : rng_.state().s) out.u64(word);
  out.u8(rng_.state().has_spare_normal ? 1 : 0);
  out.f64(rng_.state().spare_normal);
}

PpoAgent PpoAgent::deserialize(BinaryReader& in, std::uint32_t format_version) {
  const auto fail = [&](const std::string& what) {
    return std::runtime_error(in.source() + ": " + what);
  };
  PpoConfig config;
  try {
    config = PpoConfig::from_text(in.str());
  } catch (const std::invalid_argument& e) {
    throw fail(std::string("bad configuration: ") + e.what());
  }
  const std::int64_t obs_dim = in.i64();
  const std::int64_t act_dim = in.i64();
  if (obs_dim <= 0 || obs_dim > 1000000 || act_dim <= 0 || act_dim > 1000000) {
    throw fail("implausible dimensions obs_dim=" + std::to_string(obs_dim) +
               " act_dim=" + std::to_string(act_dim));
  }
  const Vector low = in.vec(act_dim, "action_low");
  const Vector high = in.vec(act_dim, "action_high");
  LearnerConstants constants;  // version 1 did not store them: its code used these defaults
  if (format_version >= 2) {
    constants.obs_norm_epsilon = in.f64();
    constants.reward_scale_epsilon = in.f64();
    constants.adam.beta1 = in.f64();
    constants.adam.beta2 = in.f64();
    constants.adam.epsilon = in.f64();
  }
  // The rollout buffers are not in the file: a checkpoint may not ask for more than
  // kMaxRestoredRolloutBytes of them (train such a learner anew, not from a file).
  const std::int64_t rollout_bytes = static_cast<std::int64_t>(config.num_envs) *
                                     config.rollout_steps * (2 * obs_dim + act_dim + 6) * 8;
  if (rollout_bytes > kMaxRestoredRolloutBytes) {
    throw fail("the configuration asks for rollout buffers of " + std::to_string(rollout_bytes) +
               " bytes, more than the " + std::to_string(kMaxRestoredRolloutBytes) +
               " a checkpoint may ask for");
  }
  // The configuration sizes the networks: check that the file holds them before building
  // them, so that a crafted file of a few bytes cannot ask for gigabytes. Each network's
  // parameters and Adam's two moments of them follow, 8 bytes each.
  const std::int64_t actor_params = Mlp::parameter_count(
      static_cast<int>(obs_dim), config.actor_hidden, static_cast<int>(act_dim));
  const std::int64_t critic_params =
      Mlp::parameter_count(static_cast<int>(obs_dim), config.critic_hidden, 1);
  const std::int64_t needed = 3 * 8 * (actor_params + act_dim + critic_params) + 8 * 2 * obs_dim;
  if (static_cast<std::uint64_t>(needed) > in.remaining()) {
    throw fail("the configuration asks for networks of " + std::to_string(actor_params) + " and " +
               std::to_string(critic_params) + " parameters (" + std::to_string(needed) +
               " bytes with their optimiser state), the file holds " +
               std::to_string(in.remaining()) + " more bytes");
  }
  PpoAgent agent = [&] {
    try {
      return PpoAgent(config, static_cast<int>(obs_dim), static_cast<int>(act_dim), low, high,
                      constants);
    } catch (const std::invalid_argument& e) {
      throw fail(e.what());
    }
  }();
  agent.policy_.mean_net().params() =
      in.vec(agent.policy_.mean_net().num_params(), "actor parameters");
  agent.policy_.log_std() = in.vec(act_dim, "log_std");
  agent.critic_.params() = in.vec(agent.critic_.num_params(), "critic parameters");
  if (!agent.policy_.mean_net().params().allFinite() || !agent.policy_.log_std().allFinite() ||
      !agent.critic_.params().allFinite()) {
    throw fail("network parameters are not finite");
  }
  try {
    const double obs_count = in.f64();
    const Vector obs_mean = in.vec(obs_dim, "observation mean");
    const Vector obs_var = in.vec(obs_dim, "observation variance");
    agent.obs_norm_.stats().set(obs_count, obs_mean, obs_var);
    const double ret_count = in.f64();
    const Vector ret_mean = in.vec(1, "return mean");
    const Vector ret_var = in.vec(1, "return variance");
    agent.reward_scaler_.stats().set(ret_count, ret_mean, ret_var);
  } catch (const std::invalid_argument& e) {
    throw fail(e.what());
  }
  agent.reward_scaler_.discounted_returns() = in.vec(config.num_envs, "discounted returns");
  const std::int64_t t = in.i64();
  std::vector<Vector> m, v;
  const std::vector<Eigen::Index> sizes{agent.policy_.mean_net().num_params(), act_dim,
                                        agent.critic_.num_params()};
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    m.push_back(in.vec(sizes[k], "Adam first moment " + std::to_string(k)));
    v.push_back(in.vec(sizes[k], "Adam second moment " + std::to_string(k)));
  }
  if (t < 0) throw fail("negative Adam step count");
  agent.adam_.set_state(static_cast<long>(t), std::move(m), std::move(v));
  agent.env_steps_ = static_cast<long>(in.i64());
  agent.updates_ = static_cast<long>(in.i64());
  agent.learning_rate_ = in.f64();
  if (agent.env_steps_ < 0 || agent.updates_ < 0 || !(agent.learning_rate_ >= 0.0)) {
    throw fail("negative counters or learning rate");
  }
  Rng::State state;
  for (auto& word : state.s) word = in.u64();
  state.has_spare_normal = in.u8() != 0;
  state.spare_normal = in.f64();
  agent.rng_.set_state(state);
  return agent;
}

}  // namespace ppos::core
