"""scripts/main_job.sh picks its master's port: a free one unless ROS_MASTER_URI is set, so
that two main jobs on one host do not share 11311 (where each killed the other's nodes, of the
same names). PPOS_MAIN_JOB_DRY_RUN=1 makes the script print the URI and stop."""

import os
import socket
import subprocess
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "main_job.sh")


def master_uri(env_update):
    env = {k: v for k, v in os.environ.items() if k != "ROS_MASTER_URI"}
    env.update(env_update)
    env["PPOS_MAIN_JOB_DRY_RUN"] = "1"
    out = subprocess.run(["bash", SCRIPT], env=env, check=True, capture_output=True, text=True,
                         timeout=60).stdout
    line = [l for l in out.splitlines() if l.startswith("ROS_MASTER_URI=")]
    return line[-1].split("=", 1)[1]


class MainJobMasterPort(unittest.TestCase):
    def test_a_free_port_when_no_master_is_given(self):
        taken = socket.socket()
        try:
            try:
                taken.bind(("127.0.0.1", 11311))  # as another job's master would
            except OSError:
                pass  # 11311 is taken already: the same for the test
            taken.listen(1)
            uri = master_uri({})
            port = int(uri.rsplit(":", 1)[1])
            self.assertTrue(uri.startswith("http://localhost:"), uri)
            self.assertNotEqual(port, 11311)
            probe = socket.socket()
            probe.bind(("127.0.0.1", port))  # free
            probe.close()
        finally:
            taken.close()

    def test_two_jobs_get_ports_of_their_own(self):
        self.assertNotEqual(master_uri({}), master_uri({}))

    def test_a_given_master_is_kept(self):
        self.assertEqual(master_uri({"ROS_MASTER_URI": "http://localhost:12345"}),
                         "http://localhost:12345")


if __name__ == "__main__":
    unittest.main()
