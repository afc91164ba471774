#!/usr/bin/python3
"""Writes the old-definition fixture bags of test_bag_reader.cpp (OldDefinitions tests).

Each bag is a short training run (run_info, 3 updates, 4 training episodes, 2 evaluations)
recorded with the message definitions ppos had at one past commit, exactly as that ppos's
recorder wrote them: genmsg computes the full text and md5 of the old .msg files (taken from
git), genpy generates Python classes from that text, and rosbag writes their messages, so each
connection header carries the old md5sum and message_definition.

  old_definitions_fbf4469.bag   Episode before 'string sim' (0b23f4d^ = fbf4469): every other
                                message as today
  old_definitions_6d983e1.bag   the first definitions (6d983e1): no gradient_steps anywhere,
                                RunInfo without budget_unit/env_steps/gradient_steps, UpdateStats
                                without the time breakdown

Run from the repository (python3-rosbag, python3-genmsg, python3-genpy, git):
  /usr/bin/python3 test/analysis/data/make_old_definition_bags.py
The values are those test_bag_reader.cpp expects; change both together.
"""
import io
import os
import subprocess
import sys

import genmsg
import genmsg.gentools
import genmsg.msg_loader
import genpy
import genpy.dynamic
import rosbag

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
STD_MSGS = "/usr/share/std_msgs/msg"
TYPES = ["RunInfo", "UpdateStats", "Episode", "Evaluation"]


def old_classes(commit):
    """Python classes of the ppos messages as defined at `commit`."""
    context = genmsg.msg_loader.MsgContext.create_default()
    search = {"std_msgs": [STD_MSGS]}
    classes = {}
    for name in TYPES:
        text = subprocess.check_output(
            ["git", "-C", ROOT, "show", "%s:msg/%s.msg" % (commit, name)], text=True)
        spec = genmsg.msg_loader.load_msg_from_string(context, text, "ppos/" + name)
        genmsg.msg_loader.load_depends(context, spec, search)
        full_text = genmsg.gentools.compute_full_text(context, spec)
        cls = genpy.dynamic.generate_dynamic("ppos/" + name, full_text)["ppos/" + name]
        assert cls._md5sum == genmsg.gentools.compute_md5(context, spec)
        classes[name] = cls
    return classes


def setting(message, **fields):
    """Sets the fields the old definition has; the others are left out (they did not exist)."""
    for key, value in fields.items():
        if key in message.__slots__:
            setattr(message, key, value)
    return message


def write_bag(path, commit):
    c = old_classes(commit)
    with rosbag.Bag(path, "w") as bag:
        t = genpy.Time(1, 0)
        bag.write("/ppos_trainer/run_info", setting(
            c["RunInfo"](), task="HalfCheetah", method="ppos", alpha=0.3, alpha_setting="0.3",
            eps=0.2, seed=11, total_steps=7500, budget_unit="env_steps", obs_dim=17, act_dim=6,
            num_envs=8, ppos_version="old", config="method = ppos"), t)
        # Episodes end at 1000 and 2000 (before update 1 at 2500), 4500 (update 2 at 5000) and
        # 7000 (update 3 at 7500): training returns per update 15 (2 episodes), 45 and 70.
        episodes = [(1000, 10.0), (2000, 20.0), (4500, 45.0), (7000, 70.0)]
        for k, (steps, ret) in enumerate(episodes):
            bag.write("/ppos_trainer/episodes", setting(
                c["Episode"](), env=k, episode_return=ret, length=1000, terminated=False,
                env_steps=steps, gradient_steps=steps // 100,
                reward_term_names=["forward", "ctrl_cost"], reward_terms=[ret + 1.0, -1.0],
                mean_entropy=8.5), genpy.Time(2 + k, 0))
        for u in range(1, 4):
            bag.write("/ppos_trainer/updates", setting(
                c["UpdateStats"](), update=u, env_steps=2500 * u, gradient_steps=40 * u,
                samples=2500, minibatches=40, entropy=8.5 - 0.1 * u, clip_fraction=0.05 * u,
                max_ratio_deviation=0.3 + 0.1 * u, learning_rate=3e-4), genpy.Time(10 + u, 0))
        for epoch, ret in [(1, 100.0), (2, 250.5)]:
            bag.write("/ppos_trainer/evaluations", setting(
                c["Evaluation"](), epoch=epoch, env_steps=3750 * epoch,
                gradient_steps=60 * epoch, episodes=2, mean_return=ret, std_return=1.5,
                mean_length=1000.0, returns=[ret - 1.5, ret + 1.5]), genpy.Time(20 + epoch, 0))


if __name__ == "__main__":
    for commit in ["fbf4469", "6d983e1"]:
        out = os.path.join(HERE, "old_definitions_%s.bag" % commit)
        write_bag(out, commit)
        print("wrote", out, os.path.getsize(out), "bytes")
