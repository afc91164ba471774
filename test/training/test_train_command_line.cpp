// ppos_train's command line (CLI11 over the settings table): both value forms, switches, the
// last of a repeated flag, --help and --settings, and errors that name the flag.

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "ppos/training/train_command_line.hpp"

using ppos::training::parse_train_command_line;
using ppos::training::TrainCommand;

namespace {

TrainCommand parse(std::vector<const char*> args) {
  args.insert(args.begin(), "ppos_train");
  return parse_train_command_line(static_cast<int>(args.size()), args.data());
}

std::string error_of(const std::vector<const char*>& args) {
  try {
    parse(args);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(TrainCommandLine, ValuesTakeEitherFormAndTheLastOfARepeatedFlagWins) {
  const TrainCommand c = parse({"--epochs", "3", "--task=InvertedPendulum", "--seed", "4",
                                "--seed=5", "--alpha", "-1", "--checkpoint="});
  EXPECT_EQ(c.flags.epochs, 3);
  EXPECT_EQ(c.flags.task, "InvertedPendulum");
  EXPECT_EQ(c.flags.seed, 5u);
  EXPECT_EQ(c.flags.alpha, "-1");  // a value may begin with '-' (apply_alpha_setting checks it)
  EXPECT_TRUE(c.flags.given("checkpoint"));
  EXPECT_EQ(c.flags.checkpoint, "");
  EXPECT_FALSE(c.flags.given("bag"));
  EXPECT_TRUE(c.print.empty());
  // In the table's order, each once.
  const std::vector<std::pair<std::string, std::string>> given = {{"task", "InvertedPendulum"},
                                                                  {"seed", "5"},
                                                                  {"alpha", "-1"},
                                                                  {"epochs", "3"},
                                                                  {"checkpoint", ""}};
  EXPECT_EQ(c.given, given);
}

TEST(TrainCommandLine, BooleanSettingsAreSwitchesThatMayBeGivenTrueOrFalse) {
  EXPECT_TRUE(parse({"--resume"}).flags.resume);
  EXPECT_FALSE(parse({"--randomise=false"}).flags.randomise);
  EXPECT_TRUE(parse({"--randomise=false", "--randomise"}).flags.randomise);
  EXPECT_TRUE(parse({"--test-randomise=1"}).flags.randomise_tests);
  EXPECT_EQ(error_of({"--randomise=nah"}), "--randomise must be true or false, got 'nah'");
  EXPECT_EQ(error_of({"--resume="}),
            "--resume= has no value: give --resume alone, or --resume=true or --resume=false");
  // A switch takes no following word: "false" here is a stray argument.
  EXPECT_EQ(error_of({"--randomise", "false"}), "unexpected argument 'false'");
}

TEST(TrainCommandLine, ErrorsNameTheFlag) {
  EXPECT_EQ(error_of({"--epoch", "3"}), "unknown flag '--epoch' (did you mean --epochs?)");
  EXPECT_EQ(error_of({"--test-episode=3"}),
            "unknown flag '--test-episode' (did you mean --test-episodes?)");
  EXPECT_EQ(error_of({"--epochs"}), "--epochs needs a value");
  EXPECT_EQ(error_of({"--epochs", "-1"}), "--epochs must be >= 0, got -1");
  EXPECT_EQ(error_of({"--num-envs=0"}), "--num-envs must be >= 1, got 0");
  EXPECT_EQ(error_of({"--preset", "papers"}), "--preset must be default or paper, got 'papers'");
  EXPECT_EQ(error_of({"--resume", "--overwrite"}),
            "--resume and --overwrite: give one (continue, or start afresh)");
  EXPECT_EQ(error_of({"InvertedPendulum"}), "unexpected argument 'InvertedPendulum'");
}

TEST(TrainCommandLine, HelpAndSettingsArePagesToPrint) {
  const std::string help = parse({"--epochs", "-1", "--help"}).print;  // help first
  EXPECT_EQ(help.rfind("Usage: ppos_train", 0), 0u) << help;
  EXPECT_EQ(help, ppos::training::train_usage());
  EXPECT_EQ(parse({"-h"}).print, help);
  EXPECT_NE(help.find("  --epochs VALUE "), std::string::npos) << help;
  EXPECT_NE(help.find("[100]"), std::string::npos) << "defaults shown: " << help;
  EXPECT_NE(help.find("  --resume "), std::string::npos) << help;
  EXPECT_NE(help.find("  --settings "), std::string::npos) << help;
  EXPECT_EQ(parse({"--settings"}).print, ppos::training::TrainerSettings::reference());
}
