#pragma once
/// @file
/// The run bag: what a training run records (its RunInfo, episodes, updates and evaluations),
/// on the trainer's topics, written with the rosbag API by the trainer node and ppos_train alike
/// (train_parity.test tells the two apart by nothing but times), and read by ppos_analyze.
///
/// Like the `rosbag record` that train.launch once ran: the bag is BAG.active while written and
/// renamed when closed; its chunks are uncompressed and of 4 KB, so that a run killed with
/// SIGKILL keeps all but its last chunk (`rosbag reindex` on a copy of BAG.active, or
/// ppos_analyze's recovery). A compressed chunk reaches the file only when it is closed: lz4's
/// default 768 KB chunk held a whole run, all of it lost.

#include <rosbag/bag.h>

#include <cstdint>
#include <map>
#include <string>

#include "ppos/ros/run_bag_topics.hpp"
#include "ppos/training/stream_driver.hpp"

namespace ppos::nodes {

/// Writes one run bag (see the file comment).
class RunBagWriter {
 public:
  /// Opens `path`.active for writing; throws rosbag::BagException naming it.
  explicit RunBagWriter(const std::string& path);
  ~RunBagWriter();
  RunBagWriter(const RunBagWriter&) = delete;
  RunBagWriter& operator=(const RunBagWriter&) = delete;

  const std::string& path() const { return path_; }

  /// The run's identity (latched on replay), stamped `stamp`. Every message is bagged at its
  /// stamp, or at ros::TIME_MIN if that is earlier (a zero ros::Time::now() under
  /// /use_sim_time before the first /clock).
  void write_run_info(const training::TrainingRun& run, const ros::Time& stamp);
  /// What a driver step did: its episodes (named after the simulator), its update and its
  /// evaluation, each as the trainer publishes it.
  void write(const training::StreamDriver& driver, const training::StepReport& report,
             const ros::Time& stamp);
  /// Completes the bag (indexed) and renames it to its path. Idempotent.
  void close();

 private:
  /// Writes `msg` on `topic`, its header.seq numbered per topic from 0 as a roscpp publisher
  /// does, with the connection header of the trainer's publisher.
  template <typename M>
  void write_message(const std::string& topic, M msg, const ros::Time& stamp, bool latched = false);

  std::string path_;
  rosbag::Bag bag_;
  std::map<std::string, std::uint32_t> seq_;
};

}  // namespace ppos::nodes
