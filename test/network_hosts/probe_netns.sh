#!/usr/bin/env bash
# Probe (temporary): what network namespaces can do in this root.
set -x
id; ls -d /sys /sys/class 2>&1; mount | head; ls -la /run
ip netns add ppos_probe_a; echo "add a: $?"
ip netns add ppos_probe_b; echo "add b: $?"
ip netns list
ls -la /run/netns
ip link add ppos_pa type veth peer name ppos_pb; echo "veth: $?"
ip link set ppos_pa netns ppos_probe_a; echo "move a: $?"
ip link set ppos_pb netns ppos_probe_b; echo "move b: $?"
ip netns exec ppos_probe_a ip addr; echo "netns exec: $?"
ip netns exec ppos_probe_a true; echo "netns exec true: $?"
nsenter --net=/run/netns/ppos_probe_a ip addr; echo "nsenter: $?"
nsenter --net=/run/netns/ppos_probe_a ip addr add 10.213.7.1/24 dev ppos_pa; echo "addr a: $?"
nsenter --net=/run/netns/ppos_probe_a ip link set ppos_pa up
nsenter --net=/run/netns/ppos_probe_a ip link set lo up
nsenter --net=/run/netns/ppos_probe_b ip addr add 10.213.7.2/24 dev ppos_pb
nsenter --net=/run/netns/ppos_probe_b ip link set ppos_pb up
nsenter --net=/run/netns/ppos_probe_b ip link set lo up
sleep 1
nsenter --net=/run/netns/ppos_probe_b ip addr
# a TCP connection from b to a: bash /dev/tcp needs a listener; use perl if present, else python3
if command -v python3 >/dev/null; then
  nsenter --net=/run/netns/ppos_probe_a python3 -c 'import socket;s=socket.socket();s.bind(("10.213.7.1",7777));s.listen();c,a=s.accept();print("accepted",a)' &
  sleep 1
  nsenter --net=/run/netns/ppos_probe_b bash -c 'exec 3<>/dev/tcp/10.213.7.1/7777 && echo connected'; echo "tcp: $?"
  wait
fi
nsenter --net=/run/netns/ppos_probe_b ss -tn 2>&1 | head; echo "ss: $?"
ip netns exec ppos_probe_a ss -tnp 2>&1 | head; echo "ss via ip netns exec: $?"
ip netns del ppos_probe_a; ip netns del ppos_probe_b; echo "del: $?"
ip link show ppos_pa 2>&1
ls -la /run/netns
mount | grep netns
