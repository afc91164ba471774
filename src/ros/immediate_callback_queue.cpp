#include "ppos/ros/immediate_callback_queue.hpp"

#include <ros/console.h>

#include <stdexcept>
#include <utility>

#include "ppos/envs/thread_affinity.hpp"

namespace ppos::nodes {

namespace {
// Depth of ImmediateCallbackQueue callbacks running on this thread.
thread_local int running_depth = 0;
}  // namespace

ImmediateCallbackQueue::ImmediateCallbackQueue(ros::CallbackQueueInterface* fallback,
                                               std::function<bool()> divert)
    : fallback_(fallback), divert_(std::move(divert)) {
  if (fallback_ == nullptr) throw std::invalid_argument("ImmediateCallbackQueue: fallback is null");
}

bool ImmediateCallbackQueue::running_here() {
  return running_depth > 0;
}

void ImmediateCallbackQueue::pin_delivering_thread(int cpu) {
  envs::require_available_cpu(cpu);
  pin_cpu_ = cpu;
}

void ImmediateCallbackQueue::addCallback(const ros::CallbackInterfacePtr& callback,
                                         uint64_t owner_id) {
  if (running_depth == 0 && !(divert_ && divert_()) && callback->ready()) {
    const int cpu = pin_cpu_.exchange(-1);
    if (cpu >= 0) {
      try {
        envs::pin_current_thread(cpu);
        ROS_INFO("pinned the lockstep thread to CPU %d", cpu);
      } catch (const std::exception& e) {
        ROS_ERROR("could not pin the lockstep thread: %s", e.what());
      }
    }
    ++running_depth;
    ros::CallbackInterface::CallResult result;
    try {
      result = callback->call();
    } catch (...) {
      --running_depth;
      throw;
    }
    --running_depth;
    if (result != ros::CallbackInterface::TryAgain) {
      ++ran_here_;
      return;
    }
  }
  ++diverted_;
  fallback_->addCallback(callback, owner_id);
}

void ImmediateCallbackQueue::removeByID(uint64_t owner_id) {
  // Nothing is held here; diverted callbacks wait in the fallback queue.
  fallback_->removeByID(owner_id);
}

}  // namespace ppos::nodes
