// ppos_train's flags: CLI11 options made from the settings table, each value checked by the
// table's own codec (TrainerSettings::set), as the node's parameters and the config files are.

#include "ppos/training/train_command_line.hpp"

#include <memory>

#include "ppos/cli/command_line.hpp"

namespace ppos::training {

namespace {

/// ppos_train's command line on CLI11: one option per flag of the table, bound to its entry of
/// `values` (the table's order; "" for a setting without a flag), and --settings.
struct TrainFlags {
  CLI::App app;
  std::vector<std::string> values;
  std::vector<CLI::Option*> options;  ///< per setting; null without a flag
  CLI::Option* settings = nullptr;

  TrainFlags() {
    app.description(cli::wrapped(
        "One training run in one process (no roscore). Settings as train.launch: the preset's "
        "base.yaml and <task>.yaml, then --config FILE (YAML as rosparam load reads it: keys as "
        "config/base.yaml, each a scalar or a list), then the flags. Exit status 0 at the end of "
        "the budget, 1 on bad input, 3 when the checkpoint to resume cannot be read, 130 / 143 "
        "after SIGINT / SIGTERM.",
        100));
    const std::vector<TrainerSettingField>& fields = TrainerSettings::fields();
    values.assign(fields.size(), "");
    options.assign(fields.size(), nullptr);
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const TrainerSettingField& f = fields[i];
      if (f.flag.empty()) continue;
      std::string doc = f.doc;
      if (!f.boolean && !f.default_value.empty()) doc += " [" + f.default_value + "]";
      // A boolean's flag alone gives "true"; --flag=false gives "false" (the codec checks it).
      options[i] = f.boolean ? app.add_flag(f.flag, values[i], doc)
                             : app.add_option(f.flag, values[i], doc)->type_name("VALUE");
      options[i]->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    }
    settings =
        app.add_flag("--settings", "the reference of every setting (docs/trainer_settings.md)");
    cli::set_up_help(app, "ppos_train [--flag value ...]", 28, 100);
  }
};

}  // namespace

TrainCommand parse_train_command_line(int argc, const char* const* argv) {
  const auto parser = std::make_unique<TrainFlags>();
  TrainCommand c;
  c.print = cli::parse(parser->app, argc, argv);
  if (!c.print.empty()) return c;
  if (parser->settings->count() > 0) {
    c.print = TrainerSettings::reference();
    return c;
  }
  const std::vector<TrainerSettingField>& fields = TrainerSettings::fields();
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (parser->options[i] == nullptr || parser->options[i]->count() == 0) continue;
    c.flags.set(fields[i].name, parser->values[i], fields[i].flag);
    c.given.emplace_back(fields[i].name, parser->values[i]);
  }
  if (c.flags.resume && c.flags.overwrite) {
    throw std::invalid_argument("--resume and --overwrite: give one (continue, or start afresh)");
  }
  return c;
}

std::string train_usage() {
  return TrainFlags().app.help();
}

}  // namespace ppos::training
