#include "ppos/training/trainer_settings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "ppos/core/closest_name.hpp"
#include "ppos/training/alpha_setting.hpp"
#include "ppos/training/checkpoint_path.hpp"
#include "ppos/training/resume.hpp"

namespace ppos::training {

namespace {

std::string quoted(const std::string& s) {
  return "'" + s + "'";
}

long to_long(const std::string& what, const std::string& text) {
  std::size_t used = 0;
  long value = 0;
  try {
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size()) {
    throw std::invalid_argument(what + " must be an integer, got " + quoted(text));
  }
  return value;
}

long at_least(const std::string& what, const std::string& text, long minimum) {
  const long value = to_long(what, text);
  if (value < minimum) {
    throw std::invalid_argument(what + " must be >= " + std::to_string(minimum) + ", got " +
                                std::to_string(value));
  }
  return value;
}

std::string one_of(const std::string& what, const std::string& text,
                   const std::vector<std::string>& choices) {
  if (std::find(choices.begin(), choices.end(), text) != choices.end()) return text;
  std::string list;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    list += (i == 0 ? "" : i + 1 == choices.size() ? " or " : ", ") + choices[i];
  }
  throw std::invalid_argument(what + " must be " + list + ", got " + quoted(text));
}

std::string number_text(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

// The codecs of the table: parse(what, text) checks and converts (throwing with `what` first),
// print(value) writes the default for the documentation.
namespace codec {

struct text {
  static std::string parse(const std::string&, const std::string& t) { return t; }
  static std::string print(const std::string& x) { return x; }
};
using task = text;
using alpha = text;  // checked by apply_alpha_setting(), which knows the task's obs_dim

struct preset {
  static std::string parse(const std::string& what, const std::string& t) {
    return one_of(what, t, {"default", "paper"});
  }
  static std::string print(const std::string& x) { return x; }
};

struct epoch_counting {
  static std::string parse(const std::string& what, const std::string& t) {
    return one_of(what, t, {"run", "per_epoch"});
  }
  static std::string print(const std::string& x) { return x; }
};

struct test_policy {
  static std::string parse(const std::string& what, const std::string& t) {
    return one_of(what, t, {"deterministic", "stochastic"});
  }
  static std::string print(const std::string& x) { return x; }
};

struct seed {
  static std::uint64_t parse(const std::string& what, const std::string& t) {
    return static_cast<std::uint64_t>(at_least(what, t, 0));
  }
  static std::string print(std::uint64_t x) { return std::to_string(x); }
};

struct count {
  static int parse(const std::string& what, const std::string& t) {
    return static_cast<int>(at_least(what, t, 0));
  }
  static std::string print(int x) { return std::to_string(x); }
};

struct positive {
  static int parse(const std::string& what, const std::string& t) {
    return static_cast<int>(at_least(what, t, 1));
  }
  static std::string print(int x) { return std::to_string(x); }
};

struct cpu {
  static int parse(const std::string& what, const std::string& t) {
    return static_cast<int>(at_least(what, t, -1));
  }
  static std::string print(int x) { return std::to_string(x); }
};

struct long_count {
  static long parse(const std::string& what, const std::string& t) { return at_least(what, t, 0); }
  static std::string print(long x) { return std::to_string(x); }
};

struct long_positive {
  static long parse(const std::string& what, const std::string& t) { return at_least(what, t, 1); }
  static std::string print(long x) { return x > 0 ? std::to_string(x) : std::string(); }
};

struct seconds {
  static double parse(const std::string& what, const std::string& t) {
    std::size_t used = 0;
    double x = 0.0;
    try {
      x = std::stod(t, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (t.empty() || used != t.size() || !std::isfinite(x)) {
      throw std::invalid_argument(what + " must be a number, got " + quoted(t));
    }
    if (!(x > 0.0)) throw std::invalid_argument(what + " must be > 0, got " + number_text(x));
    return x;
  }
  static std::string print(double x) { return number_text(x); }
};

struct boolean {
  static bool parse(const std::string& what, const std::string& t) {
    if (t == "true" || t == "1") return true;
    if (t == "false" || t == "0") return false;
    throw std::invalid_argument(what + " must be true or false, got " + quoted(t));
  }
  static std::string print(bool x) { return x ? "true" : "false"; }
};

struct names {
  static std::vector<std::string> parse(const std::string&, const std::string& t) {
    std::vector<std::string> out;
    std::stringstream in(t);
    for (std::string item; std::getline(in, item, ',');) {
      if (!item.empty()) out.push_back(item);
    }
    return out;
  }
  static std::string print(const std::vector<std::string>& x) {
    std::string out;
    for (const std::string& s : x) out += (out.empty() ? "" : ",") + s;
    return "[" + out + "]";
  }
};

}  // namespace codec

template <typename T>
constexpr bool is_bool() {
  return std::is_same<T, bool>::value;
}

struct Row {
  TrainerSettingField field;
  void (*set)(TrainerSettings& s, const std::string& what, const std::string& text);
};

const std::vector<Row>& rows() {
  static const std::vector<Row> table = [] {
    const TrainerSettings defaults;
    std::vector<Row> out;
#define PPOS_TRAINING_TRAINER_SETTINGS_ROW(type, name, default_value, codec_name, places, flag,  \
                                           doc)                                                  \
  out.push_back(                                                                                 \
      Row{TrainerSettingField{#name, flag, places, codec::codec_name::print(defaults.name), doc, \
                              is_bool<type>()},                                                  \
          [](TrainerSettings& s, const std::string& what, const std::string& text) {             \
            s.name = codec::codec_name::parse(what, text);                                       \
          }});
    PPOS_TRAINING_TRAINER_SETTINGS(PPOS_TRAINING_TRAINER_SETTINGS_ROW)
#undef PPOS_TRAINING_TRAINER_SETTINGS_ROW
    return out;
  }();
  return table;
}

}  // namespace

void TrainerSettings::set(const std::string& key, const std::string& value,
                          const std::string& what) {
  for (const Row& row : rows()) {
    if (row.field.name == key) {
      row.set(*this, what, value);
      given_.insert(key);
      return;
    }
  }
  std::vector<std::string> known;
  for (const Row& row : rows()) known.push_back(row.field.name);
  throw std::invalid_argument(what + ": unknown setting " + quoted(key) + " (did you mean " +
                              quoted(core::closest_name(key, known)) + "?)");
}

const std::vector<TrainerSettingField>& TrainerSettings::fields() {
  static const std::vector<TrainerSettingField> out = [] {
    std::vector<TrainerSettingField> f;
    for (const Row& row : rows()) f.push_back(row.field);
    return f;
  }();
  return out;
}

std::set<std::string> TrainerSettings::keys(SettingPlace place) {
  std::set<std::string> out;
  for (const TrainerSettingField& f : fields()) {
    if (f.places & place) out.insert(f.name);
  }
  return out;
}

const TrainerSettingField* TrainerSettings::of_flag(const std::string& flag) {
  for (const TrainerSettingField& f : fields()) {
    if (!f.flag.empty() && f.flag == flag) return &f;
  }
  return nullptr;
}

core::EpochSchedule TrainerSettings::schedule() const {
  core::EpochSchedule s{epochs, steps_per_epoch};
  s.per_epoch = epoch_counting == "per_epoch";
  return s;
}

std::string TrainerSettings::reference() {
  std::string out =
      "# The trainer's settings\n\n"
      "Generated from the table in `include/ppos/training/trainer_settings.hpp` (`ppos_train "
      "--settings` prints this page; a test keeps it in step). Each is a private parameter of the "
      "trainer node (`~name`, set by train.launch), a flag of `ppos_train`, and where marked a key "
      "of the config files (`config/*.yaml`). The learner's own settings are `PpoConfig`'s "
      "(`config/base.yaml`, `include/ppos/core/ppo_config.hpp`).\n\n"
      "| setting | node parameter | ppos_train flag | config file | default | meaning |\n"
      "|---|---|---|---|---|---|\n";
  for (const TrainerSettingField& f : fields()) {
    out += "| `" + f.name + "` | " + ((f.places & kNodeParameter) ? "`~" + f.name + "`" : "") +
           " | " + (f.flag.empty() ? "" : "`" + f.flag + "`") + " | " +
           ((f.places & kConfigFile) ? "yes" : "") + " | " +
           (f.default_value.empty() ? "" : "`" + f.default_value + "`") + " | " + f.doc + " |\n";
  }
  return out;
}

std::unique_ptr<TrainingRun> make_run(const TrainerSettings& s, const RunSource& source,
                                      const SettingNames& names, const LogSink& log) {
  const SimulatorInfo& sim = source.sim;
  RunSettings run;
  run.task = sim.task;
  run.reward_term_names = sim.reward_term_names;
  run.checkpoint_every = s.checkpoint_every;
  run.schedule = s.schedule();
  run.test_episodes = s.test_episodes;
  run.test_threads = s.test_threads;
  run.background_evaluation = s.background_evaluation;
  run.update_threads = source.update_threads;
  run.model_dir = s.model_dir;
  run.test_policy = evaluation::parse_test_policy(s.test_policy);
  run.randomise_tests = s.randomise_tests;
  run.log_name = source.log_name;
  try {
    run.task_options = envs::parse_task_options(sim.task_options);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("the simulator's task_options: " + std::string(e.what()));
  }

  // The learner's configuration as given: a new run's, and on resume what names its default
  // checkpoint. PpoAgent's constructor validates it.
  core::PpoConfig config;
  for (const auto& [key, value] : source.config) {
    if (key == "alpha") continue;  // the alpha setting, below
    try {
      config.set(key, value);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(names.what(key) + ": " + e.what());
    }
  }
  apply_alpha_setting(config, s.alpha, s.alpha_ppos, s.alpha_pporb, sim.obs_dim,
                      names.what("alpha"));
  if (source.num_envs > 0) config.num_envs = source.num_envs;

  run.checkpoint_path = s.checkpoint.empty()
                            ? default_checkpoint_path(sim.task, core::to_string(config.method),
                                                      config.seed, s.preset, s.alpha)
                            : s.checkpoint;
  if (s.checkpoint.empty()) check_writable_file(run.checkpoint_path, "the default checkpoint");
  if (!s.resume && !s.overwrite && std::filesystem::exists(run.checkpoint_path)) {
    throw std::invalid_argument("the checkpoint '" + run.checkpoint_path +
                                "' exists (an earlier run's): " + names.how("resume", "true") +
                                " continues it, " + names.how("overwrite", "true") +
                                " replaces it, " + names.how("checkpoint", "FILE") +
                                " starts one elsewhere");
  }
  run.progress_path = s.progress.empty() ? progress_path_beside(run.checkpoint_path) : s.progress;

  if (s.resume) {
    ResumedAgent resumed =
        resume_agent(run.checkpoint_path, sim.task, sim.obs_dim, sim.act_dim, source.num_envs,
                     source.config, log, source.log_name);  // throws, naming the checkpoint
    run.alpha_setting = resumed.alpha_setting;
    run.resumed_metadata = resumed.metadata;
    return std::make_unique<TrainingRun>(run, std::move(resumed.agent), log);
  }
  run.alpha_setting = s.alpha;
  const Eigen::Map<const core::Vector> low(sim.action_low.data(), sim.act_dim);
  const Eigen::Map<const core::Vector> high(sim.action_high.data(), sim.act_dim);
  return std::make_unique<TrainingRun>(
      run, core::PpoAgent(config, sim.obs_dim, sim.act_dim, low, high), log);
}

std::unique_ptr<StreamDriver> make_driver(const TrainerSettings& s, const DriverSource& source,
                                          const SettingNames& names, const LogSink& log) {
  const bool several = source.simulators.size() > 1;
  const bool width_given = several && source.config.count("num_envs");
  core::PpoConfig width;
  if (width_given) {
    try {
      width.set("num_envs", source.config.at("num_envs"));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(names.what("num_envs") + ": " + e.what());
    }
  }
  RunSource run;
  run.sim = source.first;
  run.config = source.config;
  run.log_name = source.log_name;
  run.update_threads = source.update_threads;
  if (width_given) {
    run.num_envs = width.num_envs;
  } else if (s.resume) {
    run.num_envs = 0;  // the checkpoint's, whatever it is
  } else {
    run.num_envs = static_cast<int>(source.simulators.size()) * source.first.num_envs;
  }
  std::unique_ptr<TrainingRun> built = make_run(s, run, names, log);
  DriverSettings d;
  // One simulator of another width than a resumed learner's (written with several) is its block.
  d.blocks = several || built->agent().num_envs() != source.first.num_envs;
  d.sim_timeout = s.sim_timeout;
  d.stall_warning = s.stall_warning;
  d.record_episodes = !s.episode_bag.empty();
  d.record_every = s.record_every;
  d.end_simulators = s.shutdown_when_done;
  d.self = source.self;
  d.should_stop = source.should_stop;
  return std::make_unique<StreamDriver>(std::move(built), source.simulators, d, log);
}

}  // namespace ppos::training
