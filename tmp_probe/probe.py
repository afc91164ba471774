# Temporary probe: test_two_hosts.TwoHosts in a bare chroot, without ROS.
import os, subprocess, sys, tempfile, time
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "test", "network"))
import test_two_hosts as t
print("mounted before:", t.is_mount_point("/run/netns"), "exists:", os.path.isdir("/run/netns"))
tmp = tempfile.mkdtemp()
h = t.TwoHosts(tmp)
try:
    print("make:", h.make())
    print("mounted now:", t.is_mount_point("/run/netns"))
    print(h.in_ns("A", "ip", "-br", "addr").stdout)
    print(h.in_ns("B", "ip", "-br", "addr").stdout)
    srv = "import socket,time;s=socket.socket();s.bind(('10.213.7.1',7777));s.listen();c,a=s.accept();time.sleep(3)"
    cli = "import socket,time;s=socket.create_connection(('10.213.7.1',7777));time.sleep(3)"
    h.start("server", "A", ["python3", "-c", srv]); time.sleep(1)
    h.start("client", "B", ["python3", "-c", cli]); time.sleep(1)
    print("A:", t.connections(h, "A")); print("B:", t.connections(h, "B"))
    print("listeners A:", t.listeners(h, "A", "python3"))
    h.start("sleeper", "B", ["sleep", "300"])
    time.sleep(0.5)
    print("pids in B:", subprocess.run(["ip", "netns", "pids", h.names["B"]], stdout=subprocess.PIPE, universal_newlines=True).stdout.split())
finally:
    h.close()
print("after close: netns list:", repr(subprocess.run(["ip", "netns", "list"], stdout=subprocess.PIPE, universal_newlines=True).stdout),
      "mounted:", t.is_mount_point("/run/netns"), "exists:", os.path.isdir("/run/netns"))
print("sleep left:", subprocess.run("ps -e -o comm | grep -c '^sleep$'", shell=True, stdout=subprocess.PIPE, universal_newlines=True).stdout)
