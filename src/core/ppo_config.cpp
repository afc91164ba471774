#include "ppos/core/ppo_config.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ppos::core {

namespace {

std::invalid_argument bad_value(const std::string& key, const std::string& value,
                                const std::string& why) {
  return std::invalid_argument("config field '" + key + "': value '" + value + "' " + why);
}

double to_double(const std::string& key, const std::string& value) {
  std::size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(value, &used);
  } catch (const std::exception&) {
    throw bad_value(key, value, "is not a number");
  }
  if (used != value.size() || !std::isfinite(x)) throw bad_value(key, value, "is not a number");
  return x;
}

long to_long(const std::string& key, const std::string& value) {
  std::size_t used = 0;
  long x = 0;
  try {
    x = std::stol(value, &used);
  } catch (const std::exception&) {
    throw bad_value(key, value, "is not an integer");
  }
  if (used != value.size()) throw bad_value(key, value, "is not an integer");
  return x;
}

bool to_bool(const std::string& key, const std::string& value) {
  if (value == "true" || value == "1") return true;
  if (value == "false" || value == "0") return false;
  throw bad_value(key, value, "is not true or false");
}

std::vector<int> to_sizes(const std::string& key, const std::string& value) {
  // "128,128" or "" (no hidden layer).
  std::vector<int> sizes;
  std::stringstream in(value);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) continue;
    sizes.push_back(static_cast<int>(to_long(key, item)));
  }
  return sizes;
}

std::string from_sizes(const std::vector<int>& sizes) {
  std::string out;
  for (std::size_t i = 0; i < sizes.size(); ++i) out += (i ? "," : "") + std::to_string(sizes[i]);
  return out;
}

std::string from_double(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

}  // namespace

std::vector<std::string> PpoConfig::keys() {
  return {"method",         "eps",           "alpha",         "vf_coef",       "ent_coef",
          "value_clip",     "actor_hidden",  "critic_hidden", "activation",    "initial_log_std",
          "action_scaling", "learning_rate", "lr_decay",      "max_grad_norm", "minibatch_size",
          "repeat",         "norm_adv",      "recompute_adv", "gamma",         "gae_lambda",
          "num_envs",       "rollout_steps", "total_steps",   "obs_norm",      "obs_clip",
          "reward_scale",   "seed"};
}

void PpoConfig::set(const std::string& key, const std::string& value) {
  if (key == "method")
    method = parse_clip_method(value);
  else if (key == "eps")
    eps = to_double(key, value);
  else if (key == "alpha") {
    parse_alpha(value, 1);  // validates "auto" or a number
    alpha = value;
  } else if (key == "vf_coef")
    vf_coef = to_double(key, value);
  else if (key == "ent_coef")
    ent_coef = to_double(key, value);
  else if (key == "value_clip")
    value_clip = to_bool(key, value);
  else if (key == "actor_hidden")
    actor_hidden = to_sizes(key, value);
  else if (key == "critic_hidden")
    critic_hidden = to_sizes(key, value);
  else if (key == "activation")
    activation = parse_activation(value);
  else if (key == "initial_log_std")
    initial_log_std = to_double(key, value);
  else if (key == "action_scaling")
    action_scaling = to_bool(key, value);
  else if (key == "learning_rate")
    learning_rate = to_double(key, value);
  else if (key == "lr_decay")
    lr_decay = to_bool(key, value);
  else if (key == "max_grad_norm")
    max_grad_norm = to_double(key, value);
  else if (key == "minibatch_size")
    minibatch_size = static_cast<int>(to_long(key, value));
  else if (key == "repeat")
    repeat = static_cast<int>(to_long(key, value));
  else if (key == "norm_adv")
    norm_adv = to_bool(key, value);
  else if (key == "recompute_adv")
    recompute_adv = to_bool(key, value);
  else if (key == "gamma")
    gamma = to_double(key, value);
  else if (key == "gae_lambda")
    gae_lambda = to_double(key, value);
  else if (key == "num_envs")
    num_envs = static_cast<int>(to_long(key, value));
  else if (key == "rollout_steps")
    rollout_steps = static_cast<int>(to_long(key, value));
  else if (key == "total_steps")
    total_steps = to_long(key, value);
  else if (key == "obs_norm")
    obs_norm = to_bool(key, value);
  else if (key == "obs_clip")
    obs_clip = to_double(key, value);
  else if (key == "reward_scale")
    reward_scale = to_bool(key, value);
  else if (key == "seed")
    seed = static_cast<std::uint64_t>(to_long(key, value));
  else
    throw std::invalid_argument("unknown config field '" + key + "'");
}

std::string PpoConfig::to_text() const {
  std::ostringstream out;
  const auto b = [](bool x) { return x ? "true" : "false"; };
  out << "method = " << to_string(method) << "\n"
      << "eps = " << from_double(eps) << "\n"
      << "alpha = " << alpha << "\n"
      << "vf_coef = " << from_double(vf_coef) << "\n"
      << "ent_coef = " << from_double(ent_coef) << "\n"
      << "value_clip = " << b(value_clip) << "\n"
      << "actor_hidden = " << from_sizes(actor_hidden) << "\n"
      << "critic_hidden = " << from_sizes(critic_hidden) << "\n"
      << "activation = " << to_string(activation) << "\n"
      << "initial_log_std = " << from_double(initial_log_std) << "\n"
      << "action_scaling = " << b(action_scaling) << "\n"
      << "learning_rate = " << from_double(learning_rate) << "\n"
      << "lr_decay = " << b(lr_decay) << "\n"
      << "max_grad_norm = " << from_double(max_grad_norm) << "\n"
      << "minibatch_size = " << minibatch_size << "\n"
      << "repeat = " << repeat << "\n"
      << "norm_adv = " << b(norm_adv) << "\n"
      << "recompute_adv = " << b(recompute_adv) << "\n"
      << "gamma = " << from_double(gamma) << "\n"
      << "gae_lambda = " << from_double(gae_lambda) << "\n"
      << "num_envs = " << num_envs << "\n"
      << "rollout_steps = " << rollout_steps << "\n"
      << "total_steps = " << total_steps << "\n"
      << "obs_norm = " << b(obs_norm) << "\n"
      << "obs_clip = " << from_double(obs_clip) << "\n"
      << "reward_scale = " << b(reward_scale) << "\n"
      << "seed = " << seed << "\n";
  return out.str();
}

PpoConfig PpoConfig::from_text(const std::string& text) {
  PpoConfig config;
  std::stringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string content = trim(line.substr(0, line.find('#')));
    if (content.empty()) continue;
    const auto eq = content.find('=');
    if (eq == std::string::npos) {
      throw std::invalid_argument("config line " + std::to_string(number) + " has no '=': '" +
                                  content + "'");
    }
    config.set(trim(content.substr(0, eq)), trim(content.substr(eq + 1)));
  }
  config.validate();
  return config;
}

void PpoConfig::validate() const {
  const auto require = [](bool ok, const std::string& key, const std::string& why) {
    if (!ok) throw std::invalid_argument("config field '" + key + "' " + why);
  };
  require(eps > 0.0 && eps < 1.0, "eps", "must lie in (0, 1), got " + from_double(eps));
  parse_alpha(alpha, 1);
  require(vf_coef >= 0.0, "vf_coef", "must be >= 0");
  require(ent_coef >= 0.0, "ent_coef", "must be >= 0");
  for (int h : actor_hidden) require(h > 0, "actor_hidden", "sizes must be positive");
  for (int h : critic_hidden) require(h > 0, "critic_hidden", "sizes must be positive");
  require(learning_rate > 0.0, "learning_rate", "must be > 0");
  require(minibatch_size > 0, "minibatch_size", "must be > 0");
  require(repeat > 0, "repeat", "must be > 0");
  require(gamma > 0.0 && gamma <= 1.0, "gamma", "must lie in (0, 1]");
  require(gae_lambda >= 0.0 && gae_lambda <= 1.0, "gae_lambda", "must lie in [0, 1]");
  require(num_envs > 0, "num_envs", "must be > 0, got " + std::to_string(num_envs));
  require(rollout_steps > 0, "rollout_steps", "must be > 0");
  require(total_steps > 0, "total_steps", "must be > 0");
  require(obs_clip > 0.0, "obs_clip", "must be > 0");
}

double PpoConfig::resolved_alpha(int obs_dim) const {
  return parse_alpha(alpha, obs_dim);
}

long PpoConfig::total_updates() const {
  const long per_update = static_cast<long>(num_envs) * rollout_steps;
  return (total_steps + per_update - 1) / per_update;
}

}  // namespace ppos::core
