"""A private single-node Slurm cluster for the sweep's Slurm test (Debian 12's slurm-wlm 22.05
and munge, as root; /work/shared/spec/slurm-single-node.md says why each setting).

Everything lives under one directory: munge's key, socket and pid file, slurm.conf, the state,
spool, pid and log files. Ports are not Slurm's defaults, so a cluster already on the machine is
not disturbed. stop() kills the daemons by the pids in their pid files, and only those.
"""

import os
import shutil
import signal
import socket
import subprocess
import time


class ClusterError(Exception):
    pass


def missing_requirements():
    """Why this machine cannot run the cluster, or None."""
    if os.geteuid() != 0:
        return "the Slurm test must run as root (slurmd and munged here are started as root)"
    for tool in ("munged", "mungekey", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo"):
        if shutil.which(tool) is None and not os.path.exists(os.path.join("/usr/sbin", tool)):
            return ("%s is missing: install slurm-wlm and munge (scripts/install_deps.sh)" % tool)
    return None


def _tool(name):
    return shutil.which(name) or os.path.join("/usr/sbin", name)


def _free_port_pair(start=16817):
    """Two consecutive free TCP ports from `start` on."""
    for port in range(start, start + 400, 2):
        ok = True
        for p in (port, port + 1):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            try:
                s.bind(("", p))
            except OSError:
                ok = False
            finally:
                s.close()
        if ok:
            return port, port + 1
    raise ClusterError("no two free ports from %d on" % start)


class SlurmCluster:
    def __init__(self, directory):
        self.dir = os.path.abspath(directory)
        self.host = socket.gethostname().split(".")[0]
        self.conf = os.path.join(self.dir, "slurm.conf")
        self.munge_socket = os.path.join(self.dir, "munge", "munge.socket")
        self.pid_files = {
            "munged": os.path.join(self.dir, "munge", "munged.pid"),
            "slurmctld": os.path.join(self.dir, "slurmctld.pid"),
            "slurmd": os.path.join(self.dir, "slurmd.pid"),
        }

    def env(self):
        """The environment for Slurm's clients (sbatch, squeue, sinfo) to use this cluster."""
        env = dict(os.environ)
        env["SLURM_CONF"] = self.conf
        return env

    def write_config(self):
        os.makedirs(os.path.join(self.dir, "munge"), mode=0o700, exist_ok=True)
        for sub in ("state", "spool", "log"):
            os.makedirs(os.path.join(self.dir, sub), exist_ok=True)
        ctld_port, slurmd_port = _free_port_pair()
        cpus = os.cpu_count() or 1
        lines = [
            "ClusterName=ppostest",
            "SlurmctldHost=%s" % self.host,
            "SlurmUser=root",
            "SlurmdUser=root",
            "AuthType=auth/munge",
            "AuthInfo=socket=%s" % self.munge_socket,
            "CredType=cred/munge",
            "StateSaveLocation=%s/state" % self.dir,
            "SlurmdSpoolDir=%s/spool" % self.dir,
            "SlurmctldPidFile=%s" % self.pid_files["slurmctld"],
            "SlurmdPidFile=%s" % self.pid_files["slurmd"],
            "SlurmctldLogFile=%s/log/slurmctld.log" % self.dir,
            "SlurmdLogFile=%s/log/slurmd.log" % self.dir,
            "SlurmctldPort=%d" % ctld_port,
            "SlurmdPort=%d" % slurmd_port,
            "ProctrackType=proctrack/linuxproc",
            "TaskPlugin=task/none",
            "SelectType=select/cons_tres",
            "SelectTypeParameters=CR_Core",
            "JobAcctGatherType=jobacct_gather/none",
            "AccountingStorageType=accounting_storage/none",
            "JobCompType=jobcomp/none",
            "MpiDefault=none",
            "ReturnToService=2",
            "SchedulerType=sched/backfill",
            "SlurmctldTimeout=30",
            "SlurmdTimeout=30",
            "MinJobAge=300",
            # A bare chroot (a fresh Debian root made by debootstrap, as CI's) has /proc but
            # no /sys: hwloc then sees no CPU topology, so the node is taken as configured.
            "SlurmdParameters=config_overrides",
            "NodeName=%s CPUs=%d State=UNKNOWN" % (self.host, cpus),
            "PartitionName=test Nodes=%s Default=YES MaxTime=INFINITE State=UP" % self.host,
        ]
        with open(self.conf, "w") as f:
            f.write("\n".join(lines) + "\n")
        # slurmd starts its cgroup plugin even with proctrack/linuxproc and task/none, and the
        # default (autodetect) fails where /sys/fs/cgroup is not mounted (that chroot again).
        # Named, cgroup/v1 loads without touching the file system: nothing here uses cgroups.
        with open(os.path.join(os.path.dirname(self.conf), "cgroup.conf"), "w") as f:
            f.write("CgroupPlugin=cgroup/v1\nCgroupAutomount=no\n")

    def start(self, timeout=60.0):
        self.write_config()
        key = os.path.join(self.dir, "munge", "munge.key")
        subprocess.run([_tool("mungekey"), "-c", "-f", "-k", key], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        os.chmod(key, 0o400)
        munge_dir = os.path.join(self.dir, "munge")
        self._run([_tool("munged"), "--force", "--key-file=%s" % key,
                   "--socket=%s" % self.munge_socket,
                   "--pid-file=%s" % self.pid_files["munged"],
                   "--log-file=%s/munged.log" % munge_dir,
                   "--seed-file=%s/munged.seed" % munge_dir])
        self._wait_for(lambda: os.path.exists(self.munge_socket), 10, "munged's socket")
        self._run([_tool("slurmctld"), "-f", self.conf])
        self._run([_tool("slurmd"), "-f", self.conf])
        self._wait_for(self._node_idle, timeout, "the node to be idle in sinfo")

    def _run(self, cmd):
        result = subprocess.run(cmd, env=self.env(), stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, universal_newlines=True)
        if result.returncode != 0:
            raise ClusterError("%s failed (exit status %d): %s\n%s" % (
                cmd[0], result.returncode, result.stdout.strip(), self.logs()))

    def _node_idle(self):
        result = subprocess.run(["sinfo", "-h", "-N", "-o", "%T"], env=self.env(),
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                universal_newlines=True)
        return result.returncode == 0 and "idle" in result.stdout

    def _wait_for(self, predicate, timeout, what):
        deadline = time.time() + timeout
        while time.time() < deadline:
            if predicate():
                return
            time.sleep(0.5)
        raise ClusterError("timed out after %.0f s waiting for %s\n%s" % (timeout, what, self.logs()))

    def queue(self):
        """Jobs still in squeue (pending or running), one 'id state' per line."""
        result = subprocess.run(["squeue", "-h", "-o", "%i %T"], env=self.env(),
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                universal_newlines=True)
        if result.returncode != 0:
            raise ClusterError("squeue failed: %s" % result.stderr.strip())
        return [line for line in result.stdout.splitlines() if line.strip()]

    def logs(self, lines=15):
        text = []
        for name in ("log/slurmctld.log", "log/slurmd.log", "munge/munged.log"):
            path = os.path.join(self.dir, name)
            try:
                with open(path, errors="replace") as f:
                    tail = f.read().splitlines()[-lines:]
            except OSError:
                continue
            text.append("--- %s\n%s" % (path, "\n".join(tail)))
        return "\n".join(text)

    def stop(self):
        """The jobs cancelled (10 s for the queue to empty), SIGTERM to each daemon by its pid
        file, SIGKILL to what is left after 10 s, and to any slurmstepd of this cluster (by
        SLURM_CONF in its environment) that outlived slurmd."""
        try:
            jobs = [line.split()[0] for line in self.queue()]
            if jobs:
                subprocess.run(["scancel"] + jobs, env=self.env(), stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
                self._wait_for(lambda: not self.queue(), 10, "the cancelled jobs to end")
        except (ClusterError, OSError):
            pass   # the daemons go all the same
        pids = []
        for name in ("slurmd", "slurmctld", "munged"):
            try:
                with open(self.pid_files[name]) as f:
                    pid = int(f.read().strip())
            except (OSError, ValueError):
                continue
            try:
                os.kill(pid, signal.SIGTERM)
                pids.append(pid)
            except ProcessLookupError:
                pass
        deadline = time.time() + 10
        for pid in pids:
            while time.time() < deadline and os.path.exists("/proc/%d" % pid):
                try:
                    # A daemon is not our child: reap nothing, just wait for it to go.
                    with open("/proc/%d/stat" % pid) as f:
                        if f.read().rsplit(")", 1)[1].split()[0] == "Z":
                            break
                except OSError:
                    break
                time.sleep(0.2)
            if os.path.exists("/proc/%d" % pid):
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
        for pid in self._job_steps():
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass

    def _job_steps(self):
        """The pids of the slurmstepd processes of this cluster."""
        mine = ("SLURM_CONF=%s" % self.conf).encode()
        pids = []
        for entry in os.listdir("/proc"):
            if not entry.isdigit():
                continue
            try:
                with open("/proc/%s/comm" % entry) as f:
                    if f.read().strip() != "slurmstepd":
                        continue
                with open("/proc/%s/environ" % entry, "rb") as f:
                    if mine in f.read().split(b"\0"):
                        pids.append(int(entry))
            except OSError:
                continue
        return pids
