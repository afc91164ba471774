#pragma once
/// @file
/// The names of the bags a run writes: the run bag's topics (run_bag.hpp writes them,
/// ppos_analyze reads them) and the episode bag's (episode_bag.hpp). Header-only and without
/// ROS, so that every reader takes the names from here.

namespace ppos::nodes {

/// Caller id of the trainer, which publishes (and bags) the run's messages.
inline constexpr const char* kTrainerNode = "/ppos_trainer";
/// The run bag's topics: the trainer node's ~run_info (latched), ~episodes, ~updates and
/// ~evaluations.
inline constexpr const char* kRunInfoTopic = "/ppos_trainer/run_info";
inline constexpr const char* kEpisodesTopic = "/ppos_trainer/episodes";
inline constexpr const char* kUpdatesTopic = "/ppos_trainer/updates";
inline constexpr const char* kEvaluationsTopic = "/ppos_trainer/evaluations";
/// Chunks of the run bag, in bytes (see run_bag.hpp).
inline constexpr int kRunBagChunkBytes = 4 * 1024;

/// The episode bag's topics: per step the observation, the action that led to it, the body
/// poses and the full state reached; once per bag the test environment's geometry (latched).
inline constexpr const char* kEpisodeObservationTopic = "/ppos_eval/observations";
inline constexpr const char* kEpisodeActionTopic = "/ppos_eval/actions";
inline constexpr const char* kEpisodeStateTopic = "/ppos_eval/state";
inline constexpr const char* kEpisodeMarkersTopic = "/ppos_eval/robot_markers";
inline constexpr const char* kEpisodeTfTopic = "/tf";
/// Frame of the recorded episodes, and the prefix of their bodies' frames ("eval/<body>").
inline constexpr const char* kEpisodeWorldFrame = "world";
inline constexpr const char* kEpisodeBodyPrefix = "eval/";

}  // namespace ppos::nodes
