#include "ppos/analysis/bag_reader.hpp"

#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "ppos/analysis/bag_recovery.hpp"
#include "ppos/analysis/message_decoder.hpp"

namespace ppos::analysis {

namespace {

/// Far above any message of a training bag (an evaluation of 2^20 episodes is 8 MiB).
constexpr std::uint64_t kMaxMessageBytes = std::uint64_t{64} << 20;

/// One message as the bag holds it: where it was recorded and its bytes.
struct RecordedMessage {
  const std::string& topic;
  const std::string& datatype;
  const std::string& md5sum;
  const std::string& definition;  ///< the connection header's message_definition (may be empty)
  const std::uint8_t* data;
  std::size_t size;
};

/// Collects the messages of one bag into a RunRecord.
class RunRecordBuilder {
 public:
  explicit RunRecordBuilder(const std::string& path) { run_.source = path; }

  /// Adds a message on one of the training topics (others are ignored), read by the definition
  /// it was recorded with.
  void add(const RecordedMessage& m) {
    bool added = true;
    if (m.topic == kRunInfoTopic) {
      add_identity(read<ppos::RunInfo>(m));
    } else if (m.topic == kEvaluationsTopic) {
      run_.evaluations.push_back(read<ppos::Evaluation>(m));
    } else if (m.topic == kEpisodesTopic) {
      run_.episodes.push_back(read<ppos::Episode>(m));
    } else if (m.topic == kUpdatesTopic) {
      run_.updates.push_back(read<ppos::UpdateStats>(m));
    } else {
      added = false;
    }
    if (added) ++counts_[m.topic];
  }

  std::size_t count(const char* topic) const {
    const auto it = counts_.find(topic);
    return it == counts_.end() ? 0 : it->second;
  }
  void warn(const std::string& warning) { run_.warnings.push_back(warning); }
  void set_recovered() { run_.recovered = true; }

  /// Checks that the bag is a training run and puts its series in order.
  RunRecord finish() {
    const std::string& path = run_.source;
    if (count(kRunInfoTopic) == 0) {
      throw BagReadError(path, std::string("no message on ") + kRunInfoTopic +
                                   ": not a ppos training bag, or recorded without that topic");
    }
    if (run_.evaluations.empty()) {
      throw BagReadError(path, std::string("no message on ") + kEvaluationsTopic +
                                   ": Table 1 and the reward curves are built from the "
                                   "end-of-epoch evaluations");
    }
    if (different_identity_) {
      warn("several run_info messages with different identities; using the first (" +
           run_.identity.task + " " + run_.identity.method + " seed " +
           std::to_string(run_.identity.seed) + ")");
    }
    // One evaluation per epoch: a resumed trainer may evaluate an epoch again; the later
    // evaluation is the one of the run that continued.
    auto& evaluations = run_.evaluations;
    std::stable_sort(evaluations.begin(), evaluations.end(),
                     [](const auto& a, const auto& b) { return a.epoch < b.epoch; });
    std::vector<ppos::Evaluation> unique;
    for (const ppos::Evaluation& e : evaluations) {
      if (!unique.empty() && unique.back().epoch == e.epoch) {
        unique.back() = e;
      } else {
        unique.push_back(e);
      }
    }
    if (unique.size() != evaluations.size()) {
      warn(std::to_string(evaluations.size() - unique.size()) +
           " evaluation(s) repeat an epoch already evaluated; kept the last of each epoch");
    }
    evaluations = std::move(unique);
    std::stable_sort(run_.episodes.begin(), run_.episodes.end(),
                     [](const auto& a, const auto& b) { return a.env_steps < b.env_steps; });
    std::stable_sort(run_.updates.begin(), run_.updates.end(),
                     [](const auto& a, const auto& b) { return a.update < b.update; });
    run_.training_returns = training_returns_from_episodes(run_.episodes, run_.updates);
    return std::move(run_);
  }

 private:
  /// `m` as today's M: checked to be an M, then its bytes read by the definition it was
  /// recorded with (every length checked) and rewritten as today's definition's.
  template <class M>
  M read(const RecordedMessage& m) {
    const std::string expected_type = ros::message_traits::datatype<M>();
    const std::string today_md5 = ros::message_traits::md5sum<M>();
    if (m.datatype != expected_type) {
      throw BagReadError(
          run_.source, "topic " + m.topic + " holds " + m.datatype + ", expected " + expected_type);
    }
    const std::string& definition =
        m.definition.empty() && (m.md5sum == today_md5 || m.md5sum == "*")
            ? std::string(ros::message_traits::definition<M>())
            : m.definition;
    if (definition.empty()) {
      throw BagReadError(run_.source, "topic " + m.topic + " holds " + m.datatype + " of md5 " +
                                          m.md5sum + " (this tool's is " + today_md5 +
                                          ") without its message_definition: its layout is "
                                          "unknown");
    }
    const std::string key = m.topic + '\n' + definition;
    auto transcoder = transcoders_.find(key);
    try {
      if (transcoder == transcoders_.end()) {
        transcoder = transcoders_
                         .emplace(key, MessageTranscoder(expected_type, definition,
                                                         ros::message_traits::definition<M>()))
                         .first;
        note_definition(m, transcoder->second, today_md5);
      }
      const std::vector<std::uint8_t> bytes = transcoder->second.transcode(m.data, m.size);
      M message;
      ros::serialization::IStream stream(const_cast<std::uint8_t*>(bytes.data()),
                                         static_cast<std::uint32_t>(bytes.size()));
      ros::serialization::deserialize(stream, message);
      return message;
    } catch (const std::runtime_error& e) {  // DefinitionError, DecodeError
      throw BagReadError(run_.source, "topic " + m.topic + ", message " +
                                          std::to_string(count(m.topic.c_str()) + 1) + " (" +
                                          m.datatype + "): " + e.what());
    }
  }

  /// A warning for a topic recorded by another definition than today's: what reads as default.
  void note_definition(const RecordedMessage& m, const MessageTranscoder& transcoder,
                       const std::string& today_md5) {
    if (transcoder.same_layout()) return;
    std::string missing;
    for (const std::string& field : transcoder.missing_fields()) {
      missing += (missing.empty() ? "" : ", ") + field;
    }
    warn("topic " + m.topic + ": recorded by another definition of " + m.datatype + " (md5 " +
         m.md5sum + ", today's " + today_md5 + "), read field by field" +
         (missing.empty() ? std::string() : "; not in it, read as empty or 0: " + missing));
  }

  void add_identity(const ppos::RunInfo& id) {
    if (count(kRunInfoTopic) == 0) {
      run_.identity = id;
    } else if (id.task != run_.identity.task || id.method != run_.identity.method ||
               id.seed != run_.identity.seed || id.alpha != run_.identity.alpha) {
      // A restarted trainer publishes its run_info again; a different identity means two runs
      // were recorded into one bag.
      different_identity_ = true;
    }
  }

  RunRecord run_;
  std::map<std::string, std::size_t> counts_;
  std::map<std::string, MessageTranscoder> transcoders_;
  bool different_identity_ = false;
};

/// The normal path: an intact, indexed bag. Throws rosbag's exceptions when it is not one.
RunRecord read_indexed(const std::string& path) {
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  RunRecordBuilder builder(path);
  const std::vector<std::string> topics = {kRunInfoTopic, kEpisodesTopic, kUpdatesTopic,
                                           kEvaluationsTopic};
  // A message record's length comes from the file too: no record of an uncompressed bag is
  // longer than the file, and no ppos message near kMaxMessageBytes, compressed or not.
  const std::uint64_t limit = std::max<std::uint64_t>(bag.getSize(), kMaxMessageBytes);
  std::vector<std::uint8_t> bytes;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(topics))) {
    if (m.size() > limit) {
      throw BagReadError(path, "topic " + m.getTopic() + ": a message record claims " +
                                   std::to_string(m.size()) + " bytes, more than the file (" +
                                   std::to_string(bag.getSize()) + " bytes) or any ppos message (" +
                                   std::to_string(kMaxMessageBytes) + ") holds");
    }
    // The raw bytes: rosbag's instantiate() would deserialize them by today's definition,
    // allocating whatever their length prefixes claim.
    bytes.resize(m.size());
    ros::serialization::OStream stream(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
    m.write(stream);
    builder.add({m.getTopic(), m.getDataType(), m.getMD5Sum(), m.getMessageDefinition(),
                 bytes.data(), bytes.size()});
  }
  return builder.finish();
}

/// The fallback: the whole messages a scan of the file finds.
RunRecord read_recovered(const std::string& path, const std::string& rosbag_error) {
  RunRecordBuilder builder(path);
  builder.set_recovered();
  BagScan scan;
  try {
    scan = scan_uncompressed_bag(
        path, [&](const BagConnection& c, const std::uint8_t* data, std::uint32_t size) {
          builder.add({c.topic, c.datatype, c.md5sum, c.message_definition, data, size});
        });
  } catch (const BagReadError&) {
    throw;
  } catch (const std::runtime_error& e) {
    std::string problem = e.what();
    if (problem.rfind(path + ": ", 0) == 0) problem.erase(0, path.size() + 2);
    throw BagReadError(path, problem + " (rosbag: " + rosbag_error + ")");
  }

  const std::string summary =
      "rosbag cannot read it (" + rosbag_error +
      "): truncated or unindexed (a recording killed before it closed the bag?); recovered by "
      "scanning up to byte " +
      std::to_string(scan.whole_bytes) + " of " + std::to_string(scan.file_bytes) + ": " +
      std::to_string(builder.count(kEvaluationsTopic)) + " evaluations, " +
      std::to_string(builder.count(kEpisodesTopic)) + " episodes, " +
      std::to_string(builder.count(kUpdatesTopic)) + " updates; " +
      (scan.stop_reason.empty() ? "the file ends after its last whole record" : scan.stop_reason);
  builder.warn(summary);
  try {
    return builder.finish();
  } catch (const BagReadError& e) {
    // What is missing may have been lost with the end of the file: say what was recovered.
    throw BagReadError(path, std::string(e.what()).substr(path.size() + 2) + "; " + summary);
  }
}

}  // namespace

RunRecord read_run_record(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    // `rosbag record -O run.bag` writes run.bag.active until it closes the bag, so a recording
    // that was killed leaves only that file.
    const std::string active = path + ".active";
    if (std::filesystem::is_regular_file(active, ec)) {
      RunRecord run = read_run_record(active);
      run.warnings.insert(run.warnings.begin(),
                          "no such file; read " + active + " (its recording did not finish)");
      return run;
    }
    throw BagReadError(path, "no such file");
  }
  if (!std::filesystem::is_regular_file(status)) throw BagReadError(path, "not a regular file");

  std::string rosbag_error;
  try {
    return read_indexed(path);
  } catch (const BagReadError&) {
    throw;  // the bag was read, and is not what the analysis needs
  } catch (const std::exception& e) {
    // rosbag::BagException (unindexed, truncated, not a bag), a serialization overrun on a
    // damaged chunk, or an allocation from a garbage size: let the scan decide what is left.
    rosbag_error = e.what();
  }
  return read_recovered(path, rosbag_error);
}

}  // namespace ppos::analysis
