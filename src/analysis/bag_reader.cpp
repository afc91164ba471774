#include "ppos/analysis/bag_reader.hpp"

#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <optional>

#include "ppos/analysis/bag_recovery.hpp"

namespace ppos::analysis {

namespace {

/// Collects the messages of one bag into a RunRecord.
class RunRecordBuilder {
 public:
  explicit RunRecordBuilder(const std::string& path) { run_.source = path; }

  /// Adds the message on `topic` that `read(message)` fills in (false: it cannot, and the
  /// message is skipped); other topics are ignored. `read` is called with the message type of
  /// the topic, once the type recorded for it is checked.
  template <class Read>
  void add(const std::string& topic, const std::string& datatype, const std::string& md5sum,
           Read read) {
    bool added = false;
    if (topic == kRunInfoTopic) {
      const std::optional<ppos::RunInfo> m = checked<ppos::RunInfo>(topic, datatype, md5sum, read);
      if (m) add_identity(*m);
      added = m.has_value();
    } else if (topic == kEvaluationsTopic) {
      added = append(run_.evaluations, checked<ppos::Evaluation>(topic, datatype, md5sum, read));
    } else if (topic == kEpisodesTopic) {
      added = append(run_.episodes, checked<ppos::Episode>(topic, datatype, md5sum, read));
    } else if (topic == kUpdatesTopic) {
      added = append(run_.updates, checked<ppos::UpdateStats>(topic, datatype, md5sum, read));
    }
    if (added) ++counts_[topic];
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
    return std::move(run_);
  }

 private:
  /// The message `read` fills in, after checking that (datatype, md5sum) on `topic` is M.
  template <class M, class Read>
  std::optional<M> checked(const std::string& topic, const std::string& datatype,
                           const std::string& md5sum, Read& read) const {
    const std::string expected_type = ros::message_traits::datatype<M>();
    const std::string expected_md5 = ros::message_traits::md5sum<M>();
    if (datatype != expected_type) {
      throw BagReadError(run_.source,
                         "topic " + topic + " holds " + datatype + ", expected " + expected_type);
    }
    if (md5sum != "*" && md5sum != expected_md5) {
      throw BagReadError(run_.source, "topic " + topic + " holds " + datatype +
                                          " of another definition (md5 " + md5sum +
                                          ", this tool reads md5 " + expected_md5 +
                                          "): a bag recorded by an older or newer ppos, whose "
                                          "message definitions differ; read it with that "
                                          "version)");
    }
    M message;
    if (!read(message)) return std::nullopt;
    return message;
  }

  template <class M>
  static bool append(std::vector<M>& series, std::optional<M>&& message) {
    if (message) series.push_back(std::move(*message));
    return message.has_value();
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
  bool different_identity_ = false;
};

/// The normal path: an intact, indexed bag. Throws rosbag's exceptions when it is not one.
RunRecord read_indexed(const std::string& path) {
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  RunRecordBuilder builder(path);
  const std::vector<std::string> topics = {kRunInfoTopic, kEpisodesTopic, kUpdatesTopic,
                                           kEvaluationsTopic};
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(topics))) {
    builder.add(m.getTopic(), m.getDataType(), m.getMD5Sum(), [&](auto& message) {
      const auto read = m.instantiate<std::decay_t<decltype(message)>>();
      if (!read) throw BagReadError(path, "cannot read a message on " + m.getTopic());
      message = *read;
      return true;
    });
  }
  return builder.finish();
}

/// The fallback: the whole messages a scan of the file finds.
RunRecord read_recovered(const std::string& path, const std::string& rosbag_error) {
  RunRecordBuilder builder(path);
  builder.set_recovered();
  std::size_t undecodable = 0;
  BagScan scan;
  try {
    scan = scan_uncompressed_bag(
        path, [&](const BagConnection& c, std::uint8_t* data, std::uint32_t size) {
          builder.add(c.topic, c.datatype, c.md5sum, [&](auto& message) {
            try {
              ros::serialization::IStream stream(data, size);
              ros::serialization::deserialize(stream, message);
              return true;
            } catch (const ros::Exception&) {
              ++undecodable;
              return false;
            }
          });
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
  if (undecodable > 0) {
    builder.warn(std::to_string(undecodable) + " recovered message(s) did not decode; skipped");
  }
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
