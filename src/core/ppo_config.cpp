#include "ppos/core/ppo_config.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "ppos/core/closest_name.hpp"

namespace ppos::core {

namespace {

std::invalid_argument bad_value(const std::string& key, const std::string& value,
                                const std::string& why) {
  return std::invalid_argument("config field '" + key + "': value '" + value + "' " + why);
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

// The codecs of the field table: parse(key, text) gives the value (or throws bad_value naming
// the key), print(value) the text that parse() reads back exactly.
namespace codec {

struct real {
  static double parse(const std::string& key, const std::string& value) {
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
  static std::string print(double x) { return from_double(x); }
};

struct integer {
  static int parse(const std::string& key, const std::string& value) {
    return static_cast<int>(to_long(key, value));
  }
  static std::string print(int x) { return std::to_string(x); }
};

struct long_integer {
  static long parse(const std::string& key, const std::string& value) {
    return to_long(key, value);
  }
  static std::string print(long x) { return std::to_string(x); }
};

struct unsigned_integer {
  // The whole 64-bit range (print() writes seeds above 2^63 too); a negative number wraps
  // around as it always has ("-1" is 2^64 - 1).
  static std::uint64_t parse(const std::string& key, const std::string& value) {
    if (!value.empty() && value[0] == '-') return static_cast<std::uint64_t>(to_long(key, value));
    std::size_t used = 0;
    unsigned long long x = 0;
    try {
      x = std::stoull(value, &used);
    } catch (const std::exception&) {
      throw bad_value(key, value, "is not an integer");
    }
    if (used != value.size()) throw bad_value(key, value, "is not an integer");
    return static_cast<std::uint64_t>(x);
  }
  static std::string print(std::uint64_t x) { return std::to_string(x); }
};

struct boolean {
  static bool parse(const std::string& key, const std::string& value) {
    if (value == "true" || value == "1") return true;
    if (value == "false" || value == "0") return false;
    throw bad_value(key, value, "is not true or false");
  }
  static std::string print(bool x) { return x ? "true" : "false"; }
};

struct sizes {
  // "128,128", or "" for no hidden layer.
  static std::vector<int> parse(const std::string& key, const std::string& value) {
    std::vector<int> out;
    std::stringstream in(value);
    std::string item;
    while (std::getline(in, item, ',')) {
      if (item.empty()) continue;
      try {
        out.push_back(static_cast<int>(to_long(key, item)));
      } catch (const std::invalid_argument&) {
        throw bad_value(key, value, "is not a comma-separated list of integers");
      }
    }
    return out;
  }
  static std::string print(const std::vector<int>& x) {
    std::string out;
    for (std::size_t i = 0; i < x.size(); ++i) out += (i ? "," : "") + std::to_string(x[i]);
    return out;
  }
};

struct clip_method {
  static ClipMethod parse(const std::string&, const std::string& value) {
    return parse_clip_method(value);
  }
  static std::string print(ClipMethod x) { return to_string(x); }
};

struct activation {
  static Activation parse(const std::string&, const std::string& value) {
    return parse_activation(value);
  }
  static std::string print(Activation x) { return to_string(x); }
};

struct budget_unit {
  static BudgetUnit parse(const std::string& key, const std::string& value) {
    try {
      return parse_budget_unit(value);
    } catch (const std::invalid_argument&) {
      throw bad_value(key, value, "is not env_steps or gradient_steps");
    }
  }
  static std::string print(BudgetUnit x) { return to_string(x); }
};

struct weight_init {
  static WeightInit parse(const std::string& key, const std::string& value) {
    try {
      return parse_weight_init(value);
    } catch (const std::invalid_argument&) {
      throw bad_value(key, value, "is not scaled or unit");
    }
  }
  static std::string print(WeightInit x) { return to_string(x); }
};

struct alpha {
  static std::string parse(const std::string&, const std::string& value) {
    parse_alpha(value, 1);  // "auto" or a number
    return value;
  }
  static std::string print(const std::string& x) { return x; }
};

}  // namespace codec

// One row per line of PPOS_CORE_PPO_CONFIG_FIELDS.
struct Field {
  const char* name;
  const char* doc;
  void (*set)(PpoConfig& config, const std::string& value);
  std::string (*print)(const PpoConfig& config);
};

#define PPOS_CORE_PPO_CONFIG_ROW(type, name, default_value, codec_name, doc) \
  Field{#name, doc,                                                          \
        [](PpoConfig& config, const std::string& value) {                    \
          config.name = codec::codec_name::parse(#name, value);              \
        },                                                                   \
        [](const PpoConfig& config) { return codec::codec_name::print(config.name); }},
const Field kFields[] = {PPOS_CORE_PPO_CONFIG_FIELDS(PPOS_CORE_PPO_CONFIG_ROW)};
#undef PPOS_CORE_PPO_CONFIG_ROW

const Field* find_field(const std::string& key) {
  for (const Field& f : kFields) {
    if (key == f.name) return &f;
  }
  return nullptr;
}

}  // namespace

std::string to_string(BudgetUnit unit) {
  return unit == BudgetUnit::kGradientSteps ? "gradient_steps" : "env_steps";
}

BudgetUnit parse_budget_unit(const std::string& text) {
  if (text == "env_steps") return BudgetUnit::kEnvSteps;
  if (text == "gradient_steps") return BudgetUnit::kGradientSteps;
  throw std::invalid_argument("budget unit '" + text + "' is not env_steps or gradient_steps");
}

std::string to_string(WeightInit init) {
  return init == WeightInit::kUnit ? "unit" : "scaled";
}

WeightInit parse_weight_init(const std::string& text) {
  if (text == "scaled") return WeightInit::kScaled;
  if (text == "unit") return WeightInit::kUnit;
  throw std::invalid_argument("weight init '" + text + "' is not scaled or unit");
}

std::vector<std::string> PpoConfig::keys() {
  std::vector<std::string> names;
  for (const Field& f : kFields) names.emplace_back(f.name);
  return names;
}

std::vector<PpoConfigField> PpoConfig::fields() {
  const PpoConfig defaults;
  std::vector<PpoConfigField> out;
  for (const Field& f : kFields) out.push_back({f.name, f.print(defaults), f.doc});
  return out;
}

std::string PpoConfig::closest_key(const std::string& key) {
  return closest_name(key, keys());
}

void PpoConfig::set(const std::string& key, const std::string& value) {
  const Field* field = find_field(key);
  if (field == nullptr) {
    throw std::invalid_argument("unknown config field '" + key + "' (did you mean '" +
                                closest_key(key) + "'?)");
  }
  field->set(*this, value);
}

std::string PpoConfig::text_of(const std::string& key) const {
  const Field* field = find_field(key);
  if (field == nullptr) {
    throw std::invalid_argument("unknown config field '" + key + "' (did you mean '" +
                                closest_key(key) + "'?)");
  }
  return field->print(*this);
}

std::string PpoConfig::to_text() const {
  std::string out;
  for (const Field& f : kFields) out += std::string(f.name) + " = " + f.print(*this) + "\n";
  return out;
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
  require(rollout_episodes >= 0, "rollout_episodes",
          "must be >= 0 (0: fixed-length rollouts), got " + std::to_string(rollout_episodes));
  require(total_steps > 0, "total_steps", "must be > 0");
  require(obs_clip > 0.0, "obs_clip", "must be > 0");
  // Upper bounds: a configuration is also read from files (checkpoints, bags) that may be
  // hostile, and it sizes the learner's networks and buffers before anything else is checked.
  // Each bound is far above any run's (Humanoid's widest networks have 1,024 units).
  const auto bounded = [&](long value, long limit, const std::string& key) {
    require(value <= limit, key,
            "must be <= " + std::to_string(limit) + ", got " + std::to_string(value));
  };
  bounded(static_cast<long>(actor_hidden.size()), kMaxHiddenLayers, "actor_hidden (layers)");
  bounded(static_cast<long>(critic_hidden.size()), kMaxHiddenLayers, "critic_hidden (layers)");
  for (int h : actor_hidden) bounded(h, kMaxLayerWidth, "actor_hidden");
  for (int h : critic_hidden) bounded(h, kMaxLayerWidth, "critic_hidden");
  bounded(num_envs, kMaxEnvs, "num_envs");
  bounded(static_cast<long>(num_envs) * rollout_steps, kMaxRolloutSamples,
          "rollout_steps x num_envs");
  bounded(minibatch_size, kMaxRolloutSamples, "minibatch_size");
  bounded(repeat, kMaxRepeat, "repeat");
  bounded(rollout_episodes, kMaxRolloutSamples, "rollout_episodes");
  require(!(mean_squash && action_scaling), "mean_squash",
          "needs action_scaling false (the squashed mean is in the action's own units)");
}

double PpoConfig::resolved_alpha(int obs_dim) const {
  return parse_alpha(alpha, obs_dim);
}

long PpoConfig::minibatches_per_pass(long samples) const {
  const long full = samples / minibatch_size;
  // A short last minibatch is one of its own, or merged into the one before it.
  if (samples % minibatch_size == 0) return full;
  return merge_last_minibatch && full > 0 ? full : full + 1;
}

long PpoConfig::total_updates() const {
  if (rollout_episodes > 0) return 0;
  const long samples = static_cast<long>(num_envs) * rollout_steps;
  // What one update of a full rollout adds to the budget, in budget_unit.
  const long per_update =
      budget_unit == BudgetUnit::kGradientSteps ? repeat * minibatches_per_pass(samples) : samples;
  return (total_steps + per_update - 1) / per_update;
}

}  // namespace ppos::core
