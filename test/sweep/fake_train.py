#!/usr/bin/python3
"""A stand-in for ppos_train in the sweep's tests, where the real one adds nothing but time: the
flags the sweep gives, a checkpoint that is one line of text, a real bag of two small message
types (run_info with env_steps = the step the run started from, an update per 100 steps), a
progress CSV (comments, header, rows; a resumed run keeps the rows up to its checkpoint), and
ppos_train's exit statuses: 0, 1 (bad input, a checkpoint there without --resume), 3 (--resume
of a checkpoint it cannot read), 128 + the signal after SIGTERM or SIGINT, checkpoint and bag
written first. Steered by the environment:
  FAKE_TRAIN_SECONDS  seconds the whole budget takes (default 0.2)
  FAKE_TRAIN_OLD      1: the --help of a ppos_train from before --progress
  FAKE_TRAIN_LOG      a file that gets a line per run: "PID start|resume STEP DIRECTORY"
  FAKE_TRAIN_DEAF     1: SIGTERM is ignored (a training that does not stop in its grace)
"""

import os
import signal
import sys
import time

STEP = 100
VALUE_FLAGS = {"--task", "--method", "--seed", "--preset", "--alpha", "--bag", "--checkpoint",
               "--progress", "--config", "--total-steps", "--threads", "--num-envs", "--epochs",
               "--test-episodes", "--checkpoint-every", "--test-threads"}
HEADER = "kind,update,epoch,env_steps\n"


def usage():
    text = "Usage: fake_train [--flag value ...]\n  --bag FILE\n  --checkpoint FILE\n  --resume\n"
    if os.environ.get("FAKE_TRAIN_OLD") != "1":
        text += "  --progress FILE        the progress CSV\n"
    return text


def write_atomically(path, text):
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


def progress_lines(path, start, opts):
    """A resumed run's kept rows (up to its start), else a new file's comments and header."""
    if start and os.path.isfile(path):
        with open(path) as f:
            lines = f.readlines()
        return [l for l in lines if l.startswith("#") or l == HEADER
                or int(l.split(",")[3]) <= start]
    return ["# ppos progress 1\n", "# task: %s\n" % opts.get("--task"),
            "# seed: %s\n" % opts.get("--seed"), HEADER]


def main(argv):
    if "--help" in argv:
        sys.stdout.write(usage())
        return 0
    opts, resume, i = {}, False, 0
    while i < len(argv):
        if argv[i] == "--resume":
            resume = True
        elif argv[i] in VALUE_FLAGS and i + 1 < len(argv):
            opts[argv[i]] = argv[i + 1]
            i += 1
        else:
            print("fake_train: unknown flag %s" % argv[i], file=sys.stderr)
            return 1
        i += 1
    checkpoint, total = opts["--checkpoint"], int(opts.get("--total-steps", 1000))
    start = 0
    if resume:
        try:
            words = open(checkpoint).read().split()
            assert words[0] == "fake-ckpt"
            start = int(words[1])
        except (OSError, AssertionError, IndexError, ValueError):
            print("fake_train: checkpoint '%s' cannot be read" % checkpoint, file=sys.stderr)
            return 3
    elif os.path.exists(checkpoint):
        print("fake_train: the checkpoint '%s' exists" % checkpoint, file=sys.stderr)
        return 1
    if os.environ.get("FAKE_TRAIN_LOG"):
        with open(os.environ["FAKE_TRAIN_LOG"], "a") as f:
            f.write("%d %s %d %s\n" % (os.getpid(), "resume" if resume else "start", start,
                                       os.getcwd()))
    stopped = []
    for signum in (signal.SIGTERM, signal.SIGINT):
        signal.signal(signum, signal.SIG_IGN if os.environ.get("FAKE_TRAIN_DEAF") == "1"
                      else lambda s, _: stopped.append(s))
    print("fake_train: %s at %d steps" % ("resuming" if resume else "starting", start), flush=True)

    import genpy.dynamic
    import rosbag
    types = genpy.dynamic.generate_dynamic("fake_ppos/RunInfo", "uint64 env_steps\n")
    types.update(genpy.dynamic.generate_dynamic("fake_ppos/Update",
                                                "uint32 update\nuint64 env_steps\n"))
    bag_path = opts.get("--bag")
    # Small chunks: a SIGKILL keeps every message but the last (ppos_train's bags lose a chunk).
    bag = rosbag.Bag(bag_path + ".active", "w", chunk_threshold=64) if bag_path else None
    if bag:
        bag.write("/ppos_trainer/run_info", types["fake_ppos/RunInfo"](env_steps=start))
    progress = opts.get("--progress") if os.environ.get("FAKE_TRAIN_OLD") != "1" else None
    lines = progress_lines(progress, start, opts) if progress else []
    if progress:
        write_atomically(progress, "".join(lines))
    pause = float(os.environ.get("FAKE_TRAIN_SECONDS", "0.2")) * STEP / total
    steps = start
    while steps < total and not stopped:
        # In slices: a signal handler's flag is seen soon, not after a long step.
        end = time.monotonic() + pause
        while not stopped and time.monotonic() < end:
            time.sleep(min(0.02, pause))
        if stopped:
            break
        steps += STEP
        if bag:
            bag.write("/ppos_trainer/updates",
                      types["fake_ppos/Update"](update=steps // STEP, env_steps=steps))
        if progress:
            with open(progress, "a") as f:
                f.write("update,%d,,%d\n" % (steps // STEP, steps))
        write_atomically(checkpoint, "fake-ckpt %d\n" % steps)
    if bag:
        bag.close()
        os.replace(bag_path + ".active", bag_path)
    if stopped and steps < total:
        print("fake_train: interrupted at %d steps" % steps, flush=True)
        return 128 + stopped[0]
    print("fake_train: done at %d steps" % steps, flush=True)
    return 0


if __name__ == "__main__":
    status = main(sys.argv[1:])
    sys.stdout.flush()
    # Without the interpreter's shutdown, which puts the default handlers back: a second SIGTERM
    # then would kill the process, which ppos_train's never does.
    os._exit(status)
