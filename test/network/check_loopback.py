#!/usr/bin/env python3
"""Network check: nothing of a training listens beyond loopback.

Usage: check_loopback.py BUILD_DIR DEVEL_DIR  (writes BUILD_DIR/test_results/network/loopback.xml)

It starts short trainings (roslaunch starts the master) and reads `ss -ltnp` while they run,
each from a plain shell (an environment with nothing but HOME and PATH) that sources the
workspace's setup.bash, whose environment hook sets ROS_HOSTNAME=localhost and preloads
libppos_loopback_bind: one case for every process of the launch with a listening socket (the
master, roslaunch, rosout, ppos_sim, ppos_trainer, rosbag's recorder; the nodelet manager with
nodelet:=true). A case fails when one of the process's TCP sockets listens on an address other
than 127.0.0.0/8 or ::1.
Failing closed: without the preload (PPOS_NO_LOOPBACK_BIND=1) the package's executables still
listen on loopback (they carry the loopback bind themselves), and a nodelet manager that would
listen openly is shut down by the package's nodelet, which refuses to run in it.
A first group of cases checks libppos_loopback_bind on its own (bind() of a Python socket).
"""
import ipaddress
import os
import pathlib
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import xml.sax.saxutils as xmlesc

PROBE = r"""
import socket, sys
family = socket.AF_INET6 if ":" in sys.argv[1] else socket.AF_INET
kind = socket.SOCK_DGRAM if sys.argv[2] == "udp" else socket.SOCK_STREAM
s = socket.socket(family, kind)
s.bind((sys.argv[1], 0))
print(s.getsockname()[0])
"""


class Results:
    def __init__(self):
        self.cases = []  # (classname, name, failure message or None)

    def add(self, classname, name, failure=None):
        self.cases.append((classname, name, failure))
        print(f"check_loopback: {'FAIL' if failure else 'ok  '} {classname}.{name}"
              + (f": {failure}" if failure else ""), flush=True)

    def write(self, path):
        path.parent.mkdir(parents=True, exist_ok=True)
        failures = sum(1 for c in self.cases if c[2])
        with open(path, "w") as f:
            f.write(f'<?xml version="1.0"?>\n<testsuites tests="{len(self.cases)}" errors="0" '
                    f'failures="{failures}"><testsuite name="network" '
                    f'tests="{len(self.cases)}" failures="{failures}">\n')
            for classname, name, failure in self.cases:
                f.write(f'<testcase classname="{classname}" name="{name}"')
                if failure:
                    f.write(f"><failure message={xmlesc.quoteattr(failure)}/></testcase>\n")
                else:
                    f.write("/>\n")
            f.write("</testsuite></testsuites>\n")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def is_loopback(address):
    return ipaddress.ip_address(address.strip("[]").split("%")[0]).is_loopback


def check_preload(env, results):
    """bind() through the shim: wildcard TCP goes to loopback only when the ROS env says so."""
    cases = [  # (name, extra env, bind address, socket kind, expected address)
        ("hostname_localhost_tcp4", {"ROS_HOSTNAME": "localhost"}, "0.0.0.0", "tcp", "127.0.0.1"),
        ("hostname_localhost_tcp6", {"ROS_HOSTNAME": "localhost"}, "::", "tcp", "::1"),
        ("ros_ip_loopback_tcp4", {"ROS_IP": "127.0.0.1"}, "0.0.0.0", "tcp", "127.0.0.1"),
        ("ros_ip_of_an_interface_kept", {"ROS_IP": "192.0.2.7"}, "0.0.0.0", "tcp", "0.0.0.0"),
        ("no_ros_address_kept", {}, "0.0.0.0", "tcp", "0.0.0.0"),
        ("udp_kept", {"ROS_HOSTNAME": "localhost"}, "0.0.0.0", "udp", "0.0.0.0"),
    ]
    for name, extra, address, kind, expected in cases:
        e = {k: v for k, v in env.items() if k not in ("ROS_IP", "ROS_HOSTNAME")}
        e.update(extra)
        e["LD_PRELOAD"] = "libppos_loopback_bind.so"
        run = subprocess.run(["/usr/bin/python3", "-c", PROBE, address, kind], env=e,
                             capture_output=True, text=True, timeout=60)
        got = run.stdout.strip()
        problem = None
        if run.returncode != 0 or "cannot be preloaded" in run.stderr:
            problem = f"probe failed ({run.returncode}): {run.stderr.strip()[:300]}"
        elif got != expected:
            problem = f"bind({address}) with {extra or 'no ROS_IP/ROS_HOSTNAME'} listened on {got}, expected {expected}"
        results.add("loopback_bind", name, problem)


def listeners():
    """{pid: [(process name, local address, port)]} of every listening TCP socket."""
    out = subprocess.run(["ss", "-Hltnp"], capture_output=True, text=True, check=True).stdout
    found = {}
    for line in out.splitlines():
        fields = line.split()
        if len(fields) < 6:
            continue
        address, _, port = fields[3].rpartition(":")
        for name, pid in re.findall(r'\("([^"]+)",pid=(\d+),', line):
            found.setdefault(int(pid), []).append((name, address, int(port)))
    return found


def children():
    """{pid: (ppid, command line)} of every process."""
    out = subprocess.run(["ps", "-e", "-o", "pid=,ppid=,args="], capture_output=True, text=True,
                         check=True).stdout
    table = {}
    for line in out.splitlines():
        pid, ppid, args = (line.split(None, 2) + [""])[:3]
        table[int(pid)] = (int(ppid), args)
    return table


def descendants(root, table):
    found, todo = set(), [root]
    while todo:
        parent = todo.pop()
        for pid, (ppid, _) in table.items():
            if ppid == parent and pid not in found:
                found.add(pid)
                todo.append(pid)
    return found


def role(args):
    """Which part of the launch a process is, from its command line (None: not ours to judge)."""
    if "rosmaster" in args:
        return "master"
    if "__name:=rosout" in args:
        return "rosout"
    if "/roslaunch " in args:
        return "roslaunch"
    for node in ("ppos_sim", "ppos_trainer", "ppos_manager", "ppos_record"):
        if f"__name:={node}" in args:
            return node
    return None


def plain_shell_env(port, tmp, extra=None):
    """What a newcomer's shell has before sourcing anything, and the test's master and ROS_HOME."""
    e = {"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/local/bin:/usr/bin:/bin",
         "ROS_MASTER_URI": f"http://localhost:{port}", "ROS_HOME": tmp}
    e.update(extra or {})
    return e


def check_training(devel, nodelet, results, log):
    port = free_port()
    tmp = tempfile.mkdtemp(prefix="ppos_loopback_")
    e = plain_shell_env(port, tmp)
    tag = "nodelet" if nodelet else "nodes"
    command = (f"source {devel}/setup.bash && exec roslaunch -p {port} ppos train.launch "
               f"task:=InvertedPendulum total_steps:=200000 epochs:=2 num_envs:=2 "
               f"nodelet:={'true' if nodelet else 'false'} bag:={tmp}/run.bag "
               f"checkpoint:={tmp}/run.ckpt record_topics:=/ppos_trainer/updates")
    launch = subprocess.Popen(["bash", "-c", command], env=e, stdout=log, stderr=subprocess.STDOUT,
                              start_new_session=True)
    expected = {"master", "rosout", "roslaunch", "ppos_sim", "ppos_trainer", "ppos_record"} | (
        {"ppos_manager"} if nodelet else set())
    seen = {}
    try:
        deadline = time.time() + 120
        while time.time() < deadline and launch.poll() is None:
            table = children()
            sockets = listeners()
            seen = {}
            for pid in descendants(launch.pid, table) | {launch.pid}:
                args = table.get(pid, (0, ""))[1]
                r = role(args)
                if r is None and pid in sockets:
                    # rosbag's recorder is a child of its Python wrapper, the role of the parent.
                    r = role(table.get(table[pid][0], (0, ""))[1]) if pid in table else None
                seen.setdefault(r or " ".join(os.path.basename(a) for a in args.split()[:2]), []).extend(
                    (pid, *s) for s in sockets.get(pid, []))
            if expected <= {k for k, v in seen.items() if v}:
                break
            time.sleep(1)
        expected |= {k for k, v in seen.items() if v}  # every process of the launch
        for r in sorted(expected):
            socks = seen.get(r, [])
            if not socks:
                results.add(f"plain_shell_{tag}", r, "no listening socket found within 120 s "
                            f"(launch status {launch.poll()})")
                continue
            wide = [f"{name}[{pid}] {addr}:{p}" for pid, name, addr, p in socks if not is_loopback(addr)]
            results.add(f"plain_shell_{tag}", r,
                        f"listens beyond loopback: {', '.join(wide)}" if wide else None)
    finally:
        stop(launch)
        shutil.rmtree(tmp, ignore_errors=True)


def stop(process):
    if process.poll() is None:
        os.killpg(process.pid, signal.SIGINT)
        try:
            process.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()


def check_fail_closed(devel, results, log):
    """Without the preload: ppos_sim keeps itself on loopback; a nodelet manager does not, and
    the package's nodelet shuts it down rather than run in it."""
    port = free_port()
    tmp = tempfile.mkdtemp(prefix="ppos_loopback_")
    e = plain_shell_env(port, tmp, {"PPOS_NO_LOOPBACK_BIND": "1"})
    source = f"source {devel}/setup.bash && test -z \"$LD_PRELOAD\""
    master = subprocess.Popen(["bash", "-c", f"{source} && exec rosmaster --core -p {port}"],
                              env=e, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    sim = manager = None
    try:
        time.sleep(2)
        sim = subprocess.Popen(["bash", "-c", f"{source} && exec {devel}/lib/ppos/ppos_sim "
                                "_task:=InvertedPendulum _num_envs:=1"],
                               env=e, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
        deadline = time.time() + 60
        socks = []
        while time.time() < deadline and sim.poll() is None and len(socks) < 2:
            time.sleep(0.5)
            table = children()
            sockets = listeners()
            socks = [s for pid in descendants(sim.pid, table) | {sim.pid} for s in sockets.get(pid, [])]
        wide = [f"{addr}:{p}" for _, addr, p in socks if not is_loopback(addr)]
        results.add("fail_closed", "ppos_sim_without_preload_listens_on_loopback",
                    None if socks and not wide else
                    f"listens on {', '.join(wide)}" if wide else f"no socket (status {sim.poll()})")
        out = os.path.join(tmp, "manager.log")
        with open(out, "w") as manager_log:
            manager = subprocess.Popen(
                ["bash", "-c", f"{source} && exec rosrun nodelet nodelet manager __name:=open_manager"],
                env=e, stdout=manager_log, stderr=subprocess.STDOUT, start_new_session=True)
            time.sleep(3)
            loader = subprocess.run(
                ["bash", "-c", f"{source} && timeout 60 rosrun nodelet nodelet load ppos/SimNodelet "
                 "open_manager __name:=probe _task:=InvertedPendulum _num_envs:=1"],
                env=e, stdout=log, stderr=subprocess.STDOUT, timeout=90)
            try:
                manager.wait(timeout=60)
            except subprocess.TimeoutExpired:
                pass
        text = open(out).read()
        problem = None
        if manager.poll() is None:
            problem = "the open nodelet manager still runs after loading ppos/SimNodelet"
        elif "refusing to run" not in text:
            problem = "the manager ended without the refusal: " + text[-400:]
        results.add("fail_closed", "nodelet_in_an_open_manager_refuses_and_ends_it", problem)
        del loader
    finally:
        for p in (manager, sim, master):
            if p is not None:
                stop(p)
        shutil.rmtree(tmp, ignore_errors=True)


def main(build, devel):
    build = pathlib.Path(build).resolve()
    devel = pathlib.Path(devel).resolve()
    out = build / "test_results" / "network"
    out.mkdir(parents=True, exist_ok=True)
    results = Results()
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = f"{devel}/lib:" + env.get("LD_LIBRARY_PATH", "")
    check_preload(env, results)
    with open(out / "training.log", "w") as log:
        check_training(devel, False, results, log)
        check_training(devel, True, results, log)
        check_fail_closed(devel, results, log)
    results.write(out / "loopback.xml")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "build",
                  sys.argv[2] if len(sys.argv) > 2 else "devel"))
