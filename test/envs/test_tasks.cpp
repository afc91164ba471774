// Task tests: model facts against Gym's (v2/v3 tasks compiled with MuJoCo 2.2.2), rewards
// recomputed from the simulator state, termination, truncation, determinism, action validation and
// clipping, observation layouts and error messages.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/envs/task.hpp"
#include "ppos/envs/task_registry.hpp"
#include "test_support.hpp"

namespace ppos::envs {
namespace {

using testing_support::random_action;

// A number as printed in the spec, with one unit of its last printed digit as tolerance (not
// half: some of the spec's figures were rounded twice, e.g. bshin 1.587448 printed as 1.5875).
struct Printed {
  double value;
  double tol;
  explicit Printed(const char* text) : value(std::strtod(text, nullptr)), tol(1.0) {
    const char* dot = std::strchr(text, '.');
    if (dot != nullptr) tol = std::pow(10.0, -static_cast<double>(std::strlen(dot + 1)));
  }
};

struct BodyMass {
  const char* body;
  const char* mass;  // kg, as printed in the spec
};

// The facts of each Gym task (gym 0.26.2, compiled with MuJoCo 2.2.2).
struct TaskFacts {
  const char* name;
  int nq, nv, nu, obs_dim;
  double timestep;  // s
  int integrator;   // mjtIntegrator
  int frame_skip;
  int max_episode_steps;
  const char* total_mass;  // kg, printed
  std::vector<BodyMass> masses;
  std::vector<double> gears;
  double ctrl_limit;  // symmetric control range
  std::vector<std::string> terms;
  double qpos_noise;  // reset noise bound on qpos (uniform); 0 = see the test
  bool has_termination;
};

const std::vector<TaskFacts>& all_facts() {
  static const std::vector<TaskFacts> facts = {
      {"HalfCheetah",
       9,
       9,
       6,
       17,
       0.01,
       mjINT_EULER,
       5,
       1000,
       "14.0",
       {{"torso", "6.2502"},
        {"bthigh", "1.5435"},
        {"bshin", "1.5875"},
        {"bfoot", "1.0954"},
        {"fthigh", "1.4381"},
        {"fshin", "1.2008"},
        {"ffoot", "0.8845"}},
       {120, 90, 60, 120, 60, 30},
       1.0,
       {"forward", "ctrl_cost"},
       0.1,
       false},
      {"Ant",
       15,
       14,
       8,
       111,
       0.01,
       mjINT_RK4,
       5,
       1000,
       "0.91088",
       {{"torso", "0.32725"},
        {"front_left_leg", "0.039158"},
        {"aux_1", "0.039158"},
        {"aux_4", "0.039158"}},
       {150, 150, 150, 150, 150, 150, 150, 150},
       1.0,
       {"forward", "ctrl_cost", "contact_cost", "healthy"},
       0.1,
       true},
      {"Humanoid",
       24,
       23,
       17,
       376,
       0.003,
       mjINT_RK4,
       5,
       1000,
       "42.116",
       {{"torso", "8.9075"},
        {"lwaist", "2.2620"},
        {"pelvis", "6.6162"},
        {"right_thigh", "4.7518"},
        {"left_thigh", "4.7518"},
        {"right_shin", "2.7557"},
        {"left_shin", "2.7557"},
        {"right_foot", "1.7671"},
        {"left_foot", "1.7671"},
        {"right_upper_arm", "1.6611"},
        {"left_upper_arm", "1.6611"},
        {"right_lower_arm", "1.2295"},
        {"left_lower_arm", "1.2295"}},
       {100, 100, 100, 100, 100, 300, 200, 100, 100, 300, 200, 25, 25, 25, 25, 25, 25},
       0.4,
       {"forward", "ctrl_cost", "contact_cost", "healthy"},
       0.01,
       true},
      {"Swimmer",
       5,
       5,
       2,
       8,
       0.01,
       mjINT_RK4,
       4,
       1000,
       "106.81",
       {{"torso", "35.605"}, {"mid", "35.605"}, {"back", "35.605"}},
       {150, 150},
       1.0,
       {"forward", "ctrl_cost"},
       0.1,
       false},
      // Reacher: the spec gives body masses only; the total is their sum (tolerances added).
      {"Reacher",
       4,
       4,
       2,
       11,
       0.01,
       mjINT_RK4,
       2,
       50,
       nullptr,
       {{"body0", "0.035605"},
        {"body1", "0.035605"},
        {"fingertip", "0.0041888"},
        {"target", "0.0030536"}},
       {200, 200},
       1.0,
       {"distance", "ctrl_cost"},
       0.1,
       false},
      {"Hopper",
       6,
       6,
       3,
       11,
       0.002,
       mjINT_RK4,
       4,
       1000,
       "15.82",
       {{"torso", "3.6652"}, {"thigh", "4.0579"}, {"leg", "2.7814"}, {"foot", "5.3156"}},
       {200, 200, 200},
       1.0,
       {"forward", "ctrl_cost", "healthy"},
       0.005,
       true},
      {"Walker2d",
       9,
       9,
       6,
       17,
       0.002,
       mjINT_RK4,
       4,
       1000,
       "23.677",
       {{"torso", "3.6652"},
        {"thigh", "4.0579"},
        {"leg", "2.7814"},
        {"foot", "3.1667"},
        {"thigh_left", "4.0579"},
        {"leg_left", "2.7814"},
        {"foot_left", "3.1667"}},
       {100, 100, 100, 100, 100, 100},
       1.0,
       {"forward", "ctrl_cost", "healthy"},
       0.005,
       true},
      // InvertedPendulum: total = cart + pole as printed.
      {"InvertedPendulum",
       2,
       2,
       1,
       4,
       0.02,
       mjINT_RK4,
       2,
       1000,
       nullptr,
       {{"cart", "10.472"}, {"pole", "5.0186"}},
       {100},
       3.0,
       {"alive"},
       0.01,
       true},
  };
  return facts;
}

const TaskFacts& facts_of(const std::string& name) {
  for (const TaskFacts& f : all_facts()) {
    if (name == f.name) return f;
  }
  throw std::invalid_argument("no facts for " + name);
}

std::vector<double> copy_of(const double* p, int n) {
  return std::vector<double>(p, p + n);
}

// The mjData quantities a reward needs from before a step.
struct Before {
  std::vector<double> qpos, xpos, xipos;
  explicit Before(const Task& t)
      : qpos(copy_of(t.data()->qpos, t.model()->nq)),
        xpos(copy_of(t.data()->xpos, 3 * t.model()->nbody)),
        xipos(copy_of(t.data()->xipos, 3 * t.model()->nbody)) {}
};

double sum_sq(const std::vector<double>& a) {
  double s = 0;
  for (double v : a) s += v * v;
  return s;
}

int body(const mjModel* m, const char* name) {
  const int id = mj_name2id(m, mjOBJ_BODY, name);
  if (id < 0) throw std::runtime_error(std::string("model has no body ") + name);
  return id;
}

// Gym's reward formula of each task, recomputed from the simulator state.
double spec_reward(const Task& t, const Before& before, const std::vector<double>& a) {
  const std::string& name = t.name();
  const mjModel* m = t.model();
  const mjData* d = t.data();
  const double dt = m->opt.timestep * t.frame_skip();
  const double qx_vel = (d->qpos[0] - before.qpos[0]) / dt;
  if (name == "HalfCheetah") return 1.0 * qx_vel - 0.1 * sum_sq(a);
  if (name == "Swimmer") return 1.0 * qx_vel - 1e-4 * sum_sq(a);
  if (name == "Hopper" || name == "Walker2d") return 1.0 * qx_vel + 1.0 - 0.001 * sum_sq(a);
  if (name == "InvertedPendulum") return 1.0;
  if (name == "Ant") {
    const int torso = body(m, "torso");
    const double x_vel = (d->xpos[3 * torso] - before.xpos[3 * torso]) / dt;
    double contact = 0;
    for (int i = 0; i < 6 * m->nbody; ++i) {
      const double f = std::min(std::max(d->cfrc_ext[i], -1.0), 1.0);
      contact += f * f;
    }
    return x_vel + 1.0 - 0.5 * sum_sq(a) - 5e-4 * contact;
  }
  if (name == "Humanoid") {
    double mass = 0, com_before = 0, com_after = 0;
    for (int b = 0; b < m->nbody; ++b) {
      mass += m->body_mass[b];
      com_before += m->body_mass[b] * before.xipos[3 * b];
      com_after += m->body_mass[b] * d->xipos[3 * b];
    }
    const double x_vel = (com_after / mass - com_before / mass) / dt;
    double contact = 0;
    for (int i = 0; i < 6 * m->nbody; ++i) contact += d->cfrc_ext[i] * d->cfrc_ext[i];
    return 1.25 * x_vel + 5.0 - 0.1 * sum_sq(a) - std::min(5e-7 * contact, 10.0);
  }
  if (name == "Reacher") {
    // From the positions before the step.
    const int tip = body(m, "fingertip"), target = body(m, "target");
    double dist_sq = 0;
    for (int k = 0; k < 3; ++k) {
      const double diff = before.xpos[3 * tip + k] - before.xpos[3 * target + k];
      dist_sq += diff * diff;
    }
    return -std::sqrt(dist_sq) - sum_sq(a);
  }
  throw std::invalid_argument("no reward formula for " + name);
}

class EachTask : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    facts_ = &facts_of(GetParam());
    task_ = make_task(GetParam());
    task_->seed(7);
    obs_.resize(static_cast<std::size_t>(task_->obs_dim()));
    task_->reset(obs_.data());
  }
  const TaskFacts* facts_ = nullptr;
  std::unique_ptr<Task> task_;
  std::vector<double> obs_;
};

TEST_P(EachTask, SizesAndTimingMatchSpec) {
  const TaskFacts& f = *facts_;
  const mjModel* m = task_->model();
  EXPECT_EQ(task_->name(), f.name);
  EXPECT_EQ(m->nq, f.nq);
  EXPECT_EQ(m->nv, f.nv);
  EXPECT_EQ(m->nu, f.nu);
  EXPECT_EQ(task_->obs_dim(), f.obs_dim);
  EXPECT_EQ(task_->act_dim(), f.nu);
  EXPECT_DOUBLE_EQ(m->opt.timestep, f.timestep);
  EXPECT_EQ(m->opt.integrator, f.integrator);
  EXPECT_EQ(task_->frame_skip(), f.frame_skip);
  EXPECT_DOUBLE_EQ(task_->dt(), f.timestep * f.frame_skip);
  EXPECT_EQ(task_->max_episode_steps(), f.max_episode_steps);
  EXPECT_EQ(task_->reward_term_names(), f.terms);
  EXPECT_EQ(task_->reward_terms().size(), f.terms.size());
  ASSERT_EQ(task_->action_low().size(), static_cast<std::size_t>(f.nu));
  for (int i = 0; i < f.nu; ++i) {
    EXPECT_DOUBLE_EQ(task_->action_low()[i], -f.ctrl_limit) << "actuator " << i;
    EXPECT_DOUBLE_EQ(task_->action_high()[i], f.ctrl_limit) << "actuator " << i;
  }
  EXPECT_EQ(task_->elapsed_steps(), 0);
}

TEST_P(EachTask, SolverMediumAndInitialStateMatchSpec) {
  const std::string name = GetParam();
  const mjModel* m = task_->model();
  const bool humanoid = name == "Humanoid", swimmer = name == "Swimmer";
  EXPECT_EQ(m->opt.solver, humanoid ? mjSOL_PGS : mjSOL_NEWTON);
  EXPECT_EQ(m->opt.iterations, humanoid ? 50 : 100);
  EXPECT_EQ(m->opt.cone, mjCONE_PYRAMIDAL);
  EXPECT_DOUBLE_EQ(m->opt.gravity[2], -9.81);
  EXPECT_DOUBLE_EQ(m->opt.density, swimmer ? 4000.0 : 0.0);
  EXPECT_DOUBLE_EQ(m->opt.viscosity, swimmer ? 0.1 : 0.0);

  std::vector<double> qpos0(static_cast<std::size_t>(m->nq), 0.0);
  if (name == "Ant" || name == "Humanoid") {
    qpos0[2] = humanoid ? 1.4 : 0.75;
    qpos0[3] = 1.0;  // identity quaternion
  } else if (name == "Hopper" || name == "Walker2d") {
    qpos0[1] = 1.25;  // rootz has ref = 1.25
  } else if (name == "Reacher") {
    qpos0[2] = 0.1;  // target slides have ref (0.1, -0.1)
    qpos0[3] = -0.1;
  }
  for (int i = 0; i < m->nq; ++i) EXPECT_NEAR(m->qpos0[i], qpos0[i], 1e-12) << "qpos0[" << i << "]";
}

TEST_P(EachTask, MassesMatchSpec) {
  const TaskFacts& f = *facts_;
  const mjModel* m = task_->model();
  double total = 0;
  for (int b = 0; b < m->nbody; ++b) total += m->body_mass[b];
  double expected_total = 0, total_tol = 0;
  for (const BodyMass& bm : f.masses) {
    const Printed p(bm.mass);
    const int id = mj_name2id(m, mjOBJ_BODY, bm.body);
    ASSERT_GE(id, 0) << "no body " << bm.body;
    EXPECT_NEAR(m->body_mass[id], p.value, p.tol) << bm.body;
    expected_total += p.value;
    total_tol += p.tol;
  }
  if (f.total_mass != nullptr) {
    const Printed p(f.total_mass);
    expected_total = p.value;
    total_tol = p.tol;
  }
  EXPECT_NEAR(total, expected_total, total_tol);
}

TEST_P(EachTask, ActuatorGearsMatchSpec) {
  const TaskFacts& f = *facts_;
  const mjModel* m = task_->model();
  ASSERT_EQ(static_cast<std::size_t>(m->nu), f.gears.size());
  for (int i = 0; i < m->nu; ++i) {
    EXPECT_NEAR(m->actuator_gear[6 * i], f.gears[i], 0.5) << "actuator " << i;
    EXPECT_EQ(m->actuator_trntype[i], mjTRN_JOINT) << "actuator " << i;
  }
}

TEST_P(EachTask, RewardMatchesSpecFormulaAndTermsSumToIt) {
  std::mt19937_64 gen(11);
  int checked = 0;
  for (int step = 0; step < 40; ++step) {
    const std::vector<double> a = random_action(*task_, gen);
    const Before before(*task_);
    const StepOutcome r = task_->step(a.data(), static_cast<int>(a.size()), obs_.data());
    const double expected = spec_reward(*task_, before, a);
    EXPECT_NEAR(r.reward, expected, 1e-9 * (1.0 + std::abs(expected))) << "step " << step;
    double sum = 0;
    for (double t : task_->reward_terms()) sum += t;
    EXPECT_EQ(sum, r.reward) << "step " << step;
    ++checked;
    if (r.terminated || r.truncated) task_->reset(obs_.data());
  }
  EXPECT_EQ(checked, 40);
}

TEST_P(EachTask, ResetNoiseWithinSpecBounds) {
  const TaskFacts& f = *facts_;
  const mjModel* m = task_->model();
  const mjData* d = task_->data();
  const int n_noisy = (GetParam() == "Reacher") ? 2 : m->nq;  // Reacher's target is the goal
  for (int i = 0; i < n_noisy; ++i) {
    EXPECT_LE(std::abs(d->qpos[i] - m->qpos0[i]), f.qpos_noise) << "qpos[" << i << "]";
  }
  bool any_noise = false;
  for (int i = 0; i < m->nq; ++i) any_noise |= d->qpos[i] != m->qpos0[i];
  EXPECT_TRUE(any_noise);
  EXPECT_EQ(d->time, 0.0);
}

TEST_P(EachTask, TimeLimitTruncatesWithoutTerminating) {
  TaskOptions options;
  options.max_episode_steps = 5;
  auto task = make_task(GetParam(), "", options);
  EXPECT_EQ(task->max_episode_steps(), 5);
  task->seed(3);
  task->reset(obs_.data());
  const std::vector<double> zero(static_cast<std::size_t>(task->act_dim()), 0.0);
  for (int i = 1; i <= 5; ++i) {
    const StepOutcome r = task->step(zero.data(), task->act_dim(), obs_.data());
    EXPECT_FALSE(r.terminated) << "step " << i;
    EXPECT_EQ(r.truncated, i == 5) << "step " << i;
    EXPECT_EQ(task->elapsed_steps(), i);
  }
  task->reset(obs_.data());
  EXPECT_EQ(task->elapsed_steps(), 0);
}

TEST_P(EachTask, SameSeedSameTrajectoryDifferentSeedDifferent) {
  auto run = [&](std::uint64_t seed) {
    auto task = make_task(GetParam());
    task->seed(seed);
    std::vector<double> trace, obs(static_cast<std::size_t>(task->obs_dim()));
    task->reset(obs.data());
    trace.insert(trace.end(), obs.begin(), obs.end());
    std::mt19937_64 gen(99);  // same actions in every run
    for (int step = 0; step < 100; ++step) {
      const std::vector<double> a = random_action(*task, gen);
      const StepOutcome r = task->step(a.data(), task->act_dim(), obs.data());
      trace.insert(trace.end(), obs.begin(), obs.end());
      trace.push_back(r.reward);
      trace.push_back(r.terminated ? 1.0 : 0.0);
      if (r.terminated || r.truncated) {
        task->reset(obs.data());
        trace.insert(trace.end(), obs.begin(), obs.end());
      }
    }
    return trace;
  };
  const std::vector<double> a = run(1234), b = run(1234), c = run(1235);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));  // bit for bit
  EXPECT_NE(std::vector<double>(a.begin(), a.begin() + task_->obs_dim()),
            std::vector<double>(c.begin(), c.begin() + task_->obs_dim()));
}

TEST_P(EachTask, BadActionThrowsAndDoesNotStep) {
  std::mt19937_64 gen(5);
  const std::vector<double> warmup = random_action(*task_, gen);
  task_->step(warmup.data(), task_->act_dim(), obs_.data());
  const mjModel* m = task_->model();
  const std::vector<double> qpos = copy_of(task_->data()->qpos, m->nq);
  const std::vector<double> qvel = copy_of(task_->data()->qvel, m->nv);
  const double time = task_->data()->time;
  const std::vector<double> obs_before = obs_;
  const int n = task_->act_dim();
  const std::string name = task_->name();

  auto expect_throw = [&](std::vector<double> a, int size, const std::string& message) {
    try {
      task_->step(a.data(), size, obs_.data());
      ADD_FAILURE() << "no exception for: " << message;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
    EXPECT_EQ(copy_of(task_->data()->qpos, m->nq), qpos);
    EXPECT_EQ(copy_of(task_->data()->qvel, m->nv), qvel);
    EXPECT_EQ(task_->data()->time, time);
    EXPECT_EQ(task_->elapsed_steps(), 1);
    EXPECT_EQ(obs_, obs_before);
  };
  std::vector<double> a(static_cast<std::size_t>(n + 1), 0.0);
  expect_throw(
      a, n + 1,
      name + ": action has " + std::to_string(n + 1) + " values, expected " + std::to_string(n));
  expect_throw(
      a, n - 1,
      name + ": action has " + std::to_string(n - 1) + " values, expected " + std::to_string(n));
  std::vector<double> bad(static_cast<std::size_t>(n), 0.0);
  bad[n - 1] = std::numeric_limits<double>::quiet_NaN();
  expect_throw(bad, n, name + ": action[" + std::to_string(n - 1) + "] is NaN");
  bad[n - 1] = std::numeric_limits<double>::infinity();
  expect_throw(bad, n, name + ": action[" + std::to_string(n - 1) + "] is +Inf");
  bad[0] = -std::numeric_limits<double>::infinity();
  expect_throw(bad, n, name + ": action[0] is -Inf");
}

TEST_P(EachTask, OutOfRangeActionIsClippedAndCallerArrayKept) {
  auto twin = make_task(GetParam());
  twin->seed(7);
  std::vector<double> twin_obs(obs_.size());
  twin->reset(twin_obs.data());
  ASSERT_EQ(twin_obs, obs_);
  std::mt19937_64 gen(21);
  for (int step = 0; step < 10; ++step) {
    const std::vector<double> wild = random_action(*task_, gen, 4.0);  // mostly out of range
    std::vector<double> clipped = wild;
    for (std::size_t i = 0; i < clipped.size(); ++i) {
      clipped[i] = std::clamp(clipped[i], task_->action_low()[i], task_->action_high()[i]);
    }
    const std::vector<double> caller_copy = wild;
    const StepOutcome r1 = task_->step(wild.data(), task_->act_dim(), obs_.data());
    const StepOutcome r2 = twin->step(clipped.data(), twin->act_dim(), twin_obs.data());
    EXPECT_EQ(wild, caller_copy);
    EXPECT_EQ(r1.reward, r2.reward);
    EXPECT_EQ(r1.terminated, r2.terminated);
    EXPECT_EQ(obs_, twin_obs);
    for (int i = 0; i < task_->act_dim(); ++i) EXPECT_EQ(task_->data()->ctrl[i], clipped[i]);
    if (r1.terminated) break;
  }
}

TEST_P(EachTask, UnhealthyStateTerminatesAndStillPaysHealthyReward) {
  const std::string name = GetParam();
  if (!facts_->has_termination) {
    // Never-terminating tasks: a long random run never terminates.
    std::mt19937_64 gen(8);
    for (int step = 0; step < 60; ++step) {
      const std::vector<double> a = random_action(*task_, gen);
      EXPECT_FALSE(task_->step(a.data(), task_->act_dim(), obs_.data()).terminated);
    }
    return;
  }
  const mjModel* m = task_->model();
  const std::vector<double> zero(static_cast<std::size_t>(task_->act_dim()), 0.0);
  // From the (noisy) initial state the task is healthy.
  EXPECT_FALSE(task_->step(zero.data(), task_->act_dim(), obs_.data()).terminated);

  std::vector<double> qpos = copy_of(m->qpos0, m->nq);
  std::vector<double> qvel(static_cast<std::size_t>(m->nv), 0.0);
  double bonus = 1.0;
  if (name == "Ant") {
    qpos[2] = 1.5;  // torso above healthy_z_range (0.2, 1.0)
  } else if (name == "Humanoid") {
    qpos[2] = 2.5;  // above (1.0, 2.0)
    bonus = 5.0;
  } else if (name == "Hopper") {
    qpos[2] = 0.5;  // pitch outside (-0.2, 0.2)
  } else if (name == "Walker2d") {
    qpos[2] = 1.5;  // pitch outside (-1, 1)
  } else if (name == "InvertedPendulum") {
    qpos[1] = 0.5;  // |pole angle| > 0.2
  }
  task_->set_state(qpos.data(), qvel.data());
  const StepOutcome r = task_->step(zero.data(), task_->act_dim(), obs_.data());
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(task_->reward_terms().back(), bonus);  // healthy/alive term paid on that step too
}

INSTANTIATE_TEST_SUITE_P(AllTasks, EachTask, ::testing::ValuesIn(task_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

// ---------------------------------------------------------------------------------------------
// Task-specific checks.

std::unique_ptr<Task> reset_task(const std::string& name, std::vector<double>& obs,
                                 const TaskOptions& options = {}) {
  auto task = make_task(name, "", options);
  task->seed(17);
  obs.resize(static_cast<std::size_t>(task->obs_dim()));
  task->reset(obs.data());
  return task;
}

void run_random(Task& task, std::vector<double>& obs, int steps, std::uint64_t seed = 4) {
  std::mt19937_64 gen(seed);
  for (int i = 0; i < steps; ++i) {
    const std::vector<double> a = random_action(task, gen);
    const StepOutcome r = task.step(a.data(), task.act_dim(), obs.data());
    if (r.terminated || r.truncated) task.reset(obs.data());
  }
}

TEST(TaskRegistry, NamesAndUnknownTask) {
  const std::vector<std::string> expected = {
      "HalfCheetah", "Ant",    "Humanoid", "Swimmer",
      "Reacher",     "Hopper", "Walker2d", "InvertedPendulum"};
  EXPECT_EQ(task_names(), expected);
  try {
    make_task("Cheetah");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'Cheetah'"), std::string::npos) << msg;
    for (const std::string& n : expected) EXPECT_NE(msg.find(n), std::string::npos) << msg;
  }
}

TEST(TaskRegistry, MissingModelFileIsNamed) {
  const std::string dir = "/nonexistent/ppos_models";
  try {
    make_task("Hopper", dir);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("cannot load model '/nonexistent/ppos_models/hopper.xml'"),
              std::string::npos)
        << msg;
  }
}

TEST(TaskRegistry, ModelOfWrongSizeIsRejectedWithPath) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("ppos_envs_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "hopper.xml").string();
  std::ofstream(path) << "<mujoco><worldbody><body><joint type='slide'/>"
                         "<geom size='0.1'/></body></worldbody></mujoco>";
  try {
    make_task("Hopper", dir.string());
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("nq=1 (expected 6)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("nu=0 (expected 3)"), std::string::npos) << msg;
  }
  std::ofstream(path) << "<mujoco><worldbody><bogus/></worldbody></mujoco>";
  try {
    load_model(path);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot load model '" + path + "': "), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(TaskRegistry, ModelDirFromEnvironmentAndSharedModel) {
  const std::string source_dir = default_model_dir();
  ASSERT_TRUE(std::filesystem::exists(source_dir + "/hopper.xml")) << source_dir;
  ::setenv("PPOS_MODEL_DIR", "/some/where", 1);
  EXPECT_EQ(default_model_dir(), "/some/where");
  EXPECT_EQ(task_model_path("Walker2d"), "/some/where/walker2d.xml");
  ::unsetenv("PPOS_MODEL_DIR");
  EXPECT_EQ(default_model_dir(), source_dir);

  const LoadedModel model = load_model(task_model_path("Hopper"));
  auto a = make_task("Hopper", model);
  auto b = make_task("Hopper", model);
  EXPECT_EQ(a->model(), b->model());  // one compiled model, two mjData
  EXPECT_NE(a->data(), b->data());
  EXPECT_EQ(a->model_path(), model.path);
  EXPECT_THROW(make_task("Walker2d", model), std::runtime_error);  // wrong model for the task
}

TEST(HalfCheetah, ObservationLayoutAndFullEpisodeLength) {
  std::vector<double> obs;
  auto task = reset_task("HalfCheetah", obs);
  const std::vector<double> zero(6, 0.0);
  for (int i = 1; i <= 1000; ++i) {
    const StepOutcome r = task->step(zero.data(), 6, obs.data());
    ASSERT_FALSE(r.terminated);
    ASSERT_EQ(r.truncated, i == 1000) << i;
  }
  const mjData* d = task->data();
  for (int i = 0; i < 8; ++i) EXPECT_EQ(obs[i], d->qpos[1 + i]);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(obs[8 + i], d->qvel[i]);
}

TEST(Ant, ObservationLayoutWithRealContactForces) {
  std::vector<double> obs;
  auto task = reset_task("Ant", obs);
  for (int i = 27; i < 111; ++i) EXPECT_EQ(obs[i], 0.0);  // no forces computed at reset
  std::mt19937_64 gen(4);
  bool any_force = false, any_contact_cost = false;
  for (int step = 0; step < 40; ++step) {
    const std::vector<double> a = random_action(*task, gen);
    const StepOutcome r = task->step(a.data(), 8, obs.data());
    const mjData* d = task->data();
    for (int i = 0; i < 13; ++i) ASSERT_EQ(obs[i], d->qpos[2 + i]);
    for (int i = 0; i < 14; ++i) ASSERT_EQ(obs[13 + i], d->qvel[i]);
    for (int i = 0; i < 84; ++i) {
      ASSERT_EQ(obs[27 + i], std::min(std::max(d->cfrc_ext[i], -1.0), 1.0));
      any_force |= obs[27 + i] != 0.0;
    }
    for (int i = 0; i < 6; ++i) ASSERT_EQ(obs[27 + i], 0.0);  // world row
    any_contact_cost |= task->reward_terms()[2] < 0.0;
    if (r.terminated) break;
  }
  EXPECT_TRUE(any_force) << "the ant lands on the floor";
  EXPECT_TRUE(any_contact_cost);
}

TEST(Ant, ZeroContactForcesOption) {
  TaskOptions options;
  options.zero_contact_forces = true;
  std::vector<double> obs;
  auto task = reset_task("Ant", obs, options);
  run_random(*task, obs, 30);
  for (int i = 27; i < 111; ++i) EXPECT_EQ(obs[i], 0.0);
  EXPECT_EQ(task->reward_terms()[2], 0.0);
}

TEST(Humanoid, ObservationLayout) {
  std::vector<double> obs;
  auto task = reset_task("Humanoid", obs);
  std::mt19937_64 gen(4);
  bool any_force = false;
  for (int step = 0; step < 40; ++step) {
    const std::vector<double> a = random_action(*task, gen);
    const StepOutcome r = task->step(a.data(), 17, obs.data());
    const mjData* d = task->data();
    int k = 0;
    for (int i = 2; i < 24; ++i) ASSERT_EQ(obs[k++], d->qpos[i]);
    for (int i = 0; i < 23; ++i) ASSERT_EQ(obs[k++], d->qvel[i]);
    for (int i = 0; i < 140; ++i) ASSERT_EQ(obs[k++], d->cinert[i]);
    for (int i = 0; i < 84; ++i) ASSERT_EQ(obs[k++], d->cvel[i]);
    for (int i = 0; i < 23; ++i) ASSERT_EQ(obs[k++], d->qfrc_actuator[i]);
    for (int i = 0; i < 84; ++i) {
      ASSERT_EQ(obs[k], d->cfrc_ext[i]);
      any_force |= obs[k++] != 0.0;
    }
    ASSERT_EQ(k, 376);
    for (int i = 0; i < 6; ++i) ASSERT_EQ(obs[269 + i], 0.0);  // free joint has no actuator
    if (r.terminated) break;
  }
  EXPECT_TRUE(any_force) << "the feet reach the floor";

  TaskOptions options;
  options.zero_contact_forces = true;
  auto parity = reset_task("Humanoid", obs, options);
  run_random(*parity, obs, 40);
  for (int i = 292; i < 376; ++i) EXPECT_EQ(obs[i], 0.0);
  EXPECT_EQ(parity->reward_terms()[2], 0.0);
}

TEST(Swimmer, ObservationLayout) {
  std::vector<double> obs;
  auto task = reset_task("Swimmer", obs);
  run_random(*task, obs, 10);
  const mjData* d = task->data();
  for (int i = 0; i < 3; ++i) EXPECT_EQ(obs[i], d->qpos[2 + i]);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(obs[3 + i], d->qvel[i]);
  EXPECT_EQ(d->ncon, 0);  // the swimmer has no contacts at all
}

TEST(Reacher, GoalSamplingAndObservationLayout) {
  std::vector<double> obs;
  auto task = reset_task("Reacher", obs);
  const mjModel* m = task->model();
  const int target = mj_name2id(m, mjOBJ_BODY, "target");
  for (int episode = 0; episode < 20; ++episode) {
    task->seed(static_cast<std::uint64_t>(episode));
    task->reset(obs.data());
    const mjData* d = task->data();
    EXPECT_LT(std::hypot(d->qpos[2], d->qpos[3]), 0.2);
    EXPECT_EQ(d->qvel[2], 0.0);
    EXPECT_EQ(d->qvel[3], 0.0);
    EXPECT_LE(std::abs(d->qvel[0]), 0.005);
    EXPECT_NEAR(d->xpos[3 * target], d->qpos[2], 1e-12);  // target slides have ref = qpos0
    EXPECT_NEAR(d->xpos[3 * target + 1], d->qpos[3], 1e-12);
    // Right after reset (mj_forward) the fingertip obeys the spec's two-link kinematics.
    const int tip = mj_name2id(m, mjOBJ_BODY, "fingertip");
    const double q0 = d->qpos[0], q01 = d->qpos[0] + d->qpos[1];
    EXPECT_NEAR(d->xpos[3 * tip], 0.1 * std::cos(q0) + 0.11 * std::cos(q01), 1e-9);
    EXPECT_NEAR(d->xpos[3 * tip + 1], 0.1 * std::sin(q0) + 0.11 * std::sin(q01), 1e-9);
  }
  run_random(*task, obs, 10);
  const mjData* d = task->data();
  const int tip = mj_name2id(m, mjOBJ_BODY, "fingertip");
  EXPECT_EQ(obs[0], std::cos(d->qpos[0]));
  EXPECT_EQ(obs[1], std::cos(d->qpos[1]));
  EXPECT_EQ(obs[2], std::sin(d->qpos[0]));
  EXPECT_EQ(obs[3], std::sin(d->qpos[1]));
  EXPECT_EQ(obs[4], d->qpos[2]);
  EXPECT_EQ(obs[5], d->qpos[3]);
  EXPECT_EQ(obs[6], d->qvel[0]);
  EXPECT_EQ(obs[7], d->qvel[1]);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(obs[8 + k], d->xpos[3 * tip + k] - d->xpos[3 * target + k]);
  EXPECT_NEAR(obs[10], 0.0, 1e-12);
}

TEST(Reacher, TruncatesAtFiftySteps) {
  std::vector<double> obs;
  auto task = reset_task("Reacher", obs);
  const std::vector<double> zero(2, 0.0);
  for (int i = 1; i <= 50; ++i) {
    const StepOutcome r = task->step(zero.data(), 2, obs.data());
    EXPECT_FALSE(r.terminated);
    EXPECT_EQ(r.truncated, i == 50) << i;
  }
}

TEST(Hopper, ObservationClipsVelocitiesAndStateRangeTerminates) {
  std::vector<double> obs;
  auto task = reset_task("Hopper", obs);
  const mjModel* m = task->model();
  std::vector<double> qpos = copy_of(m->qpos0, 6), qvel(6, 0.0);
  qvel[0] = 200.0;  // beyond healthy_state_range (-100, 100); also beyond the obs clip
  qvel[3] = -50.0;
  task->set_state(qpos.data(), qvel.data());
  task->observation(obs.data());
  for (int i = 0; i < 5; ++i) EXPECT_EQ(obs[i], qpos[1 + i]);
  EXPECT_EQ(obs[5], 10.0);
  EXPECT_EQ(obs[8], -10.0);
  const std::vector<double> zero(3, 0.0);
  EXPECT_TRUE(task->step(zero.data(), 3, obs.data()).terminated);
}

TEST(Hopper, TorsoTooLowTerminates) {
  std::vector<double> obs;
  auto task = reset_task("Hopper", obs);
  const mjModel* m = task->model();
  // Torso sunk to z = 0.5 (the leg pushed into the floor): the floor contact lifts it only a few
  // centimetres within one 8 ms step.
  std::vector<double> qpos = copy_of(m->qpos0, 6), qvel(6, 0.0);
  qpos[1] = 0.5;
  task->set_state(qpos.data(), qvel.data());
  const std::vector<double> zero(3, 0.0);
  const StepOutcome r = task->step(zero.data(), 3, obs.data());
  EXPECT_LT(task->data()->qpos[1], 0.7);
  EXPECT_TRUE(r.terminated);
}

TEST(Walker2d, ObservationLayoutAndHeightLimit) {
  std::vector<double> obs;
  auto task = reset_task("Walker2d", obs);
  const mjModel* m = task->model();
  std::vector<double> qpos = copy_of(m->qpos0, 9), qvel(9, 0.0);
  qvel[4] = 30.0;
  task->set_state(qpos.data(), qvel.data());
  task->observation(obs.data());
  for (int i = 0; i < 8; ++i) EXPECT_EQ(obs[i], qpos[1 + i]);
  EXPECT_EQ(obs[8 + 4], 10.0);
  qpos[1] = 2.5;  // above healthy_z_range (0.8, 2.0)
  qvel.assign(9, 0.0);
  task->set_state(qpos.data(), qvel.data());
  const std::vector<double> zero(6, 0.0);
  EXPECT_TRUE(task->step(zero.data(), 6, obs.data()).terminated);
}

TEST(InvertedPendulum, ObservationLayout) {
  std::vector<double> obs;
  auto task = reset_task("InvertedPendulum", obs);
  const double a = 0.5;
  task->step(&a, 1, obs.data());
  const mjData* d = task->data();
  EXPECT_EQ(obs[0], d->qpos[0]);
  EXPECT_EQ(obs[1], d->qpos[1]);
  EXPECT_EQ(obs[2], d->qvel[0]);
  EXPECT_EQ(obs[3], d->qvel[1]);
  EXPECT_EQ(d->ncon, 0);  // all geoms have contype 0
}

}  // namespace
}  // namespace ppos::envs
