// The switches that make the learner the paper's trainer (Tianshou 0.3.0, config/paper/), each
// against what that trainer computes: the batch targets against a line-by-line transcription of
// its NumPy code (np.roll of the values included: it changes nothing, gae.hpp), the squashed
// mean and its gradient, unit-gain initialisation, raw actions, the merged last minibatch and
// the order in which finished episodes form the batch.

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <vector>

#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/episode_rollout_buffer.hpp"
#include "ppos/core/gae.hpp"
#include "ppos/core/ppo_agent.hpp"
#include "ppos/core/ppo_loss.hpp"

using namespace ppos::core;

namespace {

// Tianshou 0.3.0, ppo.py process_fn (rew_norm) with base.py _episodic_return, transcribed
// statement by statement on std::vector (a reference written apart from the library's code).
struct Reference {
  std::vector<double> returns, advantages;
};

double mean_of(const std::vector<double>& x) {
  double s = 0.0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double std_of(const std::vector<double>& x, int ddof) {
  const double m = mean_of(x);
  double s = 0.0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - ddof));
}

Reference tianshou_process_fn(std::vector<double> rew, const std::vector<double>& v,
                              const std::vector<double>& v_next, const std::vector<double>& done,
                              double gamma, double lambda) {
  // if self._rew_norm: mean, std = batch.rew.mean(), batch.rew.std() (numpy: ddof 0)
  const double rm = mean_of(rew), rs = std_of(rew, 0);
  if (!(std::abs(rs) <= 1e-8))
    for (double& r : rew) r = (r - rm) / rs;
  // _episodic_return: returns = np.roll(v_s_, 1); m = (1 - done) * gamma; ...
  const std::size_t n = rew.size();
  std::vector<double> returns(n), m(n), delta(n);
  for (std::size_t i = 0; i < n; ++i) returns[i] = v_next[(i + n - 1) % n];
  for (std::size_t i = 0; i < n; ++i) m[i] = (1.0 - done[i]) * gamma;
  for (std::size_t i = 0; i < n; ++i) delta[i] = rew[i] + v_next[i] * m[i] - returns[i];
  for (std::size_t i = 0; i < n; ++i) m[i] *= lambda;
  double gae = 0.0;
  for (std::size_t k = n; k-- > 0;) {
    gae = delta[k] + m[k] * gae;
    returns[k] += gae;
  }
  // compute_episodic_return(rew_norm=True): returns standardised (numpy std)
  const double gm = mean_of(returns), gs = std_of(returns, 0);
  if (!(std::abs(gs) <= 1e-8))
    for (double& r : returns) r = (r - gm) / gs;
  // batch.adv = batch.returns - batch.v; standardised with torch's std (ddof 1)
  std::vector<double> adv(n);
  for (std::size_t i = 0; i < n; ++i) adv[i] = returns[i] - v[i];
  const double am = mean_of(adv), as = std_of(adv, 1);
  if (!(std::abs(as) <= 1e-8))
    for (double& a : adv) a = (a - am) / as;
  return {returns, adv};
}

}  // namespace

TEST(PaperBatchTargets, EqualTianshouProcessFnOnABatchOfWholeEpisodes) {
  // Three episodes in the order they ended: lengths 4, 3 (time limit) and 5 (terminal).
  const std::vector<int> lengths = {4, 3, 5};
  std::vector<double> rew, v, v_next, terminated, truncated, done;
  Rng rng(3);
  for (std::size_t e = 0; e < lengths.size(); ++e) {
    double value = rng.normal();
    for (int t = 0; t < lengths[e]; ++t) {
      const bool last = t + 1 == lengths[e];
      rew.push_back(2.0 + rng.normal());
      v.push_back(value);
      value = rng.normal();     // the next state's value ...
      v_next.push_back(value);  // ... is the next step's V(s) within the episode
      terminated.push_back(last && e != 1 ? 1.0 : 0.0);
      truncated.push_back(last && e == 1 ? 1.0 : 0.0);
      done.push_back(last ? 1.0 : 0.0);
    }
  }
  const Reference ref = tianshou_process_fn(rew, v, v_next, done, 0.99, 0.95);
  const auto as_vector = [](const std::vector<double>& x) {
    return Vector(ConstVectorMap(x.data(), static_cast<Eigen::Index>(x.size())));
  };
  BatchTargetRules rules;
  rules.rew_norm = true;
  rules.bootstrap_truncated = false;
  Vector advantages, returns;
  compute_batch_targets(rules, as_vector(rew), as_vector(v), as_vector(v_next),
                        as_vector(terminated), as_vector(truncated), 1, 0.99, 0.95, advantages,
                        returns);
  ASSERT_EQ(returns.size(), static_cast<Eigen::Index>(rew.size()));
  for (std::size_t k = 0; k < rew.size(); ++k) {
    EXPECT_NEAR(returns(static_cast<Eigen::Index>(k)), ref.returns[k], 1e-12) << k;
    EXPECT_NEAR(advantages(static_cast<Eigen::Index>(k)), ref.advantages[k], 1e-12) << k;
  }
  EXPECT_NEAR(advantages.mean(), 0.0, 1e-12);

  // Each switch changes the targets: the normalisation everywhere, the time limit's missing
  // bootstrap at its episode's last step.
  Vector plain_adv, plain_ret;
  compute_batch_targets(BatchTargetRules{}, as_vector(rew), as_vector(v), as_vector(v_next),
                        as_vector(terminated), as_vector(truncated), 1, 0.99, 0.95, plain_adv,
                        plain_ret);
  BatchTargetRules normalised;
  normalised.rew_norm = true;
  Vector na, nr;
  compute_batch_targets(normalised, as_vector(rew), as_vector(v), as_vector(v_next),
                        as_vector(terminated), as_vector(truncated), 1, 0.99, 0.95, na, nr);
  EXPECT_GT((nr - plain_ret).cwiseAbs().maxCoeff(), 1e-3);
  BatchTargetRules terminal_limit;
  terminal_limit.bootstrap_truncated = false;
  Vector a, r;
  compute_batch_targets(terminal_limit, as_vector(rew), as_vector(v), as_vector(v_next),
                        as_vector(terminated), as_vector(truncated), 1, 0.99, 0.95, a, r);
  EXPECT_NEAR(r(6), rew[6], 1e-12);  // the time limit's last step: no bootstrap
  EXPECT_NEAR(plain_ret(6), rew[6] + 0.99 * v_next[6], 1e-12);
  EXPECT_EQ(r.head(4), plain_ret.head(4));  // an episode before it is unchanged
}

TEST(PaperLearner, UnitInitialisationGivesEveryLayerGainOneAndZeroBiases) {
  PpoConfig c;
  c.actor_hidden = {16, 16};
  c.critic_hidden = {16, 16};
  for (const WeightInit init : {WeightInit::kScaled, WeightInit::kUnit}) {
    c.weight_init = init;
    const PpoAgent agent(c, 5, 3, Vector::Constant(3, -1.0), Vector::Constant(3, 1.0));
    for (const Mlp* net : {&agent.policy().mean_net(), &agent.critic()}) {
      for (int l = 0; l < net->num_layers(); ++l) {
        const Eigen::JacobiSVD<Matrix> svd(Matrix(net->weight(l)));
        const bool output = l + 1 == net->num_layers();
        const double gain =
            init == WeightInit::kUnit
                ? 1.0
                : (!output ? std::sqrt(2.0) : (net == &agent.critic() ? 1.0 : 0.01));
        for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k)
          EXPECT_NEAR(svd.singularValues()(k), gain, 1e-9) << "layer " << l;
        EXPECT_EQ(Vector(net->bias(l)), Vector::Zero(net->bias(l).size()));
      }
    }
  }
}

TEST(PaperLearner, SquashedMeansStayInsideTheBoundAndServeTheSameAction) {
  PpoConfig c;
  c.action_scaling = false;
  c.mean_squash = true;
  c.weight_init = WeightInit::kUnit;
  const Vector high = Vector::Constant(2, 0.4);
  PpoAgent agent(c, 3, 2, -high, high);
  agent.policy().mean_net().params() *= 50.0;  // outputs far beyond the bound before tanh
  Matrix obs = Matrix::Random(3, 64), mean, raw;
  MlpCache cache;
  agent.policy().mean(obs, mean, cache);
  agent.policy().mean_net().forward(obs, raw, cache);
  EXPECT_LE(mean.cwiseAbs().maxCoeff(), 0.4);  // tanh of a large output rounds to 1
  EXPECT_GT(raw.cwiseAbs().maxCoeff(), 1.0);
  EXPECT_TRUE(mean.isApprox((raw.array().tanh() * 0.4).matrix(), 1e-15));
  DeterministicPolicy served(agent);
  for (int j = 0; j < 4; ++j) {
    const std::vector<double> o(obs.col(j).data(), obs.col(j).data() + 3);
    const std::vector<double> a = served.act(o);
    EXPECT_EQ(a[0], mean(0, j));
    EXPECT_EQ(a[1], mean(1, j));
  }
}

TEST(PaperLearner, TheSquashedMeansGradientMatchesFiniteDifferences) {
  const int obs_dim = 3, act_dim = 2, n = 16;
  Rng rng(9);
  Mlp actor(obs_dim, {5}, act_dim, Activation::kRelu);
  actor.init_orthogonal(rng, {1.0, 3.0});
  GaussianPolicy policy(std::move(actor), -0.5, Vector::Constant(act_dim, 0.7));
  Mlp critic(obs_dim, {4}, 1, Activation::kRelu);
  critic.init_orthogonal(rng, {1.0, 1.0});
  Minibatch b;
  b.obs = Matrix::Random(obs_dim, n);
  Matrix mean;
  MlpCache cache;
  policy.mean(b.obs, mean, cache);
  policy.sample(mean, rng, b.actions);
  Vector lp;
  policy.log_prob(mean, b.actions, lp);
  b.old_log_prob = lp.array() - 0.1;
  b.advantages = Vector::Random(n);
  b.returns = Vector::Random(n);
  b.old_values = Vector::Random(n);
  LossSettings s;
  s.clip = {ClipMethod::kPpos, 0.2, 0.3};
  s.vf_coef = 0.25;
  s.ent_coef = 0.01;
  LossWorkspace ws;
  LossGradients g;
  ppo_loss(policy, critic, s, b, &g, ws);
  const double h = 1e-6;
  Vector& params = policy.mean_net().params();
  for (Eigen::Index i = 0; i < params.size(); ++i) {
    const double saved = params(i);
    params(i) = saved + h;
    const double up = ppo_loss(policy, critic, s, b, nullptr, ws).total;
    params(i) = saved - h;
    const double down = ppo_loss(policy, critic, s, b, nullptr, ws).total;
    params(i) = saved;
    const double fd = (up - down) / (2 * h);
    EXPECT_NEAR(g.actor(i), fd, 2e-7 + 1e-5 * std::abs(fd)) << "actor parameter " << i;
  }
}

TEST(PaperLearner, RawActionsAreTheSamplesAndClippedOnesStayInTheBounds) {
  PpoConfig c;
  c.action_scaling = false;
  c.initial_log_std = 1.0;  // samples well outside [-1, 1]
  c.num_envs = 32;
  for (const bool clip : {true, false}) {
    c.clip_actions = clip;
    PpoAgent agent(c, 2, 2, Vector::Constant(2, -1.0), Vector::Constant(2, 1.0));
    agent.reset(0, Matrix::Random(2, 32));
    const Matrix actions = agent.act(0);
    if (clip) {
      EXPECT_LE(actions.cwiseAbs().maxCoeff(), 1.0);
    } else {
      EXPECT_GT(actions.cwiseAbs().maxCoeff(), 1.5);
    }
  }
}

TEST(PaperLearner, MergingTheLastMinibatchTakesOneGradientStepLessPerPass) {
  for (const bool merge : {false, true}) {
    PpoConfig c;
    c.num_envs = 1;
    c.rollout_steps = 200;  // 3 x 64 + 8
    c.minibatch_size = 64;
    c.repeat = 2;
    c.total_steps = 400;
    c.merge_last_minibatch = merge;
    PpoAgent agent(c, 2, 1, Vector::Constant(1, -1.0), Vector::Constant(1, 1.0));
    Rng rng(1);
    agent.reset(0, Matrix::Random(2, 1));
    while (!agent.ready_to_update()) {
      agent.act(0);
      const Matrix next = Matrix::Random(2, 1);
      agent.observe(0, Vector::Constant(1, rng.normal()), Vector::Zero(1), Vector::Zero(1), next,
                    next);
    }
    const UpdateStats s = agent.update();
    EXPECT_EQ(s.minibatches, merge ? 6 : 8);
    EXPECT_EQ(agent.gradient_steps(), merge ? 6 : 8);
  }
}

TEST(PaperLearner, FinishedEpisodesJoinTheBatchInTheOrderTheyEnded) {
  // Env 1 ends an episode at step 2, env 0 at step 3: the batch holds env 1's episode first, as
  // Tianshou's collector moves each episode into the buffer when it ends.
  EpisodeRolloutBuffer buffer(2, 1, 1, 4);
  RolloutBuffer batch(8, 1, 1, 1);
  const auto step = [&](double t, bool end0, bool end1) {
    const Matrix obs = Matrix::Constant(1, 2, t);
    Vector term(2);
    term << (end0 ? 1.0 : 0.0), (end1 ? 1.0 : 0.0);
    Vector rewards(2);
    rewards << 10.0 + t, 20.0 + t;
    buffer.add(obs, Matrix::Zero(1, 2), Vector::Zero(2), rewards, term, Vector::Zero(2), obs);
  };
  step(1, false, false);
  step(2, false, true);
  step(3, true, false);
  buffer.take_finished(batch);
  ASSERT_EQ(batch.num_samples(), 5);
  const std::vector<double> expected = {21, 22, 11, 12, 13};
  for (int k = 0; k < 5; ++k) EXPECT_EQ(batch.rewards()(k), expected[static_cast<std::size_t>(k)]);
}
