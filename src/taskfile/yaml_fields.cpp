// YamlFile: yaml-cpp's nodes read as the task file schema needs them, errors with positions.

#include "ppos/taskfile/yaml_fields.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "ppos/core/closest_name.hpp"
#include "ppos/core/parse_number.hpp"

namespace ppos::taskfile {

namespace {

const char* type_name(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  return "a scalar";
}

}  // namespace

YamlFile::YamlFile(std::string path) : path_(std::move(path)) {
  try {
    root_ = YAML::LoadFile(path_);
  } catch (const YAML::BadFile&) {
    throw std::invalid_argument(path_ + ": cannot read the task file");
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(path_ + ":" + std::to_string(e.mark.line + 1) + ":" +
                                std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
}

std::string YamlFile::where(const YAML::Node& node) const {
  if (!node.IsDefined()) return path_;
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return path_;
  return path_ + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

void YamlFile::fail(const YAML::Node& node, const std::string& message) const {
  throw std::invalid_argument(where(node) + ": " + message);
}

void YamlFile::check_map(const YAML::Node& node, const std::string& what,
                         const std::vector<std::string>& known) const {
  if (!node.IsMap()) fail(node, what + ": expected a map, got " + type_name(node));
  std::set<std::string> seen;
  for (const auto& item : node) {
    const std::string key = item.first.IsScalar() ? item.first.Scalar() : std::string();
    if (key.empty()) fail(item.first, what + ": a key must be a word");
    bool is_known = false;
    for (const std::string& k : known) is_known = is_known || k == key;
    if (!is_known) {
      fail(item.first, what + ": unknown key '" + key + "' (did you mean '" +
                           core::closest_name(key, known) + "'?)");
    }
    if (!seen.insert(key).second) fail(item.first, what + ": '" + key + "' is given twice");
  }
}

YAML::Node YamlFile::key_node(const YAML::Node& node, const std::string& key) const {
  for (const auto& item : node) {
    if (item.first.IsScalar() && item.first.Scalar() == key) return item.first;
  }
  return node;
}

std::string YamlFile::as_string(const YAML::Node& node, const std::string& what) const {
  if (!node.IsScalar()) fail(node, what + ": expected a word, got " + type_name(node));
  return node.Scalar();
}

double YamlFile::as_double(const YAML::Node& node, const std::string& what) const {
  if (!node.IsScalar()) fail(node, what + ": expected a number, got " + type_name(node));
  const std::string& text = node.Scalar();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (text == ".inf" || text == "inf" || text == "+.inf" || text == "+inf") return kInf;
  if (text == "-.inf" || text == "-inf") return -kInf;
  const std::optional<double> value = core::parse_double(text);
  if (!value) fail(node, what + ": expected a number, got '" + text + "'");
  return *value;
}

int YamlFile::as_int(const YAML::Node& node, const std::string& what) const {
  if (!node.IsScalar()) fail(node, what + ": expected an integer, got " + type_name(node));
  const std::string& text = node.Scalar();
  const std::optional<long> value = core::parse_long(text);
  if (!value || *value < -2147483647L || *value > 2147483647L) {
    fail(node, what + ": expected an integer, got '" + text + "'");
  }
  return static_cast<int>(*value);
}

bool YamlFile::as_bool(const YAML::Node& node, const std::string& what) const {
  if (node.IsScalar()) {
    const std::string& t = node.Scalar();
    if (t == "true" || t == "True" || t == "yes") return true;
    if (t == "false" || t == "False" || t == "no") return false;
  }
  fail(node, what + ": expected true or false");
}

std::vector<double> YamlFile::as_doubles(const YAML::Node& node, const std::string& what) const {
  std::vector<double> out;
  if (node.IsSequence()) {
    for (const YAML::Node& item : node) out.push_back(as_double(item, what));
  } else {
    out.push_back(as_double(node, what));
  }
  return out;
}

std::pair<double, double> YamlFile::as_range(const YAML::Node& node, const std::string& what,
                                             bool symmetric, bool point) const {
  if (node.IsScalar() && (symmetric || point)) {
    const double s = as_double(node, what);
    if (symmetric && !(s >= 0)) fail(node, what + ": a half-width must be >= 0");
    return symmetric ? std::make_pair(-s, s) : std::make_pair(s, s);
  }
  if (!node.IsSequence() || node.size() != 2) {
    fail(node, what + ": expected [low, high]" +
                   std::string(symmetric ? " or a half-width" : (point ? " or a number" : "")));
  }
  const double low = as_double(node[0], what), high = as_double(node[1], what);
  if (!(low <= high)) fail(node, what + ": low exceeds high");
  return {low, high};
}

std::vector<std::string> YamlFile::as_names(const YAML::Node& node, const std::string& what,
                                            bool allow_all) const {
  if (node.IsScalar()) {
    if (node.Scalar() == "all") {
      if (!allow_all) fail(node, what + ": name the elements ('all' is not allowed here)");
      return {};
    }
    return {node.Scalar()};
  }
  if (!node.IsSequence()) fail(node, what + ": expected a name, a list of names or all");
  std::vector<std::string> names;
  for (const YAML::Node& item : node) names.push_back(as_string(item, what));
  if (names.empty() && !allow_all) fail(node, what + ": the list is empty");
  return names;
}

}  // namespace ppos::taskfile
