#!/usr/bin/python3
"""A rospy subscriber of the training's stream: prints every finished training episode and every
evaluation as they come.

    rosrun ppos episode_listener.py            # /ppos_trainer/episodes and .../evaluations
"""

import rospy
from ppos.msg import Episode, Evaluation


def on_episode(e):
    print("episode  %8d steps  return %9.2f  length %4d  %s" % (
        e.env_steps, e.episode_return, e.length, "terminated" if e.terminated else "time limit"))


def on_evaluation(e):
    print("epoch %3d %8d steps  test return %9.2f +- %.2f over %d episodes" % (
        e.epoch, e.env_steps, e.mean_return, e.std_return, e.episodes))


if __name__ == "__main__":
    rospy.init_node("episode_listener", anonymous=True)
    trainer = rospy.get_param("~trainer", "/ppos_trainer")
    rospy.Subscriber(trainer + "/episodes", Episode, on_episode, queue_size=100)
    rospy.Subscriber(trainer + "/evaluations", Evaluation, on_evaluation, queue_size=10)
    rospy.spin()
