#!/usr/bin/env python3
"""End-to-end check of one simulated experiment (rostest node).

The experiment's launch file runs the metrics_recorder, which publishes the run's figures as JSON
on the latched /trolley/experiment/done when the goal is reached or the scenario's time limit
passes (in sim time). This node waits for that message (with a wall-clock guard in case the
simulation stalls) and asserts the paper's figures.
Thresholds are parameters, so one checker serves every experiment:
  ~max_track_err_mean_cm, ~max_track_err_max_cm, ~max_e_p_mean_cm, ~max_e_p_std_cm,
  ~max_time_to_goal_s, ~min_yields, ~max_nmpc_p99_ms, ~bearing_limit_deg, ~wall_timeout_s,
and those of issue 19:
  ~expect_goal (default true; false: the goal must NOT be reached),
  ~expect_result (a Transport result name, e.g. BLOCKED: the action must end with it, the assembly
    standing still afterwards: moved at most ~max_moved_after_result_m, default 0.05 m),
  ~min_person_distance_m (clearance of any body to any person), ~min_person_distance_moving_m (the same
    while a robot moves: a simulated person may walk up to an assembly standing still),
  ~min_replans and ~max_replan_latency_s (static classification -> new path).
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
        if self.param("expect_goal") is False:
            self.assertFalse(self.m.get("goal_reached"), "the goal was reached where no way exists: %s"
                             % self.m.get("end_reason"))
            return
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

    def test_transport_result(self):
        name = self.param("expect_result")
        if name is None:
            self.skipTest("no particular Transport result expected")
        self.assertEqual(self.m.get("transport_result_name"), name, "Transport result %s (%s), run ended: %s"
                         % (self.m.get("transport_result_name"), self.m.get("transport_result"),
                            self.m.get("end_reason")))
        self.assertIn("moved_after_result_m", self.m, "no truth after the result")
        self.assertLessEqual(self.m["moved_after_result_m"], float(self.param("max_moved_after_result_m") or 0.05),
                             "the assembly moved after %s" % name)

    def test_person_distance(self):
        limit = self.param("min_person_distance_m")
        if limit is None:
            self.skipTest("no person distance threshold for this experiment")
        d = self.m.get("min_person_distance_m")
        self.assertIsNotNone(d, "no person near the assembly recorded")
        self.assertGreaterEqual(d, float(limit), "a person came %.2f m close to the %s (person %s at t = %s s)"
                                % (d, self.m.get("min_person_distance_body"), self.m.get("min_person_distance_person_id"),
                                   self.m.get("min_person_distance_t_s")))

    def test_person_distance_moving(self):
        limit = self.param("min_person_distance_moving_m")
        if limit is None:
            self.skipTest("no threshold on the person distance while moving for this experiment")
        d = self.m.get("min_person_distance_moving_m")
        self.assertIsNotNone(d, "no person near the moving assembly recorded (did it move?)")
        self.assertGreaterEqual(d, float(limit), "while moving, a person came %.2f m close to the %s at t = %s s"
                                % (d, self.m.get("min_person_distance_moving_body"),
                                   self.m.get("min_person_distance_moving_t_s")))

    def test_replanning(self):
        n, latency = self.param("min_replans"), self.param("max_replan_latency_s")
        if n is None and latency is None:
            self.skipTest("no replanning expected")
        self.assertGreaterEqual(self.m.get("static_obstacles", 0), 1, "no obstacle was classified static")
        if n is not None:
            self.assertGreaterEqual(self.m.get("replans", 0), int(n), "replans counted by the Transport feedback: %s"
                                    % self.m.get("feedback_statuses"))
        if latency is not None:
            self.assertIsNotNone(self.m.get("replan_latency_s"), "no new path after the static classification "
                                 "(replans %s)" % self.m.get("replans"))
            self.assertLessEqual(self.m["replan_latency_s"], float(latency))

    def test_yields(self):
        n = self.param("min_yields")
        if n is None:
            self.skipTest("the scenario sends nobody across the path")
        self.assertGreaterEqual(self.m.get("yields", 0), int(n))


if __name__ == "__main__":
    rostest.rosrun("trolley_bringup", "experiment_test", ExperimentTest, sys.argv)
