#!/usr/bin/env python3
"""rostest node: drives trolley_localization/LocalizationNodelet with a synthetic world on sim time.

Publishes /clock, a latched /map (a 12 x 8 m room with boxes), tf leader/odom -> leader/base_link
(the robot standing, then driving) and leader/base_link -> leader/lidar, and /leader/lidar/points
ray-cast in that map (x y z intensity ring). Checks: no pose before an initial pose (diagnostics
WARN), /leader/initialpose -> a pose near the truth with a sane covariance and tf map -> leader/odom,
the global_localization service, and bad inputs (a cloud without x, a NaN initial pose, an empty
cloud): an ERROR naming the problem, the pose kept, still alive afterwards."""
import math
import struct
import threading
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseWithCovarianceStamped, TransformStamped
from nav_msgs.msg import OccupancyGrid
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import PointCloud2, PointField
from std_srvs.srv import Empty

RES = 0.05
W, H = 240, 160


def make_grid():
    g = np.zeros((H, W), dtype=np.int8)
    g[0, :] = g[-1, :] = g[:, 0] = g[:, -1] = 100
    g[40:52, 60:72] = 100      # boxes (rows = y, cols = x)
    g[100:140, 150:154] = 100
    g[20:26, 180:220] = 100
    g[110:118, 30:60] = 100
    return g


GRID = make_grid()


def cast(x, y, yaw, n=360, max_range=15.0):
    """Ranges from (x, y) at n angles (sensor frame -pi..pi), 1 cm steps."""
    ang = -math.pi + 2 * math.pi * np.arange(n) / n
    steps = np.arange(0.01, max_range, 0.01)
    px = x + np.outer(np.cos(yaw + ang), steps)
    py = y + np.outer(np.sin(yaw + ang), steps)
    cx = np.clip((px / RES).astype(int), 0, W - 1)
    cy = np.clip((py / RES).astype(int), 0, H - 1)
    hit = GRID[cy, cx] >= 65
    first = np.where(hit.any(axis=1), hit.argmax(axis=1), len(steps) - 1)
    return ang, steps[first]


def cloud_msg(stamp, x, y, yaw, fields=("x", "y", "z", "intensity", "ring"), empty=False):
    ang, r = cast(x + 0.2 * math.cos(yaw), y + 0.2 * math.sin(yaw), yaw)
    m = PointCloud2()
    m.header.stamp = stamp
    m.header.frame_id = "leader/lidar"
    m.height = 1
    off = 0
    for name in fields:
        dt = PointField.UINT16 if name == "ring" else PointField.FLOAT32
        m.fields.append(PointField(name=name, offset=off, datatype=dt, count=1))
        off += 2 if name == "ring" else 4
    m.point_step = off
    pts = []
    if not empty:
        for ring, z in enumerate((0.3, 0.0, -0.3)):  # 3 rings, all inside the height band
            for a, d in zip(ang, r):
                vals = {"x": d * math.cos(a), "y": d * math.sin(a), "z": z, "intensity": 40.0, "ring": ring}
                pts.append(b"".join(struct.pack("<H" if n == "ring" else "<f", vals[n]) for n in fields))
    m.width = len(pts)
    m.row_step = m.point_step * m.width
    m.data = b"".join(pts)
    m.is_dense = True
    return m


class LocalizationNodeletTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("localization_nodelet_check")
        cls.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        cls.map_pub = rospy.Publisher("/map", OccupancyGrid, queue_size=1, latch=True)
        cls.cloud_pub = rospy.Publisher("/leader/lidar/points", PointCloud2, queue_size=2)
        cls.init_pub = rospy.Publisher("/leader/initialpose", PoseWithCovarianceStamped, queue_size=1)
        cls.tf_pub = tf2_ros.TransformBroadcaster()
        cls.static_pub = tf2_ros.StaticTransformBroadcaster()
        cls.poses, cls.diags = [], []
        rospy.Subscriber("/leader/localization/pose", PoseWithCovarianceStamped, cls.poses.append)
        rospy.Subscriber("/diagnostics", DiagnosticArray,
                         lambda m: cls.diags.extend(s for s in m.status if "localization" in s.name))
        cls.t = 1.0
        cls.direction = 1.0
        cls.truth = [3.0, 3.0, 0.3]  # base in map
        cls.odom = [0.0, 0.0, 0.0]   # base in odom
        m = OccupancyGrid()
        m.header.frame_id = "map"
        m.info.resolution = RES
        m.info.width, m.info.height = W, H
        m.info.origin.orientation.w = 1.0
        m.data = GRID.flatten().tolist()
        cls.map_pub.publish(m)
        st = TransformStamped()
        st.header.frame_id = "leader/base_link"
        st.child_frame_id = "leader/lidar"
        st.transform.translation.x, st.transform.translation.z = 0.2, 1.0
        st.transform.rotation.w = 1.0
        cls.static_pub.sendTransform(st)
        rospy.wait_for_service("/leader/global_localization", timeout=60.0)

    @classmethod
    def tick(cls, n=1, move=0.0, cloud=True, **kw):
        """n scan periods of 0.1 s; the robot drives `move` m per period, back and forth between x = 3 and 6."""
        for _ in range(n):
            if cls.truth[0] > 6.0:
                cls.direction = -1.0
            elif cls.truth[0] < 3.0:
                cls.direction = 1.0
            for k in range(10):  # odometry at 100 Hz
                cls.t += 0.01
                for s in (cls.truth, cls.odom):
                    s[0] += 0.1 * cls.direction * move * math.cos(s[2])
                    s[1] += 0.1 * cls.direction * move * math.sin(s[2])
                stamp = rospy.Time.from_sec(cls.t)
                cls.clock_pub.publish(Clock(clock=stamp))
                tf = TransformStamped()
                tf.header.stamp = stamp
                tf.header.frame_id = "leader/odom"
                tf.child_frame_id = "leader/base_link"
                tf.transform.translation.x, tf.transform.translation.y = cls.odom[0], cls.odom[1]
                tf.transform.rotation.z = math.sin(cls.odom[2] / 2)
                tf.transform.rotation.w = math.cos(cls.odom[2] / 2)
                cls.tf_pub.sendTransform(tf)
                rospy.rostime.wallsleep(0.002)
            if cloud:
                cls.cloud_pub.publish(cloud_msg(rospy.Time.from_sec(cls.t - 0.005), *cls.truth, **kw))
            rospy.rostime.wallsleep(0.02)

    def wait_for(self, cond, ticks=100, **kw):
        for _ in range(ticks):
            if cond():
                return True
            self.tick(**kw)
        return cond()

    def last_diag(self):
        return self.diags[-1] if self.diags else None

    def test_1_no_pose_before_an_initial_pose_then_initialpose(self):
        self.tick(10)
        self.assertEqual(len(self.poses), 0, "a pose before any initial pose")
        self.assertTrue(self.wait_for(lambda: self.last_diag() is not None and self.last_diag().level == 1))
        self.assertIn("initial pose", self.last_diag().message)
        p = PoseWithCovarianceStamped()
        p.header.frame_id = "map"
        p.pose.pose.position.x, p.pose.pose.position.y = self.truth[0] + 0.2, self.truth[1] - 0.15
        p.pose.pose.orientation.z, p.pose.pose.orientation.w = math.sin(0.35 / 2), math.cos(0.35 / 2)
        p.pose.covariance[0] = p.pose.covariance[7] = 0.09
        p.pose.covariance[35] = 0.02
        self.init_pub.publish(p)
        self.assertTrue(self.wait_for(lambda: len(self.poses) > 5, move=0.03), "no pose after initialpose")
        q = self.poses[-1].pose
        err = math.hypot(q.pose.position.x - self.truth[0], q.pose.position.y - self.truth[1])
        self.assertLess(err, 0.05)
        self.assertGreater(q.covariance[0], 0.0)
        self.assertLess(math.sqrt(q.covariance[0]), 0.2)
        self.assertEqual(self.poses[-1].header.frame_id, "map")
        buf = tf2_ros.Buffer()
        tf2_ros.TransformListener(buf)
        self.assertTrue(self.wait_for(lambda: buf.can_transform("map", "leader/odom", rospy.Time(0)), move=0.03))
        self.assertTrue(self.wait_for(lambda: self.last_diag().level == 0, move=0.03), self.last_diag().message)

    def test_2_bad_inputs_keep_the_pose(self):
        n = len(self.poses)
        self.tick(5, fields=("y", "z", "ring"))  # no x
        self.assertTrue(self.wait_for(lambda: self.last_diag().level == 2, ticks=10, fields=("y", "z", "ring")))
        self.assertIn("'x'", self.last_diag().message)
        self.tick(5, empty=True)
        self.assertEqual(self.last_diag().level, 2)
        # NaN initial pose: ignored
        p = PoseWithCovarianceStamped()
        p.header.frame_id = "map"
        p.pose.pose.position.x = float("nan")
        p.pose.pose.orientation.w = 1.0
        self.init_pub.publish(p)
        # the pose was kept (carried, its covariance growing) and the node is alive
        self.assertTrue(self.wait_for(lambda: len(self.poses) > n + 3, move=0.03))
        q = self.poses[-1].pose.pose.position
        self.assertLess(math.hypot(q.x - self.truth[0], q.y - self.truth[1]), 0.05)
        self.assertTrue(self.wait_for(lambda: self.last_diag().level == 0, move=0.03), self.last_diag().message)

    def test_3_global_localization(self):
        rospy.ServiceProxy("/leader/global_localization", Empty)()
        n = len(self.poses)
        ok = self.wait_for(lambda: len(self.poses) > n + 3 and math.hypot(
            self.poses[-1].pose.pose.position.x - self.truth[0],
            self.poses[-1].pose.pose.position.y - self.truth[1]) < 0.05, ticks=150, move=0.03)
        last = self.poses[-1].pose.pose.position if self.poses else None
        self.assertTrue(ok, "global localization did not converge: last pose %s, truth %s, diagnostics %s"
                        % (last, self.truth, self.last_diag().message))


if __name__ == "__main__":
    rostest.rosrun("trolley_localization", "localization_nodelet", LocalizationNodeletTest)
