#pragma once
/// @file
/// One simulator as the trainer node talks to it: the service calls it makes to it (env_info
/// until it answers, reset) on a thread of the simulator's own, so that a simulator that never
/// answers stalls no other and none of the trainer's work; its observations, stamped in the
/// thread that delivers them (or, for a simulator in the same process, run on a lockstep
/// thread of the link's own); its actions publisher.

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "ppos/EnvAction.h"
#include "ppos/EnvInfo.h"
#include "ppos/EnvObservation.h"
#include "ppos/ros/immediate_callback_queue.hpp"

namespace ppos::nodes {

class SimulatorLink {
 public:
  /// Returns whether the simulator is taken (false: it is refused, and polled again).
  using InfoCallback = std::function<bool(SimulatorLink&, const EnvInfo::Response&)>;
  /// Called where the message is delivered (roscpp's network thread over TCPROS, the
  /// publishing thread within a process), with the steady time it arrived.
  using MessageCallback = std::function<void(
      SimulatorLink&, const ros::MessageEvent<const EnvObservation>&, std::int64_t received_ns)>;

  /// The simulator whose services are in namespace `ns` (resolved in `nh`), index `index` of
  /// the trainer's list.
  SimulatorLink(int index, const ros::NodeHandle& nh, const std::string& ns);
  /// Stops its thread (a call in progress returns when roscpp shuts down) and subscription.
  ~SimulatorLink();
  SimulatorLink(const SimulatorLink&) = delete;
  SimulatorLink& operator=(const SimulatorLink&) = delete;

  int index() const { return index_; }
  const std::string& ns() const { return ns_; }
  const std::string& info_service() const { return info_service_; }

  /// Calls its env_info at once and every second, on the link's thread, and `on_info` there
  /// with each answer, until `on_info` takes it.
  void poll_env_info(InfoCallback on_info);
  /// Advertises the actions and subscribes to the observations of the topics `info` names (an
  /// old simulator's: `actions` and `observations`); `on_message` takes every observation.
  ///
  /// `own_thread`: `on_message` runs on a thread of the link's own instead of where the
  /// message is delivered. For a simulator in the same process (nodelets of one manager) whose
  /// action callback runs where the actions are published (LockstepThread::kDelivering), the
  /// whole lockstep then runs on that one thread: the answer steps the simulator there, its
  /// observation joins the queue of the thread that is running, and the next step starts
  /// when the callback returns, with no thread woken per step. Delivered where it is
  /// published, the observation would instead go to another thread each step (a callback
  /// queue never runs a callback inside another), and waking it costs tens of microseconds on
  /// a virtual machine.
  void connect(const EnvInfo::Response& info, MessageCallback on_message, bool own_thread = false);
  /// The queue that runs the observation callback where messages are delivered (null before
  /// connect(), and with its own thread).
  ImmediateCallbackQueue* delivering_queue() const { return queue_.get(); }
  /// connect() gave the observations a thread of the link's own.
  bool own_thread() const { return lockstep_spinner_ != nullptr; }
  /// Pins the link's own lockstep thread to `cpu` (checked at once: throws
  /// std::invalid_argument for a CPU that is not available), from its next callback on; a
  /// failure then is logged. Throws std::logic_error without own_thread().
  void pin_own_thread(int cpu);
  const std::string& observations_topic() const { return obs_topic_; }
  void publish(const EnvAction::ConstPtr& actions) { action_pub_.publish(actions); }
  /// Asks for fresh episodes (its reset service), on the link's thread.
  void request_reset();
  /// True when nothing publishes its observations (it has ended, or never joined).
  bool gone() const { return sub_.getNumPublishers() == 0; }
  /// Unsubscribes: waits for a message callback in progress; none starts after.
  void shutdown();

  /// Its next step may update, evaluate or end the run (kept by the trainer).
  std::atomic<bool> long_step_next{false};
  /// Its messages handed to the trainer's spinner and not handled yet (kept by the trainer).
  std::atomic<int> deferred{0};

 private:
  int index_;
  ros::NodeHandle nh_;
  std::string ns_, info_service_, reset_service_, obs_topic_;
  ros::CallbackQueue client_queue_;  ///< its service calls
  ros::AsyncSpinner client_spinner_;
  ros::SteadyTimer poll_timer_;
  std::unique_ptr<ImmediateCallbackQueue> queue_;
  ros::CallbackQueue lockstep_queue_;                    ///< connect()'s own_thread
  std::unique_ptr<ros::AsyncSpinner> lockstep_spinner_;  ///< its one thread
  ros::Subscriber sub_;
  ros::Publisher action_pub_;
};

/// The trainer's simulators, a link each, polled for their env_info from the start: the first
/// that answers sets the run's task; each answer is kept until the run exists, then handed on.
class SimulatorLinks {
 public:
  using JoinCallback = SimulatorLink::InfoCallback;

  /// Links to the simulators of `namespaces` (resolved in `nh`), each polled at once.
  SimulatorLinks(const ros::NodeHandle& nh, const std::vector<std::string>& namespaces);

  /// Waits (while ros::ok(), with a warning every 5 s) for the first answer; returns its link.
  /// Throws std::runtime_error when roscpp shuts down first.
  SimulatorLink& wait_for_first();
  /// From now on each answer goes to `on_join` at once (on the simulator's thread; a simulator
  /// it refuses is polled again); calls it here for the answers that came before.
  void start_joining(JoinCallback on_join);
  const EnvInfo::Response& info(const SimulatorLink& sim) const;

  std::size_t size() const { return links_.size(); }
  SimulatorLink& operator[](std::size_t k) { return *links_[k]; }
  auto begin() const { return links_.begin(); }
  auto end() const { return links_.end(); }
  /// Ends every link's thread and subscription (first, in the trainer's destructor).
  void clear() { links_.clear(); }

 private:
  bool answered(SimulatorLink& sim, const EnvInfo::Response& info);

  std::mutex mutex_;  ///< guards answers_ and on_join_
  std::vector<std::unique_ptr<EnvInfo::Response>> answers_;
  JoinCallback on_join_;
  std::vector<std::unique_ptr<SimulatorLink>> links_;  ///< last: their threads stop first
};

}  // namespace ppos::nodes
