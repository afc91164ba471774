#pragma once
/// @file
/// Videos of recorded episodes: every step's state drawn by MuJoCo, one panel per episode side
/// by side on a common time axis, encoded as MP4 and GIF.

#include <memory>
#include <string>
#include <vector>

#include "ppos/envs/task.hpp"
#include "ppos/render/offscreen_renderer.hpp"
#include "ppos/render/video_encoder.hpp"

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

/// Size, rate and length of a video.
struct VideoOptions {
  int width = 640, height = 360;  ///< of one panel, pixels (even)
  double fps = 0;  ///< 0: real time at one frame per step (1 / dt), or per k steps (the
                   ///< smallest k that gives <= 60 fps: Hopper's 125 steps/s become 41.7 fps)
  double max_seconds = 0;  ///< 0: the whole (longest) episode
  bool gif = true;         ///< also write NAME.gif
  GifOptions gif_options;
  std::string model_dir;  ///< MJCF directory ("": the package's models/)
  CameraOptions camera;
};

/// Draws the frames of one or more episodes, side by side. Frame k shows the state at time
/// k / fps of every episode; an episode that has ended keeps its last state (and says so in its
/// label). Each panel has its own task instance and tracking camera.
class EpisodeVideo {
 public:
  /// Builds the tasks and renderers. Throws std::invalid_argument for no episodes, an empty
  /// episode, an unknown task (listing the known ones), a state of the wrong size (naming the
  /// episode and step), or episodes of tasks with different dt.
  EpisodeVideo(std::vector<RecordedEpisode> episodes, const VideoOptions& options);
  ~EpisodeVideo();

  int frames() const { return frames_; }
  double fps() const { return fps_; }
  int width() const { return options_.width * static_cast<int>(panels_.size()); }
  int height() const { return options_.height; }
  /// The step of panel `p` shown in frame `k`.
  int step_at(int p, int k) const;
  /// Renders frame k (0 <= k < frames()) into `out`.
  void render(int k, Image& out);

  /// Renders every frame into `<stem>.mp4` (and `<stem>.gif` if options.gif); returns the
  /// frames written.
  int write(const std::string& stem);

 private:
  struct Panel;
  std::vector<RecordedEpisode> episodes_;
  VideoOptions options_;
  std::vector<std::unique_ptr<Panel>> panels_;
  double dt_ = 0, fps_ = 0;
  int frames_ = 0;
  Image panel_image_;
};

}  // namespace ppos::render
