#pragma once
// Helpers shared by the rostest suites: waiting on conditions while callbacks are served.

#include <fcntl.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <ros/serialization.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

#include "ppos/ros/node_pid.hpp"

namespace ppos::test {

/// The serialization of `m`, as a bag stores it.
template <class M>
std::string serialized(const M& m) {
  std::string bytes(ros::serialization::serializationLength(m), '\0');
  ros::serialization::OStream stream(reinterpret_cast<std::uint8_t*>(bytes.data()),
                                     static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::serialize(stream, m);
  return bytes;
}

/// The test's private parameter `prefix`: the path stem of the files it writes (its .test file
/// sets it, with $(anon ...) so that runs side by side do not collide).
inline std::string prefix() {
  std::string prefix;
  ros::NodeHandle("~").getParam("prefix", prefix);
  return prefix;
}

/// The whole content of the file at `path` ("" when it cannot be read).
inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// Removes, beside `stem`, every file and directory whose name starts with its file name: the
/// bags, logs and checkpoints of a test's launches, and whatever a failed case left.
inline void remove_files_with_prefix(const std::filesystem::path& stem) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(stem.parent_path(), ec)) {
    if (entry.path().filename().string().rfind(stem.filename().string(), 0) == 0) {
      std::filesystem::remove_all(entry.path(), ec);
    }
  }
}

/// Spins the global queue until `done()` or `timeout` seconds of wall time; returns done().
inline bool spin_until(const std::function<bool()>& done, double timeout) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && !done() && ros::WallTime::now() < end) {
    ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.01));
  }
  return done();
}

/// Waits until `pub` has at least one subscriber (so that nothing published is lost).
template <typename Publisher>
bool wait_for_subscriber(const Publisher& pub, double timeout) {
  return spin_until([&] { return pub.getNumSubscribers() > 0; }, timeout);
}

using ppos::nodes::node_pid;

/// `roslaunch ppos train.launch ARGS` on this test's master, its output in `log`.
class TrainLaunch {
 public:
  TrainLaunch(const std::vector<std::string>& args, const std::string& log) {
    std::vector<std::string> argv = {"roslaunch", "ppos", "train.launch"};
    argv.insert(argv.end(), args.begin(), args.end());
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      std::vector<char*> c_argv;
      for (std::string& a : argv) c_argv.push_back(a.data());
      c_argv.push_back(nullptr);
      execvp(c_argv[0], c_argv.data());
      _exit(127);
    }
  }
  ~TrainLaunch() {
    if (!ended()) {
      ::kill(pid_, SIGINT);  // roslaunch stops its nodes
      if (!spin_until([&] { return ended(); }, 30.0)) kill_all();
    }
  }

  /// Waits until the launch's nodes (`trainer` and `sims`) are registered and remembers their
  /// processes.
  bool wait_for_nodes(double timeout, const std::vector<std::string>& sims = {"/ppos_sim"},
                      const std::string& trainer = "/ppos_trainer") {
    std::vector<std::string> names = {trainer};
    names.insert(names.end(), sims.begin(), sims.end());
    return spin_until(
               [&] {
                 nodes_.clear();
                 for (const std::string& node : names) {
                   const int pid = ppos::test::node_pid(node);
                   if (pid > 0) nodes_.push_back(pid);
                 }
                 return nodes_.size() == names.size() || ended();
               },
               timeout) &&
           !ended();
  }
  /// SIGKILL to the trainer, the simulators and roslaunch, in that order.
  void kill_all() {
    for (int pid : nodes_) ::kill(pid, SIGKILL);
    ::kill(pid_, SIGKILL);
    for (int pid : nodes_) {
      spin_until([pid] { return ::kill(pid, 0) != 0; }, 10.0);
    }
    spin_until([&] { return ended(); }, 10.0);
  }

  bool ended() {
    if (exited_) return true;
    int status = 0;
    exited_ = waitpid(pid_, &status, WNOHANG) == pid_;
    if (exited_) status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return exited_;
  }
  /// roslaunch's exit status (once ended()).
  int status() const { return status_; }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int status_ = -1;
  std::vector<int> nodes_;
};

}  // namespace ppos::test
