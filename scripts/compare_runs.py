#!/usr/bin/python3
"""Compares two training runs message by message, ignoring what says when rather than what.

    scripts/compare_runs.py REFERENCE.bag CANDIDATE.bag [--checkpoints A.ckpt B.ckpt]
                            [--progress A.csv B.csv] [--allow-new-fields]

Bags (run bags or episode bags) are read with the rosbag API; every topic must hold the same
number of messages, and message i of a topic in one bag must equal message i of that topic in
the other in every field but the wall-clock ones: header stamps, steps_per_second and every
*_seconds field (UpdateStats), ppos_version (RunInfo). Floats are compared as bits (repr), so
"equal" means bit-identical. Connection headers are compared too (callerid, latching, type),
md5sum and message_definition only when --allow-new-fields is not given (a missing `latching`
counts as "0", as rosbag record writes it for a topic that is not latched). With
--allow-new-fields a field present in the candidate's messages only (a field added to a
message definition) is reported and skipped; a field missing from the candidate is a
difference either way.

Checkpoints are compared byte for byte; progress CSVs row by row without their wall-clock
columns (steps_per_second, *_seconds) and the ppos_version line.

Prints one line per compared file and `IDENTICAL` or `DIFFERENT` at the end; exit status 0 when
everything compared is identical, 1 otherwise, 2 on bad usage.
"""

import argparse
import csv
import hashlib
import sys

IGNORED_FIELDS = {"stamp", "steps_per_second", "ppos_version"}


def ignored(name):
    return name in IGNORED_FIELDS or name.endswith("_seconds")


def flatten(value, prefix, out, extra, reference_slots=None):
    """Flattens a genpy message into {path: repr} (ignored fields left out)."""
    slots = getattr(value, "__slots__", None)
    if slots is None:
        if isinstance(value, (list, tuple)):
            out[prefix + ".len"] = repr(len(value))
            for i, item in enumerate(value):
                flatten(item, "%s[%d]" % (prefix, i), out, extra)
        elif isinstance(value, bytes):
            out[prefix] = value.hex()
        else:
            out[prefix] = repr(value)
        return
    for name in slots:
        if ignored(name):
            continue
        flatten(getattr(value, name), prefix + "." + name if prefix else name, out, extra)


def read_bag(path):
    import rosbag  # noqa: E402 (only needed for bags)

    topics = {}
    headers = {}
    with rosbag.Bag(path) as bag:
        for conn in bag._connections.values():
            h = dict(conn.header)
            headers.setdefault(conn.topic, h)
        for topic, msg, _ in bag.read_messages():
            topics.setdefault(topic, []).append(msg)
    return topics, headers


def compare_bags(a, b, allow_new_fields):
    ta, ha = read_bag(a)
    tb, hb = read_bag(b)
    problems = []
    notes = []
    if sorted(ta) != sorted(tb):
        problems.append("topics differ: %s vs %s" % (sorted(ta), sorted(tb)))
    for topic in sorted(set(ta) & set(tb)):
        keys = ["callerid", "latching", "type"]
        if not allow_new_fields:
            keys += ["md5sum", "message_definition"]
        for k in keys:
            # A connection without `latching` is not latched: rosbag record writes "0".
            default = b"0" if k == "latching" else None
            if ha[topic].get(k, default) != hb[topic].get(k, default):
                problems.append("%s: connection header %s differs: %r vs %r" %
                                (topic, k, ha[topic].get(k), hb[topic].get(k)))
        ma, mb = ta[topic], tb[topic]
        if len(ma) != len(mb):
            problems.append("%s: %d vs %d messages" % (topic, len(ma), len(mb)))
        new_fields = set()
        for i, (x, y) in enumerate(zip(ma, mb)):
            fx, fy = {}, {}
            flatten(x, "", fx, None)
            flatten(y, "", fy, None)
            missing = [k for k in fx if k not in fy]
            added = [k for k in fy if k not in fx]
            if missing:
                problems.append("%s message %d: fields missing from the candidate: %s" %
                                (topic, i, missing[:5]))
                break
            if added:
                if not allow_new_fields:
                    problems.append("%s message %d: fields only in the candidate: %s" %
                                    (topic, i, added[:5]))
                    break
                new_fields.update(k.split("[")[0].split(".")[0] for k in added)
            diff = [k for k in fx if fx[k] != fy[k]]
            if diff:
                k = diff[0]
                problems.append("%s message %d differs first in %s: %s vs %s (%d fields differ)" %
                                (topic, i, k, fx[k], fy[k], len(diff)))
                break
        if new_fields:
            notes.append("%s: new fields skipped: %s" % (topic, ", ".join(sorted(new_fields))))
    counts = ", ".join("%s %d" % (t, len(ta[t])) for t in sorted(ta))
    return problems, notes, counts


def compare_checkpoints(a, b):
    da = open(a, "rb").read()
    db = open(b, "rb").read()
    if da == db:
        return [], "%d bytes, sha256 %s" % (len(da), hashlib.sha256(da).hexdigest()[:16])
    return ["checkpoints differ (%d vs %d bytes)" % (len(da), len(db))], ""


def read_progress(path):
    identity, rows = [], []
    with open(path) as f:
        lines = f.read().splitlines()
    body = [l for l in lines if not l.startswith("#")]
    identity = [l for l in lines if l.startswith("#") and "ppos_version" not in l]
    reader = list(csv.reader(body))
    header = reader[0]
    keep = [i for i, name in enumerate(header) if not ignored(name)]
    for row in reader[1:]:
        rows.append([row[i] if i < len(row) else "" for i in keep])
    return identity, [header[i] for i in keep], rows


def compare_progress(a, b):
    ia, ca, ra = read_progress(a)
    ib, cb, rb = read_progress(b)
    problems = []
    if ia != ib:
        problems.append("progress identity lines differ")
    if ca != cb:
        problems.append("progress columns differ")
    if len(ra) != len(rb):
        problems.append("progress: %d vs %d rows" % (len(ra), len(rb)))
    for i, (x, y) in enumerate(zip(ra, rb)):
        if x != y:
            problems.append("progress row %d differs: %s vs %s" % (i, x, y))
            break
    return problems, "%d rows" % len(ra)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("bags", nargs="*", metavar="BAG", help="REFERENCE.bag CANDIDATE.bag")
    p.add_argument("--checkpoints", nargs=2, metavar=("A", "B"))
    p.add_argument("--progress", nargs=2, metavar=("A", "B"))
    p.add_argument("--allow-new-fields", action="store_true")
    args = p.parse_args()
    if len(args.bags) not in (0, 2) or not (args.bags or args.checkpoints or args.progress):
        p.print_usage(sys.stderr)
        return 2
    problems = []
    if args.bags:
        bag_problems, notes, counts = compare_bags(args.bags[0], args.bags[1],
                                                   args.allow_new_fields)
        print("bag %s vs %s: %s (%s)" % (args.bags[0], args.bags[1],
                                         "identical" if not bag_problems else "DIFFERENT", counts))
        for n in notes:
            print("  note: " + n)
        problems += bag_problems
    if args.checkpoints:
        ckpt_problems, what = compare_checkpoints(*args.checkpoints)
        print("checkpoint %s vs %s: %s %s" % (args.checkpoints[0], args.checkpoints[1],
                                              "identical" if not ckpt_problems else "DIFFERENT",
                                              what))
        problems += ckpt_problems
    if args.progress:
        prog_problems, what = compare_progress(*args.progress)
        print("progress %s vs %s: %s (%s)" % (args.progress[0], args.progress[1],
                                              "identical" if not prog_problems else "DIFFERENT",
                                              what))
        problems += prog_problems
    for pr in problems:
        print("  " + pr)
    print("IDENTICAL" if not problems else "DIFFERENT")
    return 0 if not problems else 1


if __name__ == "__main__":
    sys.exit(main())
