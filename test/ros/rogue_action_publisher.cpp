// A node of its own that publishes one ppos/EnvAction on /actions and exits: the "other node"
// of sim_node.test's ownership test (a node of the test process would be the session's owner).
//   rogue_action_publisher SESSION STEP NUM_ENVS ACT_DIM VALUE...
// Exits 0 once the message is sent to a subscriber, 1 on bad arguments or when nobody subscribes
// within 10 s.

#include <ros/ros.h>

#include <cstdio>
#include <string>

#include "ppos/EnvAction.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "rogue_action_publisher", ros::init_options::AnonymousName);
  if (argc < 6) {
    std::fprintf(stderr, "usage: rogue_action_publisher SESSION STEP NUM_ENVS ACT_DIM VALUE...\n");
    return 1;
  }
  ppos::EnvAction msg;
  msg.session = std::stoull(argv[1]);
  msg.step = std::stoull(argv[2]);
  msg.num_envs = static_cast<std::uint32_t>(std::stoul(argv[3]));
  msg.act_dim = static_cast<std::uint32_t>(std::stoul(argv[4]));
  for (int i = 5; i < argc; ++i) msg.actions.push_back(std::stod(argv[i]));
  ros::NodeHandle nh;
  ros::Publisher pub = nh.advertise<ppos::EnvAction>("/actions", 1);
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(10.0);
  while (ros::ok() && pub.getNumSubscribers() == 0 && ros::WallTime::now() < end) {
    ros::WallDuration(0.01).sleep();
  }
  if (pub.getNumSubscribers() == 0) {
    std::fprintf(stderr, "rogue_action_publisher: nobody subscribes to /actions\n");
    return 1;
  }
  pub.publish(msg);
  ros::WallDuration(0.5).sleep();  // let the connection deliver it before the node goes away
  return 0;
}
