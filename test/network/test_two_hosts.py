"""Two network hosts on this machine: a training whose trainer and simulator talk through a
network, not loopback (docs/scaling.md).

The test makes two network namespaces of its own, A and B, joined by a veth pair whose ends
alone carry addresses (10.213.7.1/24 in A, 10.213.7.2/24 in B; `lo` up in each). In A: the
master and `train.launch local_sim:=false` (the trainer, which writes the bag); in B: `sim.launch`, with
ROS_MASTER_URI naming A's veth address and ROS_IP each side's own. It trains InvertedPendulum
for trainer.test's budget (60,000 steps) to trainer.test's return (a mean deterministic return of
at least 950, here the last evaluation's), and checks that
  - the bag holds the run's identity, episodes, updates and evaluations;
  - the master gives each node a URI on its side's veth address;
  - the trainer's TCP connections to the simulator go over the veth: every such connection
    seen from A (`ss -tnp`, 10.213.7.1 to 10.213.7.2, process ppos_trainer) is seen from B with
    the ends swapped (process ppos_sim), and there are at least two (observations and actions);
  - with a real ROS_IP the preloaded libppos_loopback_bind (in the simulator's environment)
    leaves the simulator's listeners on the network: none listens on loopback only.

Processes run in a namespace through `nsenter --net=/run/netns/NAME`, not `ip netns exec`:
the latter also unshares the mount namespace and remounts /sys, which fails in a chroot whose /
is no mount point (CI's bare Debian 12 root: `"mount --make-rslave /" failed: Invalid
argument`); nsenter enters the network namespace only, which is all the test needs.

Clean-up on every exit path (test failure, exception, SIGINT/SIGTERM/SIGHUP, which are turned
into exceptions): the launches' process groups (SIGINT, then SIGKILL), any process left in
the namespaces, the namespaces (and with them the veth pair), the /run/netns bind mount when
`ip netns add` made it, and the temporary directory (bag, checkpoint, ROS logs).

Where namespaces are not permitted (not root, no CAP_SYS_ADMIN/CAP_NET_ADMIN, no iproute2 or
util-linux), the test fails and says so: it never passes without having run.
"""

import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

SUBNET = "10.213.7"
ADDRESS = {"A": SUBNET + ".1", "B": SUBNET + ".2"}
MASTER_PORT = 11311  # inside namespace A: no other master can hold it there
BUDGET = 60000  # trainer.test's budget and return
MIN_RETURN = 950.0
TRAINING_LIMIT = 150  # seconds for the whole training (16-33 s measured on this 2-core machine, the longer ones under load)


class Interrupted(Exception):
    pass


def _raise_interrupted(signum, _frame):
    raise Interrupted("signal %d" % signum)


def run(command, **kwargs):
    return subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          universal_newlines=True, **kwargs)


def missing_requirements():
    """Why this machine cannot make the two hosts, or None."""
    if os.geteuid() != 0:
        return ("network namespaces need root (CAP_SYS_ADMIN and CAP_NET_ADMIN); this test runs as "
                "uid %d, so it cannot make its two hosts and FAILS rather than pass unseen"
                % os.geteuid())
    for tool, package in (("ip", "iproute2"), ("ss", "iproute2"), ("nsenter", "util-linux"),
                          ("roslaunch", "python3-roslaunch"), ("roscore", "ros-core-dev")):
        if shutil.which(tool) is None:
            return "%s is missing (Debian package %s; scripts/install_deps.sh installs it)" % (
                tool, package)
    if run(["rospack", "find", "ppos"]).returncode != 0:
        return "the ppos package is not on ROS_PACKAGE_PATH (source build/devel/setup.bash)"
    return None


def is_mount_point(path):
    with open("/proc/self/mountinfo") as f:
        return any(line.split()[4] == path for line in f)


class TwoHosts:
    """The namespaces, the veth pair and the processes started in them; close() undoes all."""

    def __init__(self, tmp):
        tag = str(os.getpid())
        self.tmp = tmp
        self.names = {"A": "ppos_a_" + tag, "B": "ppos_b_" + tag}
        self.veth = {"A": "pva" + tag, "B": "pvb" + tag}
        self.made = []
        self.processes = []  # (name, Popen, log path)
        self.run_netns_existed = os.path.isdir("/run/netns")
        self.run_netns_was_mounted = is_mount_point("/run/netns")

    def enter(self, side):
        return ["nsenter", "--net=/run/netns/" + self.names[side], "--"]

    def in_ns(self, side, *command, check=True):
        r = run(self.enter(side) + list(command))
        if check and r.returncode != 0:
            raise RuntimeError("in %s: %s: %s" % (side, " ".join(command), r.stdout.strip()))
        return r

    def remove_stale(self):
        """Namespaces of an earlier run of this test that was killed (SIGKILL skips clean-up)."""
        for line in run(["ip", "netns", "list"]).stdout.splitlines():
            m = re.match(r"^(ppos_[ab]_(\d+))\b", line)
            if m and not os.path.exists("/proc/" + m.group(2)):
                for pid in run(["ip", "netns", "pids", m.group(1)]).stdout.split():
                    try:
                        os.kill(int(pid), signal.SIGKILL)
                    except (ProcessLookupError, ValueError):
                        pass
                run(["ip", "netns", "del", m.group(1)])
                print("test_two_hosts: removed %s, left by a killed run" % m.group(1))

    def make(self):
        """Returns None, or why namespaces cannot be made here."""
        self.remove_stale()
        for side in ("A", "B"):
            r = run(["ip", "netns", "add", self.names[side]])
            if r.returncode != 0:
                return ("this machine does not permit network namespaces: `ip netns add %s` "
                        "failed: %s" % (self.names[side], r.stdout.strip()))
            self.made.append(self.names[side])
        # The pair is made inside A with its peer put straight into B: nothing of it ever
        # appears in this machine's own namespace.
        self.in_ns("A", "ip", "link", "add", self.veth["A"], "type", "veth", "peer", "name",
                   self.veth["B"], "netns", self.names["B"])
        for side in ("A", "B"):
            self.in_ns(side, "ip", "link", "set", "lo", "up")
            self.in_ns(side, "ip", "addr", "add", ADDRESS[side] + "/24", "dev", self.veth[side])
            self.in_ns(side, "ip", "link", "set", self.veth[side], "up")
        return None

    def ros_env(self, side):
        env = {k: v for k, v in os.environ.items()
               if k not in ("ROS_HOSTNAME", "ROS_IP", "ROS_MASTER_URI", "LD_PRELOAD")}
        env["ROS_MASTER_URI"] = "http://%s:%d" % (ADDRESS["A"], MASTER_PORT)
        env["ROS_IP"] = ADDRESS[side]
        env["ROS_HOME"] = os.path.join(self.tmp, "ros_home_" + side)
        return env

    def start(self, name, side, command):
        log = os.path.join(self.tmp, name + ".log")
        with open(log, "w") as out:
            p = subprocess.Popen(self.enter(side) + command, stdout=out, stderr=subprocess.STDOUT,
                                 env=self.ros_env(side), start_new_session=True)
        self.processes.append((name, p, log))
        return p

    def log(self, name):
        for n, _, path in self.processes:
            if n == name:
                with open(path, errors="replace") as f:
                    return f.read()
        return ""

    def logs(self, lines=40):
        text = ""
        for name, _, path in self.processes:
            with open(path, errors="replace") as f:
                tail = f.read().splitlines()[-lines:]
            text += "\n--- %s (last %d lines) ---\n%s" % (name, lines, "\n".join(tail))
        return text

    def stop(self, name, grace=20.0):
        for n, p, _ in self.processes:
            if n == name and p.poll() is None:
                try:
                    os.killpg(p.pid, signal.SIGINT)
                    p.wait(grace)
                except subprocess.TimeoutExpired:
                    os.killpg(p.pid, signal.SIGKILL)
                    p.wait()
                except ProcessLookupError:
                    pass

    def close(self):
        for name, _, _ in reversed(self.processes):
            self.stop(name)
        for name, p, _ in self.processes:  # their groups: nodes that outlived roslaunch
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for ns in self.made:
            # Anything still in our namespaces is ours.
            for pid in run(["ip", "netns", "pids", ns]).stdout.split():
                try:
                    os.kill(int(pid), signal.SIGKILL)
                except (ProcessLookupError, ValueError):
                    pass
        for ns in reversed(self.made):
            r = run(["ip", "netns", "del", ns])
            if r.returncode != 0:
                print("test_two_hosts: ip netns del %s: %s" % (ns, r.stdout.strip()))
        self.made = []
        # `ip netns add` bind-mounts /run/netns on itself when it is no mount point (a chroot):
        # undone when this test made it and left it empty.
        if (not self.run_netns_was_mounted and is_mount_point("/run/netns")
                and not os.listdir("/run/netns")):
            run(["umount", "/run/netns"])
        if not self.run_netns_existed and os.path.isdir("/run/netns") \
                and not os.listdir("/run/netns"):
            os.rmdir("/run/netns")


def master_call(hosts, side, method, *args):
    """An XML-RPC call to the master, made from inside namespace SIDE (through the veth from B)."""
    script = ("import sys, xmlrpc.client\n"
              "m = xmlrpc.client.ServerProxy(sys.argv[1])\n"
              "print(repr(getattr(m, sys.argv[2])('/test_two_hosts', *sys.argv[3:])))\n")
    r = hosts.in_ns(side, "/usr/bin/python3", "-c", script, hosts.ros_env(side)["ROS_MASTER_URI"],
                    method, *args, check=False)
    return r.stdout.strip() if r.returncode == 0 else None


ESTABLISHED = re.compile(r"^ESTAB\s+\d+\s+\d+\s+(\S+):(\d+)\s+(\S+):(\d+)\s+users:\(\(\"([^\"]+)\"")


def connections(hosts, side):
    """Established TCP connections in SIDE: (local, local port, peer, peer port, process)."""
    r = hosts.in_ns(side, "ss", "-tnpH", check=False)
    found = set()
    for line in r.stdout.splitlines():
        m = ESTABLISHED.match(line)
        if m:
            found.add((m.group(1), int(m.group(2)), m.group(3), int(m.group(4)), m.group(5)))
    return found


def listeners(hosts, side, process):
    """The addresses PROCESS listens on in SIDE, and its pid (None when it does not listen)."""
    r = hosts.in_ns(side, "ss", "-ltnpH", check=False)
    found, pid = [], None
    for line in r.stdout.splitlines():
        m = re.search(r'\(\("%s",pid=(\d+)' % re.escape(process), line)
        if m:
            found.append(line.split()[3])
            pid = int(m.group(1))
    return found, pid


def environment(pid):
    try:
        with open("/proc/%d/environ" % pid, "rb") as f:
            return dict(v.split("=", 1) for v in f.read().decode(errors="replace").split("\0")
                        if "=" in v)
    except OSError:
        return {}


class TwoHostTraining(unittest.TestCase):
    def test_trainer_and_simulator_in_two_network_namespaces(self):
        why = missing_requirements()
        if why:
            self.fail(why)
        previous = {s: signal.signal(s, _raise_interrupted)
                    for s in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)}
        tmp = tempfile.mkdtemp(prefix="ppos_two_hosts_")
        hosts = TwoHosts(tmp)
        try:
            why = hosts.make()
            if why:
                self.fail(why)
            try:
                self.train_through_the_veth(hosts, tmp)
            except AssertionError:
                print(hosts.logs())  # before the reason, which stays the message's last line
                raise
        finally:
            hosts.close()
            shutil.rmtree(tmp, ignore_errors=True)
            for s, handler in previous.items():
                signal.signal(s, handler)
        self.assertEqual(run(["ip", "netns", "list"]).stdout.count(hosts.names["A"]), 0)

    def train_through_the_veth(self, hosts, tmp):
        started = time.time()
        hosts.start("roscore", "A", ["roscore", "-p", str(MASTER_PORT)])
        deadline = time.time() + 30
        while master_call(hosts, "B", "getPid") is None:
            self.assertLess(time.time(), deadline,
                            "the master in A is not reachable from B")
            time.sleep(0.5)

        bag = os.path.join(tmp, "two_hosts.bag")
        common = ["task:=InvertedPendulum", "seed:=0", "num_envs:=8", "tf_rate:=0"]
        train = hosts.start("train.launch", "A", [
            "roslaunch", "--no-summary", "ppos", "train.launch", "local_sim:=false",
            "method:=ppos", "total_steps:=%d" % BUDGET, "epochs:=4", "test_episodes:=5",
            "checkpoint:=" + os.path.join(tmp, "two_hosts.ckpt"), "bag:=" + bag] + common)
        sim = hosts.start("sim.launch", "B",
                          ["roslaunch", "--no-summary", "ppos", "sim.launch"] + common)

        # While it trains: the master's view of the nodes and the sockets on both sides.
        uris, pairs, sim_listens, sim_env = {}, set(), [], {}
        while train.poll() is None and time.time() - started < TRAINING_LIMIT:
            for node in ("/ppos_sim", "/ppos_trainer"):
                if node not in uris:
                    answer = master_call(hosts, "B", "lookupNode", node)
                    if answer and answer.startswith("[1,"):
                        uris[node] = answer
            if not sim_listens:
                sim_listens, pid = listeners(hosts, "B", "ppos_sim")
                sim_env = environment(pid) if pid else {}
            from_a = connections(hosts, "A")
            from_b = connections(hosts, "B")
            for local, lport, peer, pport, process in from_a:
                if (local, peer, process) == (ADDRESS["A"], ADDRESS["B"], "ppos_trainer") and \
                        (peer, pport, local, lport, "ppos_sim") in from_b:
                    pairs.add((lport, pport))
            if sim.poll() is not None:
                if sim.returncode != 0:
                    self.fail("sim.launch in B ended (status %d) before the training did"
                              % sim.returncode)
                # The simulator ends when the trainer tells it that the run is over, which may
                # be just before the training's launch ends: that one must follow.
                deadline = time.time() + 60
                while train.poll() is None and time.time() < deadline:
                    time.sleep(0.5)
                if train.poll() is None:
                    self.fail("sim.launch in B ended (status 0), the training not within 60 s")
                break
            time.sleep(2)
        if train.poll() is None:
            self.fail("the training did not end within %d s" % TRAINING_LIMIT)
        seconds = time.time() - started
        hosts.stop("sim.launch")
        output = hosts.log("train.launch")
        print("two hosts: training of %d steps through the veth ended after %.1f s" % (BUDGET, seconds))
        print("two hosts: trainer-simulator connections (port in A, port in B): %s" % sorted(pairs))
        print("two hosts: master's URIs: %s; ppos_sim listens on %s" % (uris, sim_listens))

        self.assertIn("the budget of %d steps is spent" % BUDGET, output)
        self.assertIn("http://%s:" % ADDRESS["B"], uris.get("/ppos_sim", ""), uris)
        self.assertIn("http://%s:" % ADDRESS["A"], uris.get("/ppos_trainer", ""), uris)
        # Observations (the trainer connects to the simulator) and actions (the other way):
        # at least two connections, each seen from both ends.
        self.assertGreaterEqual(len(pairs), 2,
                                "trainer-simulator connections over the veth: %s" % pairs)
        self.assertTrue(sim_listens, "no listener of ppos_sim seen in B")
        self.assertIn("libppos_loopback_bind.so", sim_env.get("LD_PRELOAD", ""), sim_env)
        self.assertEqual(sim_env.get("ROS_HOSTNAME"), ADDRESS["B"])
        for address in sim_listens:
            self.assertFalse(address.startswith("127."),
                             "ppos_sim listens on loopback with ROS_IP=%s: %s"
                             % (ADDRESS["B"], sim_listens))
        self.check_bag(bag)

    def check_bag(self, bag):
        import rosbag  # python3-rosbag; imported here so that missing_requirements speaks first

        self.assertTrue(os.path.isfile(bag), "no bag %s (%s)" % (bag, os.listdir(os.path.dirname(bag))))
        counts, run_info, evaluations = {}, [], []
        with rosbag.Bag(bag) as b:
            for topic, msg, _ in b.read_messages():
                counts[topic] = counts.get(topic, 0) + 1
                if topic == "/ppos_trainer/run_info":
                    run_info.append(msg)
                elif topic == "/ppos_trainer/evaluations":
                    evaluations.append(msg)
        print("two hosts: bag %s" % counts)
        self.assertEqual(len(run_info), 1, counts)
        self.assertEqual(run_info[0].task, "InvertedPendulum")
        self.assertEqual(run_info[0].num_envs, 8)
        self.assertGreater(counts.get("/ppos_trainer/episodes", 0), 0, counts)
        self.assertGreater(counts.get("/ppos_trainer/updates", 0), 0, counts)
        self.assertTrue(evaluations, counts)
        last = evaluations[-1]
        print("two hosts: last evaluation at %d steps: mean return %.1f over %d episodes"
              % (last.env_steps, last.mean_return, last.episodes))
        self.assertEqual(last.env_steps, BUDGET)
        self.assertGreaterEqual(last.mean_return, MIN_RETURN)


if __name__ == "__main__":
    unittest.main()
