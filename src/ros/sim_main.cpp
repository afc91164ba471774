#include "ppos/ros/node_main.hpp"
#include "ppos/ros/sim_node.hpp"

int main(int argc, char** argv) {
  return ppos::nodes::run_node<ppos::nodes::SimNode>(argc, argv, "ppos_sim",
                                                     ppos::nodes::LockstepThread::kDelivering);
}
