// One user config file, written as people write YAML (block and flow lists, comments, quoted
// text, YAML 1.1 booleans, a number the parameter server holds as a double), gives the same
// configuration through `train.launch config:=FILE` (rosparam load, the node's parameters) and
// through `ppos_train --config FILE` (read_config_file()): a one-update run each way, whose
// progress files must begin with the same identity lines, the values of the file among them.
// A value with '#' inside its quotes is the same text to both (in their refusal of it).

#include <gtest/gtest.h>
#include <ros/ros.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ros_test_support.hpp"

namespace fs = std::filesystem;
using ppos::test::prefix;
using ppos::test::read_file;
using ppos::test::spin_until;
using ppos::test::TrainLaunch;

namespace {

/// The `# ...` lines at the top of a progress file: the run's identity.
std::string identity_lines(const std::string& progress) {
  std::stringstream in(progress);
  std::string out;
  for (std::string line; std::getline(in, line) && line.rfind("#", 0) == 0;) out += line + "\n";
  return out;
}

// The file: every form below is one the old line-by-line reader of ppos_train read otherwise
// than rosparam (or not at all).
constexpr const char* kUserConfig = R"(# A user's config: what differs from config/base.yaml.
actor_hidden:            # a block list
  - 32
  - 16                   # a comment between its items
critic_hidden: [48,      # a flow list over two lines
                24]
activation: "relu"       # quoted text
test_policy: 'stochastic'
alpha_ppos: 0.3          # a double to the parameter server, printed back as 0.3
norm_adv: no             # YAML 1.1: false
obs_norm: On             # and true
rollout_steps: 1_28      # YAML 1.1: 128
epochs: 1
)";

/// Runs ppos_train (built next to this test) with `flags`; returns its exit status.
int run_ppos_train(const std::string& flags, const std::string& log) {
  const fs::path train = fs::read_symlink("/proc/self/exe").parent_path() / "ppos_train";
  EXPECT_TRUE(fs::exists(train)) << train;
  const int status = std::system((train.string() + " " + flags + " >" + log + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// train.launch with `args` until it ends by itself; its exit status (-1: still running after
/// `timeout` seconds).
int run_launch(const std::vector<std::string>& args, const std::string& log, double timeout) {
  TrainLaunch launch(args, log);
  if (!spin_until([&] { return launch.ended(); }, timeout)) return -1;
  return launch.status();
}

}  // namespace

TEST(ConfigFileParity, OneUserFileGivesTheNodesAndPposTrainTheSameConfiguration) {
  const std::string config = prefix() + "_user.yaml";
  std::ofstream(config) << kUserConfig;
  // One update of 8 x 128 steps and its evaluation (2 stochastic test episodes).
  const std::string nodes = prefix() + "_nodes";
  ASSERT_EQ(run_launch({"task:=InvertedPendulum", "seed:=2", "total_steps:=1024",
                        "config:=" + config, "checkpoint:=" + nodes + ".ckpt"},
                       nodes + ".log", 120.0),
            0)
      << read_file(nodes + ".log");
  const std::string train = prefix() + "_train";
  ASSERT_EQ(run_ppos_train("--task InvertedPendulum --seed 2 --total-steps 1024 --config " +
                               config + " --checkpoint " + train + ".ckpt",
                           train + ".log"),
            0)
      << read_file(train + ".log");

  const std::string by_nodes = identity_lines(read_file(nodes + ".progress.csv"));
  const std::string by_train = identity_lines(read_file(train + ".progress.csv"));
  EXPECT_EQ(by_nodes, by_train);
  // The file's values, not the presets', in both.
  for (const char* line :
       {"# config.actor_hidden: 32,16\n", "# config.critic_hidden: 48,24\n",
        "# config.activation: relu\n", "# config.alpha: 0.3\n", "# config.norm_adv: false\n",
        "# config.obs_norm: true\n", "# config.rollout_steps: 128\n", "# test_policy: stochastic\n",
        "# epochs: 1\n"}) {
    EXPECT_NE(by_nodes.find(line), std::string::npos) << line << by_nodes;
  }
}

TEST(ConfigFileParity, AHashInsideQuotesIsTextToBoth) {
  // No setting takes a '#', so both refuse the value; both name all of it.
  const std::string config = prefix() + "_hash.yaml";
  std::ofstream(config) << "alpha_ppos: \"0.3 # not a comment\"  # a comment\n";
  const std::string nodes = prefix() + "_hash_nodes";
  run_launch({"task:=InvertedPendulum", "config:=" + config, "checkpoint:=" + nodes + ".ckpt"},
             nodes + ".log", 60.0);
  const std::string train = prefix() + "_hash_train";
  EXPECT_EQ(run_ppos_train(
                "--task InvertedPendulum --config " + config + " --checkpoint " + train + ".ckpt",
                train + ".log"),
            1);
  for (const std::string& log : {nodes + ".log", train + ".log"}) {
    EXPECT_NE(read_file(log).find("got '0.3 # not a comment'"), std::string::npos)
        << log << ":\n"
        << read_file(log);
  }
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_config_file_parity");
  ros::NodeHandle keep_alive;
  const int status = RUN_ALL_TESTS();
  ppos::test::remove_files_with_prefix(prefix());
  return status;
}
