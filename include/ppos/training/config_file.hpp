#pragma once
/// @file
/// A config file (config/*.yaml, `ppos_train --config FILE`) read as `train.launch` gives it to
/// the trainer node: `<rosparam command="load">` parses it with PyYAML's safe loader (YAML 1.1:
/// `yes` and `on` are booleans, `010` is 8, `1e5` without a dot is text), the parameter server
/// holds its XML-RPC values, and the node reads each back as text (nodes::param_to_text(): a
/// double with 17 significant digits, a list as comma-separated items). Here yaml-cpp parses and
/// the scalars are resolved and printed the same way, so that a file gives ppos_train exactly
/// the settings it gives the node (test/ros/config_file_parity.test checks it).

#include <map>
#include <string>

namespace ppos::training {

/// One key of a config file.
struct ConfigValue {
  /// The value as the trainer node reads it from the parameter server: `true` / `false`, an
  /// integer, a double with 17 significant digits ("0.29999999999999999"), text as written, a
  /// list's items joined by ',' (a list inside a list flattened into it, as the node does).
  std::string text;
  std::string origin;  ///< where its key is: "PATH:LINE:COLUMN" (1-based)
};

/// The keys of the YAML file `path`, which must hold one map of setting names to scalars or
/// lists of scalars, in any YAML form (block or flow lists, quoted or plain text, comments).
/// An empty file has no keys. A key given twice takes its last value, as rosparam does.
/// Throws std::invalid_argument "PATH:LINE:COLUMN: ..." for what train.launch could not load or
/// the node could not read either: a file that is not YAML, more than one document, a top level
/// that is not a map, a key with '/' or '~' (a nested or global parameter, no setting), a map
/// as a value, a value that is null, an integer beyond the parameter server's 32 bits, a date,
/// a tag other than the standard scalar ones. The message names the key.
std::map<std::string, ConfigValue> read_config_file(const std::string& path);

}  // namespace ppos::training
