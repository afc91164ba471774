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
#include "ppos/core/number_text.hpp"
#include "ppos/envs/thread_affinity.hpp"

namespace ppos::nodes {

std::string param_to_text(const XmlRpc::XmlRpcValue& value) {
  XmlRpc::XmlRpcValue v = value;  // the accessors are not const
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(v) ? "true" : "false";
    case XmlRpc::XmlRpcValue::TypeInt:
      return std::to_string(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble:
      // The shortest text of the same double: 0.3 reads "0.3" as the user wrote it (and as
      // ppos_train's config reader prints it), not "0.29999999999999999".
      return core::shortest_text(static_cast<double>(v));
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

std::map<std::string, std::string> read_config_parameters(const ros::NodeHandle& nh) {
  std::map<std::string, std::string> given;
  for (const std::string& key : core::PpoConfig::keys()) {
    XmlRpc::XmlRpcValue value;
    if (nh.getParam(key, value)) given[key] = param_to_text(value);
  }
  return given;
}

training::TrainerSettings read_trainer_settings(const ros::NodeHandle& pnh) {
  training::TrainerSettings settings;
  for (const std::string& key : training::TrainerSettings::keys(training::kNodeParameter)) {
    XmlRpc::XmlRpcValue value;
    if (!pnh.getParam(key, value)) continue;
    const std::string what = "parameter '" + pnh.resolveName(key) + "'";
    try {
      settings.set(key, param_to_text(value), what);
    } catch (const std::invalid_argument&) {
      throw;
    } catch (const std::exception& e) {  // an XML-RPC value of no text form
      throw std::invalid_argument(what + ": " + e.what());
    }
  }
  return settings;
}

std::vector<std::string> simulator_namespaces(const ros::NodeHandle& nh,
                                              const training::TrainerSettings& settings,
                                              const training::SettingNames& names) {
  if (settings.given("sim") && settings.given("sims")) {
    throw std::invalid_argument(names.what("sim") + " and " + names.what("sims") +
                                " are both set: give one");
  }
  if (settings.given("sims") && settings.sims.empty()) {
    throw std::invalid_argument(names.what("sims") +
                                " must be a non-empty list of simulator namespaces");
  }
  std::vector<std::string> out;
  for (const std::string& ns :
       settings.given("sims") ? settings.sims : std::vector<std::string>{settings.sim}) {
    const std::string resolved = nh.resolveName(ns);
    if (std::find(out.begin(), out.end(), resolved) != out.end()) {
      throw std::invalid_argument(names.what("sims") + " lists " + resolved + " twice");
    }
    out.push_back(resolved);
  }
  return out;
}

training::SettingNames parameter_names(const ros::NodeHandle& pnh) {
  training::SettingNames names;
  names.what = [pnh](const std::string& key) { return "parameter '" + pnh.resolveName(key) + "'"; };
  names.how = [](const std::string& key, const std::string& value) { return key + ":=" + value; };
  return names;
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

int lockstep_cpu_parameter(const ros::NodeHandle& pnh) {
  const int cpu = pnh.param("lockstep_cpu", -1);
  if (cpu < 0) return -1;
  try {
    envs::require_available_cpu(cpu);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("parameter '" + pnh.resolveName("lockstep_cpu") + "': " + e.what());
  }
  return cpu;
}

void apply_lockstep_cpu(const ros::NodeHandle& pnh, int cpu, ImmediateCallbackQueue* queue) {
  if (cpu < 0) return;
  if (queue == nullptr) {
    ROS_WARN(
        "%s is set, but this node does not run lockstep callbacks where they are "
        "delivered (realtime mode, or built that way): not pinned",
        pnh.resolveName("lockstep_cpu").c_str());
    return;
  }
  queue->pin_delivering_thread(cpu);
}

}  // namespace ppos::nodes
