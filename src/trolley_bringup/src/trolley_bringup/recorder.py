"""ROS side of the metrics: subscribes to the simulator's truth and the stack's topics, decides
when the run has ended (goal reached, the sim-time limit, or an abort), and writes metrics.json +
series.json. Used by the `metrics_recorder` node and by the end-to-end rostests.

Every run ends, with an explicit outcome in metrics.json (`outcome`, `failure_reason`, `exit_code`;
the node exits with `exit_code`):
- "goal_reached" (0): at rest within the goal tolerance;
- "goal_not_reached" (1): the sim-time limit (twice the scenario's duration) passed first;
- "aborted" (2): the run could not go on: a component failed to start (spawn_nodelet records the
  reason under /trolley/startup/failures), /clock never came or stopped advancing (the simulator, or
  the manager hosting it, died), the wall-clock limit passed, the configuration is invalid, or the
  launch was shut down before the run ended.
The pure pieces (assembly_from_dict, check_map, Watchdog, startup_failures) are in run_checks.py
(no ROS), unit-tested in test/unit/test_recorder.py."""
import json
import math
import os
import threading
import time

import actionlib
import rospy
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from nav_msgs.msg import Path
from std_msgs.msg import String
from trolley_msgs.msg import AssemblyState, Behavior, NmpcStatus, ObstacleArray, SimEvent
from trolley_msgs.msg import TransportAction, TransportGoal

from trolley_bringup import metrics
from trolley_bringup.run_checks import (ABORTED, EXIT_CODES, GOAL_NOT_REACHED, GOAL_REACHED,  # noqa: F401
                                        STARTUP_FAILURES, ConfigError, Watchdog, _number, assembly_from_dict,
                                        check_map, default_wall_limit, failure_result, load_scenario,
                                        startup_failures, write_metrics)


def assembly_from_params():
    """assembly_from_dict() of the parameter server's /trolley/assembly."""
    return assembly_from_dict(rospy.get_param("/trolley/assembly", {}))


def _yaw(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class Recorder(object):
    """Records one run; `finished` becomes true at the goal, after `timeout` sim seconds, or on an
    abort (poll()). Raises ConfigError for an invalid assembly, scenario or map."""

    def __init__(self):
        self.scenario = rospy.get_param("~scenario", "run")
        self.output_dir = rospy.get_param("~output_dir", "")
        self.map_file = rospy.get_param("~map_file", "")
        scenario = load_scenario(rospy.get_param("~scenario_file", ""))
        self.scenario = rospy.get_param("~scenario", scenario.get("name", "run"))
        goal = scenario.get("goal", {})
        self.goal = (float(rospy.get_param("~goal_x", goal.get("x", 0.0))),
                     float(rospy.get_param("~goal_y", goal.get("y", 0.0))),
                     float(rospy.get_param("~goal_yaw", goal.get("yaw", 0.0))))
        self.tolerance = _number(rospy.get_param("~goal_tolerance", 0.3), "~goal_tolerance", positive=True)
        duration = float(scenario.get("duration", 120.0))
        # the run fails when the goal is not reached within twice the scenario's duration
        self.timeout = _number(rospy.get_param("~timeout", 2.0 * duration), "~timeout", positive=True)
        self.goal_from_path = bool(rospy.get_param("~goal_from_path", False))
        self.send_goal = bool(rospy.get_param("~send_goal", True))
        # a transport that ends without success (BLOCKED, NO_PATH, ...) ends the run this much sim time
        # later (the assembly must stand still meanwhile: metrics moved_after_result_m)
        self.hold_after_result = _number(rospy.get_param("~hold_after_result", 5.0), "~hold_after_result",
                                         non_negative=True)
        self.run = metrics.Run(assembly_from_params())
        self.warnings = []
        if scenario.get("trolley_count") is not None and scenario.get("trolley_count") != self.run.assembly["trolley_count"]:
            self.warnings.append("the scenario asks for %s trolleys but /trolley/assembly/trolley_count is %d"
                                 % (scenario.get("trolley_count"), self.run.assembly["trolley_count"]))
        mismatch = check_map(scenario.get("map", ""), self.map_file,
                             rospy.get_param("~maps_dir", os.path.dirname(self.map_file)))
        self.built_map = bool(rospy.get_param("~built_map", False))
        if mismatch and self.built_map:
            rospy.loginfo("metrics_recorder: a built map (built_map true): %s", mismatch)
        elif mismatch:
            raise ConfigError(mismatch)
        for w in self.warnings:
            rospy.logwarn("metrics_recorder: %s", w)
        # wall-clock guards (the run itself advances on sim time)
        rtf = _number(rospy.get_param("~real_time_factor", 1.0), "~real_time_factor", non_negative=True)
        wall_limit = _number(rospy.get_param("~wall_time_limit", 0.0), "~wall_time_limit", non_negative=True)
        if wall_limit == 0.0:
            wall_limit = default_wall_limit(duration, rtf)
        self.watchdog = Watchdog(time.monotonic(), wall_limit,
                                 _number(rospy.get_param("~clock_stall_timeout", 20.0), "~clock_stall_timeout",
                                         positive=True),
                                 _number(rospy.get_param("~clock_start_timeout", 60.0), "~clock_start_timeout",
                                         positive=True))
        rospy.loginfo("metrics_recorder: run %s ends at the goal, after %.0f s of sim time, after %.0f s of wall "
                      "time, or when /clock stops for %.0f s", self.scenario, self.timeout, wall_limit,
                      self.watchdog.clock_stall_timeout)
        self.launch_pid = os.getppid()
        self.lock = threading.Lock()
        self.finished = False  # the run has ended (no more goal checks)
        self.done = False      # ... and its figures are computed and written
        self.result = None
        self.outcome = None
        self.t_first = None
        self.wall_first = None  # time.monotonic() at the first truth sample (real-time factor)
        self.goal_sent = None   # (sim time, time.monotonic()) when the goal was sent
        self.t_goal = None
        self.t_near = None
        self.stopped_since = None
        self.action_result = None
        self.done_pub = rospy.Publisher("/trolley/experiment/done", String, queue_size=1, latch=True)
        self.subs = [
            rospy.Subscriber("/sim/ground_truth", AssemblyState, self.on_truth, queue_size=50),
            rospy.Subscriber("/trolley/global_path", Path, self.on_path, queue_size=2),
            rospy.Subscriber("/trolley/nmpc/status", NmpcStatus, self.on_nmpc, queue_size=50),
            rospy.Subscriber("/trolley/behavior", Behavior, self.on_behavior, queue_size=50),
            rospy.Subscriber("/sim/pedestrians", ObstacleArray, self.on_people, queue_size=10),
            rospy.Subscriber("/sim/events", SimEvent, self.on_event, queue_size=50),
            rospy.Subscriber("/trolley/obstacles", ObstacleArray, self.on_obstacles, queue_size=10),
        ]
        self.static_ids = set()
        for robot in ("leader", "follower"):  # localization error (metrics.localization_errors)
            self.subs.append(rospy.Subscriber("/%s/localization/pose" % robot, PoseWithCovarianceStamped,
                                              self.on_localization, callback_args=robot, queue_size=20))
        self.state_valid_since = None
        self.subs.append(rospy.Subscriber("/trolley/state", AssemblyState, self.on_state, queue_size=5))
        self.client = None
        if self.send_goal:
            self.client = actionlib.SimpleActionClient("/trolley/transport", TransportAction)
            self.goal_timer = rospy.Timer(rospy.Duration(0.5), self.try_send_goal)

    def on_state(self, m):
        if not m.valid:
            self.state_valid_since = None
        elif self.state_valid_since is None:
            self.state_valid_since = m.header.stamp.to_sec()

    def try_send_goal(self, _event):
        if self.client is None or self.finished:
            return
        # like an operator, send the goal once the estimate has been valid for a second
        if self.state_valid_since is None or rospy.Time.now().to_sec() - self.state_valid_since < 1.0:
            rospy.loginfo_throttle(5.0, "metrics_recorder: waiting for a valid /trolley/state")
            return
        if not self.client.wait_for_server(rospy.Duration(0.01)):
            rospy.loginfo_throttle(5.0, "metrics_recorder: waiting for /trolley/transport")
            return
        g = TransportGoal()
        g.goal = PoseStamped()
        g.goal.header.frame_id = "map"
        g.goal.header.stamp = rospy.Time.now()
        g.goal.pose.position.x, g.goal.pose.position.y = self.goal[0], self.goal[1]
        g.goal.pose.orientation.z = math.sin(0.5 * self.goal[2])
        g.goal.pose.orientation.w = math.cos(0.5 * self.goal[2])
        g.position_tolerance = self.tolerance
        self.client.send_goal(g, done_cb=self.on_action_done, feedback_cb=self.on_feedback)
        self.goal_sent = (rospy.Time.now().to_sec(), time.monotonic())
        rospy.loginfo("metrics_recorder: goal (%.2f, %.2f, %.2f) sent to /trolley/transport", *self.goal)
        self.goal_timer.shutdown()

    def on_action_done(self, state, result):
        self.action_result = (state, result.result_code if result else None, result.message if result else "")
        self.run.result = (rospy.Time.now().to_sec(), self.action_result[1], self.action_result[2])
        rospy.loginfo("metrics_recorder: transport ended: state %d, result %s (%s): %s", state, self.action_result[1],
                      metrics.RESULT_NAMES.get(self.action_result[1], "?"), self.action_result[2])

    def on_feedback(self, fb):
        entry = (rospy.Time.now().to_sec(), fb.phase, fb.replans, fb.status)
        if not self.run.feedback or self.run.feedback[-1][1:] != entry[1:]:
            self.run.feedback.append(entry)
            if fb.phase in (metrics.REPLANNING, metrics.BLOCKED_WAITING):
                rospy.loginfo("metrics_recorder: transport feedback: phase %d, %d replans: %s", fb.phase, fb.replans,
                              fb.status)

    def on_obstacles(self, m):
        now = rospy.Time.now().to_sec()
        for o in m.obstacles:
            if o.classification == 2 and o.id not in self.static_ids:  # Obstacle.CLASS_STATIC
                self.static_ids.add(o.id)
                self.run.statics.append((now, o.id))
                rospy.loginfo("metrics_recorder: obstacle %d at (%.2f, %.2f) classified static", o.id, o.position.x,
                              o.position.y)

    def on_truth(self, m):
        t = m.header.stamp.to_sec()
        self.run.truth.append((t, m.leader.x, m.leader.y, m.leader.theta, m.follower.x, m.follower.y,
                               m.follower.theta, m.v_leader, m.v_follower, m.e_p, m.phi_leader, m.phi_follower))
        if self.finished:
            return
        if self.t_first is None:
            self.t_first = t
            self.wall_first = time.monotonic()
        ref = (0.5 * (m.leader.x + m.follower.x), 0.5 * (m.leader.y + m.follower.y))
        near = math.hypot(ref[0] - self.goal[0], ref[1] - self.goal[1]) <= self.tolerance
        if near and self.t_near is None and self.run.path:
            self.t_near = t
        still = abs(m.v_leader) < 0.05 and abs(m.v_follower) < 0.05
        moved = any(abs(s[7]) > 0.05 for s in self.run.truth[-200:]) or self.t_goal is not None
        if near and still and (moved or len(self.run.truth) > 1000):
            if self.stopped_since is None:
                self.stopped_since = t
            if t - self.stopped_since >= 0.5:
                self.t_goal = self.stopped_since
                self.finish("goal reached", GOAL_REACHED)
        else:
            self.stopped_since = None
        res = self.run.result
        if res is not None and res[1] not in (None, 0) and t - res[0] >= self.hold_after_result:
            self.finish("the transport ended with %s: %s" % (metrics.RESULT_NAMES.get(res[1], res[1]), res[2]),
                        GOAL_NOT_REACHED)
            return
        if t - self.t_first > self.timeout:
            self.finish("time limit of %.0f s reached" % self.timeout, GOAL_NOT_REACHED)

    def poll(self, wall_now=None):
        """Wall-clock checks, called by the node's loop (which runs on wall time, so it goes on when
        /clock never comes): start-up failures of this launch, the watchdog. Aborts the run."""
        if self.finished:
            return
        try:
            failed = startup_failures(rospy.get_param(STARTUP_FAILURES, {}), self.launch_pid)
        except Exception:  # the master is gone: the watchdog below still ends the run
            failed = []
        if failed:
            self.finish("start-up failed: " + "; ".join(failed), ABORTED)
            return
        try:
            sim_now = rospy.get_rostime().to_sec()
        except Exception:
            sim_now = 0.0
        why = self.watchdog.check(time.monotonic() if wall_now is None else wall_now, sim_now)
        if why:
            self.finish(why, ABORTED)

    def on_shutdown(self):
        """rospy shutdown hook: a launch ended (Ctrl-C, a spawner's failure, another required node)
        before the run did still writes metrics.json, with the start-up failures if there are any."""
        if self.finished:
            return
        try:
            failed = startup_failures(rospy.get_param(STARTUP_FAILURES, {}), self.launch_pid)
        except Exception:
            failed = []
        why = "the launch was shut down before the run ended"
        if failed:
            why = "start-up failed: " + "; ".join(failed)
        self.finish(why, ABORTED)

    def exit_code(self):
        return EXIT_CODES.get(self.outcome, EXIT_CODES[ABORTED])

    def on_path(self, m):
        if m.poses:
            self.run.path_times.append(rospy.Time.now().to_sec())
            self.run.path = [(p.pose.position.x, p.pose.position.y, _yaw(p.pose.orientation)) for p in m.poses]
            if self.goal_from_path:
                self.goal = self.run.path[-1]

    def on_nmpc(self, m):
        if m.iterations > 0 or m.solve_ms > 0.0:  # cycles that ran the solver (not holds or stops)
            self.run.nmpc.append((m.header.stamp.to_sec(), m.solve_ms, m.fallback))

    def on_behavior(self, m):
        self.run.behavior.append((m.header.stamp.to_sec(), m.mode, m.reason, m.obstacle_id))

    def on_people(self, m):
        self.run.add_people(m.header.stamp.to_sec(),
                            [(o.id, o.position.x, o.position.y, o.radius) for o in m.obstacles])

    def on_localization(self, m, robot):
        p = m.pose.pose
        self.run.loc[robot].append((m.header.stamp.to_sec(), p.position.x, p.position.y, _yaw(p.orientation)))

    def on_event(self, m):
        self.run.events.append((m.header.stamp.to_sec(), m.type, m.description, m.body_a, m.body_b))
        if m.type == metrics.DETACHED or (m.type == metrics.COLLISION and
                                          metrics.ASSEMBLY_BODIES & {m.body_a, m.body_b}):
            rospy.logwarn("metrics_recorder: sim event: %s", m.description)
        elif m.type == metrics.COLLISION:  # between people, or a person and a wall: not the robots'
            rospy.loginfo("metrics_recorder: sim event (not the assembly): %s", m.description)

    def finish(self, why, outcome):
        with self.lock:  # from the truth callback, the node's loop or the shutdown hook
            if self.finished:
                return
            self.finished = True
            self.outcome = outcome
        # the run's wall time ends here, before the metrics are computed (seconds of numpy work)
        wall_end = time.monotonic()
        self.result = metrics.compute(self.run, self.goal[:2], self.tolerance, t_goal=self.t_goal,
                                      t_near=self.t_near)
        self.result.update(scenario=self.scenario, end_reason=why, map_file=self.map_file,
                           trolleys=self.run.assembly["trolley_count"], l_m=self.run.assembly["l"],
                           outcome=outcome, exit_code=EXIT_CODES[outcome],
                           failure_reason=None if outcome == GOAL_REACHED else why)
        if self.warnings:
            self.result["warnings"] = list(self.warnings)
        if self.t_first is not None and self.run.truth:
            # achieved real-time factor of the whole run: sim seconds over wall seconds
            sim_s = self.run.truth[-1][0] - self.t_first
            wall_s = wall_end - self.wall_first
            self.result.update(sim_duration_s=sim_s, wall_duration_s=wall_s,
                               real_time_factor=sim_s / wall_s if wall_s > 0.0 else 0.0)
            if self.goal_sent is not None:
                # the transport alone: from the goal to the end (without the start-up at real time)
                sim_t = self.run.truth[-1][0] - self.goal_sent[0]
                wall_t = wall_end - self.goal_sent[1]
                self.result["real_time_factor_transport"] = sim_t / wall_t if wall_t > 0.0 else 0.0
        if self.action_result is not None:
            self.result["transport_result"] = self.action_result[2]
        log = rospy.loginfo if outcome == GOAL_REACHED else (rospy.logwarn if outcome == GOAL_NOT_REACHED
                                                             else rospy.logerr)
        log("metrics_recorder: %s: %s: %s", outcome, why, json.dumps(self.result, sort_keys=True))
        if self.output_dir:
            self.write(self.output_dir)
        try:
            self.done_pub.publish(String(data=json.dumps(self.result)))
        except Exception:  # shutting down
            pass
        self.done = True

    def write(self, directory):
        write_metrics(directory, self.result)
        series = {"truth": self.run.truth, "path": self.run.path, "nmpc": self.run.nmpc,
                  "behavior": self.run.behavior, "events": self.run.events,
                  "people": self.run.people[::5], "assembly": self.run.assembly, "goal": self.goal,
                  "localization": self.run.loc, "feedback": self.run.feedback, "statics": self.run.statics,
                  "path_times": self.run.path_times, "result": self.run.result}
        with open(os.path.join(directory, "series.json"), "w") as f:
            json.dump(series, f)
        rospy.loginfo("metrics_recorder: wrote %s/metrics.json", directory)
