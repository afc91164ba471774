"""ppos.checkpoint and ppos.policy against the C++ side: a checkpoint of each preset (the
recommended one: tanh layers, observation normalisation, actions scaled from [-1, 1]; the
paper's: ReLU layers, a tanh-squashed mean, no normalisation, clipped actions) written by
ppos_train, read in NumPy, and its deterministic policy equal to what ppos_policy's get_action
service answers, to 1e-12, on a few hundred observations."""

import os
import signal
import socket
import struct
import subprocess
import tempfile
import time

import numpy as np
import pytest

from ppos.checkpoint import CheckpointError, load_checkpoint
from ppos.policy import DeterministicPolicy

BIN_DIR = os.environ.get("PPOS_BIN_DIR", os.path.join(os.path.dirname(__file__), "..", "..",
                                                      "devel", "lib", "ppos"))


def train(directory, preset):
    path = os.path.join(directory, "%s.ckpt" % preset)
    budget = "4096" if preset == "default" else "200"
    subprocess.run([os.path.join(BIN_DIR, "ppos_train"), "--task", "InvertedPendulum", "--preset",
                    preset, "--total-steps", budget, "--epochs", "1", "--test-episodes", "1",
                    "--threads", "1", "--checkpoint", path],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT, timeout=300)
    return path


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def checkpoints():
    with tempfile.TemporaryDirectory() as directory:
        yield {preset: train(directory, preset) for preset in ("default", "paper")}


@pytest.fixture(scope="module")
def served(checkpoints):
    """ppos_policy serving each checkpoint (serve.launch), on a master of this test's own."""
    import rospy  # noqa: F401  (rospy's service proxy below)
    from ppos.srv import GetAction
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port, ROS_HOSTNAME="localhost")
    launches = []
    try:
        proxies = {}
        for k, (preset, path) in enumerate(sorted(checkpoints.items())):
            ns = "served_%s" % preset
            launches.append(subprocess.Popen(
                ["roslaunch", "-p", str(port), "ppos", "serve.launch", "checkpoint:=" + path,
                 "ns:=" + ns], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT,
                start_new_session=True))
            if k == 0:
                time.sleep(3)  # the first launch starts the master
            proxies[preset] = "/%s/ppos_policy/get_action" % ns
        os.environ["ROS_MASTER_URI"] = env["ROS_MASTER_URI"]
        os.environ["ROS_HOSTNAME"] = "localhost"
        import rospy
        rospy.init_node("test_policy", anonymous=True, disable_signals=True)
        for name in proxies.values():
            rospy.wait_for_service(name, timeout=120)
        yield {preset: rospy.ServiceProxy(name, GetAction) for preset, name in proxies.items()}
    finally:
        for launch in launches:
            os.killpg(launch.pid, signal.SIGINT)
        for launch in launches:
            try:
                launch.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(launch.pid, signal.SIGKILL)


@pytest.mark.parametrize("preset", ["default", "paper"])
def test_the_numpy_policy_equals_get_action(checkpoints, served, preset):
    policy = DeterministicPolicy.from_file(checkpoints[preset])
    rng = np.random.default_rng(7)
    observations = rng.normal(scale=2.0, size=(300, policy.obs_dim))
    batch = policy(observations)
    worst = 0.0
    for obs, ours in zip(observations, batch):
        answer = served[preset](observation=list(obs))
        assert answer.success, answer.message
        worst = max(worst, float(np.max(np.abs(np.array(answer.action) - ours))))
        # One observation or a batch: the same to rounding (NumPy's BLAS may take another
        # summation order for a matrix-vector product than for a matrix product).
        np.testing.assert_allclose(policy(obs), ours, rtol=0, atol=1e-12)
    assert worst <= 1e-12, "largest difference %g" % worst


def test_the_checkpoint_holds_the_run(checkpoints):
    default = load_checkpoint(checkpoints["default"])
    assert default.metadata["task"] == "InvertedPendulum"
    assert default.config["actor_hidden"] == [64, 64] and default.config["activation"] == "tanh"
    assert default.env_steps == 4096 and default.updates == 2
    paper = load_checkpoint(checkpoints["paper"])
    assert paper.config["mean_squash"] and paper.config["actor_hidden"] == [128, 128]
    assert paper.config["budget_unit"] == "gradient_steps" and paper.gradient_steps >= 200


def test_a_damaged_file_is_an_error_naming_it(checkpoints, tmp_path):
    data = open(checkpoints["default"], "rb").read()
    cases = {"short": data[:20], "magic": b"X" + data[1:],
             "flipped": data[:len(data) // 2] + bytes([data[len(data) // 2] ^ 1]) + data[len(data) // 2 + 1:],
             "version": data[:8] + struct.pack("<I", 9) + data[12:]}
    expected = {"short": "shorter than", "magic": "bad magic", "flipped": "corrupted",
                "version": "format version 9"}
    for name, content in cases.items():
        path = tmp_path / (name + ".ckpt")
        path.write_bytes(content)
        with pytest.raises(CheckpointError) as error:
            load_checkpoint(str(path))
        assert str(path) in str(error.value) and expected[name] in str(error.value)
