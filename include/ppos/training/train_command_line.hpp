#pragma once
/// @file
/// ppos_train's command line: one flag per setting of the TrainerSettings table that has one
/// (kTrainFlag), parsed by CLI11, its --help generated from the table.

#include <string>
#include <utility>
#include <vector>

#include "ppos/training/trainer_settings.hpp"

namespace ppos::training {

/// What ppos_train's command line asks for: its flags' settings, or a page to print.
struct TrainCommand {
  TrainerSettings flags;  ///< the settings the flags give, each checked (TrainerSettings::set)
  /// The settings the flags give, as (setting, text), in the table's order.
  std::vector<std::pair<std::string, std::string>> given;
  std::string print;  ///< --help or --settings: the text to print instead of a run
};

/// Parses ppos_train's flags: `--flag value` or `--flag=value`; a boolean setting's flag alone
/// (`--resume`) or with `=true` / `=false`; the last of a flag given twice wins. --help (-h) or
/// --settings anywhere asks for that page instead. Throws std::invalid_argument naming the flag:
/// an unknown one (and the closest known one), one without its value, a value the table's check
/// refuses ("--epochs must be >= 0, got -1"), a word that is no flag, --resume with --overwrite.
TrainCommand parse_train_command_line(int argc, const char* const* argv);

/// ppos_train's --help: its usage, what it does, and every flag of the table with its meaning
/// and default.
std::string train_usage();

}  // namespace ppos::training
