#pragma once
/// @file
/// The `main()` shared by the node executables: init, construct the node class, spin, and
/// turn a construction failure into a logged error and a non-zero exit.

#include <ros/ros.h>

#include <csignal>
#include <exception>

#include "ppos/ros/loopback_guard.hpp"
#include "ppos/taskfile/task_file_loader.hpp"

namespace ppos::nodes {

/// SIGTERM (Slurm's time limit, `docker stop`, systemd, roslaunch's escalation) ends the node
/// as SIGINT does, through its shutdown path (the trainer's shutdown checkpoint): roscpp traps
/// SIGINT only, and SIGTERM would otherwise end the process on the spot. Installed only where
/// SIGTERM has its default action (a host program's own handler is kept).
inline void shut_down_on_sigterm() {
  struct sigaction current {};
  if (::sigaction(SIGTERM, nullptr, &current) != 0 || current.sa_handler != SIG_DFL) return;
  struct sigaction action {};
  // ros::requestShutdown() only sets a flag (it is what roscpp's own SIGINT handler calls).
  action.sa_handler = [](int) { ros::requestShutdown(); };
  sigemptyset(&action.sa_mask);
  ::sigaction(SIGTERM, &action, nullptr);
}

/// `args` follow the node handles into Node's constructor.
template <typename Node, typename... Args>
int run_node(int argc, char** argv, const char* name, Args... args) {
  ros::init(argc, argv, name);
  shut_down_on_sigterm();
  taskfile::install_task_file_loader();  // every `task` parameter may name a task file
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    require_loopback_listeners(ros::this_node::getName());  // the servers run now
    Node node(nh, pnh, args...);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("%s: %s", name, e.what());
    return 1;
  }
  return 0;
}

}  // namespace ppos::nodes
