#include "ppos/ros/run_bag.hpp"

#include <algorithm>
#include <filesystem>

#include "ppos/ros/message_conversion.hpp"

namespace ppos::nodes {

RunBagWriter::RunBagWriter(const std::string& path) : path_(path) {
  bag_.setCompression(rosbag::compression::Uncompressed);
  bag_.setChunkThreshold(kRunBagChunkBytes);
  bag_.open(path_ + ".active", rosbag::bagmode::Write);  // throws naming it
}

RunBagWriter::~RunBagWriter() {
  close();
}

template <typename M>
void RunBagWriter::write_message(const std::string& topic, M msg, const ros::Time& stamp,
                                 bool latched) {
  msg.header.seq = seq_[topic]++;
  // A given connection header replaces rosbag's own, so it carries the type fields too; and
  // `latching` as a publisher sends it, so that the bag is the one `rosbag record` wrote.
  const auto header = boost::make_shared<ros::M_string>(
      ros::M_string{{"callerid", kTrainerNode},
                    {"topic", topic},
                    {"type", ros::message_traits::datatype<M>()},
                    {"md5sum", ros::message_traits::md5sum<M>()},
                    {"message_definition", ros::message_traits::definition<M>()},
                    {"latching", latched ? "1" : "0"}});
  // Under /use_sim_time ros::Time::now() is 0 until the first /clock, and rosbag refuses a
  // time below ros::TIME_MIN (it throws): such a message is bagged at TIME_MIN instead.
  bag_.write(topic, std::max(stamp, ros::TIME_MIN), msg, header);
}

void RunBagWriter::write_run_info(const training::TrainingRun& run, const ros::Time& stamp) {
  write_message(kRunInfoTopic, run_info_message(run, stamp), stamp, /*latched=*/true);
}

void RunBagWriter::write(const training::StreamDriver& driver, const training::StepReport& report,
                         const ros::Time& stamp) {
  const RunMessages messages = run_messages(driver, report, stamp);
  for (const Episode& e : messages.episodes) write_message(kEpisodesTopic, e, stamp);
  if (messages.update) write_message(kUpdatesTopic, *messages.update, stamp);
  for (const Evaluation& e : messages.evaluations) write_message(kEvaluationsTopic, e, stamp);
}

void RunBagWriter::close() {
  if (!bag_.isOpen()) return;
  bag_.close();
  std::error_code ec;
  std::filesystem::rename(path_ + ".active", path_, ec);
}

}  // namespace ppos::nodes
