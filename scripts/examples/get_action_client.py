#!/usr/bin/python3
"""A rospy client of the policy: asks /ppos_trainer/get_action (or another service, the first
argument) for the action of an observation, and prints it.

    rosrun ppos get_action_client.py /ppos_policy/get_action 0 0 0 0
"""

import sys

import rospy
from ppos.srv import EnvInfo, GetAction


def main(argv):
    service = argv[1] if len(argv) > 1 else "/ppos_trainer/get_action"
    rospy.wait_for_service(service, timeout=30)
    get_action = rospy.ServiceProxy(service, GetAction)
    if len(argv) > 2:
        observation = [float(x) for x in argv[2:]]
    else:  # zeros of the size the node expects (its env_info)
        info = rospy.ServiceProxy(service.rsplit("/", 1)[0] + "/env_info", EnvInfo)()
        observation = [0.0] * info.obs_dim
    answer = get_action(observation=observation)
    if not answer.success:
        print("refused: %s" % answer.message, file=sys.stderr)
        return 1
    print(" ".join("%.6g" % a for a in answer.action))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
