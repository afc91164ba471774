// read_config_file(): a config file's values as the trainer node reads them after rosparam load
// (PyYAML's YAML 1.1 types, XML-RPC doubles printed with 17 digits, lists comma-separated), and
// errors that name the file, the line, the column and the key. The expected texts are PyYAML's
// (yaml.safe_load) printed as nodes::param_to_text() prints them.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <string>

#include "ppos/training/config_file.hpp"

using ppos::training::ConfigValue;
using ppos::training::read_config_file;

namespace {

/// `text` written to a file of the test's own; its path.
std::string file_of(const std::string& text) {
  static int n = 0;
  const std::string path = ::testing::TempDir() + "config_file_" + std::to_string(n++) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

std::map<std::string, std::string> texts(const std::string& yaml) {
  std::map<std::string, std::string> out;
  for (const auto& [key, value] : read_config_file(file_of(yaml))) out[key] = value.text;
  return out;
}

/// The message of what read_config_file() throws for `yaml`, its path replaced by "FILE".
std::string error_of(const std::string& yaml) {
  const std::string path = file_of(yaml);
  try {
    read_config_file(path);
  } catch (const std::invalid_argument& e) {
    std::string message = e.what();
    if (message.rfind(path, 0) == 0) message = "FILE" + message.substr(path.size());
    return message;
  }
  return "";
}

}  // namespace

TEST(ConfigFile, ListsInEitherFormAreCommaSeparatedAndCommentsAreNotValues) {
  const auto v = texts(
      "# a comment line\n"
      "actor_hidden:        # a block list\n"
      "  - 32\n"
      "  - 16               # between its items\n"
      "critic_hidden: [48,  # a flow list over two lines\n"
      "                24]\n"
      "sims: [a, 'b', \"c # d\"]\n"
      "empty: []\n"
      "nested: [1, [2, 3]]  # flattened, as the node joins XML-RPC arrays\n");
  EXPECT_EQ(v.at("actor_hidden"), "32,16");
  EXPECT_EQ(v.at("critic_hidden"), "48,24");
  EXPECT_EQ(v.at("sims"), "a,b,c # d");
  EXPECT_EQ(v.at("empty"), "");
  EXPECT_EQ(v.at("nested"), "1,2,3");
  EXPECT_EQ(v.size(), 5u);
}

TEST(ConfigFile, ScalarsTakeYaml11TypesAsRosparamGivesThemToTheNode) {
  const auto v = texts(
      "hash: \"a # b\"        # '#' inside quotes is text\n"
      "colon: 'a: b'\n"
      "quoted_bool: \"yes\"\n"
      "tagged: !!str 12\n"
      "yes_: yes\n"
      "on_: On\n"
      "off_: OFF\n"
      "true_: True\n"
      "y_: y\n"
      "octal: 010\n"
      "hex: 0x1F\n"
      "binary: 0b101\n"
      "underscores: 1_000\n"
      "base60: 1:30\n"
      "signed: +12\n"
      "not_octal: 012345678\n"
      "double: 0.3\n"
      "exponent: 3.0e-4\n"
      "unsigned_exponent: 1.0e5\n"
      "no_dot: 1e5\n"
      "dot: 1.\n"
      "leading_dot: .5\n"
      "minus_zero: -0.0\n"
      "inf: -.inf\n"
      "float_tag: !!float 1\n"
      "int_max: 2147483647\n"
      "text: plain words\n"
      "alias: &a 7\n"
      "again: *a\n"
      "twice: 1\n"
      "twice: 2\n");
  const std::map<std::string, std::string> expected = {
      {"hash", "a # b"},
      {"colon", "a: b"},
      {"quoted_bool", "yes"},
      {"tagged", "12"},
      {"yes_", "true"},
      {"on_", "true"},
      {"off_", "false"},
      {"true_", "true"},
      {"y_", "y"},  // YAML 1.1 as PyYAML has it: y is text
      {"octal", "8"},
      {"hex", "31"},
      {"binary", "5"},
      {"underscores", "1000"},
      {"base60", "90"},
      {"signed", "12"},
      {"not_octal", "012345678"},
      {"double", "0.3"},
      {"exponent", "3e-04"},
      {"unsigned_exponent", "1.0e5"},  // text to PyYAML: its exponent has no sign
      {"no_dot", "1e5"},
      {"dot", "1"},
      {"leading_dot", "0.5"},
      {"minus_zero", "-0"},
      {"inf", "-inf"},
      {"float_tag", "1"},
      {"int_max", "2147483647"},
      {"text", "plain words"},
      {"alias", "7"},
      {"again", "7"},
      {"twice", "2"},  // the last, as in rosparam's dictionary
  };
  EXPECT_EQ(v, expected);
}

TEST(ConfigFile, EachValueSaysWhereItsKeyIs) {
  const std::string path = file_of("# comment\n\nepochs: 3\n  # indented comment\nrepeat: 2\n");
  const auto v = read_config_file(path);
  EXPECT_EQ(v.at("epochs").origin, path + ":3:1");
  EXPECT_EQ(v.at("repeat").origin, path + ":5:1");
  EXPECT_TRUE(read_config_file(file_of("")).empty());
  EXPECT_TRUE(read_config_file(file_of("# only comments\n")).empty());
}

TEST(ConfigFile, WhatTrainLaunchCannotLoadIsAnErrorNamingTheFileTheLineAndTheKey) {
  EXPECT_EQ(error_of("epochs: 1\nrepeat:\n"),
            "FILE:2:1: repeat: no value (train.launch cannot load a null)");
  EXPECT_EQ(error_of("repeat: ~\n"),
            "FILE:1:1: repeat: no value (train.launch cannot load a null)");
  EXPECT_EQ(error_of("total_steps: 5000000000\n"),
            "FILE:1:14: total_steps: 5000000000 does not fit the parameter server's 32-bit "
            "integers (train.launch cannot load it; a number with a decimal point can be larger: "
            "5000000000.0)");
  EXPECT_EQ(error_of("epochs: {x: 1}\n"),
            "FILE:1:9: epochs: a map is no setting's value (a setting is a scalar or a list)");
  EXPECT_EQ(error_of("actor_hidden: [64, {x: 1}]\n"),
            "FILE:1:20: actor_hidden: a map is no setting's value (a setting is a scalar or a "
            "list)");
  EXPECT_EQ(error_of("epochs: 2\nppos_trainer/epochs: 1\n"),
            "FILE:2:1: 'ppos_trainer/epochs': a nested or global parameter's name, no setting "
            "(settings are plain names, as in config/base.yaml)");
  EXPECT_EQ(error_of("seed: 2001-12-14\n"),
            "FILE:1:7: seed: '2001-12-14' is a date to YAML, no setting's value (quote it to make "
            "it text)");
  EXPECT_EQ(error_of("seed: !radians 1\n"),
            "FILE:1:7: seed: the tag '!radians' is not for config files (plain values, or !!str, "
            "!!int, !!float, !!bool)");
  EXPECT_EQ(error_of("epochs: 1\n---\nepochs: 2\n"),
            "FILE:3:1: a second YAML document (train.launch loads one per file)");
  EXPECT_EQ(error_of("- epochs\n"),
            "FILE:1:1: expected a map of settings (`key: value` lines), got a list");
  EXPECT_EQ(error_of("epochs: [1, 2\n").substr(0, 7), "FILE:2:");  // yaml-cpp's own message
  EXPECT_EQ(error_of("a: 1\n b: 2\n").substr(0, 5), "FILE:");
  const std::string missing = ::testing::TempDir() + "no_such_config.yaml";
  std::remove(missing.c_str());
  EXPECT_THROW(read_config_file(missing), std::invalid_argument);
}
