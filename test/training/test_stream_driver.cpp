// StreamDriver without ROS: it answers each step once and resends only an answer that was lost,
// refuses foreign publishers, malformed messages and steps another trainer's actions produced,
// drops and takes back a silent block, predicts the long steps, records test episodes, ends
// the run with `finished` answers, and leaves every number of a run what TrainingRun alone
// makes of the same steps.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ppos/core/binary_io.hpp"
#include "ppos/training/env_pool_stream.hpp"
#include "ppos/training/progress_file.hpp"
#include "ppos/training/stream_driver.hpp"

using namespace ppos;
using training::StreamDriver;
using training::Verdict;

namespace {

core::PpoConfig small_config(int num_envs, long total_steps) {
  core::PpoConfig c;
  c.num_envs = num_envs;
  c.rollout_steps = 32;
  c.repeat = 1;
  c.minibatch_size = 32;
  c.actor_hidden = {8};
  c.critic_hidden = {8};
  c.total_steps = total_steps;
  c.seed = 5;
  return c;
}

training::SimulatorInfo info_of(const envs::EnvPool& pool, const std::string& node) {
  const envs::Task& t = pool.task(0);
  training::SimulatorInfo info;
  info.node = node;
  info.task = t.name();
  info.obs_dim = t.obs_dim();
  info.act_dim = t.act_dim();
  info.num_envs = pool.num_envs();
  info.action_low = t.action_low();
  info.action_high = t.action_high();
  info.reward_term_names = t.reward_term_names();
  return info;
}

std::unique_ptr<training::TrainingRun> make_run(const envs::EnvPool& pool, int rollout_width,
                                                long total_steps, int epochs = 0,
                                                bool background_evaluation = false,
                                                const std::string& progress_path = "") {
  const envs::Task& t = pool.task(0);
  training::RunSettings s;
  s.background_evaluation = background_evaluation;
  s.progress_path = progress_path;
  s.task = t.name();
  s.reward_term_names = t.reward_term_names();
  s.schedule = core::EpochSchedule{epochs, 0};
  s.test_episodes = 1;
  s.test_threads = 1;
  return std::make_unique<training::TrainingRun>(
      s,
      core::PpoAgent(small_config(rollout_width, total_steps), t.obs_dim(), t.act_dim(),
                     Eigen::Map<const core::Vector>(t.action_low().data(), t.act_dim()),
                     Eigen::Map<const core::Vector>(t.action_high().data(), t.act_dim())),
      training::LogSink());
}

/// A simulator publishing as `node` (an EnvPoolStream with a session and a publisher).
struct Sim {
  envs::EnvPool pool;
  training::EnvPoolStream stream{pool};
  std::string node;
  training::ObservationView view;
  Sim(int num_envs, std::uint64_t seed, std::string name)
      : pool("InvertedPendulum", num_envs, 1, seed), node(std::move(name)) {}
  const training::ObservationView& reset() { return stamp(stream.reset()); }
  const training::ObservationView& step(const training::ActionsOut& a) {
    return stamp(stream.step(a.actions));
  }
  const training::ObservationView& stamp(const training::ObservationView& v) {
    view = v;
    view.publisher = node;
    view.received_ns = training::steady_ns();
    return view;
  }
};

std::string state_of(const core::PpoAgent& agent) {
  core::BinaryWriter out;
  agent.serialize(out);
  return out.bytes();
}

}  // namespace

TEST(StreamDriver, AnswersEachStepOnceAndResendsOnlyAnAnswerThatWasLost) {
  Sim sim(2, 1, "/sim");
  StreamDriver driver(make_run(sim.pool, 2, 10000), {"/ppos_sim"}, {}, {});
  driver.join(0, info_of(sim.pool, "/sim"));
  training::ObservationView copy = sim.reset();
  copy.received_ns = training::steady_ns() - 1000000;  // arrived before the answer went out
  const training::StepReport& first = driver.step(0, sim.view);
  ASSERT_EQ(first.verdict, Verdict::kAnswered);
  ASSERT_TRUE(first.send);
  const std::vector<double> answer(first.actions.actions, first.actions.actions + 2);
  EXPECT_EQ(first.actions.session, sim.view.session);
  EXPECT_EQ(first.actions.step, 0u);
  EXPECT_EQ(first.actions.num_envs, 2);

  // A copy published while the answer was on its way (during a long step, say) is late.
  EXPECT_EQ(driver.step(0, copy).verdict, Verdict::kIgnored);
  EXPECT_FALSE(driver.run().agent().learnable_samples() > 0);
  // A copy that arrives after the answer went out: the answer was lost, it goes again.
  copy.received_ns = training::steady_ns() + 1;
  const training::StepReport& again = driver.step(0, copy);
  EXPECT_EQ(again.verdict, Verdict::kResent);
  ASSERT_TRUE(again.send);
  EXPECT_EQ(std::vector<double>(again.actions.actions, again.actions.actions + 2), answer);
  EXPECT_EQ(driver.simulator_health(0, training::steady_ns()).resent, 1u);

  training::ActionsOut a;
  a.actions = answer.data();
  const training::StepReport& next = driver.step(0, sim.step(a));
  EXPECT_EQ(next.verdict, Verdict::kAnswered);
  EXPECT_EQ(driver.run().agent().env_steps(), 2);
  EXPECT_EQ(driver.simulator_health(0, training::steady_ns()).answered, 2u);
}

TEST(StreamDriver, RefusesStepsThatAnotherTrainersActionsProduced) {
  Sim sim(2, 1, "/sim");
  training::DriverSettings settings;
  settings.self = "/me";
  StreamDriver driver(make_run(sim.pool, 2, 10000), {"/ppos_sim"}, settings, {});
  driver.join(0, info_of(sim.pool, "/sim"));
  training::ActionsOut a = driver.step(0, sim.reset()).actions;
  const std::vector<double> mine(a.actions, a.actions + 2);
  a.actions = mine.data();
  training::ObservationView stolen = sim.step(a);
  stolen.actions_from = "/other_trainer";
  const training::StepReport& refused = driver.step(0, stolen);
  EXPECT_EQ(refused.verdict, Verdict::kRefusedOtherTrainer);
  EXPECT_FALSE(refused.send);
  EXPECT_EQ(driver.run().agent().env_steps(), 0);  // not learned from
  training::SimulatorHealth h = driver.simulator_health(0, training::steady_ns());
  EXPECT_EQ(h.refused_other_trainer, 1u);
  EXPECT_EQ(h.driven_by, "/other_trainer");
  EXPECT_EQ(driver.refused_other_trainer(), 1u);
  // The same step, produced by this trainer's own actions: learned from, the report cleared.
  stolen.actions_from = "/me";
  EXPECT_EQ(driver.step(0, stolen).verdict, Verdict::kAnswered);
  EXPECT_EQ(driver.run().agent().env_steps(), 2);
  EXPECT_TRUE(driver.simulator_health(0, training::steady_ns()).driven_by.empty());
}

TEST(StreamDriver, RefusesForeignPublishersAndMessagesOfAnotherSize) {
  Sim sim(2, 1, "/sim");
  StreamDriver driver(make_run(sim.pool, 2, 10000), {"/ppos_sim"}, {}, {});
  driver.join(0, info_of(sim.pool, "/sim"));
  training::ObservationView forged = sim.reset();
  forged.publisher = "/rogue";
  EXPECT_EQ(driver.step(0, forged).verdict, Verdict::kRefusedForeign);
  EXPECT_EQ(driver.refused_foreign(), 1u);
  training::ObservationView wrong = sim.view;
  wrong.num_envs = 3;
  EXPECT_EQ(driver.step(0, wrong).verdict, Verdict::kMalformed);
  EXPECT_EQ(driver.step(0, sim.view).verdict, Verdict::kAnswered);
}

TEST(StreamDriver, EndsTheRunAndAnswersEveryLaterStepWithFinished) {
  Sim sim(2, 1, "/sim");
  StreamDriver driver(make_run(sim.pool, 2, 128), {"/ppos_sim"}, {}, {});
  driver.join(0, info_of(sim.pool, "/sim"));
  const training::StepReport* r = &driver.step(0, sim.reset());
  std::vector<double> actions;
  int updates = 0;
  while (!r->run_over) {
    ASSERT_TRUE(r->send);
    ASSERT_FALSE(r->actions.finished);
    // The long steps are the ones that update or end the run, and they are predicted.
    const bool predicted = driver.next_step_is_long(0);
    actions.assign(r->actions.actions, r->actions.actions + 2);
    training::ActionsOut a;
    a.actions = actions.data();
    r = &driver.step(0, sim.step(a));
    if (r->update) ++updates;
    if (r->update || r->run_over) {
      EXPECT_TRUE(predicted);
    }
  }
  EXPECT_EQ(updates, 2);             // 128 steps of 2 x 32
  EXPECT_TRUE(r->final_checkpoint);  // none asked for: nothing to fail
  EXPECT_TRUE(r->send);
  EXPECT_TRUE(r->actions.finished);
  EXPECT_EQ(r->actions.actions, nullptr);
  EXPECT_EQ(r->verdict, Verdict::kEnded);
  // A republished copy, or any later step: the run is over, again.
  const training::StepReport& later = driver.step(0, sim.view);
  EXPECT_EQ(later.verdict, Verdict::kEnded);
  EXPECT_TRUE(later.actions.finished);
  EXPECT_FALSE(later.run_over);  // ended once

  // Without end_simulators the steps after the end go unanswered.
  Sim quiet(2, 1, "/sim");
  training::DriverSettings keep;
  keep.end_simulators = false;
  StreamDriver silent(make_run(quiet.pool, 2, 2), {"/ppos_sim"}, keep, {});
  silent.join(0, info_of(quiet.pool, "/sim"));
  const training::StepReport& start = silent.step(0, quiet.reset());
  actions.assign(start.actions.actions, start.actions.actions + 2);
  training::ActionsOut a;
  a.actions = actions.data();
  const training::StepReport& end = silent.step(0, quiet.step(a));
  EXPECT_TRUE(end.run_over);
  EXPECT_FALSE(end.send);
}

TEST(StreamDriver, DropsASilentBlockAndTakesItBackAsANewSession) {
  Sim one(2, 1, "/sim_0"), two(2, 2, "/sim_1");
  training::DriverSettings settings;
  settings.blocks = true;
  settings.sim_timeout = 1.0;
  StreamDriver driver(make_run(one.pool, 4, 10000), {"/ppos_sim_0", "/ppos_sim_1"}, settings, {});
  driver.join(0, info_of(one.pool, "/sim_0"));
  driver.join(1, info_of(two.pool, "/sim_1"));
  EXPECT_EQ(driver.run().trainer().num_blocks(), 2);
  std::vector<double> actions(driver.step(0, one.reset()).actions.actions,
                              driver.step(0, one.reset()).actions.actions + 2);
  ASSERT_EQ(driver.step(1, two.reset()).verdict, Verdict::kAnswered);
  driver.check_timeouts(training::steady_ns() + 2000000000);  // 2 s later: both silent
  EXPECT_TRUE(driver.simulator_health(1, training::steady_ns()).dropped);
  EXPECT_FALSE(driver.simulator_health(1, training::steady_ns()).in_session);
  // Its next step (of the same session) starts its stream again.
  training::ActionsOut a;
  a.actions = actions.data();
  const training::StepReport& back = driver.step(1, two.step(a));
  EXPECT_EQ(back.verdict, Verdict::kAnswered);
  EXPECT_FALSE(driver.simulator_health(1, training::steady_ns()).dropped);
  EXPECT_EQ(driver.run().agent().env_steps(), 0);  // a new session: no reward learned yet
}

TEST(StreamDriver, RefusesASimulatorOfAnotherTaskNamingIt) {
  Sim one(2, 1, "/sim_0");
  envs::EnvPool cheetah("HalfCheetah", 2, 1, 1);
  training::DriverSettings settings;
  settings.blocks = true;
  StreamDriver driver(make_run(one.pool, 4, 10000), {"/a", "/b"}, settings, {});
  driver.join(0, info_of(one.pool, "/sim_0"));
  try {
    driver.join(1, info_of(cheetah, "/sim_1"));
    FAIL() << "joined";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/b runs task HalfCheetah"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(driver.joined(1));
  EXPECT_NE(driver.simulator_health(1, training::steady_ns()).error.find("HalfCheetah"),
            std::string::npos);
}

class StreamDriverEvaluations : public ::testing::TestWithParam<bool> {};

TEST_P(StreamDriverEvaluations, RecordsTestEpisodeZeroOfEveryRecordEveryThEvaluation) {
  Sim sim(2, 1, "/sim");
  training::DriverSettings settings;
  settings.record_episodes = true;
  settings.record_every = 2;
  StreamDriver driver(make_run(sim.pool, 2, 256, /*epochs=*/4, GetParam()), {"/ppos_sim"}, settings,
                      {});
  driver.join(0, info_of(sim.pool, "/sim"));
  const training::StepReport* r = &driver.step(0, sim.reset());
  std::vector<long> evaluated, recorded;
  std::vector<double> actions;
  while (!r->run_over) {
    actions.assign(r->actions.actions, r->actions.actions + 2);
    training::ActionsOut a;
    a.actions = actions.data();
    r = &driver.step(0, sim.step(a));
    for (const training::EvaluationReport& e : r->evaluations) {
      evaluated.push_back(e.epoch);
      if (!e.recording) continue;
      recorded.push_back(e.epoch);
      const training::EpisodeRecording& rec = *e.recording;
      EXPECT_EQ(rec.task, "InvertedPendulum");
      ASSERT_GE(rec.steps.size(), 2u);
      EXPECT_EQ(rec.steps.front().t, 0);
      EXPECT_TRUE(rec.steps.front().action.empty());
      EXPECT_TRUE(rec.steps.front().has_state);
      EXPECT_EQ(rec.steps.back().has_state, !rec.steps.back().done());
      EXPECT_TRUE(rec.steps.back().done());
      EXPECT_EQ(static_cast<long>(rec.steps.size()) - 1, static_cast<long>(e.result.lengths[0]));
    }
  }
  EXPECT_EQ(evaluated, (std::vector<long>{1, 2, 3, 4}));
  EXPECT_EQ(recorded, (std::vector<long>{2, 4}));
}

INSTANTIATE_TEST_SUITE_P(InLineAndInTheBackground, StreamDriverEvaluations, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? "Background" : "InLine";
                         });

namespace {

/// What a driven run produced: its evaluations (epoch, counters, every return's bits, the
/// recording's steps), its progress file and its learner.
struct DrivenRun {
  std::vector<std::string> evaluations;
  std::string progress, learner;
  int reports_with_two = 0;  ///< steps that reported more than one evaluation
  double beside = 0.0;       ///< seconds of evaluations beside the training
};

std::string bits(double x) {
  std::uint64_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  return std::to_string(u);
}

DrivenRun drive(bool background, const std::string& progress_path) {
  Sim sim(2, 7, "/sim");
  training::DriverSettings settings;
  settings.record_episodes = true;
  settings.record_every = 1;
  // 64-sample rollouts and an epoch every 40 steps: epochs end between updates and at them.
  StreamDriver driver(make_run(sim.pool, 2, 1000, /*epochs=*/25, background, progress_path),
                      {"/ppos_sim"}, settings, {});
  driver.join(0, info_of(sim.pool, "/sim"));
  DrivenRun out;
  std::vector<double> actions;
  const auto take = [&](const training::StepReport& r) {
    if (r.evaluations.size() > 1) ++out.reports_with_two;
    for (const training::EvaluationReport& e : r.evaluations) {
      std::string line = std::to_string(e.epoch) + " " + std::to_string(e.env_steps) + " " +
                         std::to_string(e.gradient_steps);
      for (double x : e.result.returns) line += " " + bits(x);
      if (e.recording) {
        for (const training::RecordedStep& step : e.recording->steps) {
          for (double x : step.observation) line += " " + bits(x);
          line += " " + bits(step.reward);
        }
      }
      out.evaluations.push_back(line);
    }
  };
  const training::StepReport* r = &driver.step(0, sim.reset());
  take(*r);
  while (!r->run_over) {
    actions.assign(r->actions.actions, r->actions.actions + 2);
    training::ActionsOut a;
    a.actions = actions.data();
    r = &driver.step(0, sim.step(a));
    take(*r);
  }
  out.learner = state_of(driver.run().agent());
  out.beside = driver.run().times().evaluating_beside;
  std::ifstream in(progress_path);
  std::stringstream text;
  text << in.rdbuf();
  // The time columns (steps_per_second, *_seconds) differ from run to run; no other may.
  const std::vector<std::string>& columns = training::progress_columns();
  const auto is_time = [](const std::string& name) {
    const std::string suffix = "_seconds";
    return name == "steps_per_second" ||
           (name.size() > suffix.size() &&
            name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0);
  };
  for (std::string row; std::getline(text, row);) {
    if (row.rfind("update,", 0) == 0) {
      std::vector<std::string> fields;
      std::stringstream cells(row);
      for (std::string f; std::getline(cells, f, ',');) fields.push_back(f);
      for (std::size_t k = 0; k < fields.size() && k < columns.size(); ++k) {
        if (is_time(columns[k])) fields[k] = "t";
      }
      row.clear();
      for (const std::string& f : fields) row += f + ",";
    }
    out.progress += row + "\n";
  }
  return out;
}

}  // namespace

// Background evaluations change when the work is done, not what it gives: the same
// evaluations (counters, returns, recorded steps, bit for bit), progress rows in the same
// order, the same learner.
TEST(StreamDriver, BackgroundEvaluationsGiveEveryNumberAndRowOfEvaluationsInLine) {
  const std::string dir = ::testing::TempDir();
  const DrivenRun in_line = drive(false, dir + "ppos_in_line.progress.csv");
  const DrivenRun background = drive(true, dir + "ppos_background.progress.csv");
  ASSERT_EQ(in_line.evaluations.size(), 25u);
  EXPECT_EQ(in_line.reports_with_two, 0);
  EXPECT_EQ(in_line.beside, 0.0);
  EXPECT_GT(background.beside, 0.0);  // they did run on their thread
  EXPECT_EQ(background.evaluations, in_line.evaluations);
  EXPECT_EQ(background.progress, in_line.progress);
  EXPECT_EQ(background.learner, in_line.learner);
  EXPECT_NE(in_line.progress.find("\nevaluation,"), std::string::npos);
}

// The driver adds no number of its own: the same steps through TrainingRun alone give the
// same learner, bit for bit.
TEST(StreamDriver, LeavesEveryNumberOfTheRunWhatTrainingRunMakesOfTheSteps) {
  Sim sim(2, 3, "/sim");
  StreamDriver driver(make_run(sim.pool, 2, 200), {"/ppos_sim"}, {}, {});
  driver.join(0, info_of(sim.pool, "/sim"));
  std::vector<double> actions;
  for (const training::StepReport* r = &driver.step(0, sim.reset()); !r->run_over;) {
    actions.assign(r->actions.actions, r->actions.actions + 2);
    training::ActionsOut a;
    a.actions = actions.data();
    r = &driver.step(0, sim.step(a));
  }
  envs::EnvPool pool("InvertedPendulum", 2, 1, 3);
  training::EnvPoolStream stream(pool);
  std::unique_ptr<training::TrainingRun> direct = make_run(pool, 2, 200);
  core::EnvStepView view = training::to_step_view(stream.reset());
  for (;;) {
    const core::StepOutcome& out = direct->step(0, view);
    if (out.finished) break;
    view = training::to_step_view(stream.step(out.actions->data()));
  }
  EXPECT_EQ(state_of(driver.run().agent()), state_of(direct->agent()));
}

// The trainer node calls the driver under one mutex, except from its service thread, which
// answers during updates: ~env_info reads the refusal counts and ~get_action the policy
// snapshot without the lock. Those two are safe from any thread (atomic counts, a locked
// snapshot); the sanitizer build (TSan) runs this case.
TEST(StreamDriver, RefusalCountsAndThePolicySnapshotAreReadableFromAnyThread) {
  Sim sim(2, 1, "/sim");
  StreamDriver driver(make_run(sim.pool, 2, 10000), {"/ppos_sim"}, {}, {});
  driver.join(0, info_of(sim.pool, "/sim"));
  std::mutex mutex;
  std::atomic<bool> done{false};
  std::thread service([&] {
    std::uint64_t seen = 0;
    while (!done) {
      seen = std::max(seen, driver.refused_foreign());
      EXPECT_NE(driver.run().trainer().policy_snapshot(), nullptr);
    }
    EXPECT_LE(seen, 200u);
  });
  training::ObservationView forged = sim.reset();
  forged.publisher = "/rogue";
  for (int k = 0; k < 200; ++k) {
    std::lock_guard<std::mutex> lock(mutex);
    driver.step(0, k % 2 ? forged : sim.view);
  }
  done = true;
  service.join();
  EXPECT_EQ(driver.refused_foreign(), 100u);
}
