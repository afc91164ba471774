// LockstepStream without a roscore: the paired publisher only, each step answered once, and
// every way a stream restarts (new session, reset, gap, failure).

#include <gtest/gtest.h>

#include "ppos/training/lockstep_stream.hpp"

namespace ppos::training {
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

// A copy of the step answered last asks for the answer again only when it arrived after the
// answer went out: copies published while the answer was on its way (or while a long step
// held it back) are late, and a second answer would be refused by the simulator as stale.
TEST(LockstepStream, WantsAResendOnlyForACopyOfTheLastStepReceivedAfterItsAnswer) {
  LockstepStream stream;
  EXPECT_FALSE(stream.resend_wanted(7, 0, 100));  // nothing answered yet
  stream.answered(7, 4, /*sent_ns=*/1000);
  EXPECT_EQ(stream.classify("/s", 7, 4, false), StreamMessage::kAnswered);
  EXPECT_FALSE(stream.resend_wanted(7, 4, 999));   // received before the answer was sent
  EXPECT_FALSE(stream.resend_wanted(7, 4, 1000));  // received as it was sent
  EXPECT_TRUE(stream.resend_wanted(7, 4, 1001));   // received after: the answer was lost
  EXPECT_FALSE(stream.resend_wanted(7, 3, 5000));  // an older step: a late copy
  EXPECT_FALSE(stream.resend_wanted(8, 4, 5000));  // another session
  stream.lose();
  EXPECT_FALSE(stream.resend_wanted(7, 4, 5000));  // no stream to answer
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
}  // namespace ppos::training

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
