// ppos_render: videos of a robot, drawn by MuJoCo offscreen (EGL, no display) and encoded by
// FFmpeg. See its --help (RenderFlags) and docs/watching.md.

#include <cstdio>
#include <exception>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "ppos/cli/command_line.hpp"
#include "ppos/core/checkpoint.hpp"
#include "ppos/envs/task_registry.hpp"
#include "ppos/render/checkpoint_rollout.hpp"
#include "ppos/render/episode_video.hpp"
#include "ppos/ros/episode_bag.hpp"
#include "ppos/taskfile/task_file_loader.hpp"

namespace {

/// One value flag of ppos_render: its name, its value's name in the help, its meaning, its group.
struct Flag {
  const char* name;
  const char* value;
  const char* doc;
  const char* group;
};

const char* const kRun = "Options";
const char* const kVideo = "Video options";

const Flag kFlags[] = {
    {"--out", "DIR", "the directory of the videos (required; created if missing)", kRun},
    {"--episode", "N", "the episode of a bag: 0 = first, -1 = last (side by side: default -1)",
     kRun},
    {"--checkpoint", "CKPT", "a saved policy to play headless (needs --task)", kRun},
    {"--task", "TASK",
     "the checkpoint's task (a name or a task file); side by side: default each checkpoint's",
     kRun},
    {"--episodes", "N", "deterministic episodes of --checkpoint (1)", kRun},
    {"--seed", "S", "the seed of a checkpoint's initial states (1000)", kRun},
    {"--labels", "A,B",
     "the panels' labels (default: the bags' names; a checkpoint's method, seed "
     "and training steps)",
     kRun},
    {"--name", "NAME", "the side-by-side video's name (default: A_vs_B)", kRun},
    {"--width", "W", "width of one panel in pixels (640; even)", kVideo},
    {"--height", "H", "height of one panel in pixels (360; even)", kVideo},
    {"--fps", "F", "frames per second (default: 1 / the task's dt, real time, at most 60)", kVideo},
    {"--max-seconds", "S", "stop after S seconds of episode time (0: the whole episode)", kVideo},
    {"--gif-width", "W", "width of the GIF in pixels per panel (640)", kVideo},
    {"--gif-fps", "F", "the GIF's frames per second (8)", kVideo},
    {"--gif-colours", "N", "the GIF's palette (32)", kVideo},
    {"--gif-seconds", "S", "the GIF's length from the start (6; 0: all)", kVideo},
    {"--model-dir", "DIR", "MJCF directory (the package's models/)", kVideo},
    {"--distance", "M", "the tracking camera's distance (0: 1.2 x the model's extent, at least 2)",
     kVideo},
    {"--azimuth", "DEG", "the tracking camera's azimuth (90: from the robot's side)", kVideo},
    {"--elevation", "DEG", "the tracking camera's elevation (-20; negative looks down)", kVideo},
};

/// ppos_render's command line on CLI11: the bags (positional), the value flags as text, the
/// switches.
struct RenderFlags {
  CLI::App app;
  std::vector<std::string> bags;
  std::map<std::string, std::string> values;
  std::map<std::string, CLI::Option*> options;
  bool side_by_side = false, no_gif = false;

  RenderFlags() {
    app.description(
        "Videos of a robot, drawn by MuJoCo offscreen (EGL, no display) and encoded by FFmpeg:\n"
        "  EPISODE_BAG     every recorded test episode of a bag (BAG_episodes.bag of\n"
        "                  record_episodes:=true), or episode N, to DIR/<bag>_episode<N>.mp4 and\n"
        "                  .gif\n"
        "  --checkpoint    N deterministic episodes of a saved policy, played headless (no ROS\n"
        "                  master), to DIR/<task>_<checkpoint>_episode<K>.mp4 and .gif\n"
        "  --side-by-side  one episode of each of two episode bags (default: the last, the most\n"
        "                  trained), or of two checkpoints (FILE.ckpt: played headless from one\n"
        "                  seed, labelled with their method, seed and training steps), next to\n"
        "                  each other on the same time axis, to DIR/<name>.mp4 and .gif");
    app.add_option("BAG", bags, "an episode bag (side by side: two bags or checkpoints)");
    for (const Flag& f : kFlags) {
      options[f.name] =
          app.add_option(f.name, values[f.name], f.doc)->type_name(f.value)->group(f.group);
      options[f.name]->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    }
    app.add_flag("--side-by-side", side_by_side,
                 "two episode bags or checkpoints (A B) next to each other")
        ->group(kRun)
        ->disable_flag_override();
    app.add_flag("--no-gif", no_gif, "MP4 only")->group(kVideo)->disable_flag_override();
    ppos::cli::set_up_help(app,
                           "ppos_render EPISODE_BAG --out DIR [--episode N] [options]\n"
                           "       ppos_render --checkpoint CKPT --task TASK [--episodes N] "
                           "[--seed S] --out DIR [options]\n"
                           "       ppos_render --side-by-side A B --out DIR [--labels A,B] "
                           "[--episode N] [options]",
                           24, 100);
  }
  bool given(const std::string& flag) const { return options.at(flag)->count() > 0; }
  const std::string& value(const std::string& flag) const { return values.at(flag); }
};

[[noreturn]] void usage_error(const std::string& message) {
  throw ppos::cli::UsageError(message + " (ppos_render --help: the usage)");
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

/// The command line, or nothing when it asked for --help (printed).
std::optional<Arguments> parse(int argc, char** argv) {
  RenderFlags flags;
  const std::string help = ppos::cli::parse(flags.app, argc, argv);
  if (!help.empty()) {
    std::fputs(help.c_str(), stdout);
    return std::nullopt;
  }
  Arguments a;
  a.bags = flags.bags;
  a.side_by_side = flags.side_by_side;
  a.video.gif = !flags.no_gif;
  // Each value as the flag says, checked as given (the number of an integer flag may be 1e3).
  const auto text = [&](const char* flag, std::string& target) {
    if (flags.given(flag)) target = flags.value(flag);
  };
  const auto integer = [&](const char* flag, int& target) {
    if (flags.given(flag)) target = to_int(flag, flags.value(flag));
  };
  const auto number = [&](const char* flag, double& target) {
    if (flags.given(flag)) target = to_number(flag, flags.value(flag));
  };
  text("--out", a.out);
  integer("--episode", a.episode);
  a.episode_given = flags.given("--episode");
  integer("--episodes", a.episodes);
  if (flags.given("--seed")) a.seed = to_int("--seed", flags.value("--seed"));
  text("--checkpoint", a.checkpoint);
  text("--task", a.task);
  if (flags.given("--labels")) {
    std::stringstream list(flags.value("--labels"));
    for (std::string l; std::getline(list, l, ',');) a.labels.push_back(l);
  }
  text("--name", a.name);
  integer("--width", a.video.width);
  integer("--height", a.video.height);
  number("--fps", a.video.fps);
  number("--max-seconds", a.video.max_seconds);
  integer("--gif-width", a.video.gif_options.width);
  number("--gif-fps", a.video.gif_options.fps);
  integer("--gif-colours", a.video.gif_options.colours);
  number("--gif-seconds", a.video.gif_options.max_seconds);
  text("--model-dir", a.video.model_dir);
  number("--distance", a.video.camera.distance);
  number("--azimuth", a.video.camera.azimuth);
  number("--elevation", a.video.camera.elevation);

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
  const std::optional<Arguments> parsed = parse(argc, argv);
  if (!parsed) return 0;  // --help
  Arguments a = *parsed;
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
