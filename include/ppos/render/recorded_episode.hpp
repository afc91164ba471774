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
  std::string detail;                     ///< after the label, e.g. "seed 0, 250,000 steps"
  std::vector<std::vector<double>> qpos;  ///< [steps][nq], step 0 = the reset state
  std::vector<std::vector<double>> qvel;  ///< [steps][nv]
  /// [steps] the reward of the step that reached each state (0 for the reset state), for the
  /// return so far in the label; empty: not known (no return shown).
  std::vector<double> rewards;
  int steps() const { return static_cast<int>(qpos.size()); }
};

}  // namespace ppos::render
