#include "ppos/analysis/bag_reader.hpp"

#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <sstream>

#include "ppos/Episode.h"
#include "ppos/Evaluation.h"
#include "ppos/RunInfo.h"
#include "ppos/UpdateStats.h"
#include "ppos/analysis/bag_recovery.hpp"

namespace ppos::analysis {

namespace {

const std::vector<std::string>& analysed_topics() {
  static const std::vector<std::string> kTopics = {kRunInfoTopic, kEpisodesTopic, kUpdatesTopic,
                                                   kEvaluationsTopic};
  return kTopics;
}

/// Throws unless a message of (datatype, md5sum) on `topic` can be read as M.
template <class M>
void check_message_type(const std::string& path, const std::string& topic,
                        const std::string& datatype, const std::string& md5sum) {
  const std::string expected_type = ros::message_traits::datatype<M>();
  const std::string expected_md5 = ros::message_traits::md5sum<M>();
  if (datatype != expected_type) {
    throw BagReadError(path,
                       "topic " + topic + " holds " + datatype + ", expected " + expected_type);
  }
  if (md5sum != "*" && md5sum != expected_md5) {
    throw BagReadError(path, "topic " + topic + " holds " + datatype +
                                 " of another definition (md5 " + md5sum +
                                 ", this tool reads md5 " + expected_md5 + ")");
  }
}

/// Collects the messages of one bag into a RunRecord.
class RunRecordBuilder {
 public:
  explicit RunRecordBuilder(const std::string& path) { run_.source = path; }

  void add(const ppos::RunInfo& m) {
    RunIdentity id;
    id.task = m.task;
    id.method = m.method;
    id.alpha = m.alpha;
    id.alpha_setting = m.alpha_setting;
    id.eps = m.eps;
    id.seed = m.seed;
    id.total_steps = m.total_steps;
    id.obs_dim = m.obs_dim;
    id.act_dim = m.act_dim;
    id.num_envs = m.num_envs;
    id.ppos_version = m.ppos_version;
    id.config = m.config;
    if (!have_identity_) {
      run_.identity = id;
      have_identity_ = true;
    } else if (id.task != run_.identity.task || id.method != run_.identity.method ||
               id.seed != run_.identity.seed || id.alpha != run_.identity.alpha) {
      // A restarted trainer publishes its run_info again; a different identity means two runs
      // were recorded into one bag.
      different_identity_ = true;
    }
  }

  void add(const ppos::Evaluation& m) {
    EvaluationPoint e;
    e.epoch = m.epoch;
    e.env_steps = m.env_steps;
    e.episodes = m.episodes;
    e.mean_return = m.mean_return;
    e.std_return = m.std_return;
    e.mean_length = m.mean_length;
    run_.evaluations.push_back(e);
  }

  void add(const ppos::Episode& m) {
    EpisodePoint e;
    e.env_steps = m.env_steps;
    e.episode_return = m.episode_return;
    e.length = m.length;
    e.terminated = m.terminated;
    e.mean_entropy = m.mean_entropy;
    run_.episodes.push_back(e);
  }

  void add(const ppos::UpdateStats& m) {
    UpdatePoint u;
    u.update = m.update;
    u.env_steps = m.env_steps;
    u.entropy = m.entropy;
    u.approx_kl = m.approx_kl;
    u.clip_fraction = m.clip_fraction;
    u.max_ratio_deviation = m.max_ratio_deviation;
    u.policy_loss = m.policy_loss;
    u.value_loss = m.value_loss;
    u.learning_rate = m.learning_rate;
    u.steps_per_second = m.steps_per_second;
    run_.updates.push_back(u);
  }

  void warn(const std::string& warning) { run_.warnings.push_back(warning); }
  void set_recovered() { run_.recovered = true; }

  /// Checks that the bag is a training run and puts its series in order.
  RunRecord finish() {
    const std::string& path = run_.source;
    if (!have_identity_) {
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
    std::stable_sort(
        run_.evaluations.begin(), run_.evaluations.end(),
        [](const EvaluationPoint& a, const EvaluationPoint& b) { return a.epoch < b.epoch; });
    std::vector<EvaluationPoint> unique;
    for (const EvaluationPoint& e : run_.evaluations) {
      if (!unique.empty() && unique.back().epoch == e.epoch) {
        unique.back() = e;
      } else {
        unique.push_back(e);
      }
    }
    if (unique.size() != run_.evaluations.size()) {
      warn(std::to_string(run_.evaluations.size() - unique.size()) +
           " evaluation(s) repeat an epoch already evaluated; kept the last of each epoch");
    }
    run_.evaluations = std::move(unique);
    std::stable_sort(
        run_.episodes.begin(), run_.episodes.end(),
        [](const EpisodePoint& a, const EpisodePoint& b) { return a.env_steps < b.env_steps; });
    std::stable_sort(
        run_.updates.begin(), run_.updates.end(),
        [](const UpdatePoint& a, const UpdatePoint& b) { return a.update < b.update; });
    return std::move(run_);
  }

 private:
  RunRecord run_;
  bool have_identity_ = false;
  bool different_identity_ = false;
};

template <class M>
M instantiate(const rosbag::MessageInstance& instance, const std::string& path) {
  check_message_type<M>(path, instance.getTopic(), instance.getDataType(), instance.getMD5Sum());
  const boost::shared_ptr<M> message = instance.instantiate<M>();
  if (!message) throw BagReadError(path, "cannot read a message on " + instance.getTopic());
  return *message;
}

/// The normal path: an intact, indexed bag. Throws rosbag's exceptions when it is not one.
RunRecord read_indexed(const std::string& path) {
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Read);
  RunRecordBuilder builder(path);
  rosbag::View view(bag, rosbag::TopicQuery(analysed_topics()));
  for (const rosbag::MessageInstance& m : view) {
    const std::string& topic = m.getTopic();
    if (topic == kRunInfoTopic) {
      builder.add(instantiate<ppos::RunInfo>(m, path));
    } else if (topic == kEvaluationsTopic) {
      builder.add(instantiate<ppos::Evaluation>(m, path));
    } else if (topic == kEpisodesTopic) {
      builder.add(instantiate<ppos::Episode>(m, path));
    } else if (topic == kUpdatesTopic) {
      builder.add(instantiate<ppos::UpdateStats>(m, path));
    }
  }
  bag.close();
  return builder.finish();
}

/// Deserializes a recovered message; false (message skipped) when its bytes do not decode.
template <class M>
bool deserialize(const RawBagMessage& raw, const std::string& path, M& message) {
  check_message_type<M>(path, raw.topic, raw.datatype, raw.md5sum);
  try {
    // IStream only reads, but takes a non-const pointer.
    ros::serialization::IStream stream(const_cast<std::uint8_t*>(raw.data.data()),
                                       static_cast<std::uint32_t>(raw.data.size()));
    ros::serialization::deserialize(stream, message);
    return true;
  } catch (const ros::Exception&) {
    return false;
  }
}

template <class M>
void add_recovered(const RawBagMessage& raw, const std::string& path, RunRecordBuilder& builder,
                   std::size_t& undecodable) {
  M message;
  if (deserialize(raw, path, message)) {
    builder.add(message);
  } else {
    ++undecodable;
  }
}

/// The fallback: scan the file for its whole messages.
RunRecord read_recovered(const std::string& path, const std::string& rosbag_error) {
  BagRecovery recovery;
  try {
    const std::vector<std::string>& topics = analysed_topics();
    recovery = recover_bag_messages(path, std::set<std::string>(topics.begin(), topics.end()));
  } catch (const std::runtime_error& e) {
    std::string problem = e.what();
    if (problem.rfind(path + ": ", 0) == 0) problem.erase(0, path.size() + 2);
    throw BagReadError(path, problem + " (rosbag: " + rosbag_error + ")");
  }
  RunRecordBuilder builder(path);
  builder.set_recovered();
  std::size_t undecodable = 0;
  std::map<std::string, std::size_t> counts;
  for (const RawBagMessage& raw : recovery.messages) {
    ++counts[raw.topic];
    if (raw.topic == kRunInfoTopic) {
      add_recovered<ppos::RunInfo>(raw, path, builder, undecodable);
    } else if (raw.topic == kEvaluationsTopic) {
      add_recovered<ppos::Evaluation>(raw, path, builder, undecodable);
    } else if (raw.topic == kEpisodesTopic) {
      add_recovered<ppos::Episode>(raw, path, builder, undecodable);
    } else if (raw.topic == kUpdatesTopic) {
      add_recovered<ppos::UpdateStats>(raw, path, builder, undecodable);
    }
  }

  std::ostringstream warning;
  warning << "rosbag cannot read it (" << rosbag_error
          << "): truncated or unindexed (a recording killed before it closed the bag?); "
             "recovered by scanning up to byte "
          << recovery.whole_bytes << " of " << recovery.file_bytes << ": "
          << counts[kEvaluationsTopic] << " evaluations, " << counts[kEpisodesTopic]
          << " episodes, " << counts[kUpdatesTopic] << " updates from " << recovery.whole_chunks
          << " whole chunk(s)";
  if (recovery.partial_chunks > 0) warning << " and " << recovery.partial_chunks << " partial one";
  warning << "; "
          << (recovery.stop_reason.empty() ? "the file ends after its last whole record"
                                           : recovery.stop_reason);
  if (recovery.dropped_chunks > 0) warning << " (its messages are lost)";
  builder.warn(warning.str());
  if (undecodable > 0) {
    builder.warn(std::to_string(undecodable) + " recovered message(s) did not decode; skipped");
  }
  if (recovery.unknown_connection_messages > 0) {
    builder.warn(std::to_string(recovery.unknown_connection_messages) +
                 " message(s) precede their connection record; skipped");
  }
  try {
    return builder.finish();
  } catch (const BagReadError& e) {
    // What is missing may have been lost with the end of the file: say what was recovered.
    std::string problem = e.what();
    problem.erase(0, path.size() + 2);
    throw BagReadError(path, problem + "; " + warning.str());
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
