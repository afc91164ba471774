#pragma once

// Helpers shared by the analysis tests: temporary directories and training bags written with
// the rosbag C++ API (no roscore needed).

#include <rosbag/bag.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "ppos/Episode.h"
#include "ppos/Evaluation.h"
#include "ppos/RunInfo.h"
#include "ppos/UpdateStats.h"
#include "ppos/analysis/run_record.hpp"

namespace ppos::analysis::test_support {

/// A fresh directory under /tmp, removed with everything in it at destruction.
class TempDir {
 public:
  TempDir() {
    std::string pattern =
        (std::filesystem::temp_directory_path() / "ppos_analysis_test_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

/// What a synthetic training run contains. Epoch e (1-based) ends at e * steps_per_epoch
/// environment steps; its evaluation has mean return eval_returns[e - 1].
struct RunSpec {
  std::string task = "HalfCheetah";
  std::string method = "ppos";
  double alpha = 0.3;
  double eps = 0.2;
  std::uint64_t seed = 1;
  std::uint32_t obs_dim = 17;
  std::uint32_t act_dim = 6;
  std::vector<double> eval_returns;
  std::uint64_t steps_per_epoch = 2500;
  bool with_run_info = true;
  bool with_evaluations = true;
};

/// Training episode k (0-based) of epoch e: ends at (e - 1) * steps + (k + 1) * steps / 2,
/// return 100 * e + k.
inline constexpr int kEpisodesPerEpoch = 2;

inline ppos::RunInfo run_info_message(const RunSpec& spec) {
  ppos::RunInfo info;
  info.task = spec.task;
  info.method = spec.method;
  info.alpha = spec.alpha;
  info.alpha_setting = std::to_string(spec.alpha);
  info.eps = spec.eps;
  info.seed = spec.seed;
  info.total_steps = spec.steps_per_epoch * spec.eval_returns.size();
  info.obs_dim = spec.obs_dim;
  info.act_dim = spec.act_dim;
  info.num_envs = 8;
  info.ppos_version = "test";
  info.config = "method = " + spec.method;
  return info;
}

/// Writes the messages of `spec` to an open bag, in the order a recording has them.
/// `after_epoch` is called after each epoch's messages (the killed-writer test uses it).
template <class AfterEpoch>
void write_run(rosbag::Bag& bag, const RunSpec& spec, AfterEpoch after_epoch) {
  if (spec.with_run_info) bag.write(kRunInfoTopic, ros::Time(1, 0), run_info_message(spec));
  for (std::size_t i = 0; i < spec.eval_returns.size(); ++i) {
    const std::uint32_t epoch = static_cast<std::uint32_t>(i + 1);
    const ros::Time stamp(10 + epoch, 0);
    for (int k = 0; k < kEpisodesPerEpoch; ++k) {
      ppos::Episode episode;
      episode.env = static_cast<std::uint32_t>(k);
      episode.env_steps = i * spec.steps_per_epoch + (k + 1) * spec.steps_per_epoch / 2;
      episode.episode_return = 100.0 * epoch + k;
      episode.length = 1000;
      episode.reward_term_names = {"forward", "ctrl_cost"};
      episode.reward_terms = {episode.episode_return + 1.0, -1.0};
      episode.mean_entropy = 2.0 - 0.01 * epoch;
      bag.write(kEpisodesTopic, stamp, episode);
    }
    ppos::UpdateStats update;
    update.update = epoch;
    update.env_steps = epoch * spec.steps_per_epoch;
    update.entropy = 2.0 - 0.01 * epoch;
    update.clip_fraction = 0.01 * epoch;
    update.max_ratio_deviation = 0.1 + 0.01 * epoch;
    update.learning_rate = 3e-4;
    bag.write(kUpdatesTopic, stamp, update);
    if (spec.with_evaluations) {
      ppos::Evaluation evaluation;
      evaluation.epoch = epoch;
      evaluation.env_steps = epoch * spec.steps_per_epoch;
      evaluation.episodes = 4;
      evaluation.mean_return = spec.eval_returns[i];
      evaluation.std_return = 1.0;
      evaluation.mean_length = 1000.0;
      evaluation.returns = std::vector<double>(4, spec.eval_returns[i]);
      bag.write(kEvaluationsTopic, stamp, evaluation);
    }
    after_epoch(epoch);
  }
}

/// Writes a complete, indexed training bag.
inline void write_training_bag(
    const std::string& path, const RunSpec& spec, std::uint32_t chunk_threshold = 768 * 1024,
    rosbag::compression::CompressionType compression = rosbag::compression::Uncompressed) {
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Write);
  bag.setChunkThreshold(chunk_threshold);
  bag.setCompression(compression);
  write_run(bag, spec, [](std::uint32_t) {});
  bag.close();
}

/// The first `fraction` of the file at `from`, written to `to`.
inline void copy_prefix(const std::string& from, const std::string& to, double fraction) {
  std::ifstream in(from, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto keep = static_cast<std::size_t>(static_cast<double>(bytes.size()) * fraction);
  std::ofstream out(to, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(keep));
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

/// An evaluation of one episode of length 1 with return `mean_return` (plain data for tests
/// that need no bag).
inline ppos::Evaluation evaluation(std::uint32_t epoch, std::uint64_t env_steps,
                                   double mean_return) {
  ppos::Evaluation e;
  e.epoch = epoch;
  e.env_steps = env_steps;
  e.episodes = 1;
  e.mean_return = mean_return;
  e.mean_length = 1.0;
  return e;
}

/// A run identity with a budget of 1000 steps, 111 x 8 dimensions and 8 environments.
inline ppos::RunInfo identity(const std::string& task, const std::string& method, double alpha,
                              std::uint64_t seed, const std::string& alpha_setting = "x") {
  ppos::RunInfo id;
  id.task = task;
  id.method = method;
  id.alpha = alpha;
  id.alpha_setting = alpha_setting;
  id.eps = 0.2;
  id.seed = seed;
  id.total_steps = 1000;
  id.obs_dim = 111;
  id.act_dim = 8;
  id.num_envs = 8;
  return id;
}

/// Returns 1, 2, ..., n as doubles.
inline std::vector<double> ramp(std::size_t n, double start = 1.0) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = start + static_cast<double>(i);
  return v;
}

}  // namespace ppos::analysis::test_support

namespace ppos::analysis::test_support {

/// The hand-computed data set of the Table 1 and pipeline tests (window 3):
///   HalfCheetah PPO  seed 1: [1, 2, 9, 4, 5, 6]    best 9 at 2, window [1, 4): (2+9+4)/3 = 5
///   HalfCheetah PPO  seed 2: [0, 1, 2, 3, 5, 13]   best 13 at 5, window shifted to [3, 6):
///                                                  (3+5+13)/3 = 7
///   HalfCheetah PPOS seed 1: [20, 8, 2, 2, 2, 2]   best 20 at 0, window [0, 3): 30/3 = 10
///   HalfCheetah PPOS seed 2: [4, 6, 13, 15, 14, 12] best 15 at 3, window [2, 5): 42/3 = 14
///   Ant PPOS (alpha 0.2) seed 1: [3]               a single evaluation: 3
/// Over seeds: PPO mean 6, sample std sqrt(((5-6)^2 + (7-6)^2) / 1) = sqrt(2) = 1.414;
/// PPOS mean 12, std sqrt((4 + 4) / 1) = sqrt(8) = 2.828; Ant 3 with no std (n = 1).
inline std::vector<std::string> write_hand_computed_bags(const TempDir& dir) {
  std::vector<std::string> paths;
  const auto add = [&](RunSpec spec, const std::string& name) {
    paths.push_back(dir.file(name));
    write_training_bag(paths.back(), spec);
  };
  RunSpec ppo;
  ppo.method = "ppo";
  ppo.seed = 1;
  ppo.eval_returns = {1, 2, 9, 4, 5, 6};
  add(ppo, "cheetah_ppo_1.bag");
  ppo.seed = 2;
  ppo.eval_returns = {0, 1, 2, 3, 5, 13};
  add(ppo, "cheetah_ppo_2.bag");
  RunSpec ppos;
  ppos.seed = 1;
  ppos.eval_returns = {20, 8, 2, 2, 2, 2};
  add(ppos, "cheetah_ppos_1.bag");
  ppos.seed = 2;
  ppos.eval_returns = {4, 6, 13, 15, 14, 12};
  add(ppos, "cheetah_ppos_2.bag");
  RunSpec ant;
  ant.task = "Ant";
  ant.obs_dim = 111;
  ant.act_dim = 8;
  ant.alpha = 0.2;
  ant.eval_returns = {3};
  add(ant, "ant_ppos_1.bag");
  return paths;
}

/// The Markdown table of write_hand_computed_bags() with window 3.
inline const char* hand_computed_table1() {
  return "Table 1: per run, the mean evaluation return over the 3 evaluations (epochs) around "
         "its best one; mean ± sample standard deviation (n - 1 denominator) over seeds; "
         "n = seeds.\n"
         "\n"
         "| task | obs dim | act dim | PPO | PPORB | PPOS |\n"
         "|---|---|---|---|---|---|\n"
         "| Ant | 111 | 8 | — | — | 3.000 ± n/a (n=1) |\n"
         "| HalfCheetah | 17 | 6 | 6.000 ± 1.414 (n=2) | — | **12.00 ± 2.828 (n=2)** |\n";
}

}  // namespace ppos::analysis::test_support

namespace ppos::analysis::test_support {

inline void write_text_file_for_test(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

}  // namespace ppos::analysis::test_support
