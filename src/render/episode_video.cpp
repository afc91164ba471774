#include "ppos/render/episode_video.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "ppos/envs/task_registry.hpp"

namespace ppos::render {

namespace {
constexpr double kMaxDefaultFps = 60;
}  // namespace

struct EpisodeVideo::Panel {
  std::unique_ptr<envs::Task> task;
  std::unique_ptr<OffscreenRenderer> renderer;
};

EpisodeVideo::EpisodeVideo(std::vector<RecordedEpisode> episodes, const VideoOptions& options)
    : episodes_(std::move(episodes)), options_(options) {
  if (episodes_.empty()) throw std::invalid_argument("EpisodeVideo: no episode to render");
  int longest = 0;
  for (std::size_t p = 0; p < episodes_.size(); ++p) {
    const RecordedEpisode& e = episodes_[p];
    const std::string name = "episode '" + e.label + "' (" + e.task + ")";
    if (e.steps() == 0 || e.qvel.size() != e.qpos.size()) {
      throw std::invalid_argument("EpisodeVideo: " + name + " has " + std::to_string(e.steps()) +
                                  " positions and " + std::to_string(e.qvel.size()) +
                                  " velocities; need the same number, at least one");
    }
    auto panel = std::make_unique<Panel>();
    panel->task = envs::make_task(e.task, options_.model_dir);  // unknown task: lists the names
    const mjModel* m = panel->task->model();
    for (int t = 0; t < e.steps(); ++t) {
      const std::size_t k = static_cast<std::size_t>(t);
      if (e.qpos[k].size() != static_cast<std::size_t>(m->nq) ||
          e.qvel[k].size() != static_cast<std::size_t>(m->nv)) {
        throw std::invalid_argument("EpisodeVideo: " + name + ", step " + std::to_string(t) +
                                    ": state has " + std::to_string(e.qpos[k].size()) + " + " +
                                    std::to_string(e.qvel[k].size()) + " values, the model " +
                                    std::to_string(m->nq) + " + " + std::to_string(m->nv));
      }
    }
    if (p == 0) {
      dt_ = panel->task->dt();
    } else if (std::abs(panel->task->dt() - dt_) > 1e-12) {
      throw std::invalid_argument("EpisodeVideo: " + name + " has dt " +
                                  std::to_string(panel->task->dt()) + " s, the first episode " +
                                  std::to_string(dt_) + " s: no common time axis");
    }
    panel->renderer =
        std::make_unique<OffscreenRenderer>(m, options_.width, options_.height, options_.camera);
    panels_.push_back(std::move(panel));
    longest = std::max(longest, e.steps());
  }
  // Default: one frame per step, or per k steps for fast tasks, so that players get <= 60 fps.
  fps_ = options_.fps > 0 ? options_.fps
                          : 1.0 / (dt_ * std::ceil(1.0 / (dt_ * kMaxDefaultFps) - 1e-9));
  // Frame k shows time k / fps, up to the last recorded state at (longest - 1) dt.
  frames_ = static_cast<int>(std::floor((longest - 1) * dt_ * fps_ + 1e-6)) + 1;
  if (options_.max_seconds > 0) {
    frames_ = std::min(frames_, std::max(1, static_cast<int>(options_.max_seconds * fps_ + 1e-6)));
  }
}

EpisodeVideo::~EpisodeVideo() = default;

int EpisodeVideo::step_at(int p, int k) const {
  const int step = static_cast<int>(std::floor(k / (fps_ * dt_) + 1e-6));
  return std::min(step, episodes_.at(static_cast<std::size_t>(p)).steps() - 1);
}

void EpisodeVideo::render(int k, Image& out) {
  const int pw = options_.width, h = options_.height;
  out.width = width();
  out.height = h;
  out.rgb.resize(static_cast<std::size_t>(out.width) * h * 3);
  for (std::size_t p = 0; p < panels_.size(); ++p) {
    const RecordedEpisode& e = episodes_[p];
    const int t = step_at(static_cast<int>(p), k);
    Panel& panel = *panels_[p];
    panel.task->set_state(e.qpos[static_cast<std::size_t>(t)].data(),
                          e.qvel[static_cast<std::size_t>(t)].data());
    // Two lines: who (method, seed, training) and how it goes (time, return so far).
    std::string text = e.label + (e.detail.empty() ? "" : (e.label.empty() ? "" : ", ") + e.detail);
    char line[96];
    std::snprintf(line, sizeof(line), "t = %.2f s", k / fps_);
    text += (text.empty() ? "" : "\n") + std::string(line);
    if (!e.rewards.empty()) {
      double so_far = 0.0;
      for (int s = 0; s <= t && s < static_cast<int>(e.rewards.size()); ++s) so_far += e.rewards[s];
      std::snprintf(line, sizeof(line), "   return %.1f", so_far);
      text += line;
    }
    if (t == e.steps() - 1 && k / (fps_ * dt_) > t + 1e-6) text += " (ended)";
    panel.renderer->render(panel.task->data(), text, panel_image_);
    const std::size_t row = static_cast<std::size_t>(pw) * 3;
    for (int y = 0; y < h; ++y) {
      std::memcpy(out.rgb.data() + (static_cast<std::size_t>(y) * out.width + p * pw) * 3,
                  panel_image_.rgb.data() + static_cast<std::size_t>(y) * row, row);
    }
  }
}

int EpisodeVideo::write(const std::string& stem) {
  const std::string mp4 = stem + ".mp4";
  Mp4Encoder encoder(mp4, width(), height(), fps_);
  Image frame;
  for (int k = 0; k < frames_; ++k) {
    render(k, frame);
    encoder.write(frame);
  }
  encoder.finish();
  if (options_.gif) {
    GifOptions gif = options_.gif_options;
    gif.fps = std::min(gif.fps, fps_);
    make_gif(mp4, stem + ".gif", gif);
  }
  return encoder.frames();
}

}  // namespace ppos::render
