#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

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
