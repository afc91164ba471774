#pragma once
// Helpers shared by the rostest suites: waiting on conditions while callbacks are served.

#include <ros/callback_queue.h>
#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include <functional>
#include <string>

namespace ppos::test {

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

/// The process id of a node, asked through its XML-RPC API (getPid), as rosnode does; -1 if
/// it cannot be found.
inline int node_pid(const std::string& node) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  if (!ros::master::execute("lookupNode", args, result, payload, true)) return -1;
  std::string host;
  std::uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port)) return -1;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue call_args, reply;
  call_args[0] = ros::this_node::getName();
  if (!client.execute("getPid", call_args, reply) ||
      reply.getType() != XmlRpc::XmlRpcValue::TypeArray)
    return -1;
  return static_cast<int>(reply[2]);
}

}  // namespace ppos::test
