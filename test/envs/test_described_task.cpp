// DescribedTask from descriptions built in code (the envs layer alone, no YAML): the observation
// sources, transforms, clips and scales against mjData; the reward quantities; the check against
// the model with the closest names; InvertedPendulum described equals the C++ task.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/envs/described_task.hpp"
#include "ppos/envs/task_registry.hpp"
#include "test_support.hpp"

namespace ppos::envs {
namespace {

using testing_support::random_action;

// A one-link arm with sites, sensors, and a site named like its body.
const char* const kArm = R"(<mujoco>
  <worldbody>
    <site name="goal" pos="0.3 0 0.1"/>
    <body name="arm" pos="0 0 0.1">
      <joint name="shoulder" type="hinge" axis="0 0 1" damping="0.1"/>
      <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.02"/>
      <site name="tip" pos="0.2 0 0"/>
      <site name="arm" pos="0 0 0"/>
    </body>
  </worldbody>
  <actuator><motor name="m" joint="shoulder" gear="1" ctrllimited="true" ctrlrange="-1 1"/></actuator>
  <sensor>
    <jointpos name="angle" joint="shoulder"/>
    <framepos name="tip_pos" objtype="site" objname="tip"/>
  </sensor>
</mujoco>)";

LoadedModel arm_model() {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("ppos_arm_" + std::to_string(::getpid()) + ".xml"))
          .string();
  std::ofstream(path) << kArm;
  return load_model(path);
}

ObservationTerm term(ObservationSource source, std::vector<std::string> names = {},
                     const std::string& origin = "") {
  ObservationTerm t;
  t.source = source;
  t.names = std::move(names);
  t.origin = origin;
  return t;
}

RewardTerm reward(const std::string& name, QuantityKind kind, std::vector<std::string> names,
                  double weight = 1.0) {
  RewardTerm r;
  r.name = name;
  r.quantity.kind = kind;
  r.quantity.names = std::move(names);
  r.weight = weight;
  return r;
}

TaskDescription arm_description() {
  TaskDescription d;
  d.name = "Arm";
  d.frame_skip = 2;
  d.time_limit = 30;
  d.observation = {term(ObservationSource::kSensor),
                   term(ObservationSource::kSitePosition, {"tip"}),
                   term(ObservationSource::kDifference, {"site:tip", "goal"}),
                   term(ObservationSource::kPreviousAction),
                   term(ObservationSource::kBodyVelocity, {"arm"}),
                   term(ObservationSource::kBodyOrientation, {"arm"}),
                   term(ObservationSource::kQvel)};
  d.observation.back().clip_low = -0.5;
  d.observation.back().clip_high = 0.5;
  d.observation.back().scale = {2.0};
  d.reward = {reward("reach", QuantityKind::kDistance, {"site:tip", "goal"}, -1.0),
              reward("effort", QuantityKind::kControlSquared, {}, -0.1),
              reward("height", QuantityKind::kHeight, {"body:arm"}),
              reward("spin", QuantityKind::kForwardVelocity, {"site:tip"})};
  d.reward.back().quantity.axis = 1;
  return d;
}

TEST(DescribedTask, ObservationSourcesReadTheirMjDataEntries) {
  const LoadedModel model = arm_model();
  auto task = make_described_task(arm_description(), model);
  ASSERT_EQ(task->obs_dim(), 4 + 3 + 3 + 1 + 6 + 4 + 1);
  std::vector<double> obs(static_cast<std::size_t>(task->obs_dim()));
  task->reset(obs.data());
  const double a = 0.8;
  std::vector<double> before_tip(task->data()->site_xpos, task->data()->site_xpos + 6);
  task->step(&a, 1, obs.data());
  task->step(&a, 1, obs.data());
  const mjData* d = task->data();
  const mjModel* m = task->model();
  const int tip = mj_name2id(m, mjOBJ_SITE, "tip"), goal = mj_name2id(m, mjOBJ_SITE, "goal");
  EXPECT_EQ(obs[0], d->sensordata[0]);  // jointpos, then framepos (3)
  EXPECT_EQ(obs[3], d->sensordata[3]);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(obs[4 + k], d->site_xpos[3 * tip + k]);
    EXPECT_EQ(obs[7 + k], d->site_xpos[3 * tip + k] - d->site_xpos[3 * goal + k]);
  }
  EXPECT_EQ(obs[10], a);  // previous action
  double velocity[6];
  mj_objectVelocity(m, d, mjOBJ_BODY, 1, velocity, 0);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(obs[11 + k], velocity[k]);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(obs[17 + k], d->xquat[4 + k]);
  EXPECT_EQ(obs[21], 2.0 * std::clamp(d->qvel[0], -0.5, 0.5));
  EXPECT_GT(std::abs(d->qvel[0]), 0.5);  // the clip did clip
  // Rewards: weight x quantity, each a named term.
  const std::vector<double>& terms = task->reward_terms();
  double dist_sq = 0;
  for (int k = 0; k < 3; ++k) {
    const double diff = d->site_xpos[3 * tip + k] - d->site_xpos[3 * goal + k];
    dist_sq += diff * diff;
  }
  EXPECT_DOUBLE_EQ(terms[0], -std::sqrt(dist_sq));
  EXPECT_DOUBLE_EQ(terms[1], -0.1 * a * a);
  EXPECT_EQ(terms[2], d->xpos[5]);  // the arm's height
  EXPECT_NE(terms[3], 0.0);         // the tip moves along y
  // Reset: zeros for the previous action.
  task->reset(obs.data());
  EXPECT_EQ(obs[10], 0.0);
}

std::string error_of(const TaskDescription& d, const LoadedModel& model) {
  try {
    make_described_task(d, model);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(DescribedTask, TheModelCheckNamesTheOriginAndTheClosestName) {
  const LoadedModel model = arm_model();
  TaskDescription d = arm_description();
  d.observation[1] = term(ObservationSource::kSitePosition, {"tpi"}, "arm.yaml:9:5");
  EXPECT_EQ(error_of(d, model),
            "arm.yaml:9:5: no site 'tpi' in model '" + model.path + "' (closest: 'tip')");
  d = arm_description();
  d.observation[2] = term(ObservationSource::kDifference, {"arm", "goal"});
  const std::string ambiguous = error_of(d, model);
  EXPECT_NE(ambiguous.find("Arm: 'arm' is both a body and a site"), std::string::npos) << ambiguous;
  d = arm_description();
  d.observation[2] = term(ObservationSource::kDifference, {"goal"});
  EXPECT_NE(error_of(d, model).find("difference takes 2 names, got 1"), std::string::npos);
  d = arm_description();
  d.reward[1].quantity.names = {"n"};
  EXPECT_NE(error_of(d, model).find("no actuator 'n'"), std::string::npos);
  d = arm_description();
  d.reward.push_back(d.reward[0]);
  EXPECT_NE(error_of(d, model).find("reward term 'reach' is given twice"), std::string::npos);
  d = arm_description();
  d.observation.back().scale = {1.0, 2.0};
  EXPECT_NE(error_of(d, model).find("scale has 2 values; the qvel term has 1 entries"),
            std::string::npos);
  d = arm_description();
  TargetSampling target;
  target.joints = {"shoulder"};
  target.low = 1.0;
  target.high = 2.0;
  target.max_norm = 0.5;  // the box [1, 2] has no point within 0.5 of the origin
  d.targets = {target};
  EXPECT_NE(error_of(d, model).find("no point of the box"), std::string::npos);
  // A model of other sizes than the plan's.
  const auto plan = compile_task_plan(arm_description(), model.model.get(), model.path);
  EXPECT_THROW(DescribedTask(plan, load_model(task_model_path("Reacher")), {}), std::runtime_error);
}

TaskDescription inverted_pendulum() {
  TaskDescription d;
  d.name = "InvertedPendulum";
  d.frame_skip = 2;
  d.observation = {term(ObservationSource::kQpos), term(ObservationSource::kQvel)};
  d.reward = {reward("alive", QuantityKind::kAlive, {})};
  d.terminate_when_not_finite = true;
  TerminationRange range;
  range.quantity.kind = QuantityKind::kJointPosition;
  range.quantity.names = {"hinge"};
  range.low = -0.2;
  range.high = 0.2;
  d.healthy_ranges = {range};
  ResetNoise noise;
  noise.low = -0.01;
  noise.high = 0.01;
  d.qpos_noise = {noise};
  d.qvel_noise = {noise};
  return d;
}

TEST(DescribedTask, InvertedPendulumDescribedInCodeEqualsTheCppTask) {
  const LoadedModel model = load_model(task_model_path("InvertedPendulum"));
  auto cpp = make_task("InvertedPendulum", model);
  auto described = make_described_task(inverted_pendulum(), model);
  EXPECT_EQ(cpp->model(), described->model());  // nothing randomised: the model is shared
  std::vector<double> oc(4), od(4);
  cpp->seed(2);
  described->seed(2);
  cpp->reset(oc.data());
  described->reset(od.data());
  std::mt19937_64 gen(8);
  int terminations = 0;
  for (int t = 0; t < 2000; ++t) {
    const std::vector<double> a = random_action(*cpp, gen);
    const StepOutcome rc = cpp->step(a.data(), 1, oc.data());
    const StepOutcome rd = described->step(a.data(), 1, od.data());
    ASSERT_EQ(std::memcmp(oc.data(), od.data(), sizeof(double) * 4), 0) << t;
    ASSERT_EQ(rc.reward, rd.reward);
    ASSERT_EQ(rc.terminated, rd.terminated) << t;
    ASSERT_EQ(rc.truncated, rd.truncated) << t;
    if (rc.terminated || rc.truncated) {
      terminations += rc.terminated;
      cpp->reset(oc.data());
      described->reset(od.data());
    }
  }
  EXPECT_GT(terminations, 20);
}

TEST(DescribedTask, AHealthyRangeOfAnyQuantityTerminates) {
  // The pole's uprightness (cos of its tilt) instead of the hinge angle.
  const LoadedModel model = load_model(task_model_path("InvertedPendulum"));
  TaskDescription d = inverted_pendulum();
  d.healthy_ranges[0].quantity.kind = QuantityKind::kUpright;
  d.healthy_ranges[0].quantity.names = {"pole"};
  d.healthy_ranges[0].low = std::cos(0.1);
  d.healthy_ranges[0].high = 1.0;
  auto task = make_described_task(d, model);
  std::vector<double> obs(4);
  task->seed(1);
  task->reset(obs.data());
  std::mt19937_64 gen(5);
  int terminations = 0;
  for (int t = 0; t < 1000; ++t) {
    const std::vector<double> a = random_action(*task, gen);
    const StepOutcome r = task->step(a.data(), 1, obs.data());
    const int pole = mj_name2id(task->model(), mjOBJ_BODY, "pole");
    ASSERT_EQ(r.terminated, task->data()->xmat[9 * pole + 8] < std::cos(0.1)) << t;
    if (r.terminated || r.truncated) {
      terminations += r.terminated;
      task->reset(obs.data());
    }
  }
  EXPECT_GT(terminations, 10);
}

}  // namespace
}  // namespace ppos::envs
