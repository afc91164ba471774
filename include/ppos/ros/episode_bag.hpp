#pragma once
/// @file
/// The test episodes that ppos_trainer records in an episode bag, read back for rendering.

#include <string>
#include <vector>

#include "ppos/render/episode_video.hpp"

namespace ppos::nodes {

/// Topic of the per-step states (ppos/EnvState) in an episode bag.
constexpr const char* kEpisodeStateTopic = "/ppos_eval/state";

/// Every recorded episode of the episode bag at `path`, in recording order (an episode starts
/// at a state with step 0), labelled `label` (the bag's file name without `.bag` when empty).
/// Throws std::runtime_error naming the bag when it cannot be opened, holds no recorded
/// episode, or holds episodes without their states (a bag recorded before /ppos_eval/state
/// existed: no exact replay is possible).
std::vector<render::RecordedEpisode> read_episode_bag(const std::string& path,
                                                      const std::string& label = "");

}  // namespace ppos::nodes
