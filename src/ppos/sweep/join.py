"""A resumed cell's bag in one piece: ppos_train --resume writes a new bag from its checkpoint
on, so when the cell ends, the attempts' bags are joined into run.bag. From each attempt the
messages up to the step the next attempt started from (what came after was trained again from
the checkpoint), then the last attempt whole, with the first attempt's run_info. Where each
attempt started is read from its own bag: the latched /ppos_trainer/run_info, whose env_steps
is the environment step count the attempt started from (msg/RunInfo.msg).

Each attempt's bag is moved to CELL/parts/attemptI.bag (or .bag.active, cut by a kill) when the
next attempt starts; the last attempt's stays in place (and is copied to parts/). The progress
file needs no joining: a resumed ppos_train keeps its rows up to the checkpoint and appends.
"""

import os
import shutil

from ppos.sweep.cells import remove
from ppos.sweep.grid import GridError

RUN_INFO = "/run_info"
BAG_SUFFIXES = (".bag", ".bag.active")


def part_path(files, attempt, suffix):
    """parts/attemptI<suffix>: what attempt I recorded, moved aside when attempt I+1 started."""
    return os.path.join(files.parts, "attempt%d%s" % (attempt, suffix))


def set_aside(files, attempt):
    """Before attempt attempt+1 resumes: the bag of attempt `attempt` (the newer of run.bag and
    run.bag.active: a cut run leaves the .active) goes to parts/. Moved, not copied, so that a
    part belongs to one attempt only. Returns the part's path, None when there was no bag."""
    bags = [p for p in (files.bag, files.bag + ".active") if os.path.isfile(p)]
    if not bags:
        return None
    os.makedirs(files.parts, exist_ok=True)
    latest = max(bags, key=os.path.getmtime)
    target = part_path(files, attempt, BAG_SUFFIXES[1] if latest.endswith(".active")
                       else BAG_SUFFIXES[0])
    os.replace(latest, target)
    for older in bags:
        # A bag older than the newest one is an earlier attempt's, already among the parts.
        if older != latest:
            remove(older)
    return target


def readable_bag(path):
    """A rosbag.Bag for reading; a cut bag (BAG.active of a killed run) is reindexed on a copy,
    returned too so that the caller removes it."""
    import rosbag
    try:
        return rosbag.Bag(path), None
    except rosbag.ROSBagException:
        copy = path + ".reindexed"
        shutil.copy2(path, copy)
        bag = rosbag.Bag(copy, "a", allow_unindexed=True)
        try:
            for _ in bag.reindex():
                pass
        finally:
            bag.close()
        return rosbag.Bag(copy), copy


def _is_run_info(topic, *_):
    return topic.endswith(RUN_INFO)


def start_step(path):
    """The env_steps of a bag's run_info: where its attempt started (0 for a fresh start)."""
    bag, copy = readable_bag(path)
    try:
        for _, msg, _ in bag.read_messages(connection_filter=_is_run_info):
            return int(msg.env_steps)
    finally:
        bag.close()
        if copy:
            remove(copy)
    raise GridError("%s has no %s message" % (path, RUN_INFO))


def first_attempt_to_join(attempts):
    """The last fresh start: what came before it (a run from nothing again, after a lost or
    corrupt checkpoint) is not part of this record."""
    fresh = [i for i, a in enumerate(attempts) if not a.get("resume")]
    return fresh[-1] if fresh else 0


def join_resumed(files, attempts):
    """Joins the bags of a resumed cell that has just ended into run.bag; what was joined, as a
    line for the log. An earlier part that cannot be read or has no run_info (a run killed right
    after it started) is left out: it recorded nothing usable."""
    last = len(attempts) - 1
    notes = []
    parts = []   # (bag, the step its attempt started from)
    for i in range(first_attempt_to_join(attempts), last):
        bag = next((part_path(files, i, s) for s in BAG_SUFFIXES
                    if os.path.isfile(part_path(files, i, s))), None)
        if bag is None:
            continue
        try:
            parts.append((bag, start_step(bag)))
        except Exception as e:  # rosbag's errors have no common base class
            notes.append("%s left out (%s)" % (os.path.basename(bag), e))
    if not parts:
        return "%s: no earlier part to join%s" % (files.bag, "".join("; " + n for n in notes))
    final_bag = part_path(files, last, ".bag")
    shutil.copy2(files.bag, final_bag)
    parts.append((final_bag, start_step(files.bag)))
    uppers = [start for _, start in parts[1:]] + [None]
    return "; ".join([join_bags([(bag, upper) for (bag, _), upper in zip(parts, uppers)],
                                files.bag)] + notes)


def join_bags(parts, target):
    """[(bag, upper step or None)] into `target`: every message of each part up to its upper
    step (a message without env_steps is kept), run_info from the first part only."""
    import rosbag
    joining = target + ".joining"
    counts = []
    with rosbag.Bag(joining, "w") as out:
        for k, (path, upper) in enumerate(parts):
            bag, copy = readable_bag(path)
            kept = 0
            try:
                for topic, msg, t, header in bag.read_messages(return_connection_header=True):
                    if k > 0 and topic.endswith(RUN_INFO):
                        continue
                    if upper is not None and getattr(msg, "env_steps", 0) > upper:
                        continue
                    out.write(topic, msg, t, connection_header=header)
                    kept += 1
            finally:
                bag.close()
                if copy:
                    remove(copy)
            counts.append("%s: %d messages%s" % (os.path.basename(path), kept,
                                                 "" if upper is None else " up to step %d" % upper))
    os.replace(joining, target)
    return "joined the attempts' bags into %s (%s)" % (target, "; ".join(counts))
