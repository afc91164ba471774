#include "ppos/envs/task_options.hpp"

#include <cstdio>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "ppos/core/parse_number.hpp"

namespace ppos::envs {

namespace {

bool parse_bool(const std::string& key, const std::string& value) {
  if (value == "true" || value == "1") return true;
  if (value == "false" || value == "0") return false;
  throw std::invalid_argument("task option '" + key + "': '" + value + "' is not true or false");
}

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  return s.substr(begin, s.find_last_not_of(" \t\r") - begin + 1);
}

}  // namespace

std::string to_text(const TaskOptions& o) {
  std::string text = std::string("zero_contact_forces = ") +
                     (o.zero_contact_forces ? "true" : "false") +
                     "\nmax_episode_steps = " + std::to_string(o.max_episode_steps) +
                     "\nclamp_actions = " + (o.clamp_actions ? "true" : "false") + "\n";
  if (!o.randomise) text += "randomise = false\n";
  if (!o.fixed_parameters.empty()) {
    text += "fixed_parameters =";
    for (const auto& [name, value] : o.fixed_parameters) {
      char number[32];
      std::snprintf(number, sizeof(number), "%.17g", value);
      text += " " + name + ":" + number;
    }
    text += "\n";
  }
  return text;
}

TaskOptions parse_task_options(const std::string& text) {
  TaskOptions o;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) {
    line = trim(line);
    if (line.empty()) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos)
      throw std::invalid_argument("task options: no '=' in '" + line + "'");
    const std::string key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
    if (key == "zero_contact_forces") {
      o.zero_contact_forces = parse_bool(key, value);
    } else if (key == "clamp_actions") {
      o.clamp_actions = parse_bool(key, value);
    } else if (key == "randomise") {
      o.randomise = parse_bool(key, value);
    } else if (key == "fixed_parameters") {
      std::stringstream items(value);
      for (std::string item; items >> item;) {
        const auto colon = item.rfind(':');
        const std::optional<double> number =
            colon == std::string::npos ? std::nullopt : core::parse_double(item.substr(colon + 1));
        if (colon == std::string::npos || colon == 0 || !number) {
          throw std::invalid_argument("task option 'fixed_parameters': '" + item +
                                      "' is not name:number");
        }
        o.fixed_parameters[item.substr(0, colon)] = *number;
      }
    } else if (key == "max_episode_steps") {
      std::size_t used = 0;
      int steps = -1;
      try {
        steps = std::stoi(value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != value.size() || steps < 0) {
        throw std::invalid_argument("task option 'max_episode_steps': '" + value +
                                    "' is not an integer >= 0");
      }
      o.max_episode_steps = steps;
    } else {
      throw std::invalid_argument("unknown task option '" + key + "'");
    }
  }
  return o;
}

}  // namespace ppos::envs
