#!/usr/bin/python3
"""The fault injector and recorder of scripts/two-machine, a rospy node run in the world's network
namespace. Waits until both robots move at cruise speed for `fault_after` s of sim time, then injects
the fault (wifi0 down for S s of sim time, or the follower computer killed and its launch restarted),
records /sim/ground_truth, /trolley/state's validity changes, the transport's action result and the
TCP connections between the two robots before and after, and writes everything to `out` (JSON) once
the metrics recorder is done (/trolley/experiment/done) or the node is shut down.

Usage (by scripts/two-machine): two_machine_monitor.py CONFIG.json"""
import json
import os
import signal
import subprocess
import sys
import threading
import time

import rospy
from std_msgs.msg import String
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from trolley_msgs.msg import AssemblyState, NmpcStatus, TransportActionResult

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
import two_machine_lib as tml  # noqa: E402

CRUISE = 0.25  # [m/s] both robots faster than this = moving at cruise speed


class Monitor:
    def __init__(self, cfg):
        self.cfg = cfg
        self.kind, self.duration = tml.parse_fault(cfg["fault"])
        self.lock = threading.Lock()
        self.truth = []        # (t, vL, vF, e_p, phiL, phiF)
        self.validity = []     # (t, valid, status) on change
        self.nmpc = []         # (t, "ok" | "fallback" | "stopping: <message>") on change
        self.results = []      # (t, status, result_code, message)
        self.events = []       # (t sim, wall, what)
        self.tcp = {}
        self.cruise_since = None
        self.done = threading.Event()
        self.follower_procs = []
        rospy.Subscriber("/sim/ground_truth", AssemblyState, self.on_truth, queue_size=100)
        rospy.Subscriber("/trolley/state", AssemblyState, self.on_state, queue_size=100)
        rospy.Subscriber("/trolley/nmpc/status", NmpcStatus, self.on_nmpc, queue_size=100)
        rospy.Subscriber("/trolley/transport/result", TransportActionResult, self.on_result, queue_size=10)
        # the commands as the world sees them (over its LAN from the leader) and the follower driver's odometry
        self.cmd = {"leader": [], "follower": []}
        self.odom = []
        for robot in ("leader", "follower"):
            rospy.Subscriber("/%s/cmd_vel" % robot, Twist, self.on_cmd, callback_args=robot, queue_size=50)
        rospy.Subscriber("/follower/odom", Odometry, self.on_odom, queue_size=100)
        # what each robot's drives command to their wheels (the drive emulators, in the world): when the brake starts
        self.wheels = {"leader": [], "follower": []}
        for robot in ("leader", "follower"):
            rospy.Subscriber("/%s/wheels/command" % robot, JointState, self.on_wheels, callback_args=robot,
                             queue_size=100)
        rospy.Subscriber("/trolley/experiment/done", String, lambda m: self.done.set(), queue_size=1)

    def on_truth(self, m):
        t = m.header.stamp.to_sec()
        with self.lock:
            self.truth.append((t, m.v_leader, m.v_follower, m.e_p, m.phi_leader, m.phi_follower))
            if abs(m.v_leader) > CRUISE and abs(m.v_follower) > CRUISE:
                if self.cruise_since is None:
                    self.cruise_since = t
            else:
                self.cruise_since = None

    def on_cmd(self, m, robot):
        rows = self.cmd[robot]
        if len(rows) < 20000:
            rows.append((self.now(), m.linear.x, m.angular.z))

    def on_wheels(self, m, robot):
        rows = self.wheels[robot]
        if len(rows) < 30000 and m.velocity:
            rows.append((m.header.stamp.to_sec(), self.now(), sum(m.velocity) / len(m.velocity)))

    def on_odom(self, m):
        if len(self.odom) < 20000:
            self.odom.append((m.header.stamp.to_sec(), self.now(), m.twist.twist.linear.x))

    def on_state(self, m):
        if not self.validity or self.validity[-1][1] != m.valid or (not m.valid and self.validity[-1][2] != m.status
                                                                        and len(self.validity) < 2000):
            self.validity.append((m.header.stamp.to_sec(), bool(m.valid), m.status))

    def on_nmpc(self, m):
        what = "stopping: %s" % m.message if m.stopping else ("fallback" if m.fallback else "ok")
        if not self.nmpc or self.nmpc[-1][1] != what:
            if len(self.nmpc) < 2000:  # (stamp, what, the cycle it belongs to, received)
                self.nmpc.append((m.header.stamp.to_sec(), what, m.cycle_time.to_sec(), self.now()))

    def on_result(self, m):
        self.results.append((m.header.stamp.to_sec(), m.status.status, m.result.result_code, m.result.message))

    def now(self):
        return rospy.get_rostime().to_sec()

    def mark(self, what, before=None):
        """(sim time, wall time, what, sim time of the newest ground truth, (sim, wall) just before the action)"""
        with self.lock:
            newest = self.truth[-1][0] if self.truth else None
        self.events.append((self.now(), time.monotonic(), what, newest, before))
        rospy.logwarn("two_machine_monitor: %s", what)

    def wait_sim(self, t_end):
        while not rospy.is_shutdown() and not self.done.is_set() and self.now() < t_end:
            time.sleep(0.005)

    def connections(self):
        """Established TCP connections between the two robots' ROS_IPs, seen from the leader."""
        p = subprocess.run(["ip", "netns", "exec", self.cfg["leader_ns"], "ss", "-tnH", "state", "established"],
                           stdout=subprocess.PIPE, universal_newlines=True)
        conns = set()
        for line in p.stdout.splitlines():
            f = line.split()
            if len(f) >= 4 and self.cfg["follower_ip"] in f[-1] and self.cfg["leader_ip"] in f[-2]:
                conns.add(f[-2] + " " + f[-1])
        return sorted(conns)

    def link(self, state):
        sides = {"follower": [self.cfg["follower_ns"]], "leader": [self.cfg["leader_ns"]],
                 "both": [self.cfg["follower_ns"], self.cfg["leader_ns"]]}[self.cfg["drop_side"]]
        for ns in sides:
            subprocess.run(["ip", "-n", ns, "link", "set", "wifi0", state], check=True)

    def kill_follower(self):
        out = subprocess.run(["ip", "netns", "pids", self.cfg["follower_ns"]], stdout=subprocess.PIPE,
                             universal_newlines=True).stdout.split()
        for pid in out:
            try:
                os.kill(int(pid), signal.SIGKILL)
            except ProcessLookupError:
                pass
        return len(out)

    def restart_follower(self):
        self.follower_procs = []
        for log_path, argv in self.cfg["follower_boot"]:
            log = open(log_path, "w")
            self.follower_procs.append(subprocess.Popen(argv, env=self.cfg["follower_env"], stdout=log,
                                                        stderr=subprocess.STDOUT, start_new_session=True))

    def inject(self):
        if self.kind == "none":
            return
        while not rospy.is_shutdown() and not self.done.is_set():
            with self.lock:
                since = self.cruise_since
                t = self.truth[-1][0] if self.truth else 0.0
            if since is not None and t - since >= self.cfg["fault_after"]:
                break
            time.sleep(0.01)
        if rospy.is_shutdown() or self.done.is_set():
            self.mark("fault not injected: the run ended before the assembly cruised for %.1f s"
                      % self.cfg["fault_after"])
            return
        self.tcp["before"] = self.connections()
        if self.kind == "link":
            before = (self.now(), time.monotonic())
            self.link("down")
            self.mark(before=before, what="drop: wifi0 down (%s side) for %.2f s" % (self.cfg["drop_side"], self.duration))
            self.wait_sim(self.events[-1][0] + self.duration)
            self.link("up")
            self.mark("return: wifi0 up")
        else:
            n = self.kill_follower()
            self.mark("drop: follower computer killed (%d processes, SIGKILL)" % n)
            self.wait_sim(self.events[-1][0] + self.cfg["reboot_downtime"])
            self.restart_follower()
            self.mark("return: follower.launch (and its relays) restarted")
        t_ret = self.events[-1][0]
        self.wait_sim(t_ret + 3.0)
        self.tcp["after_3s"] = self.connections()

    def write(self):
        with self.lock:
            data = dict(fault=self.cfg["fault"], kind=self.kind, duration=self.duration, events=self.events,
                        truth=self.truth, validity=self.validity, nmpc=self.nmpc, results=self.results,
                        tcp=self.tcp, cmd=self.cmd, follower_odom=self.odom, wheels=self.wheels)
        tmp = self.cfg["out"] + ".tmp"
        with open(tmp, "w") as f:
            json.dump(data, f)
        os.rename(tmp, self.cfg["out"])


def main():
    with open(sys.argv[1]) as f:
        cfg = json.load(f)
    rospy.init_node("two_machine_monitor", disable_signals=True)
    mon = Monitor(cfg)
    injector = threading.Thread(target=mon.inject, daemon=True)
    injector.start()
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    while not (mon.done.is_set() or stop.is_set() or rospy.is_shutdown()):
        time.sleep(0.2)
    time.sleep(0.5)
    mon.write()
    rospy.signal_shutdown("done")


if __name__ == "__main__":
    main()
