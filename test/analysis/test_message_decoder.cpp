// ROS 1 messages read by their definition text: today's messages come back byte for byte, an
// older definition becomes today's field by field, and bytes or definitions that do not add up
// are refused naming the field, before anything they claim is allocated.

#include <gtest/gtest.h>
#include <ros/serialization.h>

#include <chrono>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "ppos/Episode.h"
#include "ppos/Evaluation.h"
#include "ppos/analysis/message_decoder.hpp"
#include "ppos/analysis/message_definition.hpp"

namespace ppos::analysis {
namespace {

template <class M>
std::vector<std::uint8_t> serialize(const M& message) {
  std::vector<std::uint8_t> bytes(ros::serialization::serializationLength(message));
  ros::serialization::OStream stream(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::serialize(stream, message);
  return bytes;
}

template <class M>
M deserialize(std::vector<std::uint8_t> bytes) {
  M message;
  ros::serialization::IStream stream(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::deserialize(stream, message);
  return message;
}

template <class M>
MessageDefinition today() {
  return MessageDefinition::parse(ros::message_traits::datatype<M>(),
                                  ros::message_traits::definition<M>());
}

/// `text` without its line that starts with `start`: an "older" definition.
std::string without_line(std::string text, const std::string& start) {
  const auto at = text.find(start);
  EXPECT_NE(at, std::string::npos) << start;
  return text.erase(at, text.find('\n', at) + 1 - at);
}

ppos::Episode an_episode() {
  ppos::Episode e;
  e.header.seq = 4;
  e.header.stamp = ros::Time(12, 345);
  e.header.frame_id = "map";
  e.sim = "/ppos_sim_1";
  e.env = 3;
  e.episode_return = -12.25;
  e.length = 1000;
  e.terminated = true;
  e.env_steps = 123456789012ULL;
  e.gradient_steps = 77;
  e.reward_term_names = {"forward", "ctrl_cost"};
  e.reward_terms = {-10.0, -2.25};
  e.mean_entropy = 8.5;
  e.parameter_names = {"body_mass/pole", "gravity/z"};
  e.parameter_values = {1.5, -0.25};
  return e;
}

std::string error_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(MessageDefinition, TodaysEpisodeParsesWithItsHeader) {
  const MessageDefinition d = today<ppos::Episode>();
  const MessageSchema& episode = d.main();
  EXPECT_EQ(episode.type, "ppos/Episode");
  std::vector<std::string> names;
  for (const FieldSchema& f : episode.fields) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"header", "sim", "env", "episode_return", "length",
                                             "terminated", "env_steps", "gradient_steps",
                                             "reward_term_names", "reward_terms", "mean_entropy",
                                             "parameter_names", "parameter_values"}));
  EXPECT_EQ(episode.fields[0].type, FieldType::kMessage);
  EXPECT_EQ(episode.fields[0].message_type, "std_msgs/Header");
  EXPECT_EQ(episode.fields[8].type, FieldType::kString);
  EXPECT_EQ(episode.fields[8].array, ArrayKind::kVariable);
  const MessageSchema& header = d.schema("std_msgs/Header");
  ASSERT_EQ(header.fields.size(), 3u);
  EXPECT_EQ(header.fields[1].type, FieldType::kTime);
  // seq 4 + stamp 8 + frame_id 4; sim 4, env 4, return 8, length 4, terminated 1, steps 8 + 8,
  // two arrays 4 + 4, entropy 8, two more arrays 4 + 4.
  EXPECT_EQ(d.min_size("std_msgs/Header"), 16u);
  EXPECT_EQ(d.min_size("ppos/Episode"), 16u + 4 + 4 + 8 + 4 + 1 + 8 + 8 + 4 + 4 + 8 + 4 + 4);
}

TEST(MessageDefinition, ConstantsCommentsAliasesAndFixedArrays) {
  const MessageDefinition d = MessageDefinition::parse("pkg/Thing",
                                                       "# a comment line\n"
                                                       "int32 LIMIT=3   # a constant\n"
                                                       "string GREETING=hello # not a comment\n"
                                                       "char c  # uint8\n"
                                                       "byte b\n"
                                                       "float32[3] xyz # fixed\n"
                                                       "Part[] parts\n"
                                                       "other_pkg/Part single\n"
                                                       "================\n"
                                                       "MSG: pkg/Part\n"
                                                       "duration d\n"
                                                       "================\n"
                                                       "MSG: other_pkg/Part\n"
                                                       "\n");
  const MessageSchema& m = d.main();
  ASSERT_EQ(m.fields.size(), 5u);
  EXPECT_EQ(m.fields[0].type, FieldType::kUint8);
  EXPECT_EQ(m.fields[1].type, FieldType::kInt8);
  EXPECT_EQ(m.fields[2].array, ArrayKind::kFixed);
  EXPECT_EQ(m.fields[2].fixed_length, 3u);
  EXPECT_EQ(m.fields[3].message_type, "pkg/Part");
  EXPECT_EQ(m.fields[4].message_type, "other_pkg/Part");
  EXPECT_EQ(d.min_size("pkg/Thing"), 1u + 1 + 12 + 4 + 0);
}

TEST(MessageDefinition, UnusableDefinitionsAreRefusedNamingTheLine) {
  EXPECT_NE(error_of([] {
              MessageDefinition::parse("pkg/A", "int32 x\nfloat64\n");
            }).find("line 2 (type pkg/A): 'float64' is not 'type name'"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              MessageDefinition::parse("pkg/A", "Missing m\n");
            }).find("uses pkg/Missing, which the text does not define"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              MessageDefinition::parse("pkg/A", "B b\n=====\nMSG: pkg/B\nA a\n=====\nMSG: pkg/A\n");
            }).find("defined twice"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              MessageDefinition::parse("pkg/A", "B b\n=====\nMSG: pkg/B\nB[1] again\n");
            }).find("pkg/B contains itself"),
            std::string::npos);
  std::string deep = "T1 next\n";
  for (int k = 1; k <= 40; ++k) {
    deep += "=====\nMSG: pkg/T" + std::to_string(k) + "\nT" + std::to_string(k + 1) + " next\n";
  }
  deep += "=====\nMSG: pkg/T41\nint8 leaf\n";
  EXPECT_NE(error_of([&] {
              MessageDefinition::parse("pkg/A", deep);
            }).find("types nested deeper than 32"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              MessageDefinition::parse("pkg/A", "float64[4294967295] x\n");
            }).find("no array length this reader accepts"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              MessageDefinition::parse("pkg/A", "int32 2x\n");
            }).find("'2x' is not a field name"),
            std::string::npos);
}

TEST(MessageDecoder, TodaysMessageComesBackByteForByte) {
  const std::vector<std::uint8_t> bytes = serialize(an_episode());
  const MessageDefinition d = today<ppos::Episode>();
  const DecodedMessage m = decode_message(d, bytes.data(), bytes.size());
  EXPECT_EQ(m.fields.at("sim").strings, (std::vector<std::string>{"/ppos_sim_1"}));
  EXPECT_EQ(std::get<std::uint64_t>(m.fields.at("env_steps").numbers.at(0)), 123456789012ULL);
  EXPECT_EQ(std::get<double>(m.fields.at("reward_terms").numbers.at(1)), -2.25);
  const DecodedMessage& header = m.fields.at("header").messages.at(0);
  EXPECT_EQ(std::get<std::uint64_t>(header.fields.at("stamp").numbers.at(1)), 345u);
  EXPECT_EQ(encode_message(d, m), bytes);
  const MessageTranscoder same("ppos/Episode", ros::message_traits::definition<ppos::Episode>(),
                               ros::message_traits::definition<ppos::Episode>());
  EXPECT_TRUE(same.same_layout());
  EXPECT_TRUE(same.missing_fields().empty());
  EXPECT_EQ(same.transcode(bytes.data(), bytes.size()), bytes);
}

TEST(MessageDecoder, AnOlderDefinitionBecomesTodaysByFieldName) {
  // An Episode of a ppos before 'sim' and 'gradient_steps': its bytes lack both.
  const std::string older =
      without_line(without_line(ros::message_traits::definition<ppos::Episode>(), "string sim"),
                   "uint64 gradient_steps");
  const MessageDefinition old_definition = MessageDefinition::parse("ppos/Episode", older);
  const std::vector<std::uint8_t> today_bytes = serialize(an_episode());
  const std::vector<std::uint8_t> old_bytes = encode_message(
      old_definition,
      decode_message(today<ppos::Episode>(), today_bytes.data(), today_bytes.size()));
  EXPECT_EQ(old_bytes.size(), today_bytes.size() - (4 + 11) - 8);

  const MessageTranscoder transcoder("ppos/Episode", older,
                                     ros::message_traits::definition<ppos::Episode>());
  EXPECT_FALSE(transcoder.same_layout());
  EXPECT_EQ(transcoder.missing_fields(), (std::vector<std::string>{"sim", "gradient_steps"}));
  const ppos::Episode read =
      deserialize<ppos::Episode>(transcoder.transcode(old_bytes.data(), old_bytes.size()));
  ppos::Episode expected = an_episode();
  expected.sim = "";
  expected.gradient_steps = 0;
  EXPECT_EQ(read, expected);
}

TEST(MessageDecoder, AnEpisodeRecordedBeforeItsParameterFieldsReadsThemEmpty) {
  // An Episode of a ppos before the episode parameters were recorded (issue 22 §2).
  const std::string older = without_line(
      without_line(ros::message_traits::definition<ppos::Episode>(), "string[] parameter_names"),
      "float64[] parameter_values");
  const MessageDefinition old_definition = MessageDefinition::parse("ppos/Episode", older);
  const std::vector<std::uint8_t> today_bytes = serialize(an_episode());
  const std::vector<std::uint8_t> old_bytes = encode_message(
      old_definition,
      decode_message(today<ppos::Episode>(), today_bytes.data(), today_bytes.size()));
  // Two names (4 + 14, 4 + 9) and two values (8 + 8), each array with its length (4).
  EXPECT_EQ(old_bytes.size(), today_bytes.size() - (4 + 4 + 14 + 4 + 9) - (4 + 8 + 8));

  const MessageTranscoder transcoder("ppos/Episode", older,
                                     ros::message_traits::definition<ppos::Episode>());
  EXPECT_FALSE(transcoder.same_layout());
  EXPECT_EQ(transcoder.missing_fields(),
            (std::vector<std::string>{"parameter_names", "parameter_values"}));
  const ppos::Episode read =
      deserialize<ppos::Episode>(transcoder.transcode(old_bytes.data(), old_bytes.size()));
  ppos::Episode expected = an_episode();
  expected.parameter_names.clear();
  expected.parameter_values.clear();
  EXPECT_EQ(read, expected);
}

TEST(MessageDecoder, NumbersConvertOnlyWhereTheValueSurvives) {
  const auto transcode = [](const std::string& from, const std::string& to,
                            std::vector<std::uint8_t> bytes) {
    return MessageTranscoder("pkg/M", from, to).transcode(bytes.data(), bytes.size());
  };
  // uint32 7 as uint64, int8 -2 as int64 and as float64.
  EXPECT_EQ(transcode("uint32 x\n", "uint64 x\n", {7, 0, 0, 0}),
            (std::vector<std::uint8_t>{7, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(transcode("int8 x\n", "int64 x\n", {0xFE}),
            (std::vector<std::uint8_t>{0xFE, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF}));
  const std::vector<std::uint8_t> minus_two = transcode("int8 x\n", "float64 x\n", {0xFE});
  double d;
  std::memcpy(&d, minus_two.data(), 8);
  EXPECT_EQ(d, -2.0);
  // A fixed array of 2 becomes a variable one (a length prefix first), a field of the old
  // definition today lacks is left out, a new one is 0.
  EXPECT_EQ(transcode("uint8[2] a\nuint8 gone\n", "uint8[] a\nuint16 added\n", {5, 6, 9}),
            (std::vector<std::uint8_t>{2, 0, 0, 0, 5, 6, 0, 0}));
  EXPECT_NE(error_of([&] {
              transcode("float64 x\n", "uint32 x\n", std::vector<std::uint8_t>(8));
            }).find("field x: recorded as float64, today uint32: a float does not become"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              transcode("int32 x\n", "uint32 x\n", {0xFF, 0xFF, 0xFF, 0xFF});
            }).find("field x: recorded as int32, today uint32: -1 is out of its range"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              transcode("uint16 x\n", "uint8 x\n", {0, 1});
            }).find("256 is out of its range"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              transcode("string x\n", "float64 x\n", {0, 0, 0, 0});
            }).find("not a number"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              transcode("float64 x\n", "float64[] x\n", std::vector<std::uint8_t>(8));
            }).find("an array and a single value do not convert"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              transcode("uint8[] x\n", "uint8[3] x\n", {1, 0, 0, 0, 9});
            }).find("1 elements for 3"),
            std::string::npos);
}

TEST(MessageDecoder, TimesAndDurationsKeepTheirSigns) {
  const MessageDefinition d = MessageDefinition::parse("pkg/T", "time t\nduration[2] d\n");
  const std::vector<std::uint8_t> bytes = {1, 0, 0, 0, 2, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF,
                                           3, 0, 0, 0, 4, 0, 0, 0, 0xFB, 0xFF, 0xFF, 0xFF};
  const DecodedMessage m = decode_message(d, bytes.data(), bytes.size());
  EXPECT_EQ(std::get<std::int64_t>(m.fields.at("d").numbers.at(0)), -1);
  EXPECT_EQ(std::get<std::int64_t>(m.fields.at("d").numbers.at(3)), -5);
  EXPECT_EQ(encode_message(d, m), bytes);
}

TEST(MessageDecoder, ClaimsBeyondTheBytesAreRefusedNamingTheFieldWithoutAllocating) {
  ppos::Evaluation e;
  e.header.frame_id = std::string(130, 'x');  // a message of about 200 bytes
  e.epoch = 3;
  e.returns = {};
  std::vector<std::uint8_t> bytes = serialize(e);
  ASSERT_GT(bytes.size(), 190u);
  const MessageDefinition d = today<ppos::Evaluation>();
  // `returns` is the last field: its length prefix is the last 4 bytes. 2^31 float64 would be
  // 16 GiB; refused at once (a resize would take seconds or kill the process).
  std::vector<std::uint8_t> hostile = bytes;
  hostile[hostile.size() - 1] = 0x80;
  const auto start = std::chrono::steady_clock::now();
  const std::string error = error_of([&] { decode_message(d, hostile.data(), hostile.size()); });
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.1);
  EXPECT_NE(error.find("field returns (float64[]): 2147483648 element(s) need(s) 17179869184 "
                       "bytes, 0 are left"),
            std::string::npos)
      << error;
  // A string claiming 4 GiB, in the header.
  std::vector<std::uint8_t> long_string = bytes;
  for (int k = 12; k < 16; ++k) long_string[static_cast<std::size_t>(k)] = 0xFF;
  EXPECT_NE(error_of([&] {
              decode_message(d, long_string.data(), long_string.size());
            }).find("field header.frame_id (string): a string of 4294967295 characters"),
            std::string::npos);
  // Cut short, and one byte too many.
  EXPECT_NE(error_of([&] {
              decode_message(d, bytes.data(), bytes.size() - 2);
            }).find("field returns (float64[]): its length prefix need(s) 4 bytes, 2 are left"),
            std::string::npos);
  std::vector<std::uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_NE(error_of([&] {
              decode_message(d, longer.data(), longer.size());
            }).find("1 byte(s) left after the last field"),
            std::string::npos);
  // An array of empty messages counts each as a byte: 2^32 - 1 of them in 4 bytes are refused.
  const MessageDefinition empty = MessageDefinition::parse("pkg/A", "E[] many\n====\nMSG: pkg/E\n");
  const std::vector<std::uint8_t> many = {0xFF, 0xFF, 0xFF, 0xFF};
  EXPECT_NE(error_of([&] {
              decode_message(empty, many.data(), many.size());
            }).find("field many (E[]): 4294967295 element(s)"),
            std::string::npos);
}

}  // namespace
}  // namespace ppos::analysis
