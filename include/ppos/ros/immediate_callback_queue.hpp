#pragma once
/// @file
/// A callback queue that runs a subscription's callbacks in the thread that delivers the
/// message, as soon as it is delivered, instead of queueing them for a spinner thread: over
/// TCPROS that is roscpp's network thread, right after it has read the message; within a
/// process (nodelets) it is the thread that published.
///
/// Why: over TCPROS a queued callback costs two thread wake-ups per message (the network
/// thread reads, the spinner runs the callback), and a publish made from a spinner thread
/// wakes the network thread once more to write. In lockstep every step pays that twice, and
/// on a virtual machine each wake-up of an idle vCPU costs tens of microseconds, as much as
/// stepping the environments. Run where it is delivered, the callback reads, computes and
/// publishes without waking anything; the write goes out as the network thread returns.
///
/// The price is that the delivering thread does nothing else while the callback runs.
/// Callbacks must therefore be short and must never wait on ROS (a service call or
/// ros::shutdown() from the network thread would deadlock: their answers are read by that
/// same thread). Long ones are diverted, by a predicate asked at each delivery, to an
/// ordinary queue.

#include <ros/callback_queue_interface.h>

#include <atomic>
#include <cstdint>
#include <functional>

namespace ppos::nodes {

/// Where a node runs the callback of its lockstep subscription.
enum class LockstepThread {
  kSpinner,     ///< the node handle's callback queue (in a nodelet: the manager's threads)
  kDelivering,  ///< the delivering thread, through ImmediateCallbackQueue (executables and
                ///< the package's nodelets)
};

/// Runs callbacks inside addCallback() (roscpp's network thread for a TCPROS subscription, the
/// publishing thread for an intraprocess one), and hands them to `fallback` when:
/// - `divert()` returns true (the callback would take long);
/// - the callback answers TryAgain (another thread is running the same subscription);
/// - addCallback() is reached from inside a callback this queue is running (an intraprocess
///   publish from that callback), so that chains of callbacks never recurse.
class ImmediateCallbackQueue : public ros::CallbackQueueInterface {
 public:
  /// `fallback` must outlive this queue; `divert` may be empty (never divert). `divert` is
  /// called in the network thread and must be cheap and thread-safe.
  explicit ImmediateCallbackQueue(ros::CallbackQueueInterface* fallback,
                                  std::function<bool()> divert = {});

  /// Pins the thread that runs the callbacks here (over TCPROS, roscpp's network thread) to
  /// `cpu` at the next delivery: with the peer node's network thread on the same CPU, a lockstep
  /// message costs a context switch instead of waking another CPU. Throws std::invalid_argument if
  /// the process may not use `cpu`.
  void pin_delivering_thread(int cpu);

  void addCallback(const ros::CallbackInterfacePtr& callback, uint64_t owner_id) override;
  void removeByID(uint64_t owner_id) override;

  /// True inside a callback that an ImmediateCallbackQueue runs (in the delivering thread).
  static bool running_here();

  /// Callbacks run here / handed to the fallback queue so far (for tests and diagnostics).
  std::uint64_t ran_here() const { return ran_here_.load(std::memory_order_relaxed); }
  std::uint64_t diverted() const { return diverted_.load(std::memory_order_relaxed); }

 private:
  ros::CallbackQueueInterface* fallback_;
  std::function<bool()> divert_;
  std::atomic<int> pin_cpu_{-1};  ///< CPU to pin the delivering thread to at its next run
  std::atomic<std::uint64_t> ran_here_{0};
  std::atomic<std::uint64_t> diverted_{0};
};

/// A function to run once on a callback queue: posts work from the network thread to a
/// spinner (a service call, for instance, which must not be made in the network thread).
class DeferredCall : public ros::CallbackInterface {
 public:
  explicit DeferredCall(std::function<void()> fn) : fn_(std::move(fn)) {}
  CallResult call() override {
    fn_();
    return Success;
  }

 private:
  std::function<void()> fn_;
};

}  // namespace ppos::nodes
