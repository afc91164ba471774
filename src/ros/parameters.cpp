#include "ppos/ros/parameters.hpp"

#include <ros/console.h>

#include <sstream>
#include <stdexcept>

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
