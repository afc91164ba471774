// ppos_train as a process: a signal in the middle of an evaluation leaves a checkpoint from
// which the run goes on with that evaluation first, and waits for one in the background, losing
// none; a checkpoint that cannot be read is exit
// status 3 (a sweep sets it aside); an existing checkpoint is not overwritten by a new run; a
// task file trains (named by its path), a misspelled name in one is an error naming the file,
// the line and the closest name, and a randomised run reproduces for a seed and records every
// episode's sampled parameters in its bag; a config file's errors name the file, the line and
// the key; a bag's run_info says what played the test episodes, so that ppos_analyze
// --test-episodes scores bags as it does progress files.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ppos/analysis/bag_reader.hpp"
#include "ppos/analysis/first_test_episodes.hpp"
#include "ppos/analysis/progress_reader.hpp"
#include "ppos/core/checkpoint.hpp"

namespace fs = std::filesystem;

namespace {

/// A fresh directory, removed at destruction.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "ppos_train_test_XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

/// ppos_train with `args`, its output into `log`; returns its pid.
pid_t start(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv{const_cast<char*>(PPOS_TRAIN_BINARY)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(PPOS_TRAIN_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

int wait_status(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string read(const fs::path& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

long count_rows(const std::string& text, const std::string& prefix) {
  long n = 0;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) n += line.rfind(prefix, 0) == 0 ? 1 : 0;
  return n;
}

/// One update of 8 x 256 steps, then the epoch's evaluation: 200 HalfCheetah test episodes
/// (200,000 steps on one thread, seconds) for the signal to arrive in.
std::vector<std::string> run_args(const TempDir& dir) {
  return {"--task",          "HalfCheetah",
          "--total-steps",   "4096",
          "--epochs",        "2",
          "--test-episodes", "200",
          "--test-threads",  "1",
          "--threads",       "1",
          "--checkpoint",    (dir.path / "run.ckpt").string()};
}

}  // namespace

TEST(PposTrain, ASignalDuringAnEvaluationLeavesACheckpointThatRunsItFirstOnResume) {
  TempDir dir;
  const fs::path progress = dir.path / "run.progress.csv";
  const pid_t pid = start(run_args(dir), dir.path / "first.log");
  // The first update is the first epoch's end: its evaluation starts right after the row.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (count_rows(read(progress), "update,") == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(count_rows(read(progress), "update,"), 1) << read(dir.path / "first.log");
  kill(pid, SIGTERM);
  EXPECT_EQ(wait_status(pid), 128 + SIGTERM) << read(dir.path / "first.log");
  EXPECT_NE(read(dir.path / "first.log").find("the resumed run runs it first"), std::string::npos)
      << read(dir.path / "first.log");
  EXPECT_EQ(count_rows(read(progress), "evaluation,"), 0);
  ppos::core::LoadedCheckpoint saved =
      ppos::core::load_checkpoint((dir.path / "run.ckpt").string());
  EXPECT_EQ(saved.agent.updates(), 1);
  EXPECT_EQ(saved.metadata["evaluated_epoch"], "0");

  std::vector<std::string> resume = run_args(dir);
  resume.push_back("--resume");
  EXPECT_EQ(wait_status(start(resume, dir.path / "second.log")), 0)
      << read(dir.path / "second.log");
  const std::string rows = read(progress);
  EXPECT_EQ(count_rows(rows, "update,"), 2);
  EXPECT_EQ(count_rows(rows, "evaluation,,1,"), 1) << rows;  // epoch 1, once
  EXPECT_EQ(count_rows(rows, "evaluation,,2,"), 1) << rows;
}

// A background evaluation is not abandoned: its policy is gone once the training has moved
// on. A signal waits for it; the evaluations that ran are in the progress file, the bag and
// the checkpoint's count, and the resumed run does not run them again.
TEST(PposTrain, ASignalWaitsForABackgroundEvaluationAndLosesNone) {
  TempDir dir;
  const fs::path progress = dir.path / "run.progress.csv";
  const fs::path bag = dir.path / "run.bag";
  // An epoch per update of 8 x 256 steps, each evaluation 20 HalfCheetah episodes (20,000
  // steps): the next updates wait for it, and the signal arrives meanwhile.
  std::vector<std::string> args = {"--task", "HalfCheetah", "--total-steps", "16384"};
  args.insert(args.end(), {"--epochs", "8", "--test-episodes", "20", "--threads", "1"});
  args.insert(args.end(),
              {"--background-evaluation", "--checkpoint", (dir.path / "run.ckpt").string()});
  std::vector<std::string> first = args;
  first.insert(first.end(), {"--bag", bag.string()});
  const pid_t pid = start(first, dir.path / "first.log");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (count_rows(read(progress), "update,") == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_GE(count_rows(read(progress), "update,"), 1) << read(dir.path / "first.log");
  kill(pid, SIGTERM);
  EXPECT_EQ(wait_status(pid), 128 + SIGTERM) << read(dir.path / "first.log");
  const std::string log = read(dir.path / "first.log");
  EXPECT_EQ(log.find("the resumed run runs it first"), std::string::npos) << log;
  EXPECT_NE(log.find("beside the training"), std::string::npos) << log;
  const long evaluated = count_rows(read(progress), "evaluation,");
  ppos::core::LoadedCheckpoint saved =
      ppos::core::load_checkpoint((dir.path / "run.ckpt").string());
  ASSERT_GE(evaluated, 1);
  EXPECT_LT(saved.agent.updates(), 8) << "the signal came after the run's end";
  EXPECT_EQ(saved.metadata["evaluated_epoch"], std::to_string(evaluated));
  EXPECT_EQ(saved.metadata["evaluated_epoch"], std::to_string(saved.agent.updates()));
  EXPECT_EQ(static_cast<long>(ppos::analysis::read_run_record(bag.string()).evaluations.size()),
            evaluated);

  std::vector<std::string> resume = args;
  resume.push_back("--resume");
  EXPECT_EQ(wait_status(start(resume, dir.path / "second.log")), 0)
      << read(dir.path / "second.log");
  const std::string rows = read(progress);
  EXPECT_EQ(count_rows(rows, "update,"), 8);
  for (int epoch = 1; epoch <= 8; ++epoch) {
    EXPECT_EQ(count_rows(rows, "evaluation,," + std::to_string(epoch) + ","), 1) << rows;
  }
}

TEST(PposTrain, AnUnreadableCheckpointToResumeIsExitStatusThree) {
  TempDir dir;
  std::ofstream(dir.path / "run.ckpt") << std::string(64, 'x');  // a header's length of garbage
  std::vector<std::string> args = run_args(dir);
  args.push_back("--resume");
  EXPECT_EQ(wait_status(start(args, dir.path / "log")), 3) << read(dir.path / "log");
  EXPECT_NE(read(dir.path / "log").find("bad magic"), std::string::npos);
}

TEST(PposTrain, ANewRunDoesNotOverwriteAnExistingCheckpointUnlessTold) {
  TempDir dir;
  std::ofstream(dir.path / "run.ckpt") << "an earlier run's";
  EXPECT_EQ(wait_status(start(run_args(dir), dir.path / "log")), 1);
  EXPECT_NE(read(dir.path / "log").find("--overwrite replaces it"), std::string::npos)
      << read(dir.path / "log");
  EXPECT_EQ(read(dir.path / "run.ckpt"), "an earlier run's");
  std::vector<std::string> args = {
      "--task",      "InvertedPendulum", "--total-steps",
      "2048",        "--epochs",         "1",
      "--overwrite", "--checkpoint",     (dir.path / "run.ckpt").string()};
  EXPECT_EQ(wait_status(start(args, dir.path / "log")), 0) << read(dir.path / "log");
  EXPECT_NO_THROW(ppos::core::load_checkpoint((dir.path / "run.ckpt").string()));
}

/// tasks/CartPoleSwingUp.yaml copied to `path` with its model path made absolute and `from`
/// (when given) replaced by `to`.
void write_cart_pole(const fs::path& path, const std::string& from = "",
                     const std::string& to = "") {
  std::string text = read(fs::path(PPOS_TEST_TASK_DIR) / "CartPoleSwingUp.yaml");
  text.replace(text.find("../models/"), 10, std::string(PPOS_TEST_MODEL_DIR) + "/");
  if (!from.empty()) text.replace(text.find(from), from.size(), to);
  std::ofstream(path) << text;
}

/// The columns of `progress` that a seed determines (not the timings), row by row.
std::string learning_columns(const std::string& progress) {
  std::stringstream in(progress);
  std::vector<std::string> header;
  std::string out;
  const std::vector<std::string> keep = {"kind",    "env_steps",    "policy_loss", "value_loss",
                                         "entropy", "train_return", "test_return", "test_returns"};
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (header.empty()) {
      header = cells;
      continue;
    }
    for (std::size_t i = 0; i < cells.size() && i < header.size(); ++i) {
      if (std::find(keep.begin(), keep.end(), header[i]) != keep.end()) out += cells[i] + ",";
    }
    out += "\n";
  }
  return out;
}

TEST(PposTrain, ATaskFileTrainsAndAMisspelledJointIsNamedWithItsLine) {
  TempDir dir;
  const fs::path bad = dir.path / "robot.yaml";
  write_cart_pole(bad, "{qpos: hinge, transform: cos}", "{qpos: hinje, transform: cos}");
  EXPECT_EQ(wait_status(start({"--task", bad.string()}, dir.path / "bad.log")), 1);
  const std::string message = read(dir.path / "bad.log");
  EXPECT_NE(message.find(bad.string() + ":13:12: no joint 'hinje' in model"), std::string::npos)
      << message;
  EXPECT_NE(message.find("(closest: 'hinge')"), std::string::npos) << message;

  // The randomised task file, twice with one seed: the same learning, row for row.
  const fs::path good = dir.path / "robot_ok.yaml";
  write_cart_pole(good);
  std::string runs[2];
  for (int k = 0; k < 2; ++k) {
    const fs::path ckpt = dir.path / ("run" + std::to_string(k) + ".ckpt");
    std::vector<std::string> args = {"--task",       good.string(), "--total-steps",   "4096",
                                     "--epochs",     "2",           "--test-episodes", "2",
                                     "--threads",    "1",           "--seed",          "5",
                                     "--checkpoint", ckpt.string()};
    // The bag only copies values along: the second run, with one, learns as the first.
    if (k == 1) args.insert(args.end(), {"--bag", (dir.path / "run.bag").string()});
    ASSERT_EQ(wait_status(start(args, dir.path / "log")), 0) << read(dir.path / "log");
    runs[k] = read(dir.path / ("run" + std::to_string(k) + ".progress.csv"));
    EXPECT_NE(runs[k].find("# task: " + good.string()), std::string::npos) << runs[k];
    EXPECT_NE(runs[k].find("# task.randomise_tests: false"), std::string::npos) << runs[k];
    EXPECT_EQ(ppos::core::load_checkpoint(ckpt.string()).metadata["task"], good.string());
  }
  EXPECT_EQ(count_rows(runs[0], "update,"), 2);
  EXPECT_EQ(learning_columns(runs[0]), learning_columns(runs[1]));
  EXPECT_NE(learning_columns(runs[0]).find("evaluation,4096,"), std::string::npos);

  // Every episode in the bag names the parameters its environment drew, and their values.
  const ppos::analysis::RunRecord record =
      ppos::analysis::read_run_record((dir.path / "run.bag").string());
  ASSERT_FALSE(record.episodes.empty());
  for (const ppos::Episode& e : record.episodes) {
    ASSERT_FALSE(e.parameter_names.empty());
    EXPECT_EQ(e.parameter_names.front(), "body_mass/pole");
    ASSERT_EQ(e.parameter_values.size(), e.parameter_names.size());
    EXPECT_GE(e.parameter_values.front(), 0.5);  // the file's scale range of the pole's mass
    EXPECT_LE(e.parameter_values.front(), 2.0);
  }
}

TEST(PposTrain, AConfigFileErrorNamesTheFileTheLineAndTheKey) {
  TempDir dir;
  const fs::path config = dir.path / "mine.yaml";
  const std::vector<std::string> args = {"--task",       "InvertedPendulum",
                                         "--config",     config.string(),
                                         "--checkpoint", (dir.path / "run.ckpt").string()};
  const auto message_of = [&](const std::string& yaml) {
    std::ofstream(config) << yaml;
    EXPECT_EQ(wait_status(start(args, dir.path / "log")), 1) << read(dir.path / "log");
    return read(dir.path / "log");
  };
  const std::string where = config.string() + ":";
  std::string log = message_of("# mine\nactor_hidden:\n  - 32\nlearnig_rate: 1.0e-3\n");
  EXPECT_NE(
      log.find(where + "4:1: unknown config key 'learnig_rate' (did you mean learning_rate?)"),
      std::string::npos)
      << log;
  log = message_of("actor_hidden: [32, 16]\nepochs: -1\n");
  EXPECT_NE(log.find(where + "2:1: config key 'epochs' must be >= 0, got -1"), std::string::npos)
      << log;
  log = message_of("repeat: 2\n\neps: [0.1, 0.2]\n");  // checked with the learner's settings
  EXPECT_NE(log.find(where + "3:1: config key 'eps': "), std::string::npos) << log;
  EXPECT_NE(log.find("'0.1,0.2' is not a number"), std::string::npos) << log;
  log = message_of("repeat:\n");
  EXPECT_NE(log.find(where + "1:1: repeat: no value"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir.path / "run.ckpt"));
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

TEST(PposTrain, ABagRecordsItsTestPolicyAndEpisodesAndIsScoredByItsFirstEpisodes) {
  TempDir dir;
  for (const std::string policy : {"deterministic", "stochastic"}) {
    const fs::path bag = dir.path / (policy + ".bag");
    const fs::path ckpt = dir.path / (policy + ".ckpt");
    ASSERT_EQ(wait_status(start({"--task", "InvertedPendulum", "--total-steps", "4096", "--epochs",
                                 "2", "--test-episodes", "3", "--test-policy", policy, "--threads",
                                 "1", "--bag", bag.string(), "--checkpoint", ckpt.string()},
                                dir.path / "log")),
              0)
        << read(dir.path / "log");
    ppos::analysis::RunRecord from_bag = ppos::analysis::read_run_record(bag.string());
    EXPECT_EQ(from_bag.identity.test_policy, policy);
    EXPECT_EQ(from_bag.identity.test_episodes, 3u);
    ASSERT_EQ(from_bag.evaluations.size(), 2u);
    ASSERT_EQ(from_bag.evaluations[1].returns.size(), 3u);
    if (policy == "stochastic") {
      EXPECT_THROW(ppos::analysis::keep_first_test_episodes(from_bag, 1), std::invalid_argument);
      continue;
    }
    // Scored by its first episode, the bag gives what its progress file gives.
    ppos::analysis::RunRecord from_progress =
        ppos::analysis::read_progress_record((dir.path / (policy + ".progress.csv")).string());
    EXPECT_EQ(from_progress.identity.test_policy, policy);
    ppos::analysis::keep_first_test_episodes(from_bag, 1);
    ppos::analysis::keep_first_test_episodes(from_progress, 1);
    for (std::size_t e = 0; e < 2; ++e) {
      ASSERT_EQ(from_bag.evaluations[e].returns.size(), 1u);
      EXPECT_EQ(from_bag.evaluations[e].returns, from_progress.evaluations[e].returns);
      EXPECT_EQ(from_bag.evaluations[e].mean_return, from_progress.evaluations[e].mean_return);
    }
  }
}
