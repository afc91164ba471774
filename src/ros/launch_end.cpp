#include "ppos/ros/launch_end.hpp"

#include <ros/ros.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

namespace ppos::nodes {

namespace {

/// The command line of process `pid`, one entry per argument (empty when it cannot be read).
std::vector<std::string> command_line(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  std::string arg;
  for (char c : text) {
    if (c == '\0') {
      args.push_back(arg);
      arg.clear();
    } else {
      arg += c;
    }
  }
  return args;
}

}  // namespace

bool started_by_roslaunch() {
  const std::vector<std::string> args = command_line(::getppid());
  bool roslaunch = false;
  // `/usr/bin/python3 /usr/bin/roslaunch ...` or `roslaunch ...` (a script with a shebang).
  for (std::size_t i = 0; i < args.size() && i < 2; ++i) {
    roslaunch = roslaunch || std::filesystem::path(args[i]).filename() == "roslaunch";
  }
  for (const std::string& a : args) {
    if (a == "--child") return false;  // a remote machine's roslaunch: not the launch itself
  }
  return roslaunch;
}

void end_launch_or_node(double grace_seconds) {
  if (!started_by_roslaunch() || ::kill(::getppid(), SIGINT) != 0) {
    ros::requestShutdown();
    return;
  }
  ROS_INFO("%s: asked roslaunch to end the launch", ros::this_node::getName().c_str());
  // roslaunch's SIGINT comes back to this process in a moment; should it not, end anyway.
  std::thread([grace_seconds] {
    const auto end =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_seconds);
    while (ros::ok() && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ros::requestShutdown();
  }).detach();
}

}  // namespace ppos::nodes
