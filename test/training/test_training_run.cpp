#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "ppos/core/checkpoint.hpp"
#include "ppos/training/env_pool_stream.hpp"
#include "ppos/training/resume.hpp"
#include "ppos/training/training_run.hpp"

using namespace ppos;

namespace {

core::PpoConfig small_config(long total_steps) {
  core::PpoConfig c;
  c.num_envs = 2;
  c.rollout_steps = 50;
  c.repeat = 1;
  c.minibatch_size = 50;
  c.actor_hidden = {8};
  c.critic_hidden = {8};
  c.total_steps = total_steps;
  c.seed = 5;
  return c;
}

struct PoolRun {
  envs::EnvPool pool{"InvertedPendulum", 2, 1, 5};
  std::vector<std::string> lines;
  std::unique_ptr<training::TrainingRun> run;
  long evaluations = 0, updates = 0, episodes = 0;
  std::vector<evaluation::EvaluationResult> results;  ///< one per evaluation, in epoch order

  PoolRun(training::RunSettings s, core::PpoAgent agent) {
    s.task = "InvertedPendulum";
    s.reward_term_names = pool.task(0).reward_term_names();
    run = std::make_unique<training::TrainingRun>(
        s, std::move(agent),
        [this](training::LogLevel, const std::string& l) { lines.push_back(l); });
  }
  static core::PpoAgent agent(const envs::EnvPool& pool, long total_steps) {
    const envs::Task& t = pool.task(0);
    return core::PpoAgent(small_config(total_steps), t.obs_dim(), t.act_dim(),
                          Eigen::Map<const core::Vector>(t.action_low().data(), t.act_dim()),
                          Eigen::Map<const core::Vector>(t.action_high().data(), t.act_dim()));
  }
  void train() {
    training::EnvPoolStream stream(pool);
    core::EnvStepView view = training::to_step_view(stream.reset());
    for (;;) {
      const core::StepOutcome& out = run->step(0, view);
      episodes += out.num_episodes;
      updates += out.update ? 1 : 0;
      if (out.evaluation_due) {
        results.push_back(run->evaluate(out.epoch));
        ++evaluations;
      }
      if (out.finished) break;
      view = training::to_step_view(stream.step(out.actions->data()));
    }
    run->finish();
  }
  bool logged(const std::string& text) const {
    for (const std::string& l : lines)
      if (l.find(text) != std::string::npos) return true;
    return false;
  }
};

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          (name + "_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed())))
      .string();
}

}  // namespace

TEST(TrainingRun, EvaluatesEachEpochCheckpointsAndAccountsForItsTime) {
  training::RunSettings s;
  s.schedule = core::EpochSchedule{4, 0};
  s.test_episodes = 2;
  s.test_threads = 1;
  s.checkpoint_every = 2;
  s.checkpoint_path = temp_path("training_run.ckpt");
  s.alpha_setting = "auto";
  envs::EnvPool probe("InvertedPendulum", 2, 1, 5);
  PoolRun r(s, PoolRun::agent(probe, 400));
  ASSERT_NE(r.run->evaluator(), nullptr);
  EXPECT_EQ(r.run->evaluator()->episodes(), 2);
  r.train();
  EXPECT_EQ(r.evaluations, 4);
  EXPECT_EQ(r.updates, 4);  // 400 steps in rollouts of 2 x 50
  EXPECT_GT(r.episodes, 0);
  EXPECT_EQ(r.run->agent().gradient_steps(), 8);  // 2 minibatches of 50 each
  // One progress line per update, with both counters and the time shares; the totals at the end.
  EXPECT_TRUE(r.logged("ppos_trainer: 400/400 steps (100.0%) | 8 gradient steps |"));
  EXPECT_TRUE(r.logged("| time sim "));
  EXPECT_TRUE(r.logged("ppos_trainer: epoch 4/4 at 400 steps, 8 gradient steps: test return"));
  EXPECT_TRUE(r.logged("ppos_trainer: time: simulator "));
  const training::RunTimes& t = r.run->times();
  EXPECT_GT(t.simulator, 0.0);
  EXPECT_GT(t.acting, 0.0);
  EXPECT_GT(t.updating, 0.0);
  EXPECT_GT(t.evaluating, 0.0);
  // The final checkpoint holds the whole run and the node's metadata.
  core::LoadedCheckpoint saved = core::load_checkpoint(s.checkpoint_path);
  EXPECT_EQ(saved.agent.env_steps(), 400);
  EXPECT_EQ(saved.agent.updates(), 4);
  EXPECT_EQ(saved.metadata["task"], "InvertedPendulum");
  EXPECT_EQ(saved.metadata["alpha_setting"], "auto");
  EXPECT_EQ(saved.metadata["method"], "ppos");
  std::remove(s.checkpoint_path.c_str());
}

TEST(TrainingRun, EpochsOfAFixedLengthAndTheDefaultTestEpisodes) {
  training::RunSettings s;
  s.schedule = core::EpochSchedule{100, 150};  // steps_per_epoch wins: 2 epochs in 400 steps
  s.test_threads = 1;
  envs::EnvPool probe("InvertedPendulum", 2, 1, 5);
  PoolRun r(s, PoolRun::agent(probe, 400));
  EXPECT_EQ(r.run->evaluator()->episodes(), training::kDefaultTestEpisodes);
  EXPECT_EQ(r.run->epochs(), 2);
  r.train();
  EXPECT_EQ(r.evaluations, 2);
}

TEST(TrainingRun, ADeterministicEvaluationsFirstEpisodesAreThoseOfAShorterOne) {
  // Deterministic evaluations re-seed every test environment (EnvPool::reset), and environment i
  // has its own stream: the first K episodes of an N-episode evaluation are, bit for bit, what a
  // K-episode evaluation plays. That is what lets ppos_analyze --test-episodes K score archived
  // runs as a run with fewer test episodes would have scored them. The training does not see the
  // evaluator: the checkpoints are the same bytes. Stochastic evaluations draw every
  // environment's actions from one stream, so theirs are other episodes.
  std::vector<std::vector<evaluation::EvaluationResult>> by_episodes;
  std::vector<std::string> checkpoints;
  for (int episodes : {1, 3}) {
    training::RunSettings s;
    s.schedule = core::EpochSchedule{4, 0};
    s.test_episodes = episodes;
    s.test_threads = 1;
    s.checkpoint_path = temp_path("subset_" + std::to_string(episodes) + ".ckpt");
    envs::EnvPool probe("InvertedPendulum", 2, 1, 5);
    PoolRun r(s, PoolRun::agent(probe, 400));
    r.train();
    ASSERT_EQ(r.results.size(), 4u);
    by_episodes.push_back(r.results);
    std::ifstream in(s.checkpoint_path, std::ios::binary);
    checkpoints.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    std::remove(s.checkpoint_path.c_str());
  }
  EXPECT_EQ(checkpoints[0], checkpoints[1]);
  bool any_short = false;
  for (std::size_t e = 0; e < 4; ++e) {
    ASSERT_EQ(by_episodes[0][e].returns.size(), 1u);
    ASSERT_EQ(by_episodes[1][e].returns.size(), 3u);
    EXPECT_EQ(by_episodes[0][e].returns[0], by_episodes[1][e].returns[0]) << "evaluation " << e;
    EXPECT_EQ(by_episodes[0][e].lengths[0], by_episodes[1][e].lengths[0]) << "evaluation " << e;
    // Episodes that end early (the pendulum falls): the other environments' ends and resets
    // after them did not reach environment 0.
    any_short = any_short || by_episodes[1][e].lengths[0] < 1000;
  }
  EXPECT_TRUE(any_short);

  std::vector<double> stochastic_first;
  for (int episodes : {1, 3}) {
    training::RunSettings s;
    s.schedule = core::EpochSchedule{1, 0};
    s.test_episodes = episodes;
    s.test_threads = 1;
    s.test_policy = evaluation::TestPolicy::kStochastic;
    envs::EnvPool probe("InvertedPendulum", 2, 1, 5);
    PoolRun r(s, PoolRun::agent(probe, 400));
    r.train();
    ASSERT_EQ(r.results.size(), 1u);
    stochastic_first.push_back(r.results[0].returns[0]);
  }
  EXPECT_NE(stochastic_first[0], stochastic_first[1]);
}

TEST(TrainingRun, ResumeRefusesAnotherTaskOtherSettingsAndTakesANewBudget) {
  const std::string path = temp_path("resume.ckpt");
  envs::EnvPool probe("InvertedPendulum", 2, 1, 5);
  const int obs = probe.obs_dim(), act = probe.act_dim();
  core::save_checkpoint(path, PoolRun::agent(probe, 400),
                        {{"task", "InvertedPendulum"}, {"alpha_setting", "0.25"}});
  std::vector<std::string> lines;
  const training::LogSink log = [&](training::LogLevel, const std::string& l) {
    lines.push_back(l);
  };
  EXPECT_THROW(training::resume_agent(path, "Hopper", obs, act, 2, {}, log, "t"),
               std::runtime_error);
  EXPECT_THROW(training::resume_agent(path, "InvertedPendulum", obs + 1, act, 2, {}, log, "t"),
               std::runtime_error);
  EXPECT_THROW(training::resume_agent(path, "InvertedPendulum", obs, act, 3, {}, log, "t"),
               std::runtime_error);
  // num_envs 0: the checkpoint's width, whatever it is (a trainer fed by blocks).
  EXPECT_EQ(
      training::resume_agent(path, "InvertedPendulum", obs, act, 0, {}, log, "t").agent.num_envs(),
      2);
  EXPECT_THROW(training::resume_agent(path, "InvertedPendulum", obs + 1, act, 0, {}, log, "t"),
               std::runtime_error);
  EXPECT_THROW(
      training::resume_agent(path, "InvertedPendulum", obs, act, 2, {{"seed", "6"}}, log, "t"),
      std::runtime_error);
  training::ResumedAgent same =
      training::resume_agent(path, "InvertedPendulum", obs, act, 2, {{"seed", "5"}}, log, "t");
  EXPECT_EQ(same.agent.config().total_steps, 400);
  EXPECT_EQ(same.alpha_setting, "0.25");
  training::ResumedAgent longer = training::resume_agent(path, "InvertedPendulum", obs, act, 2,
                                                         {{"total_steps", "800"}}, log, "t");
  EXPECT_EQ(longer.agent.config().total_steps, 800);
  EXPECT_NE(lines.front().find("t: resuming with the checkpoint's budget of 400 steps"),
            std::string::npos);
  std::remove(path.c_str());
}

TEST(TrainingRun, AGradientStepBudgetIsLoggedAndScheduledInGradientSteps) {
  envs::EnvPool probe("InvertedPendulum", 2, 1, 5);
  core::PpoAgent agent = PoolRun::agent(probe, 400);
  core::PpoConfig c = agent.config();
  c.set("budget_unit", "gradient_steps");
  c.total_steps = 4;  // 2 minibatches per update: the run ends at the 2nd update, 200 env steps
  const envs::Task& t = probe.task(0);
  training::RunSettings s;
  s.schedule = core::EpochSchedule{2, 0};
  s.test_episodes = 2;
  s.test_threads = 1;
  PoolRun r(s, core::PpoAgent(c, t.obs_dim(), t.act_dim(),
                              Eigen::Map<const core::Vector>(t.action_low().data(), t.act_dim()),
                              Eigen::Map<const core::Vector>(t.action_high().data(), t.act_dim())));
  r.train();
  EXPECT_EQ(r.updates, 2);
  EXPECT_EQ(r.evaluations, 2);
  EXPECT_EQ(r.run->agent().env_steps(), 200);
  EXPECT_TRUE(r.logged("ppos_trainer: 4/4 gradient steps (100.0%) | 200 env steps |"));
  EXPECT_TRUE(r.logged("budget 4 gradient steps") ||
              r.run->describe().find("budget 4 gradient steps") != std::string::npos);
}

TEST(TrainingRun, UpdateThreadsAreTheRunsAndDoNotChangeItsCheckpoint) {
  // The same run with 1 and 2 update threads: the agent gets the count, the final checkpoints
  // are the same bytes.
  std::vector<std::string> bytes;
  for (int threads : {1, 2}) {
    training::RunSettings s;
    s.schedule = core::EpochSchedule{0, 0};
    s.update_threads = threads;
    s.checkpoint_path = temp_path("threads_" + std::to_string(threads) + ".ckpt");
    envs::EnvPool probe("InvertedPendulum", 2, 1, 5);
    PoolRun r(s, PoolRun::agent(probe, 300));
    EXPECT_EQ(r.run->agent().update_threads(), threads);
    r.train();
    std::ifstream in(s.checkpoint_path, std::ios::binary);
    bytes.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    std::remove(s.checkpoint_path.c_str());
  }
  ASSERT_FALSE(bytes[0].empty());
  EXPECT_EQ(bytes[0], bytes[1]);
  training::RunSettings bad;
  bad.schedule = core::EpochSchedule{0, 0};
  bad.update_threads = 0;
  envs::EnvPool probe("InvertedPendulum", 2, 1, 5);
  EXPECT_THROW(PoolRun(bad, PoolRun::agent(probe, 300)), std::invalid_argument);
}

core::PpoAgent gradient_budget_agent(const envs::EnvPool& pool, long total_steps) {
  core::PpoAgent a = PoolRun::agent(pool, 1);
  core::PpoConfig c = a.config();
  c.budget_unit = core::BudgetUnit::kGradientSteps;
  c.total_steps = total_steps;
  const envs::Task& t = pool.task(0);
  return core::PpoAgent(c, t.obs_dim(), t.act_dim(),
                        Eigen::Map<const core::Vector>(t.action_low().data(), t.act_dim()),
                        Eigen::Map<const core::Vector>(t.action_high().data(), t.act_dim()));
}

TEST(TrainingRun, PerEpochCountingEndsEachEpochOnItsOwnCountAndTheRunAfterItsEpochs) {
  // Tianshou's trainer: epochs of 3 gradient steps counted from 0 each; an update takes 2 (two
  // minibatches of 50), so an epoch takes 2 updates, its overshoot dropped: 3 epochs are 6
  // updates (12 gradient steps), where epochs dividing the budget of 9 would take 5.
  training::RunSettings s;
  s.schedule = core::EpochSchedule{3, 0};
  s.schedule.per_epoch = true;
  s.test_episodes = 1;
  s.test_threads = 1;
  envs::EnvPool probe("InvertedPendulum", 2, 1, 5);
  PoolRun r(s, gradient_budget_agent(probe, 9));
  EXPECT_EQ(r.run->epochs(), 3);
  r.train();
  EXPECT_EQ(r.evaluations, 3);
  EXPECT_EQ(r.updates, 6);
  EXPECT_EQ(r.run->agent().gradient_steps(), 12);
  EXPECT_EQ(r.run->trainer().epoch_start(), 12);
  s.schedule.per_epoch = false;
  PoolRun shared(s, gradient_budget_agent(probe, 9));
  shared.train();
  EXPECT_EQ(shared.updates, 5);
  // An environment-step budget: refused (Tianshou counted gradient steps).
  s.schedule.per_epoch = true;
  EXPECT_THROW(PoolRun(s, PoolRun::agent(probe, 400)), std::invalid_argument);
}

TEST(TrainingRun, AResumedPerEpochRunGoesOnInTheEpochItWasIn) {
  const std::string path = temp_path("per_epoch.ckpt");
  envs::EnvPool probe("InvertedPendulum", 2, 1, 5);
  training::RunSettings s;
  s.schedule = core::EpochSchedule{3, 0};
  s.schedule.per_epoch = true;
  s.test_episodes = 1;
  s.test_threads = 1;
  PoolRun whole(s, gradient_budget_agent(probe, 9));
  whole.train();
  PoolRun first(s, gradient_budget_agent(probe, 9));
  {
    // 3 updates: epoch 1 ended at gradient step 4, epoch 2 began there.
    training::EnvPoolStream stream(first.pool);
    core::EnvStepView view = training::to_step_view(stream.reset());
    while (first.run->agent().updates() < 3)
      view = training::to_step_view(stream.step(first.run->step(0, view).actions->data()));
  }
  ASSERT_TRUE(first.run->save(path));
  core::LoadedCheckpoint saved = core::load_checkpoint(path);
  EXPECT_EQ(saved.metadata["epoch"], "1");
  EXPECT_EQ(saved.metadata["epoch_start"], "4");
  s.resumed_metadata = saved.metadata;
  PoolRun resumed(s, std::move(saved.agent));
  EXPECT_EQ(resumed.run->trainer().last_epoch(), 1);
  resumed.train();
  EXPECT_EQ(resumed.run->agent().gradient_steps(), whole.run->agent().gradient_steps());
  EXPECT_EQ(resumed.run->trainer().last_epoch(), 3);
  s.resumed_metadata.erase("epoch");  // a checkpoint that does not say: refused, not guessed
  EXPECT_THROW(PoolRun(s, core::load_checkpoint(path).agent), std::invalid_argument);
  std::remove(path.c_str());
}

TEST(TrainingRun, AnInterruptedEvaluationIsPendingInTheCheckpointAndRunsFirstOnResume) {
  const std::string path = temp_path("pending.ckpt");
  envs::EnvPool probe("InvertedPendulum", 2, 1, 5);
  training::RunSettings s;
  s.schedule = core::EpochSchedule{4, 0};
  s.test_episodes = 2;
  s.test_threads = 1;
  s.checkpoint_path = path;
  PoolRun r(s, PoolRun::agent(probe, 400));
  training::EnvPoolStream stream(r.pool);
  core::EnvStepView view = training::to_step_view(stream.reset());
  for (;;) {
    const core::StepOutcome& out = r.run->step(0, view);
    if (out.evaluation_due) {
      EXPECT_THROW(r.run->evaluate(out.epoch, {}, [] { return true; }),
                   evaluation::EvaluationInterrupted);
      break;
    }
    view = training::to_step_view(stream.step(out.actions->data()));
  }
  EXPECT_EQ(r.run->pending_evaluation(), 1);
  ASSERT_TRUE(r.run->save(path));
  core::LoadedCheckpoint saved = core::load_checkpoint(path);
  EXPECT_EQ(saved.metadata["evaluated_epoch"], "0");
  s.resumed_metadata = saved.metadata;
  PoolRun resumed(s, std::move(saved.agent));
  EXPECT_EQ(resumed.run->pending_evaluation(), 1);
  resumed.run->evaluate(1);
  EXPECT_EQ(resumed.run->pending_evaluation(), 0);
  std::remove(path.c_str());
}

TEST(TrainingRun, TheProgressFileHasARowPerUpdateAndEvaluationAndAResumeKeepsItsRows) {
  const std::string path = temp_path("progress.csv");
  envs::EnvPool probe("InvertedPendulum", 2, 1, 5);
  training::RunSettings s;
  s.schedule = core::EpochSchedule{2, 0};
  s.test_episodes = 2;
  s.test_threads = 1;
  s.progress_path = path;
  const auto read_lines = [&] {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  };
  const auto rows = [](const std::vector<std::string>& lines, const std::string& kind) {
    long n = 0;
    for (const std::string& l : lines) n += l.rfind(kind + ",", 0) == 0 ? 1 : 0;
    return n;
  };
  {
    PoolRun r(s, PoolRun::agent(probe, 400));
    r.train();
  }
  std::vector<std::string> lines = read_lines();
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0], training::kProgressFormatLine);
  EXPECT_EQ(rows(lines, "update"), 4);
  EXPECT_EQ(rows(lines, "evaluation"), 2);
  const auto header = std::find_if(lines.begin(), lines.end(),
                                   [](const std::string& l) { return l.rfind("kind,", 0) == 0; });
  ASSERT_NE(header, lines.end());
  EXPECT_NE(std::find(lines.begin(), lines.end(), "# task: InvertedPendulum"), lines.end());
  EXPECT_NE(std::find(lines.begin(), lines.end(), "# config.seed: 5"), lines.end());
  // Every row has every column (the returns of an evaluation are ';'-separated, in its cell).
  for (auto it = header + 1; it != lines.end(); ++it)
    EXPECT_EQ(std::count(it->begin(), it->end(), ','),
              std::count(header->begin(), header->end(), ','))
        << *it;

  // A resumed run from update 2 keeps rows up to it and epoch 1's evaluation (written at update
  // 2), drops the rest, which it trains again; a cut last line is not a row.
  {
    std::ofstream cut(path, std::ios::app);
    cut << "update,99,,";
  }
  core::PpoAgent agent = PoolRun::agent(probe, 400);
  {
    PoolRun two(s, PoolRun::agent(probe, 400));
    training::EnvPoolStream stream(two.pool);
    core::EnvStepView view = training::to_step_view(stream.reset());
    while (two.run->agent().updates() < 2)
      view = training::to_step_view(stream.step(two.run->step(0, view).actions->data()));
    agent = two.run->agent();
  }
  // (the run above started the file afresh: a new run) -- write the whole run again, then resume
  {
    PoolRun again(s, PoolRun::agent(probe, 400));
    again.train();
  }
  s.resumed_metadata = {{"evaluated_epoch", "1"}};
  {
    PoolRun resumed(s, std::move(agent));
    lines = read_lines();
    EXPECT_EQ(rows(lines, "update"), 2);
    EXPECT_EQ(rows(lines, "evaluation"), 1);
    resumed.train();
  }
  lines = read_lines();
  EXPECT_EQ(rows(lines, "update"), 4);
  EXPECT_EQ(rows(lines, "evaluation"), 2);
  std::remove(path.c_str());
}
