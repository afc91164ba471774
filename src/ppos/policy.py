"""A checkpoint's deterministic policy as a NumPy function: what the trainer's and ppos_policy's
get_action services answer (core::DeterministicPolicy), without ROS or the C++ library.

    from ppos.policy import DeterministicPolicy
    policy = DeterministicPolicy.from_file("run.ckpt")
    action = policy(observation)          # [obs_dim] -> [act_dim]
    actions = policy(observations)        # [batch x obs_dim] -> [batch x act_dim]
"""

import numpy as np

from ppos.checkpoint import load_checkpoint


class DeterministicPolicy:
    """The mean action of a checkpoint's policy: observation normalisation with the saved
    statistics, the mean network (squashed into the action's high bound with mean_squash), and
    the map into the action bounds (scaled from [-1, 1] with action_scaling, else clipped)."""

    def __init__(self, checkpoint):
        c = checkpoint.config
        self.obs_dim, self.act_dim = checkpoint.obs_dim, checkpoint.act_dim
        self.actor = checkpoint.actor
        self.normalize = bool(c.get("obs_norm", True))
        self.obs_clip = float(c.get("obs_clip", 10.0))
        self.obs_mean = checkpoint.obs_mean
        self.obs_inv_std = 1.0 / np.sqrt(checkpoint.obs_var + checkpoint.obs_norm_epsilon)
        self.low, self.high = checkpoint.action_low, checkpoint.action_high
        self.scaling = bool(c.get("action_scaling", True))
        self.mean_bound = np.abs(self.high) if c.get("mean_squash", False) else None

    @classmethod
    def from_file(cls, path):
        return cls(load_checkpoint(path))

    def __call__(self, observation):
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        obs = np.atleast_2d(obs)
        if obs.shape[1] != self.obs_dim:
            raise ValueError("observation has %d values, expected %d" % (obs.shape[1], self.obs_dim))
        if not np.all(np.isfinite(obs)):
            raise ValueError("observation is not finite")
        x = obs
        if self.normalize:
            x = np.clip((obs - self.obs_mean) * self.obs_inv_std, -self.obs_clip, self.obs_clip)
        mean = self.actor(x)
        if self.mean_bound is not None:
            mean = np.tanh(mean) * self.mean_bound
        if self.scaling:
            actions = (np.clip(mean, -1.0, 1.0) + 1.0) * (0.5 * (self.high - self.low)) + self.low
        else:
            actions = np.clip(mean, self.low, self.high)
        return actions[0] if single else actions
