#include "ppos/ros/network_thread_queue.hpp"

#include <stdexcept>
#include <utility>

namespace ppos::nodes {

namespace {
// Depth of NetworkThreadQueue callbacks running on this thread.
thread_local int running_depth = 0;
}  // namespace

NetworkThreadQueue::NetworkThreadQueue(ros::CallbackQueueInterface* fallback,
                                       std::function<bool()> divert)
    : fallback_(fallback), divert_(std::move(divert)) {
  if (fallback_ == nullptr) throw std::invalid_argument("NetworkThreadQueue: fallback is null");
}

void NetworkThreadQueue::addCallback(const ros::CallbackInterfacePtr& callback, uint64_t owner_id) {
  if (running_depth == 0 && !(divert_ && divert_()) && callback->ready()) {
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

void NetworkThreadQueue::removeByID(uint64_t owner_id) {
  // Nothing is held here; diverted callbacks wait in the fallback queue.
  fallback_->removeByID(owner_id);
}

}  // namespace ppos::nodes
