// The observation of a measured state (MeasuredObservation, Task::observe_state) against the
// task's own observation of the same state in an episode: bit for bit for observations of qpos,
// qvel and the previous action, to rounding for a floating base given as an odometry gives it;
// which joints an observation depends on; the errors naming a joint that cannot be measured.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "ppos/envs/described_task.hpp"
#include "ppos/envs/measured_observation.hpp"
#include "ppos/envs/task_registry.hpp"
#include "test_support.hpp"

namespace ppos::envs {
namespace {

using testing_support::random_action;

/// What a sensor_msgs/JointState of `task`'s state carries: every hinge and slide joint by
/// name, in reverse model order, with a joint the model does not have first.
struct JointStateOf {
  explicit JointStateOf(const Task& task) {
    const mjModel* m = task.model();
    const mjData* d = task.data();
    names.push_back("gripper_not_in_the_model");
    position.push_back(1e300);
    velocity.push_back(-1e300);
    for (int j = m->njnt - 1; j >= 0; --j) {
      if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) continue;
      names.push_back(mj_id2name(m, mjOBJ_JOINT, j));
      position.push_back(d->qpos[m->jnt_qposadr[j]]);
      velocity.push_back(d->qvel[m->jnt_dofadr[j]]);
    }
  }
  std::vector<std::string> names;
  std::vector<double> position, velocity;
};

/// The clipped action, as the task applies it (and a task file's previous action holds it).
std::vector<double> clipped(const Task& task, std::vector<double> action) {
  for (std::size_t i = 0; i < action.size(); ++i) {
    action[i] = std::clamp(action[i], task.action_low()[i], task.action_high()[i]);
  }
  return action;
}

/// Steps `task` through `steps` steps of random actions (overshooting the bounds); after each,
/// `measured` gets the state as a robot's topics would carry it (joints by name, a floating
/// base's twist in its own frame), and observation entries [0, compared) are compared with the
/// step's: bit for bit when `tolerance` is 0, else within it.
void expect_step_observations(Task& task, MeasuredObservation& measured, int steps, int compared,
                              double tolerance) {
  std::mt19937_64 gen(7);
  task.seed(11);
  std::vector<double> obs(static_cast<std::size_t>(task.obs_dim()));
  std::vector<double> mine(obs.size());
  task.reset(obs.data());
  for (int t = 0; t < steps; ++t) {
    const std::vector<double> action = random_action(task, gen, 1.5);
    const StepOutcome out = task.step(action.data(), task.act_dim(), obs.data());
    const JointStateOf state(task);
    ASSERT_EQ(measured.set_joints(state.names, state.position, state.velocity), "");
    if (const ObservedJoint* base = measured.base()) {
      const mjModel* m = task.model();
      const double* q = task.data()->qpos + m->jnt_qposadr[base->id];
      const double* v = task.data()->qvel + m->jnt_dofadr[base->id];
      // An odometry's twist is in the base's frame: MuJoCo's linear velocity is in the world's.
      double inverse[4], linear[3];
      mju_negQuat(inverse, q + 3);
      mju_rotVecQuat(linear, v, inverse);
      measured.set_base(q, q + 3, linear, v + 3);
    }
    ASSERT_TRUE(measured.finite());
    const std::vector<double> previous = clipped(task, action);
    measured.observe(previous.data(), mine.data());
    for (int i = 0; i < compared; ++i) {
      if (tolerance == 0) {
        ASSERT_EQ(mine[i], obs[i]) << task.name() << " step " << t << " entry " << i;
      } else {
        ASSERT_NEAR(mine[i], obs[i], tolerance) << task.name() << " step " << t << " entry " << i;
      }
    }
    for (int i = compared; i < task.obs_dim(); ++i) ASSERT_TRUE(std::isfinite(mine[i]));
    if (out.terminated || out.truncated) task.reset(obs.data());
  }
}

TEST(MeasuredObservation, EqualsTheStepsObservationBitForBitForQposAndQvelTasks) {
  for (const char* name : {"InvertedPendulum", "HalfCheetah", "Hopper", "Swimmer"}) {
    auto task = make_task(name);
    MeasuredObservation measured(make_task(name));
    EXPECT_EQ(measured.base(), nullptr) << name;
    expect_step_observations(*task, measured, 300, task->obs_dim(), 0);
  }
}

TEST(MeasuredObservation, AFloatingBaseFromItsOdometryEqualsToRounding) {
  // Ant: qpos[2:] (13) and qvel (14) to rounding (the linear velocity goes through two
  // rotations), then the contact forces, which are those of the measured state (after its
  // mj_forward) rather than of the step's last substep: not compared.
  auto task = make_task("Ant");
  MeasuredObservation measured(make_task("Ant"));
  ASSERT_NE(measured.base(), nullptr);
  EXPECT_EQ(measured.base()->name, "root");
  EXPECT_EQ(measured.joints().size(), 8u);
  expect_step_observations(*task, measured, 200, 27, 1e-12);
}

TEST(MeasuredObservation, KinematicTermsAreOfTheMeasuredState) {
  // Reacher reads the fingertip's position: after a reset (mj_forward) the task's own
  // observation is of the same kinematics, bit for bit; after a step the measured one is
  // the state's (a fresh mj_forward), the qpos and qvel entries still bit for bit.
  auto task = make_task("Reacher");
  MeasuredObservation measured(make_task("Reacher"));
  std::vector<double> obs(static_cast<std::size_t>(task->obs_dim())), mine(obs.size());
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    task->seed(seed);
    task->reset(obs.data());
    const JointStateOf state(*task);
    ASSERT_EQ(measured.set_joints(state.names, state.position, state.velocity), "");
    measured.observe(nullptr, mine.data());
    EXPECT_EQ(mine, obs) << "seed " << seed;
  }
  std::mt19937_64 gen(5);
  const std::vector<double> action = random_action(*task, gen);
  task->step(action.data(), task->act_dim(), obs.data());
  const JointStateOf state(*task);
  ASSERT_EQ(measured.set_joints(state.names, state.position, state.velocity), "");
  measured.observe(nullptr, mine.data());
  auto fresh = make_task("Reacher");
  fresh->set_state(task->data()->qpos, task->data()->qvel);
  std::vector<double> expected(obs.size());
  fresh->observation(expected.data());
  EXPECT_EQ(mine, expected);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(mine[i], obs[i]) << i;  // cos, sin, target (qpos)
}

// The cart-pole of tasks/CartPoleSwingUp.yaml, described in code, with the previous action.
ObservationTerm term(ObservationSource source, std::vector<std::string> names = {}) {
  ObservationTerm t;
  t.source = source;
  t.names = std::move(names);
  return t;
}

TaskDescription cartpole(std::vector<ObservationTerm> observation) {
  TaskDescription d;
  d.name = "CartPole";
  d.frame_skip = 4;
  d.time_limit = 250;
  d.observation = std::move(observation);
  RewardTerm upright;
  upright.name = "upright";
  upright.quantity.kind = QuantityKind::kUpright;
  upright.quantity.names = {"pole"};
  d.reward = {upright};
  ResetNoise hanging;
  hanging.joints = {"hinge"};
  hanging.low = 3.0416;
  hanging.high = 3.2416;
  d.qpos_noise = {hanging};
  ResetNoise noise;
  noise.low = -0.05;
  noise.high = 0.05;
  d.qvel_noise = {noise};
  return d;
}

std::vector<ObservationTerm> cartpole_observation() {
  std::vector<ObservationTerm> o = {
      term(ObservationSource::kQpos, {"slider"}), term(ObservationSource::kQpos, {"hinge"}),
      term(ObservationSource::kQpos, {"hinge"}), term(ObservationSource::kQvel),
      term(ObservationSource::kPreviousAction)};
  o[1].transform = ObservationTransform::kCos;
  o[2].transform = ObservationTransform::kSin;
  o[3].scale = {1.0, 0.2};
  return o;
}

LoadedModel cartpole_model() {
  return load_model(default_model_dir() + "/cartpole_swingup.xml");
}

TEST(MeasuredObservation, ATaskFilesObservationWithThePreviousActionBitForBit) {
  const LoadedModel model = cartpole_model();
  auto task = make_described_task(cartpole(cartpole_observation()), model);
  MeasuredObservation measured(make_described_task(cartpole(cartpole_observation()), model));
  ASSERT_EQ(measured.joints().size(), 2u);
  EXPECT_EQ(measured.joints()[0].name, "slider");
  EXPECT_EQ(measured.joints()[1].name, "hinge");
  expect_step_observations(*task, measured, 600, task->obs_dim(), 0);
}

TEST(ObservedJoints, APlanReadsItsTermsAndTheKinematicChainsOfItsBodies) {
  const LoadedModel model = cartpole_model();
  const auto joints = [&](std::vector<ObservationTerm> o) {
    std::string out;
    for (const ObservedJoint& j : observed_joints(*make_described_task(cartpole(o), model))) {
      out += j.name + (j.position ? "+p" : "") + (j.velocity ? "+v" : "") + " ";
    }
    return out;
  };
  EXPECT_EQ(joints({term(ObservationSource::kQpos, {"hinge"})}), "hinge+p ");
  EXPECT_EQ(joints({term(ObservationSource::kQvel, {"slider"})}), "slider+v ");
  EXPECT_EQ(joints({term(ObservationSource::kPreviousAction)}), "");
  EXPECT_EQ(joints({term(ObservationSource::kSitePosition, {"tip"})}), "slider+p hinge+p ");
  EXPECT_EQ(joints({term(ObservationSource::kBodyPosition, {"cart"})}), "slider+p ");
  EXPECT_EQ(joints({term(ObservationSource::kBodyOrientation, {"pole"})}), "slider+p hinge+p ");
  EXPECT_EQ(joints({term(ObservationSource::kDifference, {"tip", "centre"})}), "slider+p hinge+p ");
  EXPECT_EQ(joints({term(ObservationSource::kBodyVelocity, {"cart"})}), "slider+p+v ");
  ObservationTerm some = term(ObservationSource::kQpos);
  some.exclude = {"slider"};
  EXPECT_EQ(joints({some, term(ObservationSource::kQvel)}), "slider+v hinge+p+v ");
  // A C++ task: its observation is code, every joint counts.
  EXPECT_EQ(observed_joints(*make_task("HalfCheetah")).size(), 9u);
}

TEST(MeasuredObservation, AMissingJointIsNamedAndChangesNothing) {
  const LoadedModel model = cartpole_model();
  MeasuredObservation measured(make_described_task(cartpole(cartpole_observation()), model));
  const std::vector<double> before = measured.qpos();
  EXPECT_EQ(measured.set_joints({"slider", "elbow"}, {0.5, 1.0}, {0.1, 0.2}),
            "joint 'hinge' is missing");
  EXPECT_EQ(measured.set_joints({"slider", "hinge"}, {0.5, 1.0}, {}),
            "joint 'slider' has no velocity");
  EXPECT_EQ(measured.set_joints({"slider", "hinge"}, {0.5}, {0.1, 0.2}), "2 names but 1 positions");
  EXPECT_EQ(measured.qpos(), before);
  // Positions alone do where the observation reads no velocity.
  MeasuredObservation angles(
      make_described_task(cartpole({term(ObservationSource::kQpos, {"hinge"})}), model));
  EXPECT_EQ(angles.set_joints({"hinge"}, {0.25}, {}), "");
  double obs = 0;
  angles.observe(nullptr, &obs);
  EXPECT_EQ(obs, 0.25);
  EXPECT_EQ(angles.set_joints({"hinge"}, {NAN}, {}), "");
  EXPECT_FALSE(angles.finite());
}

TEST(MeasuredObservation, JointsThatCannotBeMeasuredAreNamed) {
  const std::string path = ::testing::TempDir() + "ppos_ball_joint.xml";
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs(R"(<mujoco><worldbody>
    <body name="cart"><joint name="rail" type="slide"/><geom type="box" size="0.1 0.1 0.1"/>
      <body name="hand"><joint name="wrist" type="ball"/><geom type="sphere" size="0.1"/></body>
    </body></worldbody><actuator><motor joint="rail"/></actuator></mujoco>)",
             f);
  std::fclose(f);
  TaskDescription d;
  d.name = "Ball";
  d.observation = {term(ObservationSource::kQpos)};
  d.reward = cartpole({}).reward;  // a task needs a reward: the upright-ness of the hand
  d.reward[0].quantity.names = {"hand"};
  try {
    MeasuredObservation measured(make_described_task(d, load_model(path)));
    FAIL() << "a ball joint was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "Ball: the observation depends on ball joint 'wrist', which one value per joint "
              "cannot carry");
  }
}

}  // namespace
}  // namespace ppos::envs
