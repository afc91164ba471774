#pragma once
// Helpers shared by the rostest suites: waiting on conditions while callbacks are served.

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <functional>

namespace ppos::test {

/// Spins the global queue until `done()` or `timeout` seconds of wall time; returns done().
inline bool spin_until(const std::function<bool()>& done, double timeout) {
  const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
  while (ros::ok() && !done() && ros::WallTime::now() < end) {
    ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.01));
  }
  return done();
}

/// Waits until `pub` has at least one subscriber (so that nothing published is lost).
template <typename Publisher>
bool wait_for_subscriber(const Publisher& pub, double timeout) {
  return spin_until([&] { return pub.getNumSubscribers() > 0; }, timeout);
}

}  // namespace ppos::test
