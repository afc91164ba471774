#pragma once
/// @file
/// The `main()` shared by the node executables: init, construct the node class, spin, and
/// turn a construction failure into a logged error and a non-zero exit.

#include <ros/ros.h>

#include <exception>

namespace ppos::nodes {

/// `args` follow the node handles into Node's constructor.
template <typename Node, typename... Args>
int run_node(int argc, char** argv, const char* name, Args... args) {
  ros::init(argc, argv, name);
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  try {
    Node node(nh, pnh, args...);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("%s: %s", name, e.what());
    return 1;
  }
  return 0;
}

}  // namespace ppos::nodes
