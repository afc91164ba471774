#pragma once
/// @file
/// ROS 1 serialisation (http://wiki.ros.org/msg#Serialization: little-endian numbers, a uint32
/// length before every string and variable array, nested messages inline) read by a
/// MessageDefinition rather than by generated code, and written back by another one: a message
/// recorded by an older definition of a ppos type becomes the bytes today's definition reads,
/// field by field by name (message_decoder's MessageTranscoder; bag_reader.cpp deserializes them
/// into today's struct).
///
/// The bytes are untrusted (a bag is a file anyone can write): before anything is allocated,
/// every length prefix is checked against the bytes left — a variable array of n elements needs
/// at least n times the smallest size of its element, a string of n characters n bytes — so a
/// message claiming 2^31 float64 in 200 bytes is refused at once, naming the field. An element of
/// no bytes at all (an empty message type) counts as 1 byte for this check. Bytes left over after
/// the last field are refused too: the definition does not describe them.

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "ppos/analysis/message_definition.hpp"

namespace ppos::analysis {

/// A number as recorded: integers keep their signedness and all 64 bits, floats are doubles.
using DecodedNumber = std::variant<std::int64_t, std::uint64_t, double>;

struct DecodedMessage;

/// The value of one field.
struct DecodedField {
  FieldSchema schema;                    ///< the field as the recorded definition has it
  std::vector<DecodedNumber> numbers;    ///< numbers and bools; time and duration: sec, nsec each
  std::vector<std::string> strings;      ///< string fields
  std::vector<DecodedMessage> messages;  ///< message fields
};

/// A message read by its definition: its fields by name.
struct DecodedMessage {
  std::map<std::string, DecodedField> fields;
};

/// Bytes that are not a message of the definition, or a value that today's type cannot hold;
/// what() names the field ("header.frame_id", "returns") and what is wrong with it.
class DecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads `size` bytes as a message of `definition`'s main type. Throws DecodeError naming the
/// field where the bytes end too soon, a length prefix claims more than the bytes left, or bytes
/// are left over.
DecodedMessage decode_message(const MessageDefinition& definition, const std::uint8_t* data,
                              std::size_t size);

/// Serialises `message` as a message of `definition`'s main type: every field of that type from
/// the field of the same name; a field `message` lacks is written as its default (0, false, "",
/// an empty variable array, N defaults for a fixed one); fields of `message` the definition lacks
/// are left out. Numbers convert where the value survives: between integer types when it is in
/// range, integer to float, float32 to and from float64, bool to and from 0/1. Throws DecodeError
/// naming the field for any other change of type (a float become an integer, a string a number,
/// an array a scalar, a fixed array of another length).
std::vector<std::uint8_t> encode_message(const MessageDefinition& definition,
                                         const DecodedMessage& message);

/// Messages recorded by one definition, rewritten as messages of today's definition of the same
/// type (both as full text, e.g. ros::message_traits::definition<M>() for today's).
class MessageTranscoder {
 public:
  /// Throws DefinitionError when either text does not parse.
  MessageTranscoder(const std::string& type, const std::string& recorded_definition,
                    const std::string& today_definition);

  /// The bytes of today's definition for the recorded message in [data, data + size). Throws
  /// DecodeError as decode_message() and encode_message() do.
  std::vector<std::uint8_t> transcode(const std::uint8_t* data, std::size_t size) const;

  /// Today's fields the recorded definition does not have (they read as their defaults), e.g.
  /// {"sim", "gradient_steps"} for an Episode recorded before both existed.
  const std::vector<std::string>& missing_fields() const { return missing_; }
  /// Whether the recorded definition is today's, field for field (same names, types, order).
  bool same_layout() const { return same_layout_; }

 private:
  MessageDefinition recorded_;
  MessageDefinition today_;
  std::vector<std::string> missing_;
  bool same_layout_ = false;
};

}  // namespace ppos::analysis
