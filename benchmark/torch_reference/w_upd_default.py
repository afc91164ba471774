#!/usr/bin/env python3
"""PyTorch side of ppos_bench_core's W-upd-default workload (benchmark/bench_core.cpp).

One PPO update of the recommended networks (config/base.yaml) on HalfCheetah-sized data: actor
17-64-64-6 and critic 17-64-64-1 with tanh hidden layers, a state-independent log standard
deviation, one Adam optimiser, the gradient norm of actor and critic clipped to 0.5. A rollout
of 2,048 random samples in shuffled minibatches of 64, ten passes: 320 Adam steps. One thread.
Figure: samples that got a gradient per second (mean of two updates after a warm-up one).

    taskset -c 0 /usr/bin/python3 w_upd_default.py

The result line is parsed by ppos_bench_core; keep its wording.
"""
import time

import torch
from torch import nn

OBS, ACT, WIDTH = 17, 6, 64
SAMPLES, MINIBATCH, PASSES = 2048, 64, 10
EPS, VALUE_WEIGHT, MAX_GRAD_NORM = 0.2, 0.25, 0.5


def tanh_mlp(outputs):
    return nn.Sequential(nn.Linear(OBS, WIDTH), nn.Tanh(), nn.Linear(WIDTH, WIDTH), nn.Tanh(),
                         nn.Linear(WIDTH, outputs))


def main():
    torch.set_num_threads(1)
    torch.manual_seed(0)
    actor, critic = tanh_mlp(ACT), tanh_mlp(1)
    log_std = nn.Parameter(torch.zeros(ACT))
    networks = [*actor.parameters(), *critic.parameters()]
    optimiser = torch.optim.Adam(networks + [log_std], lr=3e-4)

    obs = torch.randn(SAMPLES, OBS)
    actions = torch.randn(SAMPLES, ACT)
    old_log_prob = -8.0 + 0.1 * torch.randn(SAMPLES)
    advantages = torch.randn(SAMPLES)
    returns = torch.randn(SAMPLES)

    def update():
        for _ in range(PASSES):
            order = torch.randperm(SAMPLES)
            for start in range(0, SAMPLES, MINIBATCH):
                rows = order[start:start + MINIBATCH]
                policy = torch.distributions.Normal(actor(obs[rows]), log_std.exp())
                ratio = (policy.log_prob(actions[rows]).sum(dim=-1) - old_log_prob[rows]).exp()
                adv = advantages[rows]
                surrogate = torch.min(ratio * adv, ratio.clamp(1 - EPS, 1 + EPS) * adv).mean()
                value_error = critic(obs[rows]).squeeze(-1) - returns[rows]
                loss = -surrogate + VALUE_WEIGHT * value_error.pow(2).mean()
                optimiser.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(networks, MAX_GRAD_NORM)
                optimiser.step()

    update()  # warm-up
    start = time.perf_counter()
    update()
    update()
    seconds = (time.perf_counter() - start) / 2
    print(f"torch 2x64 tanh mb64: {SAMPLES * PASSES / seconds:.0f} sample-gradients/s")


if __name__ == "__main__":
    main()
