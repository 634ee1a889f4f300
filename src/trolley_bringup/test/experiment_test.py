#!/usr/bin/env python3
"""End-to-end check of one simulated experiment (rostest node).

The experiment's launch file runs the metrics_recorder, which publishes the run's figures as JSON
on the latched /trolley/experiment/done when the goal is reached or the scenario's time limit
passes (in sim time). This node waits for that message (with a wall-clock guard in case the
simulation stalls) and asserts the paper's figures.
Thresholds are parameters, so one checker serves every experiment:
  ~max_track_err_mean_cm, ~max_track_err_max_cm, ~max_e_p_mean_cm, ~max_e_p_std_cm,
  ~max_time_to_goal_s, ~min_yields, ~max_nmpc_p99_ms, ~bearing_limit_deg, ~wall_timeout_s.
"""
import json
import math
import sys
import time
import unittest

import rospy
import rostest
from std_msgs.msg import String


class ExperimentTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("experiment_test")
        cls.m = None
        done = []
        sub = rospy.Subscriber("/trolley/experiment/done", String, lambda msg: done.append(msg.data), queue_size=1)
        wall_timeout = float(rospy.get_param("~wall_timeout_s", 600.0))
        deadline = time.time() + wall_timeout
        while not rospy.is_shutdown() and not done and time.time() < deadline:
            time.sleep(0.1)  # waits for the recorder's message; the run itself advances in sim time
        sub.unregister()
        if done:
            cls.m = json.loads(done[0])
        else:
            cls.m = {"end_reason": "no result within the wall-clock guard of %.0f s" % wall_timeout}
        print("EXPERIMENT %s" % json.dumps(cls.m, sort_keys=True))

    def param(self, name):
        return rospy.get_param("~" + name, None)

    def test_goal_reached(self):
        self.assertTrue(self.m.get("goal_reached"), "goal not reached: %s: %s (final distance %.2f m)"
                        % (self.m.get("outcome"), self.m.get("failure_reason") or self.m.get("end_reason"),
                           self.m.get("final_goal_distance_m", math.nan)))
        limit = self.param("max_time_to_goal_s")
        if limit is not None:
            self.assertLessEqual(self.m["time_to_goal_s"], limit)

    def test_no_collision_no_detachment(self):
        self.assertEqual(self.m.get("collisions"), 0, "collisions: %s" % self.m.get("events"))
        self.assertEqual(self.m.get("detachments"), 0, "detachments: %s" % self.m.get("events"))

    def test_bearings_within_limit(self):
        lim = float(self.param("bearing_limit_deg") or 45.0)
        for k in ("phi_leader_deg_min", "phi_follower_deg_min"):
            self.assertGreaterEqual(self.m.get(k, -999.0), -lim, k)
        for k in ("phi_leader_deg_max", "phi_follower_deg_max"):
            self.assertLessEqual(self.m.get(k, 999.0), lim, k)

    def test_nmpc_solve_time(self):
        limit = float(self.param("max_nmpc_p99_ms") or 1000.0 / 30.0)
        self.assertIn("nmpc_solve_ms_p99", self.m, "no /trolley/nmpc/status received")
        self.assertLess(self.m["nmpc_solve_ms_p99"], limit, "NMPC solve median %s ms, fallbacks %s, events %s"
                        % (self.m.get("nmpc_solve_ms_median"), self.m.get("nmpc_fallbacks"), self.m.get("events")))

    def test_tracking_error(self):
        mean, mx = self.param("max_track_err_mean_cm"), self.param("max_track_err_max_cm")
        if mean is None and mx is None:
            self.skipTest("no tracking thresholds for this experiment")
        self.assertIn("track_err_cm_mean", self.m)
        if mean is not None:
            self.assertLessEqual(self.m["track_err_cm_mean"], mean)
        if mx is not None:
            self.assertLessEqual(self.m["track_err_cm_max"], mx)

    def test_stack_distance(self):
        mean, std = self.param("max_e_p_mean_cm"), self.param("max_e_p_std_cm")
        if mean is None and std is None:
            self.skipTest("no e_p thresholds for this experiment")
        if mean is not None:
            self.assertLessEqual(abs(self.m["e_p_cm_mean"]), mean)
        if std is not None:
            self.assertLessEqual(self.m["e_p_cm_std"], std)

    def test_yields(self):
        n = self.param("min_yields")
        if n is None:
            self.skipTest("the scenario sends nobody across the path")
        self.assertGreaterEqual(self.m.get("yields", 0), int(n))


if __name__ == "__main__":
    rostest.rosrun("trolley_bringup", "experiment_test", ExperimentTest, sys.argv)
