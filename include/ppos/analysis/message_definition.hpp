#pragma once
/// @file
/// ROS 1 message definitions as text (the `.msg` format, http://wiki.ros.org/msg): what a bag's
/// connection header records as `message_definition` — the message's own fields, then every
/// message type it uses, each after a line of '=' and a line `MSG: package/Type`. Parsed into
/// the layout message_decoder.hpp reads bytes by, so that a bag written by an older definition
/// of a ppos message can still be read.
///
/// Why not a library: roscpp and rosbag deserialize only into the C++ type generated from
/// today's definition (ros::serialization), and refuse a bag of another md5 at instantiate();
/// genmsg, which parses this format, is Python. This parser reads what genmsg writes: comments
/// (`#` to the end of the line), constants (`type NAME=value`, skipped: they take no bytes),
/// fields `type name` with `type` a builtin, `builtin[]`, `builtin[N]`, `Header`
/// (std_msgs/Header), `package/Type` or `Type` (of the same package), and the same with arrays.

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace ppos::analysis {

/// The element type of a field.
enum class FieldType {
  kBool,
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat32,
  kFloat64,
  kString,
  kTime,      ///< uint32 sec, uint32 nsec
  kDuration,  ///< int32 sec, int32 nsec
  kMessage,   ///< a message type of the definition (FieldSchema::message_type)
};

/// How many elements a field holds.
enum class ArrayKind {
  kScalar,    ///< one
  kFixed,     ///< `type[N]`: N, no length prefix
  kVariable,  ///< `type[]`: a uint32 length prefix, then that many
};

/// One field of a message type.
struct FieldSchema {
  std::string name;
  FieldType type = FieldType::kUint8;
  std::string message_type;  ///< for kMessage: the resolved "package/Type"
  ArrayKind array = ArrayKind::kScalar;
  std::uint32_t fixed_length = 0;  ///< for kFixed
  std::string type_text;           ///< as written, e.g. "float64[]" (for messages about it)
};

/// The fields of one message type, in serialization order.
struct MessageSchema {
  std::string type;  ///< "package/Type"
  std::vector<FieldSchema> fields;
};

/// A definition that cannot be parsed or used; what() names the type and the line.
class DefinitionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Every message type of one definition text: the main one and those it uses.
class MessageDefinition {
 public:
  /// Parses `text`, the full definition of `type` ("package/Type"). Throws DefinitionError for a
  /// line that is not a field, constant or comment, a type used but not defined in the text, a
  /// type that contains itself (no message could end), types nested more than 32 deep, or a
  /// fixed array above 2^24 elements.
  static MessageDefinition parse(const std::string& type, const std::string& text);

  /// The main type's schema.
  const MessageSchema& main() const { return types_.at(main_); }
  /// The schema of `type`, one the main type uses. Throws std::out_of_range for another.
  const MessageSchema& schema(const std::string& type) const { return types_.at(type); }
  /// The fewest bytes a message of `type` can have (its strings and variable arrays empty),
  /// capped at 2^62.
  std::uint64_t min_size(const std::string& type) const { return min_sizes_.at(type); }

 private:
  std::string main_;
  std::map<std::string, MessageSchema> types_;
  std::map<std::string, std::uint64_t> min_sizes_;
};

/// Bytes one element of a fixed-size builtin takes (bool 1, ..., float64 8, time 8); 0 for
/// kString and kMessage, whose size depends on their content.
std::uint32_t fixed_element_size(FieldType type);

/// The fields of `today` (and of the message types it uses, as "header.frame_id") that `recorded`
/// does not have: what reads as its default when a message recorded by `recorded` is read as
/// `today`'s. Both must define the same main type's layout by field name.
std::vector<std::string> fields_missing_from(const MessageDefinition& today,
                                             const MessageDefinition& recorded);

}  // namespace ppos::analysis
