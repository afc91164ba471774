// The node classes as nodelets: the same classes as the executables, so that one manager can
// host the simulator and the trainer and pass messages as shared pointers.

#include <nodelet/nodelet.h>

#include <memory>
#include <pluginlib/class_list_macros.hpp>
#include <thread>

#include "ppos/ros/loopback_guard.hpp"
#include "ppos/ros/node_main.hpp"
#include "ppos/ros/policy_node.hpp"
#include "ppos/ros/sim_node.hpp"
#include "ppos/ros/trainer_node.hpp"

namespace ppos::nodes {

/// `NodeArgs` follow the node handles into Node's constructor.
template <typename Node, auto... NodeArgs>
class NodeletOf : public nodelet::Nodelet {
 private:
  void onInit() override {
    shut_down_on_sigterm();  // the manager's process: its nodelets' shutdown paths run
    taskfile::install_task_file_loader();  // every `task` parameter may name a task file
    // The trainer waits for the simulator in its constructor: construct off the manager's
    // loading thread so that nodelets loaded into the same manager do not wait for each other.
    init_thread_ = std::thread([this] {
      try {
        // The manager's listeners: its XML-RPC server needs the preloaded loopback bind.
        require_loopback_listeners(getName());
        node_ = std::make_unique<Node>(getNodeHandle(), getPrivateNodeHandle(), NodeArgs...);
      } catch (const std::exception& e) {
        // As the executables exit: a node that cannot start ends the manager, and with it a
        // launch that requires the manager, instead of leaving the others waiting for it.
        NODELET_FATAL("%s; shutting the manager down", e.what());
        ros::requestShutdown();
      }
    });
  }

 public:
  ~NodeletOf() override {
    if (init_thread_.joinable()) init_thread_.join();
  }

 private:
  std::thread init_thread_;
  std::unique_ptr<Node> node_;
};

// In one manager the simulator's action callback runs in the publishing thread, and the
// trainer answers a simulator of its own process on its link's lockstep thread: the trainer's
// action publish steps the simulator right there, whose observation joins that same thread's
// queue, so the lockstep runs on one thread with no hand-off per step (SimulatorLink::connect()).
class SimNodelet : public NodeletOf<SimNode, LockstepThread::kDelivering> {};
class TrainerNodelet : public NodeletOf<TrainerNode, LockstepThread::kDelivering> {};
class PolicyNodelet : public NodeletOf<PolicyNode> {};

}  // namespace ppos::nodes

PLUGINLIB_EXPORT_CLASS(ppos::nodes::SimNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(ppos::nodes::TrainerNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(ppos::nodes::PolicyNodelet, nodelet::Nodelet)
