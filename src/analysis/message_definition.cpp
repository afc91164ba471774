#include "ppos/analysis/message_definition.hpp"

#include <algorithm>
#include <cctype>
#include <functional>
#include <set>
#include <sstream>

namespace ppos::analysis {

namespace {

// No message of ours has arrays near this; a larger fixed array in a bag's definition is garbage.
constexpr std::uint64_t kMaxFixedLength = std::uint64_t{1} << 24;
constexpr std::uint64_t kSizeCap = std::uint64_t{1} << 62;
// Reading recurses once per level: a deeper text (no message of ours nests beyond 2) could
// exhaust the stack.
constexpr std::size_t kMaxNesting = 32;

const std::map<std::string, FieldType>& builtin_types() {
  // char and byte are the deprecated aliases of uint8 and int8.
  static const std::map<std::string, FieldType> kTypes = {
      {"bool", FieldType::kBool},       {"int8", FieldType::kInt8},
      {"byte", FieldType::kInt8},       {"uint8", FieldType::kUint8},
      {"char", FieldType::kUint8},      {"int16", FieldType::kInt16},
      {"uint16", FieldType::kUint16},   {"int32", FieldType::kInt32},
      {"uint32", FieldType::kUint32},   {"int64", FieldType::kInt64},
      {"uint64", FieldType::kUint64},   {"float32", FieldType::kFloat32},
      {"float64", FieldType::kFloat64}, {"string", FieldType::kString},
      {"time", FieldType::kTime},       {"duration", FieldType::kDuration},
  };
  return kTypes;
}

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

bool is_identifier(const std::string& name) {
  if (name.empty() || !std::isalpha(static_cast<unsigned char>(name[0]))) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

bool is_separator(const std::string& line) {
  const std::string t = trim(line);
  return t.size() >= 3 && t.find_first_not_of('=') == std::string::npos;
}

std::uint64_t saturating_product(std::uint64_t a, std::uint64_t b) {
  if (a == 0 || b == 0) return 0;
  return a > kSizeCap / b ? kSizeCap : std::min(a * b, kSizeCap);
}

/// Parses one section (the lines of one message type).
class SectionParser {
 public:
  SectionParser(const std::string& main_type, const std::string& type)
      : main_type_(main_type), package_(type.substr(0, type.find('/'))) {
    schema_.type = type;
  }

  void line(const std::string& raw, int number) {
    number_ = number;
    std::string text = trim(raw);
    if (text.empty() || text[0] == '#') return;
    const auto space = text.find_first_of(" \t");
    if (space == std::string::npos) fail("'" + text + "' is not 'type name'");
    const std::string type_text = text.substr(0, space);
    std::string rest = trim(text.substr(space));
    // A constant (`type NAME=value`) takes no bytes; a string constant's value may hold '#'.
    const auto equals = rest.find('='), hash = rest.find('#');
    if (equals != std::string::npos && (hash == std::string::npos || equals < hash)) return;
    if (hash != std::string::npos) rest = trim(rest.substr(0, hash));
    if (!is_identifier(rest)) fail("'" + rest + "' is not a field name");
    schema_.fields.push_back(field(type_text, rest));
  }

  MessageSchema take() { return std::move(schema_); }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw DefinitionError("definition of " + main_type_ + ", line " + std::to_string(number_) +
                          " (type " + schema_.type + "): " + what);
  }

  FieldSchema field(const std::string& type_text, const std::string& name) const {
    FieldSchema f;
    f.name = name;
    f.type_text = type_text;
    std::string base = type_text;
    if (const auto bracket = type_text.find('['); bracket != std::string::npos) {
      if (type_text.back() != ']') fail("'" + type_text + "' is not a type");
      base = type_text.substr(0, bracket);
      const std::string length = type_text.substr(bracket + 1, type_text.size() - bracket - 2);
      if (length.empty()) {
        f.array = ArrayKind::kVariable;
      } else {
        if (length.size() > 9 || length.find_first_not_of("0123456789") != std::string::npos ||
            std::stoull(length) > kMaxFixedLength) {
          fail("'" + type_text + "' is no array length this reader accepts (at most " +
               std::to_string(kMaxFixedLength) + ")");
        }
        f.array = ArrayKind::kFixed;
        f.fixed_length = static_cast<std::uint32_t>(std::stoul(length));
      }
    }
    const auto builtin = builtin_types().find(base);
    if (builtin != builtin_types().end()) {
      f.type = builtin->second;
      return f;
    }
    f.type = FieldType::kMessage;
    if (base == "Header") {
      f.message_type = "std_msgs/Header";
    } else if (base.find('/') == std::string::npos) {
      f.message_type = package_ + "/" + base;
    } else {
      f.message_type = base;
    }
    const auto slash = f.message_type.find('/');
    if (!is_identifier(f.message_type.substr(0, slash)) ||
        !is_identifier(f.message_type.substr(slash + 1))) {
      fail("'" + type_text + "' is not a type");
    }
    return f;
  }

  std::string main_type_;
  std::string package_;
  MessageSchema schema_;
  int number_ = 0;
};

}  // namespace

std::uint32_t fixed_element_size(FieldType type) {
  switch (type) {
    case FieldType::kBool:
    case FieldType::kInt8:
    case FieldType::kUint8:
      return 1;
    case FieldType::kInt16:
    case FieldType::kUint16:
      return 2;
    case FieldType::kInt32:
    case FieldType::kUint32:
    case FieldType::kFloat32:
      return 4;
    case FieldType::kInt64:
    case FieldType::kUint64:
    case FieldType::kFloat64:
    case FieldType::kTime:
    case FieldType::kDuration:
      return 8;
    case FieldType::kString:
    case FieldType::kMessage:
      return 0;
  }
  return 0;
}

MessageDefinition MessageDefinition::parse(const std::string& type, const std::string& text) {
  if (type.find('/') == std::string::npos) {
    throw DefinitionError("definition of '" + type + "': not a type 'package/Type'");
  }
  MessageDefinition definition;
  definition.main_ = type;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  SectionParser section(type, type);
  const auto close_section = [&](SectionParser& s) {
    MessageSchema schema = s.take();
    const std::string name = schema.type;
    if (!definition.types_.emplace(name, std::move(schema)).second) {
      throw DefinitionError("definition of " + type + ": " + name + " is defined twice");
    }
  };
  while (std::getline(in, line)) {
    ++number;
    if (!is_separator(line)) {
      section.line(line, number);
      continue;
    }
    // "=====" then "MSG: package/Type" starts the next type's section.
    close_section(section);
    std::string header;
    do {
      if (!std::getline(in, header)) {
        throw DefinitionError("definition of " + type + ": the text ends after the '=' line " +
                              std::to_string(number));
      }
      ++number;
    } while (trim(header).empty());
    const std::string t = trim(header);
    if (t.rfind("MSG:", 0) != 0) {
      throw DefinitionError("definition of " + type + ", line " + std::to_string(number) +
                            ": expected 'MSG: package/Type' after the '=' line");
    }
    section = SectionParser(type, trim(t.substr(4)));
  }
  close_section(section);

  // The fewest bytes of every type the main one uses; a type missing or containing itself is
  // refused here, so that decoding never recurses without end.
  std::set<std::string> visiting;
  const std::function<std::uint64_t(const std::string&)> min_size =
      [&](const std::string& name) -> std::uint64_t {
    if (const auto known = definition.min_sizes_.find(name); known != definition.min_sizes_.end()) {
      return known->second;
    }
    const auto schema = definition.types_.find(name);
    if (schema == definition.types_.end()) {
      throw DefinitionError("definition of " + type + ": uses " + name +
                            ", which the text does not define");
    }
    if (!visiting.insert(name).second) {
      throw DefinitionError("definition of " + type + ": " + name + " contains itself");
    }
    if (visiting.size() > kMaxNesting) {
      throw DefinitionError("definition of " + type + ": types nested deeper than " +
                            std::to_string(kMaxNesting));
    }
    std::uint64_t total = 0;
    for (const FieldSchema& f : schema->second.fields) {
      const std::uint64_t element = f.type == FieldType::kMessage  ? min_size(f.message_type)
                                    : f.type == FieldType::kString ? 4
                                                                   : fixed_element_size(f.type);
      const std::uint64_t bytes = f.array == ArrayKind::kScalar ? element
                                  : f.array == ArrayKind::kFixed
                                      ? saturating_product(element, f.fixed_length)
                                      : 4;
      total = std::min(total + bytes, kSizeCap);
    }
    visiting.erase(name);
    definition.min_sizes_[name] = total;
    return total;
  };
  min_size(type);
  return definition;
}

std::vector<std::string> fields_missing_from(const MessageDefinition& today,
                                             const MessageDefinition& recorded) {
  std::vector<std::string> missing;
  const std::function<void(const MessageSchema&, const MessageSchema&, const std::string&)> walk =
      [&](const MessageSchema& now, const MessageSchema& then, const std::string& prefix) {
        for (const FieldSchema& f : now.fields) {
          const auto old = std::find_if(then.fields.begin(), then.fields.end(),
                                        [&](const FieldSchema& o) { return o.name == f.name; });
          if (old == then.fields.end()) {
            missing.push_back(prefix + f.name);
          } else if (f.type == FieldType::kMessage && old->type == FieldType::kMessage) {
            walk(today.schema(f.message_type), recorded.schema(old->message_type),
                 prefix + f.name + (f.array == ArrayKind::kScalar ? "." : "[]."));
          }
        }
      };
  walk(today.main(), recorded.main(), "");
  return missing;
}

}  // namespace ppos::analysis
