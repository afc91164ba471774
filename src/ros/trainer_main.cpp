#include "ppos/ros/node_main.hpp"
#include "ppos/ros/trainer_node.hpp"

int main(int argc, char** argv) {
  return ppos::nodes::run_node<ppos::nodes::TrainerNode>(argc, argv, "ppos_trainer",
                                                         ppos::nodes::LockstepThread::kDelivering);
}
