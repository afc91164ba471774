"""Reading ppos checkpoints (the C++ format of include/ppos/core/checkpoint.hpp, versions 1
and 2) into NumPy arrays, without ROS or the C++ library.

    from ppos.checkpoint import load_checkpoint
    ckpt = load_checkpoint("~/.ros/ppos_HalfCheetah_ppos_0.ckpt")
    ckpt.metadata["task"], ckpt.config["actor_hidden"], ckpt.actor.weights[0].shape

A file that is not a checkpoint, is truncated, corrupted (its FNV-1a hash) or of an unknown
version raises CheckpointError naming the file and what is wrong.
"""

import os
import struct

import numpy as np

MAGIC = b"PPOSCKPT"
HEADER_BYTES = 28
READABLE_VERSIONS = (1, 2)


class CheckpointError(Exception):
    """A file that cannot be read as a ppos checkpoint; the message names the file."""


class _Reader:
    """Little-endian reading with bounds checks, as core::BinaryReader."""

    def __init__(self, data, source):
        self.data, self.offset, self.source = data, 0, source

    def need(self, n, what):
        if n > len(self.data) - self.offset:
            raise CheckpointError("%s: truncated: %s at byte %d needs %d bytes, %d left"
                                  % (self.source, what, self.offset, n, len(self.data) - self.offset))

    def unpack(self, fmt, what):
        size = struct.calcsize(fmt)
        self.need(size, what)
        value = struct.unpack_from(fmt, self.data, self.offset)[0]
        self.offset += size
        return value

    def u8(self, what="u8"):
        return self.unpack("<B", what)

    def u64(self, what="u64"):
        return self.unpack("<Q", what)

    def i64(self, what="i64"):
        return self.unpack("<q", what)

    def f64(self, what="f64"):
        return self.unpack("<d", what)

    def str(self, what="string"):
        n = self.u64(what + " length")
        self.need(n, what)
        text = bytes(self.data[self.offset:self.offset + n]).decode("utf-8")
        self.offset += n
        return text

    def vec(self, size=None, what="vector"):
        n = self.u64(what + " length")
        if size is not None and n != size:
            raise CheckpointError("%s: %s has %d values, expected %d" % (self.source, what, n, size))
        self.need(8 * n, what)
        values = np.frombuffer(self.data, dtype="<f8", count=n, offset=self.offset).copy()
        self.offset += 8 * n
        return values


def fnv1a64(data):
    h = 0xcbf29ce484222325
    for byte in data:
        h = ((h ^ byte) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def parse_config(text):
    """PpoConfig::to_text() as a dict of typed values (lists of ints for the layer sizes)."""
    config = {}
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        key, _, value = line.partition("=")
        key, value = key.strip(), value.strip()
        if key in ("actor_hidden", "critic_hidden"):
            config[key] = [int(v) for v in value.split(",") if v]
        elif value in ("true", "false"):
            config[key] = value == "true"
        else:
            try:
                config[key] = int(value)
            except ValueError:
                try:
                    config[key] = float(value)
                except ValueError:
                    config[key] = value
    return config


class Mlp:
    """An Mlp's parameters in its flat layout (src/core/mlp.cpp): per layer the weight matrix
    [out x in], column-major, then the bias [out]."""

    def __init__(self, params, sizes, activation):
        self.sizes, self.activation = list(sizes), activation
        self.weights, self.biases = [], []
        offset = 0
        for n_in, n_out in zip(self.sizes[:-1], self.sizes[1:]):
            self.weights.append(params[offset:offset + n_in * n_out].reshape(n_in, n_out).T)
            offset += n_in * n_out
            self.biases.append(params[offset:offset + n_out])
            offset += n_out
        if offset != len(params):
            raise ValueError("%d parameters for layers %s, expected %d" % (len(params), sizes, offset))

    @staticmethod
    def parameter_count(sizes):
        return sum((a + 1) * b for a, b in zip(sizes[:-1], sizes[1:]))

    def __call__(self, x):
        """x [batch x in] -> [batch x out]."""
        h = np.asarray(x, dtype=np.float64)
        for k, (w, b) in enumerate(zip(self.weights, self.biases)):
            h = h @ w.T + b
            if k + 1 < len(self.weights):
                h = np.maximum(h, 0.0) if self.activation == "relu" else np.tanh(h)
        return h


class Checkpoint:
    """Everything a checkpoint holds: metadata, configuration, networks and their statistics."""

    def __init__(self, path, verify_hash=True):
        self.path = os.path.expanduser(path)
        source = "checkpoint '%s'" % self.path
        try:
            with open(self.path, "rb") as f:
                data = f.read()
        except OSError as e:
            raise CheckpointError("%s: %s" % (source, e.strerror))
        if len(data) < HEADER_BYTES:
            raise CheckpointError("%s: file is %d bytes, shorter than the %d-byte header"
                                  % (source, len(data), HEADER_BYTES))
        if data[:8] != MAGIC:
            raise CheckpointError("%s: not a ppos checkpoint (bad magic)" % source)
        self.version, length, digest = struct.unpack_from("<IQQ", data, 8)
        if self.version not in READABLE_VERSIONS:
            raise CheckpointError("%s: format version %d is not supported (this reads %s)"
                                  % (source, self.version, READABLE_VERSIONS))
        payload = memoryview(data)[HEADER_BYTES:]
        if length != len(payload):
            raise CheckpointError("%s: truncated or padded: header says %d payload bytes, file has %d"
                                  % (source, length, len(payload)))
        if verify_hash and fnv1a64(payload) != digest:
            raise CheckpointError("%s: corrupted (payload hash does not match the header)" % source)
        r = _Reader(payload, source)
        self.ppos_version = r.str("ppos version")
        self.metadata = {}
        for _ in range(r.u64("metadata count")):
            key = r.str("metadata key")
            self.metadata[key] = r.str("metadata value")
        self.config_text = r.str("configuration")
        self.config = parse_config(self.config_text)
        self.obs_dim, self.act_dim = r.i64("obs_dim"), r.i64("act_dim")
        if not (0 < self.obs_dim <= 10**6 and 0 < self.act_dim <= 10**6):
            raise CheckpointError("%s: implausible dimensions obs %d act %d"
                                  % (source, self.obs_dim, self.act_dim))
        self.action_low = r.vec(self.act_dim, "action_low")
        self.action_high = r.vec(self.act_dim, "action_high")
        # Version 1 did not store the learner's constants: its code used these.
        self.obs_norm_epsilon, self.reward_scale_epsilon = 1e-8, 1e-8
        self.adam_betas, self.adam_epsilon = (0.9, 0.999), 1e-8
        if self.version >= 2:
            self.obs_norm_epsilon, self.reward_scale_epsilon = r.f64(), r.f64()
            self.adam_betas = (r.f64(), r.f64())
            self.adam_epsilon = r.f64()
        activation = self.config.get("activation", "relu")
        actor_sizes = [self.obs_dim] + self.config.get("actor_hidden", []) + [self.act_dim]
        critic_sizes = [self.obs_dim] + self.config.get("critic_hidden", []) + [1]
        self.actor = Mlp(r.vec(Mlp.parameter_count(actor_sizes), "actor parameters"),
                         actor_sizes, activation)
        self.log_std = r.vec(self.act_dim, "log_std")
        self.critic = Mlp(r.vec(Mlp.parameter_count(critic_sizes), "critic parameters"),
                          critic_sizes, activation)
        self.obs_count = r.f64("observation count")
        self.obs_mean = r.vec(self.obs_dim, "observation mean")
        self.obs_var = r.vec(self.obs_dim, "observation variance")
        self.return_count = r.f64("return count")
        self.return_mean = r.vec(1, "return mean")
        self.return_var = r.vec(1, "return variance")
        self.discounted_returns = r.vec(None, "discounted returns")
        self.adam_steps = r.i64("Adam step count")
        for name, count in (("actor", Mlp.parameter_count(actor_sizes)), ("log_std", self.act_dim),
                            ("critic", Mlp.parameter_count(critic_sizes))):
            r.vec(count, "Adam first moment " + name)
            r.vec(count, "Adam second moment " + name)
        self.env_steps, self.updates = r.i64("env_steps"), r.i64("updates")
        self.learning_rate = r.f64("learning rate")
        for _ in range(4):
            r.u64("RNG state")
        r.u8("RNG spare flag")
        r.f64("RNG spare normal")
        if r.offset != len(payload):
            raise CheckpointError("%s: %d unexpected bytes after the learner state"
                                  % (source, len(payload) - r.offset))

    @property
    def gradient_steps(self):
        """Minibatch updates so far (Adam's step count)."""
        return self.adam_steps


def load_checkpoint(path, verify_hash=True):
    """The Checkpoint at `path` (verify_hash=False skips the FNV-1a check: slow in Python for
    very large files)."""
    return Checkpoint(path, verify_hash)
