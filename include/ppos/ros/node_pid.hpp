#pragma once
/// @file
/// The process id of a running ROS node, as `rosnode` finds it: the master's lookupNode gives
/// the node's XML-RPC URI, and the node's getPid answers. For tools and tests that watch or
/// signal the nodes of a launch (CPU time in benchmarks, SIGKILL in tests).

#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcClient.h>

#include <cstdint>
#include <string>

namespace ppos::nodes {

/// The process id of node `name` (e.g. "/ppos_sim"), or -1 when the master or the node does
/// not answer.
inline int node_pid(const std::string& name) {
  XmlRpc::XmlRpcValue request, response, payload;
  request[0] = ros::this_node::getName();
  request[1] = name;
  if (!ros::master::execute("lookupNode", request, response, payload, false)) return -1;
  std::string host;
  std::uint32_t port = 0;
  if (!ros::network::splitURI(static_cast<std::string>(payload), host, port)) return -1;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue args, result;
  args[0] = ros::this_node::getName();
  if (!client.execute("getPid", args, result) ||
      result.getType() != XmlRpc::XmlRpcValue::TypeArray || result.size() != 3 ||
      static_cast<int>(result[0]) != 1) {
    return -1;
  }
  return static_cast<int>(result[2]);
}

}  // namespace ppos::nodes
