#include <gtest/gtest.h>
#include <signal.h>
#include <std_msgs/String.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "ppos/Episode.h"
#include "ppos/analysis/bag_reader.hpp"
#include "ppos/analysis/bag_recovery.hpp"
#include "ppos/analysis/curves.hpp"
#include "test_support.hpp"

namespace ppos::analysis {
namespace {

using test_support::RunSpec;
using test_support::TempDir;

bool mentions(const std::vector<std::string>& texts, const std::string& part) {
  for (const std::string& t : texts) {
    if (t.find(part) != std::string::npos) return true;
  }
  return false;
}

/// Expects `call` to throw BagReadError whose message starts with `path` and contains `part`.
template <class Call>
void expect_read_error(Call call, const std::string& path, const std::string& part) {
  try {
    call();
    ADD_FAILURE() << "no error for " << path;
  } catch (const BagReadError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(part), std::string::npos) << what;
    EXPECT_EQ(e.path(), path);
  }
}

/// Expects `run` to hold the first evaluations of `spec`, unchanged.
void expect_prefix_of(const RunRecord& run, const RunSpec& spec) {
  ASSERT_LE(run.evaluations.size(), spec.eval_returns.size());
  for (std::size_t i = 0; i < run.evaluations.size(); ++i) {
    EXPECT_EQ(run.evaluations[i].epoch, i + 1);
    EXPECT_DOUBLE_EQ(run.evaluations[i].mean_return, spec.eval_returns[i]);
  }
}

RunSpec forty_epochs() {
  RunSpec spec;
  spec.seed = 7;
  spec.eval_returns = test_support::ramp(40, 10.0);
  return spec;
}

TEST(BagReader, ReadsAnIntactBag) {
  TempDir dir;
  const RunSpec spec = forty_epochs();
  const std::string bag = dir.file("run.bag");
  test_support::write_training_bag(bag, spec);
  const RunRecord run = read_run_record(bag);
  EXPECT_EQ(run.source, bag);
  EXPECT_FALSE(run.recovered);
  EXPECT_TRUE(run.warnings.empty());
  EXPECT_EQ(run.identity.task, "HalfCheetah");
  EXPECT_EQ(run.identity.method, "ppos");
  EXPECT_DOUBLE_EQ(run.identity.alpha, 0.3);
  EXPECT_EQ(run.identity.seed, 7u);
  EXPECT_EQ(run.identity.obs_dim, 17u);
  EXPECT_EQ(run.identity.total_steps, 100000u);
  EXPECT_EQ(run.evaluations.size(), 40u);
  EXPECT_EQ(run.episodes.size(), 80u);
  EXPECT_EQ(run.updates.size(), 40u);
  expect_prefix_of(run, spec);
  EXPECT_EQ(run.updates[3].env_steps, 10000u);
  EXPECT_DOUBLE_EQ(run.episodes[1].episode_return, 101.0);
}

/// A bag written whole and then cut at 70% of its size, for each chunk layout.
struct CutCase {
  const char* name;
  std::uint32_t chunk_threshold;
};

class CutBag : public ::testing::TestWithParam<CutCase> {};

TEST_P(CutBag, CutShortKeepsItsFirstEpochsWithAWarning) {
  TempDir dir;
  const RunSpec spec = forty_epochs();
  const std::string whole = dir.file("whole.bag");
  test_support::write_training_bag(whole, spec, GetParam().chunk_threshold);
  const std::string cut = dir.file("cut.bag");
  test_support::copy_prefix(whole, cut, 0.7);

  const RunRecord run = read_run_record(cut);
  EXPECT_TRUE(run.recovered);
  EXPECT_TRUE(mentions(run.warnings, "recovered by scanning"))
      << ::testing::PrintToString(run.warnings);
  EXPECT_EQ(run.identity.seed, 7u);
  EXPECT_GT(run.evaluations.size(), 10u);
  EXPECT_LT(run.evaluations.size(), 40u);
  expect_prefix_of(run, spec);

  // Its curves still come out, with fewer points than the whole run's.
  const RunRecord full = read_run_record(whole);
  const Series cut_series = extract_series(run, CurveMetric::kEvaluationReturn);
  EXPECT_EQ(cut_series.size(), run.evaluations.size());
  EXPECT_LT(cut_series.size(), extract_series(full, CurveMetric::kEvaluationReturn).size());
  EXPECT_GT(extract_series(run, CurveMetric::kEntropy).size(), 10u);
}

INSTANTIATE_TEST_SUITE_P(Layouts, CutBag,
                         ::testing::Values(CutCase{"one_kilobyte_chunks", 1024},
                                           CutCase{"many_chunks", 2048},
                                           CutCase{"one_chunk", 768 * 1024}),
                         [](const ::testing::TestParamInfo<CutCase>& info) {
                           return std::string(info.param.name);
                         });

TEST(BagReader, CompressedBagIsReadWholeAndCutIsAnErrorNamingTheCompression) {
  // Complete lz4 and bz2 bags are rosbag's to read; cut, their chunks cannot be recovered.
  for (auto compression : {rosbag::compression::LZ4, rosbag::compression::BZ2}) {
    TempDir dir;
    const RunSpec spec = forty_epochs();
    const std::string whole = dir.file("whole.bag");
    test_support::write_training_bag(whole, spec, 2048, compression);
    EXPECT_EQ(read_run_record(whole).evaluations.size(), 40u);
    const std::string cut = dir.file("cut.bag");
    test_support::copy_prefix(whole, cut, 0.5);
    expect_read_error([&] { read_run_record(cut); }, cut,
                      "only uncompressed chunks can be recovered");
  }
}

TEST(BagReader, AnyCutPointGivesAPrefixOrAnErrorNamingTheFile) {
  // Every truncation point (every 97 bytes) of a bag of small chunks: never a crash or a wrong
  // value; more of the file never gives fewer evaluations.
  TempDir dir;
  RunSpec spec = forty_epochs();
  spec.eval_returns.resize(12);
  const std::string whole = dir.file("whole.bag");
  test_support::write_training_bag(whole, spec, 1024);
  const std::string bytes = test_support::read_file(whole);
  std::size_t previous = 0;
  for (std::size_t size = 0; size < bytes.size(); size += 97) {
    const std::string cut = dir.file("cut.bag");
    {
      std::ofstream out(cut, std::ios::binary | std::ios::trunc);
      out.write(bytes.data(), static_cast<std::streamsize>(size));
    }
    try {
      const RunRecord run = read_run_record(cut);
      EXPECT_TRUE(run.recovered) << size;
      expect_prefix_of(run, spec);
      EXPECT_GE(run.evaluations.size(), previous) << size;
      previous = run.evaluations.size();
    } catch (const BagReadError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(cut, 0), 0u) << e.what();
      EXPECT_EQ(previous, 0u) << "error after a readable prefix at " << size << ": " << e.what();
    }
  }
  EXPECT_GT(previous, 5u);
}

TEST(BagReader, BagActiveOfAWriterKilledWithSigkill) {
  // A child process records like `rosbag record` (rosbag::Bag, 768 KB chunks by default; small
  // ones here so that several are finished) and is killed with SIGKILL in the middle of epoch
  // 30: it leaves an unindexed .bag.active with an unterminated last chunk.
  TempDir dir;
  const std::string active = dir.file("run.bag.active");
  RunSpec spec = forty_epochs();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    rosbag::Bag bag;
    bag.open(active, rosbag::bagmode::Write);
    bag.setChunkThreshold(4096);
    write_run(bag, spec, [](std::uint32_t epoch) {
      if (epoch == 30) kill(getpid(), SIGKILL);
    });
    _exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  // rosbag itself refuses the file.
  rosbag::Bag bag;
  EXPECT_THROW(bag.open(active, rosbag::bagmode::Read), rosbag::BagException);

  const RunRecord run = read_run_record(active);
  EXPECT_TRUE(run.recovered);
  EXPECT_TRUE(mentions(run.warnings, "unindexed")) << ::testing::PrintToString(run.warnings);
  // Up to 30 epochs were written; what was still in the writer's stdio buffer is lost.
  EXPECT_GT(run.evaluations.size(), 20u);
  EXPECT_LE(run.evaluations.size(), 30u);
  expect_prefix_of(run, spec);
  EXPECT_GE(run.episodes.size(), 2 * run.evaluations.size());

  // Asked for the bag the recording was meant to produce, the reader finds the .active file.
  const RunRecord by_final_name = read_run_record(dir.file("run.bag"));
  EXPECT_EQ(by_final_name.source, active);
  EXPECT_EQ(by_final_name.evaluations.size(), run.evaluations.size());
  EXPECT_TRUE(mentions(by_final_name.warnings, "read " + active));
}

TEST(BagReader, BagActiveOfAKilledLz4WriterHasNothingToRecover) {
  // What train.launch's recorder left before it wrote uncompressed chunks: the lz4 chunk it
  // was filling is not on disk, so a killed run lost every message.
  TempDir dir;
  const std::string active = dir.file("run.bag.active");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    rosbag::Bag bag;
    bag.open(active, rosbag::bagmode::Write);
    bag.setCompression(rosbag::compression::LZ4);
    write_run(bag, forty_epochs(), [](std::uint32_t epoch) {
      if (epoch == 30) kill(getpid(), SIGKILL);
    });
    _exit(0);  // not reached
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  expect_read_error([&] { read_run_record(active); }, active, "is compressed (lz4)");
}

TEST(BagRecovery, WholeBagScanFindsEveryMessage) {
  TempDir dir;
  const RunSpec spec = forty_epochs();
  const std::string bag = dir.file("run.bag");
  test_support::write_training_bag(bag, spec, 2048);
  std::map<std::string, int> count;
  const BagScan scan =
      scan_uncompressed_bag(bag, [&](const BagConnection& c, std::uint8_t*, std::uint32_t) {
        ++count[c.topic];
        if (c.topic == kEvaluationsTopic) {
          EXPECT_EQ(c.datatype, "ppos/Evaluation");
        }
      });
  EXPECT_EQ(count[kEvaluationsTopic], 40);
  EXPECT_EQ(count[kEpisodesTopic], 80);
  EXPECT_EQ(count[kRunInfoTopic], 1);
  EXPECT_EQ(scan.whole_bytes, scan.file_bytes);
  EXPECT_TRUE(scan.stop_reason.empty()) << scan.stop_reason;
}

TEST(BagReader, NotABagIsAnErrorNamingTheFile) {
  TempDir dir;
  const std::string text = dir.file("notes.bag");
  std::ofstream(text) << "these are not the messages you are looking for\n";
  expect_read_error([&] { read_run_record(text); }, text, "not a rosbag file");
  const std::string empty = dir.file("empty.bag");
  std::ofstream(empty).flush();
  expect_read_error([&] { read_run_record(empty); }, empty, "not a rosbag file");
  expect_read_error([&] { read_run_record(dir.file("missing.bag")); }, dir.file("missing.bag"),
                    "no such file");
  expect_read_error([&] { read_run_record(dir.path()); }, dir.path(), "not a regular file");
}

TEST(BagReader, BagWithoutRunInfoOrEvaluationsIsAnErrorNamingTheFile) {
  TempDir dir;
  RunSpec spec = forty_epochs();
  spec.with_run_info = false;
  const std::string no_info = dir.file("no_info.bag");
  test_support::write_training_bag(no_info, spec);
  expect_read_error([&] { read_run_record(no_info); }, no_info, "/ppos_trainer/run_info");

  spec.with_run_info = true;
  spec.with_evaluations = false;
  const std::string no_evaluations = dir.file("no_evaluations.bag");
  test_support::write_training_bag(no_evaluations, spec);
  expect_read_error([&] { read_run_record(no_evaluations); }, no_evaluations,
                    "/ppos_trainer/evaluations");

  // A bag of something else entirely.
  const std::string other = dir.file("other.bag");
  {
    rosbag::Bag bag(other, rosbag::bagmode::Write);
    std_msgs::String s;
    s.data = "hello";
    bag.write("/chatter", ros::Time(1, 0), s);
  }
  expect_read_error([&] { read_run_record(other); }, other, "/ppos_trainer/run_info");
}

TEST(BagReader, WrongTypeOnATopicIsAnErrorNamingTheTopic) {
  TempDir dir;
  const std::string bag_path = dir.file("wrong.bag");
  {
    rosbag::Bag bag(bag_path, rosbag::bagmode::Write);
    bag.write(kRunInfoTopic, ros::Time(1, 0), test_support::run_info_message(forty_epochs()));
    std_msgs::String s;
    s.data = "not an evaluation";
    bag.write(kEvaluationsTopic, ros::Time(2, 0), s);
  }
  expect_read_error([&] { read_run_record(bag_path); }, bag_path,
                    "topic /ppos_trainer/evaluations holds std_msgs/String");
}

TEST(BagReader, EpisodesOfAnOlderDefinitionAreAnErrorSayingSo) {
  // A bag of a ppos before Episode.sim: the same type, another md5.
  TempDir dir;
  const std::string bag_path = dir.file("old.bag");
  {
    rosbag::Bag bag(bag_path, rosbag::bagmode::Write);
    bag.write(kRunInfoTopic, ros::Time(1, 0), test_support::run_info_message(forty_epochs()));
    ppos::Episode episode;
    const auto old = boost::make_shared<ros::M_string>(
        ros::M_string{{"callerid", "/ppos_trainer"},
                      {"topic", kEpisodesTopic},
                      {"type", ros::message_traits::datatype<ppos::Episode>()},
                      {"md5sum", "0123456789abcdef0123456789abcdef"},
                      {"message_definition", ros::message_traits::definition<ppos::Episode>()}});
    bag.write(kEpisodesTopic, ros::Time(2, 0), episode, old);
  }
  expect_read_error([&] { read_run_record(bag_path); }, bag_path,
                    "md5 0123456789abcdef0123456789abcdef, this tool reads md5 " +
                        std::string(ros::message_traits::md5sum<ppos::Episode>()) +
                        "): a bag recorded by an older or newer ppos");
}

TEST(BagReader, RepeatedEpochKeepsTheLastWithAWarning) {
  TempDir dir;
  const std::string bag_path = dir.file("resumed.bag");
  {
    rosbag::Bag bag(bag_path, rosbag::bagmode::Write);
    bag.write(kRunInfoTopic, ros::Time(1, 0), test_support::run_info_message(forty_epochs()));
    for (double value : {1.0, 2.0}) {
      ppos::Evaluation e;
      e.epoch = 1;
      e.env_steps = 2500;
      e.mean_return = value;
      bag.write(kEvaluationsTopic, ros::Time(2, 0), e);
    }
  }
  const RunRecord run = read_run_record(bag_path);
  ASSERT_EQ(run.evaluations.size(), 1u);
  EXPECT_DOUBLE_EQ(run.evaluations[0].mean_return, 2.0);
  EXPECT_TRUE(mentions(run.warnings, "repeat an epoch"));
}

}  // namespace
}  // namespace ppos::analysis
