#include "ppos/ros/parameters.hpp"

#include <ros/console.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "ppos/core/closest_name.hpp"

namespace ppos::nodes {

std::string param_to_text(const XmlRpc::XmlRpcValue& value) {
  XmlRpc::XmlRpcValue v = value;  // the accessors are not const
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
      return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble: {
      std::ostringstream out;
      out.precision(17);
      out << static_cast<double>(v);
      return out.str();
    }
    case XmlRpc::XmlRpcValue::TypeString:
      return static_cast<std::string>(v);
    case XmlRpc::XmlRpcValue::TypeArray: {
      std::string out;
      for (int i = 0; i < v.size(); ++i) out += (i ? "," : "") + param_to_text(v[i]);
      return out;
    }
    default:
      throw std::invalid_argument("unsupported parameter type");
  }
}

core::PpoConfig read_ppo_config(const ros::NodeHandle& nh, core::PpoConfig base,
                                const std::set<std::string>& skip) {
  for (const std::string& key : core::PpoConfig::keys()) {
    if (skip.count(key)) continue;
    XmlRpc::XmlRpcValue value;
    if (!nh.getParam(key, value)) continue;
    try {
      base.set(key, param_to_text(value));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("parameter '" + nh.resolveName(key) + "': " + e.what());
    }
  }
  base.validate();
  return base;
}

void check_known_parameters(const std::string& ns, const std::vector<std::string>& names,
                            const std::set<std::string>& known) {
  const std::string prefix = ns.empty() || ns.back() != '/' ? ns + "/" : ns;
  std::set<std::string> unknown;
  for (const std::string& name : names) {
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string key = name.substr(prefix.size());
    if (!known.count(key.substr(0, key.find('/')))) unknown.insert(key);
  }
  if (unknown.empty()) return;
  std::string message;
  for (const std::string& key : unknown) {
    message += (message.empty() ? "unknown parameter '" : "; unknown parameter '") + prefix + key +
               "' (did you mean '" +
               core::closest_name(key, std::vector<std::string>(known.begin(), known.end())) +
               "'?)";
  }
  throw std::invalid_argument(message +
                              ". Known: every field of ppos::core::PpoConfig and the node's own "
                              "parameters");
}

void apply_lockstep_cpu(const ros::NodeHandle& pnh, ImmediateCallbackQueue* queue) {
  const int cpu = pnh.param("lockstep_cpu", -1);
  if (cpu < 0) return;
  const std::string name = pnh.resolveName("lockstep_cpu");
  if (queue == nullptr) {
    ROS_WARN(
        "%s is set, but this node does not run lockstep callbacks where they are "
        "delivered (realtime mode, or built that way): not pinned",
        name.c_str());
    return;
  }
  try {
    queue->pin_delivering_thread(cpu);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("parameter '" + name + "': " + e.what());
  }
}

}  // namespace ppos::nodes
