#include "ppos/ros/node_main.hpp"
#include "ppos/ros/policy_node.hpp"

int main(int argc, char** argv) {
  return ppos::nodes::run_node<ppos::nodes::PolicyNode>(argc, argv, "ppos_policy");
}
