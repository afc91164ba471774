// ImmediateCallbackQueue without a roscore: callbacks run where addCallback() is called, or go to
// the fallback queue when they must.

#include <gtest/gtest.h>
#include <ros/callback_queue.h>

#include <functional>
#include <stdexcept>
#include <thread>

#include "ppos/ros/immediate_callback_queue.hpp"

using ppos::nodes::ImmediateCallbackQueue;

namespace {

/// Counts its calls, remembers the thread, and answers what it is told.
class Probe : public ros::CallbackInterface {
 public:
  explicit Probe(std::function<void()> body = {}, CallResult result = Success, bool ready = true)
      : body_(std::move(body)), result_(result), ready_(ready) {}
  CallResult call() override {
    ++calls;
    thread = std::this_thread::get_id();
    if (body_) body_();
    return result_;
  }
  bool ready() override { return ready_; }

  int calls = 0;
  std::thread::id thread;

 private:
  std::function<void()> body_;
  CallResult result_;
  bool ready_;
};

}  // namespace

TEST(ImmediateCallbackQueue, RunsCallbacksAtOnceInTheDeliveringThread) {
  ros::CallbackQueue fallback;
  ImmediateCallbackQueue queue(&fallback);
  auto probe = boost::make_shared<Probe>();
  queue.addCallback(probe, 1);
  EXPECT_EQ(probe->calls, 1);  // before addCallback returned
  EXPECT_EQ(probe->thread, std::this_thread::get_id());
  EXPECT_TRUE(fallback.isEmpty());
  EXPECT_EQ(queue.ran_here(), 1u);
  EXPECT_EQ(queue.diverted(), 0u);
}

TEST(ImmediateCallbackQueue, RunningHereIsTrueOnlyInsideItsCallbacks) {
  ros::CallbackQueue fallback;
  bool divert = false;
  ImmediateCallbackQueue queue(&fallback, [&] { return divert; });
  EXPECT_FALSE(ImmediateCallbackQueue::running_here());
  bool inside = false;
  queue.addCallback(
      boost::make_shared<Probe>([&] { inside = ImmediateCallbackQueue::running_here(); }), 1);
  EXPECT_TRUE(inside);
  EXPECT_FALSE(ImmediateCallbackQueue::running_here());
  // Diverted, the callback runs in the spinner of the fallback: not "here".
  divert = true;
  inside = true;
  queue.addCallback(
      boost::make_shared<Probe>([&] { inside = ImmediateCallbackQueue::running_here(); }), 1);
  fallback.callAvailable();
  EXPECT_FALSE(inside);
}

TEST(ImmediateCallbackQueue, DivertsToTheFallbackWhenThePredicateSaysSo) {
  ros::CallbackQueue fallback;
  bool divert = true;
  ImmediateCallbackQueue queue(&fallback, [&] { return divert; });
  auto probe = boost::make_shared<Probe>();
  queue.addCallback(probe, 1);
  EXPECT_EQ(probe->calls, 0);
  EXPECT_FALSE(fallback.isEmpty());
  std::thread spinner([&] { fallback.callAvailable(); });
  spinner.join();
  EXPECT_EQ(probe->calls, 1);
  EXPECT_NE(probe->thread, std::this_thread::get_id());  // ran on the spinner
  divert = false;
  queue.addCallback(probe, 1);
  EXPECT_EQ(probe->calls, 2);
  EXPECT_EQ(queue.diverted(), 1u);
  EXPECT_EQ(queue.ran_here(), 1u);
}

TEST(ImmediateCallbackQueue, HandsOnCallbacksThatAreNotReadyOrAskToTryAgain) {
  ros::CallbackQueue fallback;
  ImmediateCallbackQueue queue(&fallback);
  auto busy = boost::make_shared<Probe>(std::function<void()>{}, ros::CallbackInterface::TryAgain);
  queue.addCallback(busy, 1);
  EXPECT_EQ(busy->calls, 1);
  EXPECT_FALSE(fallback.isEmpty());  // queued to be tried again
  auto not_ready =
      boost::make_shared<Probe>(std::function<void()>{}, ros::CallbackInterface::Success, false);
  queue.addCallback(not_ready, 2);
  EXPECT_EQ(not_ready->calls, 0);
  EXPECT_EQ(queue.diverted(), 2u);
  EXPECT_EQ(queue.ran_here(), 0u);
}

TEST(ImmediateCallbackQueue, NeverRecursesIntoItself) {
  // A callback that publishes intraprocess reaches addCallback() again on the same thread: the
  // inner callback must wait for the fallback, or lockstep chains would recurse without end.
  ros::CallbackQueue fallback;
  ImmediateCallbackQueue queue(&fallback);
  auto inner = boost::make_shared<Probe>();
  auto outer = boost::make_shared<Probe>([&] { queue.addCallback(inner, 2); });
  queue.addCallback(outer, 1);
  EXPECT_EQ(outer->calls, 1);
  EXPECT_EQ(inner->calls, 0);
  fallback.callAvailable();
  EXPECT_EQ(inner->calls, 1);
  // Once the outer callback has returned, callbacks run here again.
  queue.addCallback(inner, 2);
  EXPECT_EQ(inner->calls, 2);
}

TEST(ImmediateCallbackQueue, AnExceptionLeavesTheQueueUsable) {
  ros::CallbackQueue fallback;
  ImmediateCallbackQueue queue(&fallback);
  auto thrower = boost::make_shared<Probe>([] { throw std::runtime_error("boom"); });
  EXPECT_THROW(queue.addCallback(thrower, 1), std::runtime_error);
  auto probe = boost::make_shared<Probe>();
  queue.addCallback(probe, 2);
  EXPECT_EQ(probe->calls, 1);  // not mistaken for a recursive delivery
}

TEST(ImmediateCallbackQueue, RemoveByIdDropsDivertedCallbacksOfThatOwner) {
  ros::CallbackQueue fallback;
  ImmediateCallbackQueue queue(&fallback, [] { return true; });
  auto mine = boost::make_shared<Probe>();
  auto other = boost::make_shared<Probe>();
  queue.addCallback(mine, 7);
  queue.addCallback(other, 8);
  queue.removeByID(7);
  fallback.callAvailable();
  EXPECT_EQ(mine->calls, 0);
  EXPECT_EQ(other->calls, 1);
}

TEST(ImmediateCallbackQueue, RefusesANullFallback) {
  EXPECT_THROW(ImmediateCallbackQueue(nullptr), std::invalid_argument);
}

TEST(DeferredCall, RunsItsFunctionOnTheQueueThatCallsIt) {
  ros::CallbackQueue queue;
  int runs = 0;
  queue.addCallback(boost::make_shared<ppos::nodes::DeferredCall>([&] { ++runs; }), 1);
  EXPECT_EQ(runs, 0);
  queue.callAvailable();
  EXPECT_EQ(runs, 1);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
