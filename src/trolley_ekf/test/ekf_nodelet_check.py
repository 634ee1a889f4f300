#!/usr/bin/env python3
"""Integration test of trolley_ekf/EkfNodelet on simulated time.

The test is the clock: it advances /clock in 20 ms steps and, at each step, publishes both
robots' odometry (50 Hz), their localization poses (10 Hz) and the marker (10 Hz) of a tandem
drive on a circle, then waits (lock-step) for the EKF's /trolley/state of that instant. It checks
that the state is valid and close to the truth, that bad inputs (NaN, wrong frame, an outlier)
do no harm, that tf map->assembly is published, and that stopping the follower's pose stream
makes the state invalid with a status and a diagnostic naming that sensor.
"""

import math
import random
import sys
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseWithCovarianceStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock, Log
from tf2_msgs.msg import TFMessage
from trolley_msgs.msg import AssemblyState

DT = 0.02  # odometry / clock step [s]
T0 = 1.0  # first sim time [s]
POSE_STOP = 4.0  # follower pose stream stops here [s]
T_END = 6.0
T_MAX = 60.0  # [s] sim time bound of the wait for the stale follower pose
STALE_WAIT_WALL = 10.0  # [s] wall-clock bound of that wait (failure guard only)
RADIUS = 5.0  # circle of the drive [m]
OMEGA = 0.08  # angular speed on the circle [rad/s] -> v = 0.4 m/s
POSE_SIGMA = 0.01  # [m]
YAW_SIGMA = 0.005  # [rad]
MARKER_SIGMA = 0.005  # [m]
POS_TOL = 0.05  # position error of each robot [m]
EP_TOL = 0.03  # stack stretch error [m]
PHI_TOL = 0.05  # bearing error [rad]
WAIT_WALL = 10.0  # lock-step wait for one state message (failure guard only; a loaded machine can stall
                  # the manager for seconds, and sim time waits for it) [s]
MANAGER = "ekf_test_manager"  # the nodelet manager of test/ekf_nodelet.test


def stamp(t):
    """Exact ROS time on the 1 ns grid (avoids 1.159999999 for 1.16, which would delay timers)."""
    ns = int(round(t * 1e9))
    return rospy.Time(ns // 1000000000, ns % 1000000000)


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


class EkfNodeletTest(unittest.TestCase):
    def setUp(self):
        self.l = rospy.get_param("/trolley/assembly/stack_length_table")[
            rospy.get_param("/trolley/assembly/trolley_count") - 1]
        self.delta = 2.0 * math.asin(self.l / (2.0 * RADIUS))  # leader ahead on the circle
        self.cond = threading.Condition()
        self.state = None
        self.tf_seen = False
        self.diag_follower_error = None
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.pose_pub = {r: rospy.Publisher("/%s/localization/pose" % r, PoseWithCovarianceStamped, queue_size=10)
                         for r in ("leader", "follower")}
        self.odom_pub = {r: rospy.Publisher("/%s/odom" % r, Odometry, queue_size=10) for r in ("leader", "follower")}
        self.marker_pub = rospy.Publisher("/trolley/marker", PoseWithCovarianceStamped, queue_size=10)
        self.state_sub = rospy.Subscriber("/trolley/state", AssemblyState, self.on_state, queue_size=50)
        rospy.Subscriber("/tf", TFMessage, self.on_tf, queue_size=50)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diag, queue_size=50)
        self.stale_log = None
        rospy.Subscriber("/rosout", Log, self.on_log, queue_size=200)
        self.rng = random.Random(4)

    # ---- callbacks ----
    def on_state(self, msg):
        with self.cond:
            self.state = msg
            self.cond.notify_all()

    def on_tf(self, msg):
        for t in msg.transforms:
            if t.header.frame_id == "map" and t.child_frame_id == "assembly":
                self.tf_seen = True

    def on_log(self, msg):
        if msg.level >= Log.WARN and "trolley_ekf" in msg.msg and "follower pose stale" in msg.msg:
            self.stale_log = msg.msg

    def on_diag(self, msg):
        for s in msg.status:
            if "follower pose" in s.name and s.level == DiagnosticStatus.ERROR and "stale" in s.message:
                self.diag_follower_error = s.message

    # ---- truth and messages ----
    def truth(self, t):
        """(x, y, yaw) of leader and follower on the circle, counter-clockwise."""
        poses = []
        for offset in (self.delta, 0.0):
            a = OMEGA * t + offset
            poses.append((RADIUS * math.cos(a), RADIUS * math.sin(a), wrap(a + math.pi / 2.0)))
        return poses

    def publish_clock(self, t):
        self.clock_pub.publish(Clock(clock=stamp(t)))

    def pose_msg(self, t, pose, frame="map", nan=False):
        m = PoseWithCovarianceStamped()
        m.header.stamp = stamp(t)
        m.header.frame_id = frame
        x = pose[0] + self.rng.gauss(0.0, POSE_SIGMA)
        y = pose[1] + self.rng.gauss(0.0, POSE_SIGMA)
        yaw = pose[2] + self.rng.gauss(0.0, YAW_SIGMA)
        m.pose.pose.position.x = float("nan") if nan else x
        m.pose.pose.position.y = y
        m.pose.pose.orientation.z = math.sin(yaw / 2.0)
        m.pose.pose.orientation.w = math.cos(yaw / 2.0)
        cov = [0.0] * 36
        cov[0] = cov[7] = POSE_SIGMA ** 2
        cov[14] = cov[21] = cov[28] = 1e6
        cov[35] = YAW_SIGMA ** 2
        m.pose.covariance = cov
        return m

    def odom_msg(self, t, robot):
        m = Odometry()
        m.header.stamp = stamp(t)
        m.header.frame_id = robot + "/odom"
        m.child_frame_id = robot + "/base_link"
        m.twist.twist.linear.x = OMEGA * RADIUS
        m.twist.twist.angular.z = OMEGA
        return m

    def marker_msg(self, t, leader, follower, outlier=False):
        dx, dy = leader[0] - follower[0], leader[1] - follower[1]
        c, s = math.cos(follower[2]), math.sin(follower[2])
        m = PoseWithCovarianceStamped()
        m.header.stamp = stamp(t)
        m.header.frame_id = "follower/base_link"
        m.pose.pose.position.x = c * dx + s * dy + self.rng.gauss(0.0, MARKER_SIGMA) + (0.5 if outlier else 0.0)
        m.pose.pose.position.y = -s * dx + c * dy + self.rng.gauss(0.0, MARKER_SIGMA)
        m.pose.pose.orientation.w = 1.0
        cov = [0.0] * 36
        cov[0] = cov[7] = MARKER_SIGMA ** 2
        m.pose.covariance = cov
        return m

    def clock_reaches_manager(self):
        """True once the EKF's manager is subscribed to OUR /clock publisher. get_num_connections() > 0
        alone was also satisfied by this node's own /clock subscription: the first clock steps could then
        be lost by the manager, whose time did not advance ("no /trolley/state for t = ...")."""
        conns = getattr(self.clock_pub.impl, "connections", [])
        return any(MANAGER in (getattr(c, "endpoint_id", "") or "") for c in conns)

    def wait_connections(self):
        """Start-up handshake: every input connected to the EKF and /trolley/state connected to us
        (else the first states could be lost before our subscriber is connected)."""
        pubs = [self.clock_pub, self.marker_pub] + list(self.pose_pub.values()) + list(self.odom_pub.values())
        deadline = time.monotonic() + 20.0
        while time.monotonic() < deadline and not rospy.is_shutdown():
            if (all(p.get_num_connections() > 0 for p in pubs) and self.state_sub.get_num_connections() > 0
                    and self.clock_reaches_manager()):
                for _ in range(3):  # the manager now holds T0
                    self.publish_clock(T0)
                    time.sleep(0.05)
                return True
            self.publish_clock(T0)
            time.sleep(0.05)  # start-up only: waiting for the nodelet to subscribe
        return False

    def wait_state(self, t):
        """Lock-step: wait until a /trolley/state of this step (or the previous one) arrived."""
        deadline = time.monotonic() + WAIT_WALL
        with self.cond:
            while self.state is None or self.state.header.stamp.to_sec() < t - DT - 1e-6:
                remaining = deadline - time.monotonic()
                if remaining <= 0.0 or rospy.is_shutdown():
                    return None
                self.cond.wait(remaining)
            return self.state

    def test_tracks_truth_and_flags_stale_pose(self):
        self.assertTrue(self.wait_connections(), "EKF nodelet did not subscribe")
        steps = int(round((T_END - T0) / DT))
        checked = 0
        invalid_early = []
        max_err = 0.0
        stale_seen = None
        pose_stop_wall = None
        k = -1
        while True:
            k += 1
            t = T0 + k * DT
            # Until T_END, and on until the stale follower pose and its diagnostic have been seen
            # (with stale_on_both_clocks the EKF also waits for the wall clock, and this loop runs
            # faster than real time), bounded by STALE_WAIT_WALL.
            if k > steps and ((stale_seen is not None and self.diag_follower_error is not None
                               and self.stale_log is not None)
                              or time.monotonic() - pose_stop_wall > STALE_WAIT_WALL or t > T_MAX):
                break
            if t >= POSE_STOP and pose_stop_wall is None:
                pose_stop_wall = time.monotonic()
            leader, follower = self.truth(t)
            self.publish_clock(t)
            for robot in ("leader", "follower"):
                self.odom_pub[robot].publish(self.odom_msg(t, robot))
            if k % 5 == 0:
                self.pose_pub["leader"].publish(self.pose_msg(t, leader))
            if k % 5 == 2 and t < POSE_STOP:
                self.pose_pub["follower"].publish(self.pose_msg(t, follower))
            if k % 5 == 3:
                self.marker_pub.publish(self.marker_msg(t, leader, follower, outlier=(k == 103)))
            # Bad inputs that must do no harm.
            if k == 60:
                self.pose_pub["leader"].publish(self.pose_msg(t, leader, nan=True))
            if k == 70:
                self.pose_pub["follower"].publish(self.pose_msg(t, follower, frame="odom"))

            if k == 0:
                # Step 0 publishes the clock the start-up handshake already published (T0): no time
                # passes, so no timer event of the EKF is due. Its timer was started at T0 when
                # /clock had arrived before onInit (first event at T0 + 1/rate), or at 0 when not
                # (first event at T0): waiting for a state here made the test depend on that race
                # ("no /trolley/state for t = 1.00 s"). Lock-step starts with the first advance.
                continue
            st = self.wait_state(t)
            self.assertIsNotNone(st, "no /trolley/state for t = %.2f s" % t)
            if t < T0 + 0.5:
                continue  # warm-up
            if t < POSE_STOP + 0.3:  # the last follower pose is at POSE_STOP - 0.06; timeout 0.5 s
                if not st.valid:
                    invalid_early.append("%.2f: %s" % (t, st.status))
                    continue
                sl, sf = self.truth(st.header.stamp.to_sec())
                err_l = math.hypot(st.leader.x - sl[0], st.leader.y - sl[1])
                err_f = math.hypot(st.follower.x - sf[0], st.follower.y - sf[1])
                max_err = max(max_err, err_l, err_f)
                self.assertLess(err_l, POS_TOL, "leader error at %.2f s" % t)
                self.assertLess(err_f, POS_TOL, "follower error at %.2f s" % t)
                self.assertLess(abs(wrap(st.leader.theta - sl[2])), PHI_TOL)
                self.assertLess(abs(wrap(st.follower.theta - sf[2])), PHI_TOL)
                self.assertAlmostEqual(st.l, self.l, places=6)
                self.assertLess(abs(st.e_p - (st.r - st.l)), 1e-9)
                self.assertLess(abs(st.e_p), EP_TOL, "e_p at %.2f s" % t)  # truth keeps r = l exactly
                bearing = math.atan2(sl[1] - sf[1], sl[0] - sf[0])
                self.assertLess(abs(wrap(st.phi_leader - wrap(sl[2] - bearing))), PHI_TOL)
                self.assertLess(abs(wrap(st.phi_follower - wrap(sf[2] - bearing))), PHI_TOL)
                self.assertAlmostEqual(st.v_leader, OMEGA * RADIUS, places=6)
                self.assertEqual(len(st.covariance), 36)
                self.assertTrue(all(math.isfinite(c) for c in st.covariance))
                checked += 1
            elif t > POSE_STOP + 0.6 and stale_seen is None and not st.valid and "follower pose" in st.status:
                stale_seen = st.status
        rospy.loginfo("ekf_nodelet_check: %d states checked, max position error %.4f m; stale status '%s'",
                      checked, max_err, stale_seen)
        self.assertEqual(invalid_early, [], "state invalid while all sensors run")
        self.assertGreater(checked, 100)
        self.assertIsNotNone(stale_seen, "state did not become invalid naming the follower pose")
        self.assertIn("stale", stale_seen)
        self.assertNotIn("leader pose", stale_seen)
        self.assertTrue(self.tf_seen, "no tf map -> assembly")
        self.assertIsNotNone(self.diag_follower_error, "no ERROR diagnostic for the stale follower pose")
        self.assertIsNotNone(self.stale_log, "no WARN log line naming the stale follower pose")


if __name__ == "__main__":
    rospy.init_node("ekf_nodelet_check")
    rostest.rosrun("trolley_ekf", "ekf_nodelet_check", EkfNodeletTest, sys.argv)
