#!/usr/bin/env python3
"""PyTorch side of ppos_bench_core's W-upd and W-act workloads (benchmark/bench_core.cpp).

W-upd: one PPOS update of the paper's networks on HalfCheetah-sized data. Actor 17-128-6 and
critic 17-128-1, one ReLU hidden layer each, a state-independent log standard deviation, one
Adam optimiser over all of it. A rollout of 2,048 random samples is shuffled and cut into
minibatches of 128, ten times over: 160 Adam steps. Figure: samples that got a gradient per
second of wall clock (best of three updates).

W-act: the actor's mean action for a single observation, without gradients, as a get_action
service computes it. Figure: calls per second.

    taskset -c 0 /usr/bin/python3 w_upd_paper_and_w_act.py [THREADS]   (default 1)

The two result lines are parsed by ppos_bench_core; keep their wording.
"""
import argparse
import time

import torch
from torch import nn

OBS, ACT, HIDDEN = 17, 6, 128
SAMPLES, MINIBATCH, PASSES = 2048, 128, 10
EPS, ALPHA = 0.2, 0.3


def mlp(inputs, outputs):
    return nn.Sequential(nn.Linear(inputs, HIDDEN), nn.ReLU(), nn.Linear(HIDDEN, outputs))


def ppos_clip(ratio):
    """The PPOS clipping function F(r): r inside [1 - eps, 1 + eps], a tanh roll-back outside."""
    shift = ALPHA * torch.tanh(torch.tensor(EPS))
    roll = ALPHA * torch.tanh(ratio - 1.0)
    above = 1.0 + EPS + shift - roll
    below = 1.0 - EPS - shift - roll
    return torch.where(ratio >= 1.0 + EPS, above, torch.where(ratio <= 1.0 - EPS, below, ratio))


class Workload:
    def __init__(self):
        torch.manual_seed(0)
        self.actor, self.critic = mlp(OBS, ACT), mlp(OBS, 1)
        self.log_std = nn.Parameter(torch.zeros(ACT))
        params = [*self.actor.parameters(), *self.critic.parameters(), self.log_std]
        self.optimiser = torch.optim.Adam(params, lr=3e-4)
        self.obs = torch.randn(SAMPLES, OBS)
        self.actions = torch.randn(SAMPLES, ACT)
        self.old_log_prob = -8.0 + 0.1 * torch.randn(SAMPLES)
        self.advantages = torch.randn(SAMPLES)
        self.returns = torch.randn(SAMPLES)

    def gradient_step(self, rows):
        obs = self.obs[rows]
        policy = torch.distributions.Normal(self.actor(obs), self.log_std.exp())
        log_prob = policy.log_prob(self.actions[rows]).sum(dim=-1)
        ratio = (log_prob - self.old_log_prob[rows]).exp()
        adv = self.advantages[rows]
        surrogate = torch.min(ratio * adv, ppos_clip(ratio) * adv).mean()
        value_error = self.critic(obs).squeeze(-1) - self.returns[rows]
        entropy = policy.entropy().sum(dim=-1).mean()
        loss = -surrogate + 0.5 * value_error.pow(2).mean() - 0.0 * entropy
        self.optimiser.zero_grad()
        loss.backward()
        self.optimiser.step()

    def update(self):
        for _ in range(PASSES):
            order = torch.randperm(SAMPLES)
            for start in range(0, SAMPLES, MINIBATCH):
                self.gradient_step(order[start:start + MINIBATCH])


def seconds_of(work):
    start = time.perf_counter()
    work()
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("threads", nargs="?", type=int, default=1, help="torch threads (1)")
    threads = parser.parse_args().threads
    torch.set_num_threads(threads)

    w = Workload()
    for _ in range(20):  # warm-up: allocator, kernels
        w.gradient_step(torch.randint(0, SAMPLES, (MINIBATCH,)))
    update = min(seconds_of(w.update) for _ in range(3))
    print(f"W-upd torch threads={threads}: {SAMPLES * PASSES / update:.0f} sample-gradients/s "
          f"({update * 1e3:.1f} ms per update)")

    one = torch.randn(1, OBS)
    calls = 20000
    with torch.no_grad():
        for _ in range(200):
            w.actor(one)
        act = seconds_of(lambda: [w.actor(one) for _ in range(calls)])
    print(f"W-act torch threads={threads}: {calls / act:.0f} deterministic actions/s "
          f"({act / calls * 1e6:.1f} us each)")


if __name__ == "__main__":
    main()
