#pragma once
/// @file
/// The states of a recorded episode, what an exact replay (rendering) needs: read from an
/// episode bag (ppos/ros/episode_bag.hpp) or rolled out from a checkpoint, drawn by
/// EpisodeVideo. Without the renderer, so that the episode bag module needs no EGL.

#include <string>
#include <vector>

namespace ppos::render {

/// The states of one episode: what an exact replay needs.
struct RecordedEpisode {
  std::string task;                       ///< registry name, e.g. "HalfCheetah"
  std::string label;                      ///< drawn in the panel's corner, e.g. "PPOS"
  std::vector<std::vector<double>> qpos;  ///< [steps][nq], step 0 = the reset state
  std::vector<std::vector<double>> qvel;  ///< [steps][nv]
  int steps() const { return static_cast<int>(qpos.size()); }
};

}  // namespace ppos::render
