// libppos_loopback_bind.so: preloaded (LD_PRELOAD) into the processes of the package's launch
// files, it makes a TCP listener that asks for "any address" listen on loopback instead, when
// ROS_IP or ROS_HOSTNAME says that the node is reachable on loopback only.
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

#include <cstdlib>
#include <cstring>

namespace {

using BindFunction = int (*)(int, const sockaddr*, socklen_t);

bool starts_with(const char* text, const char* prefix) {
  return std::strncmp(text, prefix, std::strlen(prefix)) == 0;
}

bool is_loopback_name(const char* name) {
  return std::strcmp(name, "localhost") == 0 || starts_with(name, "127.") ||
         std::strcmp(name, "::1") == 0;
}

/// roscpp's rule for its TCPROS listener (TransportTCP): loopback only when ROS_HOSTNAME is
/// "localhost" or ROS_IP is 127.x (ROS_HOSTNAME, when set, is also the address the node
/// advertises, so a loopback one means that no other host could use the node anyway).
bool loopback_only() {
  const char* hostname = std::getenv("ROS_HOSTNAME");
  const char* ip = std::getenv("ROS_IP");
  return (hostname != nullptr && is_loopback_name(hostname)) ||
         (ip != nullptr && is_loopback_name(ip));
}

bool is_tcp(int fd) {
  int type = 0;
  socklen_t size = sizeof(type);
  return getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &size) == 0 && type == SOCK_STREAM;
}

}  // namespace

extern "C" int bind(int fd, const sockaddr* address, socklen_t length) {
  static const auto real_bind = reinterpret_cast<BindFunction>(dlsym(RTLD_NEXT, "bind"));
  if (address != nullptr && loopback_only() && is_tcp(fd)) {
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
