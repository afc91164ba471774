// libppos_loopback_bind.so: preloaded (LD_PRELOAD: by the package's environment hook and launch
// files) into ROS processes that are not the package's own (rosout, rosbag's recorder, the
// nodelet manager), and linked into the package's node executables, it makes a TCP listener
// that asks for "any address" listen on loopback instead, when ROS_HOSTNAME or ROS_IP says that
// the node is reachable on loopback only (ppos::net::loopback_only()).
//
// Why: roscpp 1.15 binds its TCPROS listener to loopback when ROS_HOSTNAME is "localhost" or
// ROS_IP is 127.x, but its XML-RPC server (xmlrpcpp's XmlRpcSocket::bind) always binds
// INADDR_ANY, so every node's API (shutdown, parameters, publisherUpdate) is open to the network
// although the node advertises a loopback URI that no other host could use. This applies the same
// rule to every TCP listener of the process. Any other address (a ROS_IP of a real interface, for
// a multi-host setup), a specific bind address, UDP and non-IP sockets are passed through as they
// are.

#include <arpa/inet.h>
#include <dlfcn.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstring>

#include "ppos/net/loopback_rule.hpp"

namespace {

using BindFunction = int (*)(int, const sockaddr*, socklen_t);

bool is_tcp(int fd) {
  int type = 0;
  socklen_t size = sizeof(type);
  return getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &size) == 0 && type == SOCK_STREAM;
}

}  // namespace

extern "C" int bind(int fd, const sockaddr* address, socklen_t length) {
  static const auto real_bind = reinterpret_cast<BindFunction>(dlsym(RTLD_NEXT, "bind"));
  if (address != nullptr && ppos::net::loopback_only() && is_tcp(fd)) {
    if (address->sa_family == AF_INET && length >= sizeof(sockaddr_in)) {
      sockaddr_in loopback;
      std::memcpy(&loopback, address, sizeof(loopback));
      if (loopback.sin_addr.s_addr == htonl(INADDR_ANY)) {
        loopback.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        return real_bind(fd, reinterpret_cast<const sockaddr*>(&loopback), sizeof(loopback));
      }
    } else if (address->sa_family == AF_INET6 && length >= sizeof(sockaddr_in6)) {
      sockaddr_in6 loopback;
      std::memcpy(&loopback, address, sizeof(loopback));
      if (std::memcmp(&loopback.sin6_addr, &in6addr_any, sizeof(in6addr_any)) == 0) {
        loopback.sin6_addr = in6addr_loopback;
        return real_bind(fd, reinterpret_cast<const sockaddr*>(&loopback), sizeof(loopback));
      }
    }
  }
  return real_bind(fd, address, length);
}
