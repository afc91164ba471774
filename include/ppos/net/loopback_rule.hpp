#pragma once
/// @file
/// When a process of ROS 1 must keep its TCP listeners on loopback: the rule roscpp 1.15 applies
/// to its TCPROS listener (TransportTCP) and rospy's get_bind_address() to its servers, which
/// libppos_loopback_bind extends to every listener and LoopbackGuard checks. Header-only and
/// dependency-free: the preloaded library includes it too.

#include <cstdlib>
#include <cstring>

namespace ppos::net {

/// "localhost", 127.x.y.z or ::1.
inline bool is_loopback_name(const char* name) {
  return std::strcmp(name, "localhost") == 0 || std::strncmp(name, "127.", 4) == 0 ||
         std::strcmp(name, "::1") == 0;
}

/// True when ROS_HOSTNAME or ROS_IP names a loopback address (roscpp's TransportTCP rule): the
/// node advertises an address no other host could use, so nothing of it needs to listen beyond
/// loopback.
inline bool loopback_only() {
  const char* hostname = std::getenv("ROS_HOSTNAME");
  const char* ip = std::getenv("ROS_IP");
  return (hostname != nullptr && is_loopback_name(hostname)) ||
         (ip != nullptr && is_loopback_name(ip));
}

}  // namespace ppos::net
