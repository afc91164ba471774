#pragma once

/// @file
/// Typed reading of a YAML document's nodes with errors that name the file, the line and the
/// column ("tasks/Cart.yaml:12:5: frame_skip: expected an integer, got 'five'") and, for an
/// unknown key, the closest known one. yaml-cpp parses; this only checks and converts.

#include <yaml-cpp/yaml.h>

#include <string>
#include <utility>
#include <vector>

namespace ppos::taskfile {

/// One parsed YAML file and its error wording.
class YamlFile {
 public:
  /// Parses `path`. Throws std::invalid_argument "PATH: cannot read ..." or
  /// "PATH:LINE:COLUMN: <yaml-cpp's message>".
  explicit YamlFile(std::string path);

  const std::string& path() const { return path_; }
  const YAML::Node& root() const { return root_; }

  /// "PATH:LINE:COLUMN" of `node` (1-based), or "PATH" when the node has no position.
  std::string where(const YAML::Node& node) const;

  /// Throws std::invalid_argument "where(node): message".
  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const;

  /// Requires `node` to be a map whose keys are all in `known` and none twice; an unknown key is
  /// an error at its own position naming the closest known key. `what` names the map.
  void check_map(const YAML::Node& node, const std::string& what,
                 const std::vector<std::string>& known) const;

  /// The position of `key`'s key node in map `node` (for errors about the key itself).
  YAML::Node key_node(const YAML::Node& node, const std::string& key) const;

  std::string as_string(const YAML::Node& node, const std::string& what) const;
  /// A number; also .inf / -.inf (and inf / -inf).
  double as_double(const YAML::Node& node, const std::string& what) const;
  int as_int(const YAML::Node& node, const std::string& what) const;
  bool as_bool(const YAML::Node& node, const std::string& what) const;
  /// A list of numbers, or one number as a list of one.
  std::vector<double> as_doubles(const YAML::Node& node, const std::string& what) const;
  /// [low, high]; or one number s when `symmetric` ([-s, s]) or `point` allows it ([s, s]).
  std::pair<double, double> as_range(const YAML::Node& node, const std::string& what,
                                     bool symmetric = false, bool point = false) const;
  /// Element names: `all` (or an empty list) gives none (meaning every element), one name gives
  /// one, a list gives its names. With `allow_all` false, `all` is an error.
  std::vector<std::string> as_names(const YAML::Node& node, const std::string& what,
                                    bool allow_all = true) const;

 private:
  std::string path_;
  YAML::Node root_;
};

}  // namespace ppos::taskfile
