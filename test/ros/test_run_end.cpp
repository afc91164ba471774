// A finished `roslaunch ppos train.launch` ends as a success, as from a plain shell (roslaunch
// starting a master of its own, which alone would keep it running): the trainer writes its bag
// and checkpoint, tells the simulator that the run is over, every process ends, roslaunch
// exits 0 with no "REQUIRED process [...] has died!" banner, and the bag's last evaluation is
// the run's last. Also with both nodes in one nodelet manager, pinned.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "ppos/Evaluation.h"
#include "ppos/UpdateStats.h"

namespace fs = std::filesystem;

namespace {

/// A TCP port nobody listens on now.
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  ::close(fd);
  return ntohs(a.sin_port);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

struct Launch {
  int status = -1;
  std::string output;
};

/// `roslaunch ppos train.launch ARGS` on a master of its own, to its end (at most `limit` s).
Launch run_train_launch(const std::string& args, const std::string& log, int limit = 150) {
  const std::string port = std::to_string(free_port());
  const std::string command = "ROS_MASTER_URI=http://localhost:" + port +
                              " ROS_HOSTNAME=localhost timeout -s INT -k 20 " +
                              std::to_string(limit) + " roslaunch --no-summary -p " + port +
                              " ppos train.launch " + args + " >" + log + " 2>&1";
  Launch r;
  const int status = std::system(command.c_str());
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.output = read_file(log);
  return r;
}

std::string temp(const std::string& name) {
  return (fs::temp_directory_path() / ("ppos_run_end_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

constexpr const char* kRun =
    "task:=InvertedPendulum num_envs:=4 total_steps:=4096 epochs:=2 test_episodes:=2 tf_rate:=0 ";

void expect_a_successful_end(const Launch& r, const std::string& bag) {
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("REQUIRED process"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("has died"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the budget of 4096 steps is spent"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("says the run is over: the simulator ends"), std::string::npos)
      << r.output;
  ASSERT_TRUE(fs::exists(bag)) << r.output;
  EXPECT_FALSE(fs::exists(bag + ".active"));
  rosbag::Bag b(bag, rosbag::bagmode::Read);
  std::vector<ppos::Evaluation> evaluations;
  long updates = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(b)) {
    if (auto e = m.instantiate<ppos::Evaluation>()) evaluations.push_back(*e);
    if (m.instantiate<ppos::UpdateStats>()) ++updates;
  }
  // Every message of the run: both evaluations, the last one at the end of the budget.
  ASSERT_EQ(evaluations.size(), 2u) << r.output;
  EXPECT_EQ(evaluations.back().epoch, 2u);
  EXPECT_EQ(evaluations.back().env_steps, 4096u);
  EXPECT_EQ(updates, 4);  // 4096 steps in rollouts of 256 x 4
}

}  // namespace

TEST(RunEnd, AFinishedTrainLaunchExitsZeroWithoutTheBannerAndItsBagHoldsTheLastEvaluation) {
  const std::string bag = temp("nodes.bag");
  const Launch r = run_train_launch(
      std::string(kRun) + "bag:=" + bag + " checkpoint:=" + bag + ".ckpt", temp("nodes.log"));
  expect_a_successful_end(r, bag);
  for (const std::string& f : {bag, bag + ".ckpt", temp("nodes.log")}) fs::remove(f);
  fs::remove(bag.substr(0, bag.size() - 4) + ".progress.csv");
  fs::remove(bag + ".progress.csv");
}

// Pinned, as cpu_affinity:=true asks: in one manager the simulator steps on the trainer's link
// thread, which the trainer pins.
TEST(RunEnd, AFinishedTrainLaunchOfPinnedNodeletsEndsTheSameWay) {
  const std::string bag = temp("nodelets.bag");
  const Launch r = run_train_launch(
      std::string(kRun) + "nodelet:=true cpu_affinity:=true num_threads:=1 bag:=" + bag +
          " checkpoint:=" + bag + ".ckpt",
      temp("nodelets.log"));
  expect_a_successful_end(r, bag);
  EXPECT_NE(r.output.find("pinned the lockstep thread of simulator /ppos_sim to CPU 0"),
            std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("not pinned"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("could not pin"), std::string::npos) << r.output;
  for (const std::string& f : {bag, bag + ".ckpt", temp("nodelets.log")}) fs::remove(f);
  fs::remove(bag + ".progress.csv");
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
