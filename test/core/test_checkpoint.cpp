#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <thread>

#include "ppos/core/binary_io.hpp"
#include "ppos/core/checkpoint.hpp"
#include "ppos/core/deterministic_policy.hpp"
#include "ppos/core/linear_quadratic_regulator.hpp"

using namespace ppos::core;
namespace fs = std::filesystem;

namespace {

PpoConfig small_config() {
  PpoConfig c;
  c.num_envs = 4;
  c.rollout_steps = 32;
  c.repeat = 2;
  c.minibatch_size = 32;
  c.actor_hidden = {16};
  c.critic_hidden = {16};
  c.total_steps = 1024;
  c.seed = 7;
  return c;
}

PpoAgent trained_agent() {
  PpoAgent agent(small_config(), 2, 1, Vector::Constant(1, -5.0), Vector::Constant(1, 5.0));
  train_on_lqr(agent, 256);
  return agent;
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

class Checkpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    // One directory per process and test: test suites of several checkouts run at once on a
    // shared machine (gtest's random_seed is 0 in every process unless it shuffles).
    dir_ = fs::temp_directory_path() /
           ("ppos_ckpt_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    path_ = (dir_ / "agent.ckpt").string();
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  std::string path_;
};

void expect_same_state(const PpoAgent& a, const PpoAgent& b) {
  EXPECT_EQ(a.policy().mean_net().params(), b.policy().mean_net().params());
  EXPECT_EQ(a.policy().log_std(), b.policy().log_std());
  EXPECT_EQ(a.critic().params(), b.critic().params());
  EXPECT_EQ(a.obs_normalizer().stats().mean(), b.obs_normalizer().stats().mean());
  EXPECT_EQ(a.obs_normalizer().stats().var(), b.obs_normalizer().stats().var());
  EXPECT_EQ(a.obs_normalizer().stats().count(), b.obs_normalizer().stats().count());
  EXPECT_EQ(a.reward_scaler().stats().var(), b.reward_scaler().stats().var());
  EXPECT_EQ(a.optimizer().step_count(), b.optimizer().step_count());
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(a.optimizer().first_moments()[k], b.optimizer().first_moments()[k]);
    EXPECT_EQ(a.optimizer().second_moments()[k], b.optimizer().second_moments()[k]);
  }
  EXPECT_EQ(a.env_steps(), b.env_steps());
  EXPECT_EQ(a.updates(), b.updates());
  EXPECT_EQ(a.learning_rate(), b.learning_rate());
  EXPECT_EQ(a.rng().state().s, b.rng().state().s);
  EXPECT_EQ(a.config().to_text(), b.config().to_text());
}

}  // namespace

TEST_F(Checkpoint, RoundTripRestoresEverything) {
  const PpoAgent agent = trained_agent();
  save_checkpoint(path_, agent, {{"task", "LQR"}, {"note", "round trip"}});
  EXPECT_FALSE(fs::exists(path_ + ".tmp"));
  const LoadedCheckpoint loaded = load_checkpoint(path_);
  expect_same_state(agent, loaded.agent);
  EXPECT_EQ(loaded.metadata.at("task"), "LQR");
  EXPECT_EQ(loaded.ppos_version, PPOS_VERSION);
  DeterministicPolicy before(agent), after(loaded.agent);
  for (const std::vector<double>& obs : {std::vector<double>{0.3, 0.1}, {-1.0, 0.0}, {2.0, -0.5}}) {
    EXPECT_EQ(before.act(obs), after.act(obs));
  }
}

TEST_F(Checkpoint, SavingAgainReplacesTheFileAtomically) {
  PpoAgent agent = trained_agent();
  save_checkpoint(path_, agent);
  train_on_lqr(agent, 512);
  save_checkpoint(path_, agent);
  EXPECT_EQ(load_checkpoint(path_).agent.updates(), agent.updates());
  EXPECT_THROW(save_checkpoint((dir_ / "no_such_dir" / "x.ckpt").string(), agent),
               std::runtime_error);
}

TEST_F(Checkpoint, SavingLeavesNoTemporaryFileBehind) {
  save_checkpoint(path_, trained_agent());
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir_)) names.push_back(entry.path().filename());
  EXPECT_EQ(names, std::vector<std::string>{"agent.ckpt"});
}

TEST_F(Checkpoint, ConcurrentSavesToOnePathEachLeaveAWholeFile) {
  // The trainer's final save and a save_checkpoint service call may write one path at once:
  // with one shared temporary name they truncated each other's file (or renamed it away).
  PpoAgent a = trained_agent();
  PpoAgent b = a;
  train_on_lqr(b, 512);
  for (int round = 0; round < 20; ++round) {
    std::vector<std::string> errors(2);
    std::thread first([&] {
      try {
        save_checkpoint(path_, a);
      } catch (const std::exception& e) {
        errors[0] = e.what();
      }
    });
    std::thread second([&] {
      try {
        save_checkpoint(path_, b);
      } catch (const std::exception& e) {
        errors[1] = e.what();
      }
    });
    first.join();
    second.join();
    EXPECT_EQ(errors, std::vector<std::string>(2)) << "round " << round;
    const long updates = load_checkpoint(path_).agent.updates();  // whole, one or the other
    EXPECT_TRUE(updates == a.updates() || updates == b.updates()) << updates;
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(Checkpoint, AFilePlantedUnderATemporaryNameIsNotWrittenThrough) {
  // A symbolic link waiting under the name the writer would use must not redirect the write.
  const fs::path victim = dir_ / "victim";
  write(victim.string(), "precious");
  fs::create_symlink(victim, path_ + ".tmp");
  save_checkpoint(path_, trained_agent());
  EXPECT_EQ(read(victim.string()), "precious");
  EXPECT_NO_THROW(load_checkpoint(path_));
}

TEST_F(Checkpoint, AFailedRenameNamesTheFileAndLeavesNoTemporaryFile) {
  // A directory in the checkpoint's place: everything but the rename succeeds.
  fs::create_directories(fs::path(path_) / "occupied");
  std::string error;
  try {
    save_checkpoint(path_, trained_agent());
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  EXPECT_NE(error.find(path_), std::string::npos) << error;
  EXPECT_NE(error.find("renaming"), std::string::npos) << error;
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(Checkpoint, EveryCorruptionFailsWithTheFileNameAndLeavesTheAgentUntouched) {
  const PpoAgent original = trained_agent();
  save_checkpoint(path_, original);
  const std::string good = read(path_);
  PpoAgent other(small_config(), 2, 1, Vector::Constant(1, -5.0), Vector::Constant(1, 5.0));
  const PpoAgent before = other;

  struct Case {
    std::string name;
    std::string bytes;
    std::string message;
  };
  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x40;
  std::string bad_magic = good;
  bad_magic[0] = 'X';
  std::string bad_version = good;
  bad_version[8] = 9;
  const std::vector<Case> cases = {
      {"empty", "", "shorter than"},
      {"truncated header", good.substr(0, 20), "shorter than"},
      {"truncated payload", good.substr(0, good.size() - 100), "truncated"},
      {"one flipped bit", flipped, "corrupted"},
      {"not a checkpoint", bad_magic, "bad magic"},
      {"future version", bad_version, "format version 9"},
      {"trailing garbage", good + "xyz", "padded"},
  };
  for (const Case& c : cases) {
    const std::string path = (dir_ / "bad.ckpt").string();
    write(path, c.bytes);
    try {
      restore_checkpoint(path, other);
      ADD_FAILURE() << c.name << ": no error";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << c.name << ": " << what;
      EXPECT_NE(what.find(c.message), std::string::npos) << c.name << ": " << what;
    }
    expect_same_state(before, other);
  }
  EXPECT_THROW(load_checkpoint((dir_ / "missing.ckpt").string()), std::runtime_error);
}

namespace {

/// A checkpoint file of a few hundred bytes whose configuration is `config_text`: a valid header
/// and hash, dimensions and bounds, and nothing of the learner's state after them.
std::string crafted_checkpoint(const std::string& config_text) {
  BinaryWriter payload;
  payload.str(PPOS_VERSION);
  payload.u64(0);  // no metadata
  payload.str(config_text);
  payload.i64(17);
  payload.i64(6);
  payload.vec(Vector::Constant(6, -1.0));
  payload.vec(Vector::Constant(6, 1.0));
  for (double constant : {1e-8, 1e-8, 0.9, 0.999, 1e-8}) payload.f64(constant);
  BinaryWriter header;
  header.u32(kCheckpointFormatVersion);
  header.u64(payload.bytes().size());
  header.u64(fnv1a64(payload.bytes()));
  return std::string("PPOSCKPT") + header.bytes() + payload.bytes();
}

}  // namespace

/// In a child (a death test): loads `path` with the address space capped at 2 GiB; exits 0 when
/// it is refused as asking for networks the file does not hold, 2 for another error, 3 when it
/// loads. The old reader allocated the networks before it read the payload, and died there.
[[noreturn]] void load_with_capped_memory(const std::string& path) {
  rlimit limit{};
  limit.rlim_cur = limit.rlim_max = std::size_t{1} << 31;
  setrlimit(RLIMIT_AS, &limit);
  try {
    load_checkpoint(path);
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    std::exit(what.find(path) != std::string::npos &&
                      what.find("asks for networks of") != std::string::npos
                  ? 0
                  : 2);
  }
  std::exit(3);
}

TEST_F(Checkpoint, ACraftedSmallFileAskingForHugeNetworksIsRefusedWithoutBuildingThem) {
  // 2 x 60,000 hidden units: 3.6e9 parameters (86 GB with Adam's moments) in a 600-byte file.
  PpoConfig huge;
  huge.actor_hidden = {60000, 60000};
  const std::string bytes = crafted_checkpoint(huge.to_text());
  ASSERT_LT(bytes.size(), 1024u);
  write(path_, bytes);
  EXPECT_EXIT(load_with_capped_memory(path_), ::testing::ExitedWithCode(0), "");
  // Sizes beyond the configuration's bounds are refused by them, naming the field.
  PpoConfig wide;
  wide.critic_hidden = {1 << 20};
  write(path_, crafted_checkpoint(wide.to_text()));
  try {
    load_checkpoint(path_);
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("critic_hidden"), std::string::npos) << e.what();
  }
  // A rollout of 2^24 samples of 17 + 17 + 6 values is 5 GB that no file holds.
  PpoConfig long_rollout;
  long_rollout.num_envs = 4096;
  long_rollout.rollout_steps = 4096;
  write(path_, crafted_checkpoint(long_rollout.to_text()));
  try {
    load_checkpoint(path_);
    ADD_FAILURE() << "accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("rollout buffers"), std::string::npos) << e.what();
  }
}

TEST_F(Checkpoint, MismatchedDimensionsAreRefused) {
  save_checkpoint(path_, trained_agent());
  PpoConfig c = small_config();
  PpoAgent wide(c, 3, 1, Vector::Constant(1, -1.0), Vector::Constant(1, 1.0));
  const PpoAgent before = wide;
  try {
    restore_checkpoint(path_, wide);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("do not match"), std::string::npos) << e.what();
  }
  expect_same_state(before, wide);
}

TEST(PpoConfig, TextRoundTripAndErrorsNameTheField) {
  PpoConfig c;
  c.method = ClipMethod::kPporb;
  c.alpha = "0.02";
  c.actor_hidden = {64, 32};
  c.learning_rate = 1.25e-4;
  c.seed = 42;
  const PpoConfig back = PpoConfig::from_text(c.to_text());
  EXPECT_EQ(back.to_text(), c.to_text());
  EXPECT_EQ(back.actor_hidden, (std::vector<int>{64, 32}));
  try {
    PpoConfig::from_text("eps = 0.2\nbogus = 1\n");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bogus"), std::string::npos);
  }
  try {
    PpoConfig::from_text("gamma = 1.5\n");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gamma"), std::string::npos);
  }
  EXPECT_THROW(PpoConfig::from_text("learning_rate = fast"), std::invalid_argument);
  EXPECT_THROW(PpoConfig::from_text("alpha = nope"), std::invalid_argument);
}

namespace {

LearnerConstants unusual_constants() {
  LearnerConstants k;
  k.obs_norm_epsilon = 0.5;  // large next to the LQR's observation variance: changes actions
  k.reward_scale_epsilon = 0.25;
  k.adam.beta1 = 0.8;
  k.adam.beta2 = 0.99;
  k.adam.epsilon = 1e-4;
  return k;
}

// The mean action by the learner's own parts (normaliser, mean network, map to the bounds).
std::vector<double> learner_mean_action(const PpoAgent& agent, const Matrix& raw_obs) {
  Matrix obs, mean, action;
  MlpCache cache;
  agent.obs_normalizer().normalize(raw_obs, obs);
  agent.policy().mean(obs, mean, cache);
  agent.to_env_actions(mean, action);
  return std::vector<double>(action.data(), action.data() + action.size());
}

}  // namespace

TEST_F(Checkpoint, NonDefaultConstantsAreStoredSoThatActionsAndResumedUpdatesMatch) {
  PpoAgent saved(small_config(), 2, 1, Vector::Constant(1, -5.0), Vector::Constant(1, 5.0),
                 unusual_constants());
  train_on_lqr(saved, 256);  // ends right after an update (rollouts of 128 steps)
  save_checkpoint(path_, saved);
  PpoAgent loaded = load_checkpoint(path_).agent;
  EXPECT_EQ(loaded.constants().obs_norm_epsilon, 0.5);
  EXPECT_EQ(loaded.constants().reward_scale_epsilon, 0.25);
  EXPECT_EQ(loaded.obs_normalizer().epsilon(), 0.5);
  EXPECT_EQ(loaded.reward_scaler().epsilon(), 0.25);
  EXPECT_EQ(loaded.optimizer().options().beta1, 0.8);
  EXPECT_EQ(loaded.optimizer().options().beta2, 0.99);
  EXPECT_EQ(loaded.optimizer().options().epsilon, 1e-4);
  expect_same_state(saved, loaded);

  // Actions: the learner's, and the served copy's, equal the saved learner's ...
  const std::vector<double> obs{0.3, -0.1};
  const Matrix obs_column = ConstMatrixMap(obs.data(), 2, 1);
  EXPECT_EQ(learner_mean_action(loaded, obs_column), learner_mean_action(saved, obs_column));
  EXPECT_EQ(DeterministicPolicy(loaded).act(obs), learner_mean_action(saved, obs_column));
  // ... and differ from what the default epsilon would give, so the test can see the constant.
  PpoAgent default_epsilon(small_config(), 2, 1, Vector::Constant(1, -5.0),
                           Vector::Constant(1, 5.0));
  default_epsilon.obs_normalizer().stats() = saved.obs_normalizer().stats();
  default_epsilon.policy() = saved.policy();
  EXPECT_NE(learner_mean_action(default_epsilon, obs_column),
            learner_mean_action(saved, obs_column));

  // Updates: resuming gives the run that did not stop, bit for bit.
  train_on_lqr(saved, 512);
  train_on_lqr(loaded, 512);
  EXPECT_EQ(loaded.updates(), 4);
  expect_same_state(saved, loaded);
}

TEST(LearnerConstants, OutOfRangeConstantsAreRefusedNamingThem) {
  for (const auto& [name, change] :
       std::vector<std::pair<std::string, std::function<void(LearnerConstants&)>>>{
           {"obs_norm_epsilon", [](LearnerConstants& k) { k.obs_norm_epsilon = 0.0; }},
           {"reward_scale_epsilon", [](LearnerConstants& k) { k.reward_scale_epsilon = -1.0; }},
           {"beta1", [](LearnerConstants& k) { k.adam.beta1 = 1.0; }},
           {"beta2", [](LearnerConstants& k) { k.adam.beta2 = -0.1; }},
           {"adam epsilon", [](LearnerConstants& k) { k.adam.epsilon = std::nan(""); }}}) {
    LearnerConstants k;
    change(k);
    try {
      PpoAgent(small_config(), 2, 1, Vector::Constant(1, -5.0), Vector::Constant(1, 5.0), k);
      ADD_FAILURE() << name << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

// test/core/data/format_v1.ckpt was written by the code of format version 1 (commit ded9ec9)
// from this learner, trained for 64 steps with train_on_lqr(), with metadata {task: LQR,
// written_by: format version 1}.
TEST(CheckpointFormat, AVersion1FileLoadsWithTheConstantsItsCodeUsed) {
  const std::string path = std::string(PPOS_TEST_DATA_DIR) + "/format_v1.ckpt";
  std::ifstream in(path, std::ios::binary);
  char header[12];
  ASSERT_TRUE(in.read(header, sizeof(header))) << path;
  ASSERT_EQ(header[8], 1);  // the fixture really is version 1
  const LoadedCheckpoint loaded = load_checkpoint(path);
  EXPECT_EQ(loaded.ppos_version, "0.1.0");
  EXPECT_EQ(loaded.metadata.at("written_by"), "format version 1");
  const LearnerConstants defaults;
  EXPECT_EQ(loaded.agent.constants().obs_norm_epsilon, defaults.obs_norm_epsilon);
  EXPECT_EQ(loaded.agent.constants().reward_scale_epsilon, defaults.reward_scale_epsilon);
  EXPECT_EQ(loaded.agent.optimizer().options().beta1, defaults.adam.beta1);
  EXPECT_EQ(loaded.agent.optimizer().options().beta2, defaults.adam.beta2);
  EXPECT_EQ(loaded.agent.optimizer().options().epsilon, defaults.adam.epsilon);
  // 64 steps of 2 environments: 2 updates of 2 passes of 2 minibatches of 16.
  EXPECT_EQ(loaded.agent.gradient_steps(), 8);
  EXPECT_EQ(loaded.agent.config().budget_unit, BudgetUnit::kEnvSteps);  // written before the field
}

// format_v1_state.txt: the fields of the learner the file was written from, as hex floats, one
// per line ("name count values..."; "#" lines are comments).
std::map<std::string, std::vector<double>> read_state_fixture(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::map<std::string, std::vector<double>> fields;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string name, word;
    words >> name;
    std::vector<double> values;
    while (words >> word) values.push_back(std::strtod(word.c_str(), nullptr));
    if (name != "rng" && name != "adam_steps" && name != "env_steps" && name != "updates") {
      EXPECT_EQ(values.front(), static_cast<double>(values.size() - 1)) << name;
      values.erase(values.begin());  // the count
    }
    fields[name] = values;
  }
  return fields;
}

Vector as_vector(const std::vector<double>& values) {
  return ConstVectorMap(values.data(), static_cast<Eigen::Index>(values.size()));
}

// The file holds that learner bit for bit: every field the loader gives equals the recorded
// bits. The record was taken when a learner trained with these settings still had exactly
// these bits; the update's arithmetic has changed since (a vectorised tanh, other orders of the
// products' sums), so a learner trained today is the same learner to rounding only (checked
// below with a tolerance). Neither check depends on the build's code generation, so the case
// also runs in the sanitizer builds.
TEST(CheckpointFormat, AVersion1FileHoldsItsLearnerBitForBit) {
  const LoadedCheckpoint loaded =
      load_checkpoint(std::string(PPOS_TEST_DATA_DIR) + "/format_v1.ckpt");
  const auto state = read_state_fixture(std::string(PPOS_TEST_DATA_DIR) + "/format_v1_state.txt");
  const PpoAgent& a = loaded.agent;
  EXPECT_EQ(a.policy().mean_net().params(), as_vector(state.at("actor")));
  EXPECT_EQ(a.policy().log_std(), as_vector(state.at("log_std")));
  EXPECT_EQ(a.critic().params(), as_vector(state.at("critic")));
  EXPECT_EQ(a.obs_normalizer().stats().mean(), as_vector(state.at("obs_mean")));
  EXPECT_EQ(a.obs_normalizer().stats().var(), as_vector(state.at("obs_var")));
  EXPECT_EQ(a.obs_normalizer().stats().count(), state.at("obs_count").at(0));
  EXPECT_EQ(a.reward_scaler().stats().var(), as_vector(state.at("return_var")));
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(a.optimizer().first_moments()[k], as_vector(state.at("adam_m" + std::to_string(k))));
    EXPECT_EQ(a.optimizer().second_moments()[k], as_vector(state.at("adam_v" + std::to_string(k))));
  }
  EXPECT_EQ(a.learning_rate(), state.at("learning_rate").at(0));
  EXPECT_EQ(a.optimizer().step_count(), static_cast<long>(state.at("adam_steps").at(0)));
  EXPECT_EQ(a.env_steps(), static_cast<long>(state.at("env_steps").at(0)));
  EXPECT_EQ(a.updates(), static_cast<long>(state.at("updates").at(0)));
  // The rng words do not fit a double: read them again as integers.
  std::ifstream in(std::string(PPOS_TEST_DATA_DIR) + "/format_v1_state.txt");
  std::string line;
  while (std::getline(in, line) && line.rfind("rng ", 0) != 0) {
  }
  std::istringstream words(line.substr(4));
  std::array<std::uint64_t, 4> rng{};
  for (auto& w : rng) words >> w;
  EXPECT_EQ(a.rng().state().s, rng);

  // The same learner trained today, to rounding: the same configuration, counters and random
  // stream, and parameters within 1e-9.
  PpoConfig c;
  c.num_envs = 2;
  c.rollout_steps = 16;
  c.repeat = 2;
  c.minibatch_size = 16;
  c.actor_hidden = {4};
  c.critic_hidden = {4};
  c.total_steps = 256;
  c.seed = 11;
  PpoAgent today(c, 2, 1, Vector::Constant(1, -5.0), Vector::Constant(1, 5.0));
  train_on_lqr(today, 64);
  EXPECT_EQ(today.config().to_text(), a.config().to_text());
  EXPECT_EQ(today.updates(), a.updates());
  EXPECT_EQ(today.rng().state().s, a.rng().state().s);
  EXPECT_TRUE(today.policy().mean_net().params().isApprox(a.policy().mean_net().params(), 1e-9));
  EXPECT_TRUE(today.critic().params().isApprox(a.critic().params(), 1e-9));
  EXPECT_TRUE(today.policy().log_std().isApprox(a.policy().log_std(), 1e-9));
}
