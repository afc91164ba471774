#pragma once
/// @file
/// Failing closed: a node that advertises a loopback address (ROS_HOSTNAME=localhost, the
/// package's default) refuses to run when one of its process's TCP listeners is open beyond
/// loopback anyway (roscpp's XML-RPC server binds every interface unless libppos_loopback_bind
/// is in the process), instead of serving its API to the network unnoticed.

#include <string>

namespace ppos::nodes {

/// The listening TCP sockets of this process bound to every interface (0.0.0.0 or ::), as
/// "0.0.0.0:PORT" entries; empty when there are none.
std::string open_listeners();

/// Throws std::runtime_error naming the open listeners and the remedy when loopback_only() and
/// open_listeners() is not empty. Call it once the node's servers run (after ros::start()).
void require_loopback_listeners(const std::string& node);

}  // namespace ppos::nodes
