#!/usr/bin/env python3
"""Start-up errors end the launch (issue 17): launch/sim.launch with a bad input must end by itself
within a bounded time, with the reason in its output and, with the recorder, a metrics.json whose
outcome is "aborted" and whose exit_code is non-zero. Before, each of these hung forever: the
simulator never published /clock, the spawners reported success (or failed silently), the recorder
waited on sim time, and roslaunch never ended.

Each case runs `roslaunch -p PORT launch/sim.launch ...` as a subprocess with its own master on a
free port and its own ROS_HOME, under a hard timeout (the test fails, never hangs). roslaunch itself
always exits 0 after a shutdown (its SIGINT handler ends cleanly); the run's status is the recorder's
exit code and metrics.json, which scripts/demo turns into its own exit status.
Run: python3 -m pytest -q src/trolley_bringup/test/startup_failure_test.py (in a sourced workspace)."""
import json
import os
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
SIM_LAUNCH = os.path.join(ROOT, "launch", "sim.launch")
LIMIT_S = 150.0  # wall seconds for the whole launch to end (it takes ~10-30 s on a loaded machine)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_launch(tmp, *args, during=None):
    """Runs sim.launch with args; returns (exit status, wall seconds, output). Kills it at LIMIT_S.
    during(master_uri, deadline, log_path): called while the launch runs (e.g. to kill a process)."""
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_HOME=os.path.join(tmp, "ros"),
               ROS_LOG_DIR=os.path.join(tmp, "ros", "log"), PYTHONUNBUFFERED="1")
    env["PATH"] = "/usr/bin:" + env.get("PATH", "")
    cmd = ["roslaunch", "-p", str(port), "--no-summary", SIM_LAUNCH, "joint_states:=false", "lidar_rings:=8"] + list(args)
    t0 = time.monotonic()
    log_path = os.path.join(tmp, "launch.out")
    log = open(log_path, "wb")
    p = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)

    def stop():
        os.killpg(p.pid, signal.SIGINT)
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()

    try:
        if during is not None:
            during(env["ROS_MASTER_URI"], t0 + LIMIT_S, log_path)
        p.wait(timeout=max(1.0, LIMIT_S - (time.monotonic() - t0)))
        status = p.returncode
    except subprocess.TimeoutExpired:
        stop()
        status = None
    except BaseException:
        stop()
        raise
    finally:
        log.close()
    with open(log_path, "rb") as f:
        out = f.read()
    return status, time.monotonic() - t0, out.decode("utf-8", "replace")


def kill_leader_manager_once_running(master_uri, deadline, log_path):
    """Waits until the run is under way (every component loaded, the recorder has sent the goal),
    then kills /leader_manager (which hosts the simulator)."""
    import xmlrpc.client
    while time.monotonic() < deadline - 60.0:
        with open(log_path, "rb") as f:
            if b"sent to /trolley/transport" in f.read():
                break
        time.sleep(0.5)
    else:
        raise AssertionError("the run never started (no goal sent)")
    master = xmlrpc.client.ServerProxy(master_uri)
    _, _, uri = master.lookupNode("/startup_failure_test", "/leader_manager")
    _, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/startup_failure_test")
    os.kill(pid, signal.SIGKILL)


def write_truncated_map(tmp):
    """A copy of maps/narrow_space with its PGM cut in half."""
    maps = os.path.join(ROOT, "maps")
    shutil.copy(os.path.join(maps, "narrow_space.yaml"), os.path.join(tmp, "narrow_space.yaml"))
    with open(os.path.join(maps, "narrow_space.pgm"), "rb") as f:
        data = f.read()
    with open(os.path.join(tmp, "narrow_space.pgm"), "wb") as f:
        f.write(data[:len(data) // 2])
    return os.path.join(tmp, "narrow_space.yaml")


class StartupFailureTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="startup_failure_")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def assertEnded(self, status, wall, out):
        tail = out[-4000:]
        self.assertIsNotNone(status, "the launch did not end within %.0f s:\n%s" % (LIMIT_S, tail))
        self.assertLess(wall, LIMIT_S)
        return tail

    def metrics(self, out_dir, out):
        path = os.path.join(out_dir, "metrics.json")
        self.assertTrue(os.path.exists(path), "no metrics.json:\n" + out[-4000:])
        with open(path) as f:
            return json.load(f)

    def test_truncated_map_ends_the_launch_through_the_spawner(self):
        # no recorder: only the map server's spawner can end this launch
        status, wall, out = run_launch(self.tmp, "map_file:=" + write_truncated_map(self.tmp), "metrics:=false")
        tail = self.assertEnded(status, wall, out)
        self.assertIn("spawn_nodelet: /map_server (trolley_map_server/MapServerNodelet) failed to start:", out, tail)
        self.assertIn("truncated pixel data", out, tail)
        self.assertIn("; ending the launch", out, tail)

    def test_truncated_map_aborts_the_run_with_the_reason(self):
        out_dir = os.path.join(self.tmp, "out")
        status, wall, out = run_launch(self.tmp, "map_file:=" + write_truncated_map(self.tmp), "metrics:=true",
                                       "output_dir:=" + out_dir)
        tail = self.assertEnded(status, wall, out)
        m = self.metrics(out_dir, out)
        self.assertEqual(m["outcome"], "aborted", m)
        self.assertNotEqual(m["exit_code"], 0)
        # the recorder names the failed component (start-up failure) or the map mismatch (same file
        # name, another image): either way the run is aborted naming the truncated map
        self.assertIn("narrow_space", m["failure_reason"], tail)

    def test_zero_trolleys_ends_the_launch_naming_the_key(self):
        out_dir = os.path.join(self.tmp, "out")
        status, wall, out = run_launch(self.tmp, "trolleys:=0", "metrics:=true", "output_dir:=" + out_dir)
        tail = self.assertEnded(status, wall, out)
        self.assertIn("/trolley/assembly/trolley_count", out, tail)
        m = self.metrics(out_dir, out)
        self.assertEqual(m["outcome"], "aborted", m)
        self.assertEqual(m["exit_code"], 2)
        self.assertIn("/trolley/assembly/trolley_count", m["failure_reason"])

    def test_negative_trolleys_ends_the_launch_naming_the_key(self):
        # (with metrics:=false this launch ends too once every nodelet throws from onInit() on a bad
        # assembly, as the map server does; here the recorder's own check ends it in any case)
        out_dir = os.path.join(self.tmp, "out")
        status, wall, out = run_launch(self.tmp, "trolleys:=-3", "metrics:=true", "output_dir:=" + out_dir)
        tail = self.assertEnded(status, wall, out)
        self.assertIn("/trolley/assembly/trolley_count: must be >= 1, got integer -3", out, tail)
        m = self.metrics(out_dir, out)
        self.assertEqual(m["outcome"], "aborted", m)
        self.assertIn("/trolley/assembly/trolley_count: is -3", m["failure_reason"])

    def test_killed_simulator_manager_ends_the_run(self):
        # the leader's manager hosts the simulator: killed, /clock stops and nothing else ends the run
        out_dir = os.path.join(self.tmp, "out")
        status, wall, out = run_launch(self.tmp, "scenario:=tracking", "map:=tracking_area", "trolleys:=3",
                                       "metrics:=true", "output_dir:=" + out_dir, "clock_stall_timeout:=5",
                                       during=kill_leader_manager_once_running)
        tail = self.assertEnded(status, wall, out)
        m = self.metrics(out_dir, out)
        self.assertEqual(m["outcome"], "aborted", m)
        self.assertEqual(m["exit_code"], 2)
        self.assertIn("no /clock", m["failure_reason"], tail)

    def test_nan_stack_length_ends_the_launch(self):
        with open(os.path.join(ROOT, "config", "assembly.yaml")) as f:
            text = f.read()
        bad = os.path.join(self.tmp, "assembly.yaml")
        with open(bad, "w") as f:  # N = 5: the fifth entry of the table
            f.write(text.replace("1.7862, 1.9795,", "1.7862, .nan,"))
        out_dir = os.path.join(self.tmp, "out")
        status, wall, out = run_launch(self.tmp, "assembly_file:=" + bad, "metrics:=true", "output_dir:=" + out_dir)
        tail = self.assertEnded(status, wall, out)
        self.assertIn("/trolley/assembly/stack_length_table[4]: expected a finite number", out, tail)
        m = self.metrics(out_dir, out)
        self.assertEqual(m["outcome"], "aborted", m)
        self.assertIn("/trolley/assembly/stack_length_table[4]: expected a finite number", m["failure_reason"])


if __name__ == "__main__":
    unittest.main()
