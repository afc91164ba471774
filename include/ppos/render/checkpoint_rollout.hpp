#pragma once
/// @file
/// Headless episodes of a saved policy, recorded state by state for rendering (no ROS).

#include <cstdint>
#include <string>
#include <vector>

#include "ppos/render/episode_video.hpp"

namespace ppos::render {

/// Plays `episodes` deterministic episodes of the checkpoint's policy on `task` through the
/// evaluation code (evaluation::PolicyEvaluator, one environment seeded `seed + k` for episode
/// k) and records every state reached before the episode's last step and its reward, labelled
/// with the checkpoint's method ("PPOS") and detailed with its seed and training steps. Throws
/// std::invalid_argument for an unknown task (listing the known ones) or episodes < 1, and
/// std::runtime_error naming the file for a checkpoint that cannot be read or that was trained on
/// another task (or dimensions).
std::vector<RecordedEpisode> roll_out_checkpoint(const std::string& checkpoint,
                                                 const std::string& task, int episodes,
                                                 std::uint64_t seed,
                                                 const std::string& model_dir = "");

}  // namespace ppos::render
