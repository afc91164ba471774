#include "ppos/ros/loopback_guard.hpp"

#include <dirent.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "ppos/net/loopback_rule.hpp"

namespace ppos::nodes {

std::string open_listeners() {
  std::string found;
  DIR* fds = opendir("/proc/self/fd");
  if (fds == nullptr) return found;
  while (const dirent* entry = readdir(fds)) {
    char* end = nullptr;
    const long fd = std::strtol(entry->d_name, &end, 10);
    if (end == entry->d_name || *end != '\0') continue;
    int listening = 0, type = 0;
    socklen_t size = sizeof(listening);
    if (getsockopt(static_cast<int>(fd), SOL_SOCKET, SO_ACCEPTCONN, &listening, &size) != 0 ||
        !listening) {
      continue;
    }
    size = sizeof(type);
    if (getsockopt(static_cast<int>(fd), SOL_SOCKET, SO_TYPE, &type, &size) != 0 ||
        type != SOCK_STREAM) {
      continue;
    }
    sockaddr_storage address{};
    socklen_t length = sizeof(address);
    if (getsockname(static_cast<int>(fd), reinterpret_cast<sockaddr*>(&address), &length) != 0) {
      continue;
    }
    if (address.ss_family == AF_INET) {
      const auto* a = reinterpret_cast<const sockaddr_in*>(&address);
      if (a->sin_addr.s_addr == htonl(INADDR_ANY)) {
        found += (found.empty() ? "" : ", ") + std::string("0.0.0.0:") +
                 std::to_string(ntohs(a->sin_port));
      }
    } else if (address.ss_family == AF_INET6) {
      const auto* a = reinterpret_cast<const sockaddr_in6*>(&address);
      if (std::memcmp(&a->sin6_addr, &in6addr_any, sizeof(in6addr_any)) == 0) {
        found += (found.empty() ? "" : ", ") + std::string("[::]:") +
                 std::to_string(ntohs(a->sin6_port));
      }
    }
  }
  closedir(fds);
  return found;
}

void require_loopback_listeners(const std::string& node) {
  if (!net::loopback_only()) return;
  const std::string open = open_listeners();
  if (open.empty()) return;
  throw std::runtime_error(
      node +
      ": refusing to run: it advertises a loopback address (ROS_HOSTNAME/ROS_IP) but "
      "listens on " +
      open +
      ", open to the network (roscpp's XML-RPC server binds every "
      "interface): start it from the package's launch files or a shell that sourced the "
      "package's setup (which preload libppos_loopback_bind), or set ROS_IP to the address "
      "it is meant to be reachable on");
}

}  // namespace ppos::nodes
