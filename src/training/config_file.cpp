// read_config_file(): yaml-cpp parses; the scalars are resolved as PyYAML's safe loader resolves
// them for `rosparam load` (YAML 1.1) and printed as the trainer node prints the XML-RPC values
// it reads (nodes::param_to_text()), so that ppos_train and train.launch see the same text.

#include "ppos/training/config_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <regex>
#include <stdexcept>
#include <vector>

#include "ppos/core/number_text.hpp"

namespace ppos::training {

namespace {

// YAML 1.1's implicit types of a plain scalar, as PyYAML's resolver (yaml/resolver.py) matches
// them; anything else is text.
const std::regex& bool_pattern() {
  static const std::regex r(
      "yes|Yes|YES|no|No|NO|true|True|TRUE|false|False|FALSE|on|On|ON|off|Off|OFF");
  return r;
}
const std::regex& int_pattern() {
  static const std::regex r(
      "[-+]?0b[0-1_]+|[-+]?0[0-7_]+|[-+]?(?:0|[1-9][0-9_]*)|[-+]?0x[0-9a-fA-F_]+"
      "|[-+]?[1-9][0-9_]*(?::[0-5]?[0-9])+");
  return r;
}
const std::regex& float_pattern() {
  static const std::regex r(
      "[-+]?(?:[0-9][0-9_]*)\\.[0-9_]*(?:[eE][-+][0-9]+)?|\\.[0-9][0-9_]*(?:[eE][-+][0-9]+)?"
      "|[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\\.[0-9_]*|[-+]?\\.(?:inf|Inf|INF)|\\.(?:nan|NaN|NAN)");
  return r;
}
const std::regex& null_pattern() {
  static const std::regex r("~|null|Null|NULL|");
  return r;
}
const std::regex& timestamp_pattern() {
  static const std::regex r(
      "[0-9]{4}-[0-9]{2}-[0-9]{2}"
      "|[0-9]{4}-[0-9]{1,2}-[0-9]{1,2}(?:[Tt]|[ \\t]+)[0-9]{1,2}:[0-9]{2}:[0-9]{2}(?:\\.[0-9]*)?"
      "(?:[ \\t]*(?:Z|[-+][0-9]{1,2}(?::[0-9]{2})?))?");
  return r;
}

/// The file's errors: "PATH:LINE:COLUMN: message".
struct Where {
  const std::string& path;

  std::string at(const YAML::Mark& mark) const {
    if (mark.line < 0) return path;
    return path + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
  }
  [[noreturn]] void fail(const YAML::Node& node, const std::string& message) const {
    throw std::invalid_argument(at(node.Mark()) + ": " + message);
  }
};

std::string without_underscores(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c != '_') out += c;
  }
  return out;
}

/// The parts of "a:b:c".
std::vector<std::string> split_colons(const std::string& text) {
  std::vector<std::string> parts;
  for (std::size_t begin = 0;;) {
    const std::size_t colon = text.find(':', begin);
    parts.push_back(text.substr(begin, colon == std::string::npos ? colon : colon - begin));
    if (colon == std::string::npos) return parts;
    begin = colon + 1;
  }
}

/// The digits of `text` in `base`, or nullopt when one is not a digit or the number outgrows
/// any parameter (the caller refuses what exceeds 32 bits).
std::optional<long long> digits_value(const std::string& text, int base) {
  if (text.empty()) return std::nullopt;
  long long value = 0;
  for (char c : text) {
    int d = 0;
    if (c >= '0' && c <= '9') {
      d = c - '0';
    } else if (c >= 'a' && c <= 'f') {
      d = c - 'a' + 10;
    } else if (c >= 'A' && c <= 'F') {
      d = c - 'A' + 10;
    } else {
      return std::nullopt;
    }
    if (d >= base) return std::nullopt;
    value = value * base + d;
    if (value > (1LL << 40)) return std::nullopt;
  }
  return value;
}

/// An integer of the int pattern as PyYAML constructs it: underscores dropped, 0b binary, 0x
/// hexadecimal, a leading 0 octal, a:b:c base 60.
std::optional<long long> yaml_int(const std::string& written) {
  std::string t = without_underscores(written);
  long long sign = 1;
  if (!t.empty() && (t[0] == '-' || t[0] == '+')) {
    sign = t[0] == '-' ? -1 : 1;
    t = t.substr(1);
  }
  std::optional<long long> value;
  if (t == "0") {
    value = 0;
  } else if (t.rfind("0b", 0) == 0) {
    value = digits_value(t.substr(2), 2);
  } else if (t.rfind("0x", 0) == 0) {
    value = digits_value(t.substr(2), 16);
  } else if (!t.empty() && t[0] == '0') {
    value = digits_value(t, 8);
  } else if (t.find(':') != std::string::npos) {
    // Python's sum, least significant part first: value += part * base, base *= 60.
    const std::vector<std::string> parts = split_colons(t);
    long long total = 0, base = 1;
    for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
      const std::optional<long long> part = digits_value(*it, 10);
      if (!part || base > (1LL << 40)) return std::nullopt;
      total += *part * base;
      base *= 60;
    }
    value = total;
  } else {
    value = digits_value(t, 10);
  }
  if (!value) return std::nullopt;
  return sign * *value;
}

/// A double of the float pattern as PyYAML constructs it: underscores dropped, .inf, .nan, a:b.c
/// base 60, else the decimal number (correctly rounded, as Python's float() and strtod() read it).
double yaml_float(const std::string& written) {
  std::string t;
  for (char c : without_underscores(written)) {
    t += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  double sign = 1.0;
  if (!t.empty() && (t[0] == '-' || t[0] == '+')) {
    sign = t[0] == '-' ? -1.0 : 1.0;
    t = t.substr(1);
  }
  if (t == ".inf") return sign * std::numeric_limits<double>::infinity();
  if (t == ".nan") return std::numeric_limits<double>::quiet_NaN();
  if (t.find(':') != std::string::npos) {
    // As Python sums them, least significant part first.
    const std::vector<std::string> parts = split_colons(t);
    double value = 0.0, base = 1.0;
    for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
      value += std::strtod(it->c_str(), nullptr) * base;
      base *= 60.0;
    }
    return sign * value;
  }
  return sign * std::strtod(t.c_str(), nullptr);
}

/// Whether Python's float() reads `text` (after PyYAML's underscores are dropped) as a number.
bool explicit_float(const std::string& text) {
  const std::string t = without_underscores(text);
  if (t.empty() || t.find_first_of("xXpP") != std::string::npos) return false;
  char* end = nullptr;
  std::strtod(t.c_str(), &end);
  return *end == '\0';
}

/// A double as the node prints the parameter server's XML-RPC double (param_to_text): the
/// shortest text that reads back as the same double.
std::string double_text(double x) {
  return core::shortest_text(x);
}

/// The YAML 1.1 type PyYAML gives a plain scalar: "bool", "int", "float", "null", "timestamp",
/// "value" ('='), "merge" ('<<') or "str".
std::string implicit_type(const std::string& text) {
  if (std::regex_match(text, bool_pattern())) return "bool";
  if (std::regex_match(text, int_pattern())) return "int";
  if (std::regex_match(text, float_pattern())) return "float";
  if (std::regex_match(text, null_pattern())) return "null";
  if (std::regex_match(text, timestamp_pattern())) return "timestamp";
  if (text == "=") return "value";
  if (text == "<<") return "merge";
  return "str";
}

/// A scalar's text as the node reads its parameter: a plain scalar resolved by YAML 1.1's rules,
/// a quoted one or a !!str one as written, !!int, !!float and !!bool converted.
std::string scalar_text(const YAML::Node& node, const Where& where, const std::string& key) {
  static const std::string standard = "tag:yaml.org,2002:";
  const std::string& text = node.Scalar();
  const std::string& tag = node.Tag();  // "?": plain, "!": quoted
  std::string type = "str";
  if (tag == "?") {
    type = implicit_type(text);
  } else if (tag.rfind(standard, 0) == 0) {
    type = tag.substr(standard.size());
  } else if (tag != "!") {
    type = tag;
  }
  if (type == "str") return text;
  if (type == "bool") {
    if (!std::regex_match(text, bool_pattern())) {
      where.fail(node, key + ": '" + text + "' is not a boolean");
    }
    std::string lower;
    for (char c : text) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return lower == "yes" || lower == "true" || lower == "on" ? "true" : "false";
  }
  if (type == "int") {
    const std::optional<long long> value =
        std::regex_match(text, int_pattern()) ? yaml_int(text) : std::nullopt;
    if (!value) where.fail(node, key + ": '" + text + "' is not an integer");
    if (*value > std::numeric_limits<std::int32_t>::max() ||
        *value < std::numeric_limits<std::int32_t>::min()) {
      where.fail(node, key + ": " + text +
                           " does not fit the parameter server's 32-bit integers (train.launch "
                           "cannot load it; a number with a decimal point can be larger: " +
                           text + ".0)");
    }
    return std::to_string(*value);
  }
  if (type == "float") {
    // !!float takes what Python's float() takes: also "1" and "1.5e3" (no hexadecimal).
    if (!std::regex_match(text, float_pattern()) && !explicit_float(text)) {
      where.fail(node, key + ": '" + text + "' is not a number");
    }
    return double_text(yaml_float(text));
  }
  if (type == "null") where.fail(node, key + ": no value (train.launch cannot load a null)");
  if (type == "timestamp") {
    where.fail(node, key + ": '" + text +
                         "' is a date to YAML, no setting's value (quote it to make it text)");
  }
  if (type == "value" || type == "merge") {
    where.fail(node, key + ": '" + text + "' is YAML syntax, no value (quote it to make it text)");
  }
  where.fail(node, key + ": the tag '" + tag +
                       "' is not for config files (plain values, or !!str, !!int, !!float, "
                       "!!bool)");
}

/// A value's text: a scalar's, or a list's items joined by ',' (a list inside it flattened, as
/// the node joins the XML-RPC arrays it reads).
std::string value_text(const YAML::Node& node, const Where& where, const std::string& key) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return scalar_text(node, where, key);
    case YAML::NodeType::Sequence: {
      std::string out;
      bool first = true;
      for (const YAML::Node& item : node) {
        out += (first ? "" : ",") + value_text(item, where, key);
        first = false;
      }
      return out;
    }
    case YAML::NodeType::Map:
      where.fail(node, key + ": a map is no setting's value (a setting is a scalar or a list)");
    default:
      where.fail(node, key + ": no value (train.launch cannot load a null)");
  }
}

}  // namespace

std::map<std::string, ConfigValue> read_config_file(const std::string& path) {
  const Where where{path};
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAllFromFile(path);
  } catch (const YAML::BadFile&) {
    throw std::invalid_argument("cannot read the config file '" + path + "'");
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(where.at(e.mark) + ": " + e.msg);
  }
  if (documents.size() > 1) {
    where.fail(documents[1], "a second YAML document (train.launch loads one per file)");
  }
  std::map<std::string, ConfigValue> out;
  if (documents.empty() || documents[0].IsNull()) return out;
  const YAML::Node& root = documents[0];
  if (!root.IsMap()) {
    where.fail(root, std::string("expected a map of settings (`key: value` lines), got ") +
                         (root.IsSequence() ? "a list" : "a scalar"));
  }
  for (const auto& item : root) {
    const YAML::Node& key_node = item.first;
    if (!key_node.IsScalar() || key_node.Scalar().empty()) {
      where.fail(key_node, "a key must be a setting's name");
    }
    const std::string& key = key_node.Scalar();
    if (key.find('/') != std::string::npos || key[0] == '~') {
      where.fail(key_node, "'" + key +
                               "': a nested or global parameter's name, no setting (settings "
                               "are plain names, as in config/base.yaml)");
    }
    // An empty value has no position of its own (yaml-cpp's is the next line's): its key's.
    if (item.second.IsNull()) {
      where.fail(key_node, key + ": no value (train.launch cannot load a null)");
    }
    // The last of a key given twice wins, as in rosparam's dictionary.
    out[key] = ConfigValue{value_text(item.second, where, key), where.at(key_node.Mark())};
  }
  return out;
}

}  // namespace ppos::training
