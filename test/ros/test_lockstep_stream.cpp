// LockstepStream without a roscore: the paired publisher only, each step answered once, and
// every way a stream restarts (new session, reset, gap, failure).

#include <gtest/gtest.h>

#include "ppos/ros/lockstep_stream.hpp"

namespace ppos::nodes {
namespace {

TEST(LockstepStream, FollowsOneSessionStepByStep) {
  LockstepStream stream("/ppos_sim");
  EXPECT_FALSE(stream.in_session());
  EXPECT_EQ(stream.classify("/ppos_sim", 7, 0, true), StreamMessage::kFirst);
  stream.answered(7, 0);
  EXPECT_EQ(stream.classify("/ppos_sim", 7, 1, false), StreamMessage::kNext);
  stream.answered(7, 1);
  EXPECT_EQ(stream.classify("/ppos_sim", 7, 2, false), StreamMessage::kNext);
  EXPECT_TRUE(stream.in_session());
  EXPECT_EQ(stream.session(), 7u);
  EXPECT_EQ(stream.last_step(), 1u);
  EXPECT_EQ(stream.refused_foreign(), 0u);
}

TEST(LockstepStream, IgnoresRepublishedStepsAlreadyAnswered) {
  LockstepStream stream;
  stream.answered(7, 5);
  EXPECT_EQ(stream.classify("/any", 7, 5, false), StreamMessage::kAnswered);
  EXPECT_EQ(stream.classify("/any", 7, 3, false), StreamMessage::kAnswered);
  EXPECT_EQ(stream.classify("/any", 7, 0, true), StreamMessage::kAnswered);  // its reset again
}

TEST(LockstepStream, RestartsOnANewSessionAResetOrAGap) {
  LockstepStream stream;
  stream.answered(7, 5);
  EXPECT_EQ(stream.classify("/s", 8, 0, true), StreamMessage::kNewSession);
  EXPECT_EQ(stream.classify("/s", 8, 9, false), StreamMessage::kNewSession);
  EXPECT_EQ(stream.classify("/s", 7, 6, true), StreamMessage::kReset);
  EXPECT_EQ(stream.classify("/s", 7, 8, false), StreamMessage::kGap);
  for (StreamMessage m : {StreamMessage::kFirst, StreamMessage::kNewSession, StreamMessage::kReset,
                          StreamMessage::kGap}) {
    EXPECT_TRUE(starts_stream(m));
  }
  for (StreamMessage m :
       {StreamMessage::kNext, StreamMessage::kAnswered, StreamMessage::kForeign}) {
    EXPECT_FALSE(starts_stream(m));
  }
  // Classifying changes nothing: the stream is still at step 5 of session 7.
  EXPECT_EQ(stream.classify("/s", 7, 6, false), StreamMessage::kNext);
}

TEST(LockstepStream, AfterAFailureTheNextMessageStartsAgain) {
  LockstepStream stream;
  stream.answered(7, 5);
  stream.lose();
  EXPECT_EQ(stream.classify("/s", 7, 6, false), StreamMessage::kFirst);
  EXPECT_EQ(stream.classify("/s", 7, 5, false), StreamMessage::kFirst);
}

TEST(LockstepStream, RefusesAndCountsOtherPublishers) {
  LockstepStream stream("/ppos_sim");
  stream.answered(7, 5);
  // A valid next step, or a new session, from another node: refused, the stream unchanged.
  EXPECT_EQ(stream.classify("/rogue", 7, 6, false), StreamMessage::kForeign);
  EXPECT_EQ(stream.classify("/rogue", 9, 0, true), StreamMessage::kForeign);
  EXPECT_EQ(stream.classify("", 7, 6, false), StreamMessage::kForeign);
  EXPECT_EQ(stream.refused_foreign(), 3u);
  EXPECT_EQ(stream.classify("/ppos_sim", 7, 6, false), StreamMessage::kNext);
  // Unpaired, any publisher is the simulator.
  stream.set_publisher("");
  EXPECT_EQ(stream.classify("/rogue", 7, 6, false), StreamMessage::kNext);
  EXPECT_EQ(stream.refused_foreign(), 3u);
}

TEST(LockstepStream, AcceptsOnlyThePairedPublisherAndCountsTheOthers) {
  LockstepStream stream("/ppos_sim");
  EXPECT_TRUE(stream.accepts("/ppos_sim"));
  EXPECT_FALSE(stream.accepts("/rogue"));
  EXPECT_FALSE(stream.accepts(""));
  EXPECT_EQ(stream.refused_foreign(), 2u);
  EXPECT_FALSE(stream.in_session());  // the session is not touched
  stream.set_publisher("");
  EXPECT_TRUE(stream.accepts("/rogue"));
  EXPECT_EQ(stream.refused_foreign(), 2u);
}

}  // namespace
}  // namespace ppos::nodes

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
