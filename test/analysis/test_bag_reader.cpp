#include <gtest/gtest.h>
#include <signal.h>
#include <std_msgs/String.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>

#include "ppos/Episode.h"
#include "ppos/analysis/bag_reader.hpp"
#include "ppos/analysis/bag_recovery.hpp"
#include "ppos/analysis/curves.hpp"
#include "ppos/analysis/first_test_episodes.hpp"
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
  // Update e learnt after the two episodes of epoch e (returns 100 e and 100 e + 1).
  ASSERT_EQ(run.training_returns.size(), 40u);
  EXPECT_EQ(run.training_returns[3].update, 4u);
  EXPECT_EQ(run.training_returns[3].episodes, 2u);
  EXPECT_DOUBLE_EQ(run.training_returns[3].mean_return, 400.5);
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
      scan_uncompressed_bag(bag, [&](const BagConnection& c, const std::uint8_t*, std::uint32_t) {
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

TEST(BagReader, AnotherMd5WithTodaysDefinitionIsReadAsToday) {
  // The md5 names a definition, the definition is the layout: the bytes are read by the text.
  TempDir dir;
  const std::string bag_path = dir.file("other_md5.bag");
  {
    rosbag::Bag bag(bag_path, rosbag::bagmode::Write);
    bag.write(kRunInfoTopic, ros::Time(1, 0), test_support::run_info_message(forty_epochs()));
    ppos::Episode episode;
    episode.episode_return = 42.5;
    const auto header = boost::make_shared<ros::M_string>(
        ros::M_string{{"callerid", "/ppos_trainer"},
                      {"topic", kEpisodesTopic},
                      {"type", ros::message_traits::datatype<ppos::Episode>()},
                      {"md5sum", "0123456789abcdef0123456789abcdef"},
                      {"message_definition", ros::message_traits::definition<ppos::Episode>()}});
    bag.write(kEpisodesTopic, ros::Time(2, 0), episode, header);
    bag.write(kEvaluationsTopic, ros::Time(3, 0), test_support::evaluation(1, 2500, 7.0));
  }
  const RunRecord run = read_run_record(bag_path);
  ASSERT_EQ(run.episodes.size(), 1u);
  EXPECT_EQ(run.episodes[0].episode_return, 42.5);
  EXPECT_TRUE(run.warnings.empty()) << ::testing::PrintToString(run.warnings);
}

std::string fixture(const std::string& name) {
  return std::string(PPOS_ANALYSIS_TEST_DATA_DIR) + "/" + name;
}

/// The run test/analysis/data/make_old_definition_bags.py writes, as today's messages.
void expect_old_fixture_run(const RunRecord& run, bool has_gradient_steps) {
  EXPECT_EQ(run.identity.task, "HalfCheetah");
  EXPECT_EQ(run.identity.method, "ppos");
  EXPECT_EQ(run.identity.seed, 11u);
  EXPECT_EQ(run.identity.total_steps, 7500u);
  EXPECT_EQ(run.identity.budget_unit, has_gradient_steps ? "env_steps" : "");
  ASSERT_EQ(run.evaluations.size(), 2u);
  EXPECT_EQ(run.evaluations[1].mean_return, 250.5);
  EXPECT_EQ(run.evaluations[1].returns, (std::vector<double>{249.0, 252.0}));
  EXPECT_EQ(run.evaluations[1].gradient_steps, has_gradient_steps ? 120u : 0u);
  ASSERT_EQ(run.episodes.size(), 4u);
  for (const ppos::Episode& e : run.episodes) EXPECT_EQ(e.sim, "");
  EXPECT_EQ(run.episodes[2].episode_return, 45.0);
  EXPECT_EQ(run.episodes[2].env_steps, 4500u);
  EXPECT_EQ(run.episodes[2].gradient_steps, has_gradient_steps ? 45u : 0u);
  EXPECT_EQ(run.episodes[2].reward_term_names, (std::vector<std::string>{"forward", "ctrl_cost"}));
  ASSERT_EQ(run.updates.size(), 3u);
  EXPECT_NEAR(run.updates[2].max_ratio_deviation, 0.6, 1e-12);
  EXPECT_EQ(run.updates[2].env_steps, 7500u);
  ASSERT_EQ(run.training_returns.size(), 3u);
  EXPECT_EQ(run.training_returns[0].episodes, 2u);
  EXPECT_EQ(run.training_returns[0].mean_return, 15.0);
  EXPECT_EQ(run.training_returns[2].mean_return, 70.0);
}

TEST(OldDefinitions, EpisodesRecordedBeforeSimAreReadWithSimEmpty) {
  const std::string bag = fixture("old_definitions_fbf4469.bag");
  const RunRecord run = read_run_record(bag);
  EXPECT_FALSE(run.recovered);
  expect_old_fixture_run(run, true);
  // A warning for each of the two topics whose definitions changed since.
  ASSERT_EQ(run.warnings.size(), 2u) << ::testing::PrintToString(run.warnings);
  EXPECT_TRUE(mentions(run.warnings,
                       "topic /ppos_trainer/episodes: recorded by another "
                       "definition of ppos/Episode"));
  EXPECT_TRUE(mentions(run.warnings, "not in it, read as empty or 0: sim"));
  EXPECT_TRUE(mentions(run.warnings, "not in it, read as empty or 0: test_policy, test_episodes"));
  // What played its test episodes is unknown: they are not cut.
  EXPECT_EQ(run.identity.test_policy, "");
  EXPECT_EQ(run.identity.test_episodes, 0u);
  RunRecord cut = run;
  try {
    keep_first_test_episodes(cut, 1);
    ADD_FAILURE() << "an old bag's evaluations cut";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("older than the field test_policy"), std::string::npos)
        << e.what();
  }
}

TEST(OldDefinitions, TheFirstDefinitionsReadWithTheirNewerFieldsAtZero) {
  const std::string bag = fixture("old_definitions_6d983e1.bag");
  const RunRecord run = read_run_record(bag);
  expect_old_fixture_run(run, false);
  EXPECT_EQ(run.warnings.size(), 4u) << ::testing::PrintToString(run.warnings);
  EXPECT_TRUE(mentions(run.warnings, "read as empty or 0: sim, gradient_steps"));
  EXPECT_TRUE(mentions(run.warnings,
                       "read as empty or 0: budget_unit, env_steps, gradient_steps, "
                       "test_policy, test_episodes"));
  EXPECT_TRUE(mentions(run.warnings,
                       "read as empty or 0: gradient_steps, simulator_seconds, acting_seconds, "
                       "updating_seconds, evaluating_seconds"));
}

TEST(OldDefinitions, ACutOldBagIsRecoveredByItsDefinitionsToo) {
  TempDir dir;
  const std::string cut = dir.file("cut.bag");
  test_support::copy_prefix(fixture("old_definitions_fbf4469.bag"), cut, 0.8);  // index lost
  const RunRecord run = read_run_record(cut);
  EXPECT_TRUE(run.recovered);
  expect_old_fixture_run(run, true);
  EXPECT_TRUE(mentions(run.warnings, "not in it, read as empty or 0: sim"));
}

/// A training bag whose first evaluation claims 2^31 returns (16 GiB of float64) in a message of
/// about 200 bytes: written whole, then the length prefix patched in the file. With
/// `record_length`, the message record's own data length is patched to it instead.
std::string hostile_bag(const TempDir& dir, std::uint32_t record_length = 0) {
  const std::string path = dir.file(record_length ? "hostile_record.bag" : "hostile.bag");
  ppos::Evaluation e = test_support::evaluation(1, 2500, 3.0);
  e.header.frame_id = std::string(130, 'x');
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    bag.setChunkThreshold(1024);
    bag.write(kRunInfoTopic, ros::Time(1, 0), test_support::run_info_message(forty_epochs()));
    bag.write(kEvaluationsTopic, ros::Time(2, 0), e);
    for (std::uint32_t epoch = 2; epoch <= 30; ++epoch) {
      bag.write(kEvaluationsTopic, ros::Time(2, 0), test_support::evaluation(epoch, 2500, 3.0));
    }
  }
  std::string bytes = test_support::read_file(path);
  std::vector<std::uint8_t> message(ros::serialization::serializationLength(e));
  ros::serialization::OStream stream(message.data(), static_cast<std::uint32_t>(message.size()));
  ros::serialization::serialize(stream, e);
  EXPECT_GT(message.size(), 190u);
  const auto at = bytes.find(std::string(message.begin(), message.end()));
  EXPECT_NE(at, std::string::npos);
  if (record_length == 0) {
    bytes[at + message.size() - 1] = static_cast<char>(0x80);  // returns: 0x80000000 elements
  } else {
    for (int k = 0; k < 4; ++k) {  // the record's data length, just before its data
      bytes[at - 4 + k] = static_cast<char>((record_length >> (8 * k)) & 0xFF);
    }
  }
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  return path;
}

TEST(HostileBag, AnEnormousMessageRecordIsRefusedBeforeItsBytesAreRead) {
  TempDir dir;
  const std::string bag = hostile_bag(dir, 0x7FFFFFFF);
  expect_read_error([&] { read_run_record(bag); }, bag,
                    "topic /ppos_trainer/evaluations: a message record claims 2147483647 bytes");
  // The recovery scan of the same bag cut short stops at that record: nothing before it is an
  // evaluation, so the bag has none.
  const std::string cut = dir.file("hostile_record_cut.bag");
  test_support::copy_prefix(bag, cut, 0.8);
  expect_read_error([&] { read_run_record(cut); }, cut, "no message on /ppos_trainer/evaluations");
}

TEST(HostileBag, AnEnormousArrayIsRefusedAtOnceNamingBagTopicAndField) {
  TempDir dir;
  const std::string bag = hostile_bag(dir);
  const std::string cut = dir.file("hostile_cut.bag");
  test_support::copy_prefix(bag, cut, 0.8);  // rosbag cannot open it: the recovery scan reads it
  for (const std::string& path : {bag, cut}) {
    const auto start = std::chrono::steady_clock::now();
    expect_read_error([&] { read_run_record(path); }, path,
                      "topic /ppos_trainer/evaluations, message 1 (ppos/Evaluation): field "
                      "returns (float64[]): 2147483648 element(s) need(s) 17179869184 bytes");
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 0.5)
        << path;
  }
  // Without allocating it: in a child whose address space is capped at 2 GiB the refusal is the
  // same (rosbag's instantiate() resized the vector first, and failed there with bad_alloc).
  EXPECT_EXIT(
      {
        struct rlimit limit;
        limit.rlim_cur = limit.rlim_max = std::size_t{1} << 31;
        setrlimit(RLIMIT_AS, &limit);
        for (const std::string& path : {bag, cut}) {
          try {
            read_run_record(path);
            std::exit(3);
          } catch (const BagReadError& e) {
            if (std::string(e.what()).find("field returns (float64[])") == std::string::npos) {
              std::exit(2);
            }
          } catch (...) {
            std::exit(4);
          }
        }
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "");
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
