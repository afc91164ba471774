// ppos_render: videos of a robot, drawn by MuJoCo offscreen (EGL, no display) and encoded by
// FFmpeg. See usage() and README "Watching the robot".

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/core/checkpoint.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ppos/render/checkpoint_rollout.hpp"
#include "ppos/render/episode_video.hpp"
#include "ppos/ros/episode_bag.hpp"
#include "ppos/taskfile/task_file_loader.hpp"

namespace {

const char* kUsage =
    "usage:\n"
    "  ppos_render EPISODE_BAG --out DIR [--episode N] [options]\n"
    "      every recorded test episode of a bag (BAG_episodes.bag of record_episodes:=true),\n"
    "      or episode N (0 = first, -1 = last), to DIR/<bag>_episode<N>.mp4 and .gif\n"
    "  ppos_render --checkpoint CKPT --task TASK [--episodes N] [--seed S] --out DIR [options]\n"
    "      N deterministic episodes of a saved policy, played headless (no ROS master)\n"
    "  ppos_render --side-by-side A B --out DIR [--labels A,B] [--episode N] [options]\n"
    "      one episode of each of two episode bags (default: the last, the most trained), or of\n"
    "      two checkpoints (FILE.ckpt: played headless from one seed, labelled with their method,\n"
    "      seed and training steps), next to each other on the same time axis, to\n"
    "      DIR/<name>.mp4 and .gif (--name NAME)\n"
    "options:\n"
    "  --width W --height H   size of one panel in pixels (640 x 360; even)\n"
    "  --fps F                frames per second (default: 1 / the task's dt, real time)\n"
    "  --max-seconds S        stop after S seconds of episode time\n"
    "  --gif-width W          width of the GIF in pixels per panel (640); --gif-fps F (8);\n"
    "                         --gif-colours N (32); --gif-seconds S (6; 0: all)\n"
    "  --no-gif               MP4 only\n"
    "  --model-dir DIR        MJCF directory (the package's models/)\n"
    "  --distance M --azimuth DEG --elevation DEG   tracking camera\n";

[[noreturn]] void usage_error(const std::string& message) {
  throw std::invalid_argument(message + "\n" + kUsage);
}

struct Arguments {
  std::vector<std::string> bags;
  std::string checkpoint, task, out, name;
  std::vector<std::string> labels;
  bool side_by_side = false;
  bool episode_given = false;
  int episode = 0;
  int episodes = 1;
  long seed = 1000;
  ppos::render::VideoOptions video;
};

double to_number(const std::string& flag, const std::string& value) {
  try {
    std::size_t used = 0;
    const double x = std::stod(value, &used);
    if (used == value.size()) return x;
  } catch (const std::exception&) {
  }
  usage_error(flag + ": '" + value + "' is not a number");
}

int to_int(const std::string& flag, const std::string& value) {
  const double x = to_number(flag, value);
  if (x != static_cast<int>(x)) usage_error(flag + ": '" + value + "' is not an integer");
  return static_cast<int>(x);
}

Arguments parse(int argc, char** argv) {
  Arguments a;
  std::vector<std::string> args(argv + 1, argv + argc);
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& s = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) usage_error(s + " needs a value");
      return args[++i];
    };
    if (s == "-h" || s == "--help") {
      std::fputs(kUsage, stdout);
      std::exit(0);
    } else if (s == "--out") {
      a.out = value();
    } else if (s == "--episode") {
      a.episode = to_int(s, value());
      a.episode_given = true;
    } else if (s == "--episodes") {
      a.episodes = to_int(s, value());
    } else if (s == "--seed") {
      a.seed = to_int(s, value());
    } else if (s == "--checkpoint") {
      a.checkpoint = value();
    } else if (s == "--task") {
      a.task = value();
    } else if (s == "--side-by-side") {
      a.side_by_side = true;
    } else if (s == "--labels") {
      std::stringstream list(value());
      for (std::string l; std::getline(list, l, ',');) a.labels.push_back(l);
    } else if (s == "--name") {
      a.name = value();
    } else if (s == "--width") {
      a.video.width = to_int(s, value());
    } else if (s == "--height") {
      a.video.height = to_int(s, value());
    } else if (s == "--fps") {
      a.video.fps = to_number(s, value());
    } else if (s == "--max-seconds") {
      a.video.max_seconds = to_number(s, value());
    } else if (s == "--gif-width") {
      a.video.gif_options.width = to_int(s, value());
    } else if (s == "--gif-fps") {
      a.video.gif_options.fps = to_number(s, value());
    } else if (s == "--gif-colours") {
      a.video.gif_options.colours = to_int(s, value());
    } else if (s == "--gif-seconds") {
      a.video.gif_options.max_seconds = to_number(s, value());
    } else if (s == "--no-gif") {
      a.video.gif = false;
    } else if (s == "--model-dir") {
      a.video.model_dir = value();
    } else if (s == "--distance") {
      a.video.camera.distance = to_number(s, value());
    } else if (s == "--azimuth") {
      a.video.camera.azimuth = to_number(s, value());
    } else if (s == "--elevation") {
      a.video.camera.elevation = to_number(s, value());
    } else if (!s.empty() && s[0] == '-') {
      usage_error("unknown option '" + s + "'");
    } else {
      a.bags.push_back(s);
    }
  }
  if (a.out.empty()) usage_error("--out DIR is required");
  if (a.video.width % 2 || a.video.height % 2 || a.video.width < 16 || a.video.height < 16) {
    usage_error("--width and --height must be even and at least 16");
  }
  if (!a.checkpoint.empty()) {
    if (a.task.empty()) usage_error("--checkpoint needs --task");
    if (!a.bags.empty() || a.side_by_side) usage_error("--checkpoint takes no bag");
  } else if (a.side_by_side) {
    if (a.bags.size() != 2) usage_error("--side-by-side needs two episode bags or checkpoints");
  } else if (a.bags.size() != 1) {
    usage_error("give one episode bag (or --checkpoint, or --side-by-side with two bags)");
  }
  return a;
}

/// Episode `index` of `episodes` (negative: from the end), or a clear error.
ppos::render::RecordedEpisode pick(const std::vector<ppos::render::RecordedEpisode>& episodes,
                                   int index, const std::string& bag) {
  const int n = static_cast<int>(episodes.size());
  const int k = index < 0 ? n + index : index;
  if (k < 0 || k >= n) {
    throw std::invalid_argument("--episode " + std::to_string(index) + ": '" + bag + "' has " +
                                std::to_string(n) + " recorded episodes (0.." +
                                std::to_string(n - 1) + ")");
  }
  return episodes[static_cast<std::size_t>(k)];
}

/// The task a checkpoint was trained on (its metadata), or an error naming the file.
std::string checkpoint_task(const std::string& path) {
  const ppos::core::LoadedCheckpoint loaded = ppos::core::load_checkpoint(path);
  const auto task = loaded.metadata.find("task");
  if (task == loaded.metadata.end()) {
    throw std::invalid_argument("'" + path + "' does not say its task: give --task");
  }
  return task->second;
}

std::string stem(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}

void write(std::vector<ppos::render::RecordedEpisode> panels, const std::string& out_stem,
           const ppos::render::VideoOptions& options) {
  ppos::render::EpisodeVideo video(std::move(panels), options);
  const int frames = video.write(out_stem);
  std::printf("ppos_render: %s.mp4%s: %d frames at %.3g fps (%.1f s), %dx%d\n", out_stem.c_str(),
              options.gif ? " and .gif" : "", frames, video.fps(), frames / video.fps(),
              video.width(), video.height());
}

int run(int argc, char** argv) {
  Arguments a = parse(argc, argv);
  std::filesystem::create_directories(a.out);
  const std::string dir = a.out + "/";
  if (!a.checkpoint.empty()) {
    // A task file as the checkpoint names it (its absolute path), and by its name in the output.
    const ppos::envs::TaskSource source = ppos::envs::find_task(a.task, a.video.model_dir);
    const auto episodes =
        ppos::render::roll_out_checkpoint(a.checkpoint, source.reference, a.episodes,
                                          static_cast<std::uint64_t>(a.seed), a.video.model_dir);
    for (std::size_t k = 0; k < episodes.size(); ++k) {
      write({episodes[k]},
            dir + source.name + "_" + stem(a.checkpoint) + "_episode" + std::to_string(k), a.video);
    }
  } else if (a.side_by_side) {
    std::vector<ppos::render::RecordedEpisode> panels;
    for (std::size_t b = 0; b < 2; ++b) {
      if (std::filesystem::path(a.bags[b]).extension() == ".ckpt") {
        // The same start for both policies: the difference is theirs.
        const std::string task = a.task.empty() ? checkpoint_task(a.bags[b]) : a.task;
        panels.push_back(ppos::render::roll_out_checkpoint(
            a.bags[b], task, 1, static_cast<std::uint64_t>(a.seed), a.video.model_dir)[0]);
        if (b < a.labels.size()) panels.back().label = a.labels[b];
        continue;
      }
      const std::string label = b < a.labels.size() ? a.labels[b] : stem(a.bags[b]);
      panels.push_back(pick(ppos::nodes::read_episode_bag(a.bags[b], label),
                            a.episode_given ? a.episode : -1, a.bags[b]));
    }
    ppos::render::VideoOptions options = a.video;
    options.gif_options.width *= 2;
    write(std::move(panels),
          dir + (a.name.empty() ? stem(a.bags[0]) + "_vs_" + stem(a.bags[1]) : a.name), options);
  } else {
    const auto episodes =
        ppos::nodes::read_episode_bag(a.bags[0], a.labels.empty() ? std::string() : a.labels[0]);
    const std::string name = dir + (a.name.empty() ? stem(a.bags[0]) : a.name) + "_episode";
    const int n = static_cast<int>(episodes.size());
    if (a.episode_given) {
      const int k = a.episode < 0 ? n + a.episode : a.episode;
      write({pick(episodes, a.episode, a.bags[0])}, name + std::to_string(k), a.video);
    } else {
      for (int k = 0; k < n; ++k) {
        write({episodes[static_cast<std::size_t>(k)]}, name + std::to_string(k), a.video);
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    ppos::taskfile::install_task_file_loader();  // --task and bags' tasks may be task files
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ppos_render: %s\n", e.what());
    return 1;
  }
}
