#pragma once
/// @file
/// Ending a node whose work is done so that its launch ends too, as a success.
///
/// roslaunch ends on its own only when a required node dies, which it announces as "REQUIRED
/// process [...] has died!" whatever the exit status, or, on a master it did not start, once
/// every process has ended. A launch that started its own master (`roslaunch ppos
/// train.launch` from a plain shell) keeps the master and rosout running and never ends. So a
/// node that has finished asks the roslaunch that started it to stop, as Ctrl-C does: roslaunch
/// then stops every process of the launch, this one included, and exits 0 without the banner;
/// the required nodes stay required for failures.

namespace ppos::nodes {

/// True when this process was started by roslaunch (its parent process is a `roslaunch`, not
/// a remote `roslaunch --child`).
bool started_by_roslaunch();

/// Ends this node and, when roslaunch started it, the launch: SIGINT to roslaunch, which stops
/// this node in turn (its shutdown path runs as on Ctrl-C); otherwise, or when roslaunch has
/// not stopped it within `grace_seconds`, ros::requestShutdown(). Returns at once (a thread
/// keeps the time).
void end_launch_or_node(double grace_seconds = 20.0);

}  // namespace ppos::nodes
