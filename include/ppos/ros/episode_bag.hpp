#pragma once
/// @file
/// The episode bag: test episodes recorded step by step during a run's evaluations (the
/// trainer node's and ppos_train's `episode_bag`), on the simulated timeline, for rosbag play
/// (RViz: rviz/ppos_episode.rviz) and for an exact replay (ppos_render). Its topics are in
/// run_bag_topics.hpp: per step the observation, the action that led to it, the bodies' poses
/// on /tf and the full MuJoCo state; once the test environment's geometry, latched.

#include <mujoco/mujoco.h>
#include <rosbag/bag.h>

#include <string>
#include <vector>

#include "ppos/render/recorded_episode.hpp"
#include "ppos/ros/run_bag_topics.hpp"
#include "ppos/training/episode_recording.hpp"

namespace ppos::nodes {

/// Writes an episode bag.
class EpisodeBagWriter {
 public:
  /// Opens `path` (throws rosbag::BagException naming it) and writes the geometry of `model`,
  /// the test environment's, in the frames `<frame_prefix><body>` ("eval/<body>"; a trainer in
  /// namespace /a gives "a/eval/", so that the bags of two trainings play side by side).
  EpisodeBagWriter(const std::string& path, const mjModel* model,
                   const std::string& frame_prefix = kEpisodeBodyPrefix);
  ~EpisodeBagWriter();
  EpisodeBagWriter(const EpisodeBagWriter&) = delete;
  EpisodeBagWriter& operator=(const EpisodeBagWriter&) = delete;

  const std::string& path() const { return path_; }
  /// Appends `episode`, its steps dt apart, one second after the previous one.
  void write(const training::EpisodeRecording& episode);
  /// Completes the bag (indexed: rosbag play can read it). Idempotent.
  void close();

 private:
  std::string path_;
  rosbag::Bag bag_;
  ros::Time time_;                   ///< the simulated timeline of the next episode
  std::vector<std::string> frames_;  ///< tf frame per body of the test environment
};

/// Every recorded episode of the episode bag at `path`, in recording order (an episode starts
/// at a state with step 0), labelled `label` (the bag's file name without `.bag` when empty).
/// Throws std::runtime_error naming the bag when it cannot be opened, holds no recorded
/// episode, or holds episodes without their states (a bag recorded before /ppos_eval/state
/// existed: no exact replay is possible).
std::vector<render::RecordedEpisode> read_episode_bag(const std::string& path,
                                                      const std::string& label = "");

}  // namespace ppos::nodes
