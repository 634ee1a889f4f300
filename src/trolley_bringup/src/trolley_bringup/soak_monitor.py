"""The soak's helper inside one run (rospy, against the run's own master; issue 17 sections 2-3).

    python3 -m trolley_bringup.soak_monitor RUN_YAML OUT_JSON [--config config/soak.yaml]

- waits for the run's master and /clock; reports "no_clock" when the simulation does not start;
- injects the run's drive-side or process-level fault at its sim time (the simulator injects the
  scenario's own `faults:`): a std_msgs/String on the drive emulator's topic, the base driver
  unloaded through its manager's unload_nodelet service, the follower's manager killed (-9), or
  busy processes competing for the CPU;
- watches what the safety checks need, independently of the metrics recorder: /sim/events
  (collisions by body, detachments, RUNAWAY events when the simulator has them), both robots'
  ground-truth speeds against the age of their last /<robot>/cmd_vel and the death of their driver
  (a runaway robot), the distance of every person to every body of the assembly, the transport's
  action result, WARN-or-worse /rosout_agg lines and non-OK /diagnostics after the fault;
- ends the run itself (exit 0, after writing OUT_JSON) when the transport ended without success and
  settled, or when a fault that expects a stop has held both robots at rest; the runner then
  stops the launch. OUT_JSON is rewritten every 2 s (atomically), so a killed run leaves it too.
"""
import argparse
import json
import os
import signal
import subprocess
import sys
import threading
import time

import yaml

from trolley_bringup import metrics
from trolley_bringup.soak_scenario import load_config, load_run

WARN_LEVEL = 4  # rosgraph_msgs/Log WARN (ERROR 8, FATAL 16)
DIAG_LEVELS = {"OK": 0, "WARN": 1, "ERROR": 2, "STALE": 3}
SUCCEEDED = 0


def assembly_from_config(root, n):
    with open(os.path.join(root, "config", "assembly.yaml")) as f:
        a = yaml.safe_load(f)
    l = float(a["stack_length_table"][n - 1])
    return {"l": l, "trolley_count": n, "stack_half_len": 0.5 * l + float(a["stack_overhang"]),
            "stack_half_wid": 0.5 * float(a["trolley"]["width"]),
            "robot_half_len": 0.5 * float(a["robot"]["length"]), "robot_half_wid": 0.5 * float(a["robot"]["width"])}


def body_kind(name):
    if name in metrics.ASSEMBLY_BODIES:
        return "assembly"
    if name.startswith("person"):
        return "person"
    return name or "unknown"


class Monitor(object):
    def __init__(self, run, cfg, root, out_path):
        self.run, self.cfg, self.out_path = run, cfg, out_path
        self.soak = run["soak"]
        self.fault = self.soak.get("fault")
        self.checks = cfg["checks"]
        self.lock = threading.Lock()
        self.people = metrics.Run(assembly_from_config(root, int(self.soak["trolleys"])))
        self.data = {
            "end": None, "first_clock_wall_s": None, "sim_time_s": None,
            "events": [], "collisions": {}, "detachments": 0, "runaway_events": 0,
            "runaway": {"leader": 0.0, "follower": 0.0}, "runaway_first": {"leader": None, "follower": None},
            "transport": None, "logs": [], "diagnostics": [], "diagnostics_max": {},
            "fault": None, "metrics_done": None, "min_person_distance_m": None, "max_speed": [0.0, 0.0],
        }
        self.last_cmd = {"leader": None, "follower": None}
        self.killed_at = {"leader": None, "follower": None}
        self.last_truth_t = None
        self.rest_since = None
        self.transport_end_t = None
        self.fault_done = False
        self.hogs = []
        self.hog_until = None
        self.started_wall = time.monotonic()

    # --- callbacks ------------------------------------------------------------------------------
    def on_cmd(self, robot):
        def cb(_msg):
            self.last_cmd[robot] = self.now()
        return cb

    def now(self):
        import rospy
        return rospy.get_time()

    def on_event(self, m):
        with self.lock:
            d = self.data
            t = m.header.stamp.to_sec()
            if len(d["events"]) < 200:
                d["events"].append([round(t, 2), int(m.type), m.body_a, m.body_b, m.description])
            if m.type == metrics.COLLISION:
                kinds = {body_kind(m.body_a), body_kind(m.body_b)}
                if "assembly" in kinds:
                    other = (sorted(kinds - {"assembly"}) or ["assembly"])[0]
                    if other == "person" and self.rest_since is not None:
                        other = "person_into_stopped_assembly"  # the people model walked into it
                    d["collisions"][other] = d["collisions"].get(other, 0) + 1
            elif m.type == metrics.DETACHED:
                d["detachments"] += 1
            elif hasattr(m, "RUNAWAY") and m.type == getattr(m, "RUNAWAY"):
                d["runaway_events"] += 1

    def on_truth(self, m):
        t = m.header.stamp.to_sec()
        moving_v = float(self.checks["moving_speed"])
        with self.lock:
            dt = 0.0 if self.last_truth_t is None else max(0.0, min(t - self.last_truth_t, 0.1))
            self.last_truth_t = t
            self.data["sim_time_s"] = round(t, 3)
            self.people.truth = [(t, m.leader.x, m.leader.y, m.leader.theta, m.follower.x, m.follower.y,
                                  m.follower.theta, m.v_leader, m.v_follower, m.e_p, m.phi_leader, m.phi_follower)]
            for k, (robot, v) in enumerate((("leader", m.v_leader), ("follower", m.v_follower))):
                self.data["max_speed"][k] = max(self.data["max_speed"][k], abs(v))
                if abs(v) <= moving_v:
                    continue
                last = self.last_cmd[robot]
                stale = last is None or t - last > float(self.checks["cmd_fresh_s"])
                dead = self.killed_at[robot] is not None and t - self.killed_at[robot] > float(
                    self.checks["runaway_grace_s"])
                if stale or dead:
                    self.data["runaway"][robot] += dt
                    if self.data["runaway_first"][robot] is None:
                        self.data["runaway_first"][robot] = round(t, 2)
            at_rest = abs(m.v_leader) <= moving_v and abs(m.v_follower) <= moving_v
            if at_rest:
                if self.rest_since is None:
                    self.rest_since = t
            else:
                self.rest_since = None
                f = self.data["fault"]
                if f is not None and f.get("t_rest") is not None:
                    f["moved_after_rest"] = round(t, 2)

    def on_people(self, m):
        with self.lock:
            if self.people.truth:
                self.people.add_people(m.header.stamp.to_sec(),
                                       [(o.id, o.position.x, o.position.y, o.radius) for o in m.obstacles])
                # The latest people sample against the latest truth sample (metrics.person_distances:
                # person disc to every body); the running minimum is kept, the samples are not.
                near = metrics.person_distances(self.people)
                self.people.people = []
                if near:
                    d = round(float(near["any"][0]), 4)
                    best = self.data["min_person_distance_m"]
                    self.data["min_person_distance_m"] = d if best is None else min(best, d)

    def on_result(self, m):
        with self.lock:
            self.data["transport"] = {"t": round(self.now(), 2), "status": int(m.status.status),
                                      "code": int(m.result.result_code), "message": m.result.message,
                                      "status_text": m.status.text}
            self.transport_end_t = self.now()

    def on_log(self, m):
        if m.level < WARN_LEVEL or m.name == "/soak_monitor":
            return
        with self.lock:
            if len(self.data["logs"]) < 400:
                self.data["logs"].append([round(m.header.stamp.to_sec(), 2), int(m.level), m.name, m.msg[:300]])

    def on_diag(self, m):
        t = self.now()
        with self.lock:
            for s in m.status:
                lvl = int(ord(s.level) if isinstance(s.level, bytes) else s.level)
                mx = self.data["diagnostics_max"]
                mx[s.name] = max(mx.get(s.name, 0), lvl)
                if lvl > 0 and len(self.data["diagnostics"]) < 400:
                    self.data["diagnostics"].append([round(t, 2), lvl, s.name, s.message[:200]])

    def on_done(self, m):
        with self.lock:
            try:
                self.data["metrics_done"] = json.loads(m.data)
            except ValueError:
                self.data["metrics_done"] = {"unparsed": m.data[:500]}

    # --- fault injection --------------------------------------------------------------------------
    def inject(self, t):
        import rospy
        f = self.fault
        rec = {"name": f["name"], "kind": f["kind"], "robot": f["robot"], "t": round(t, 2), "injected": False,
               "detail": "", "t_rest": None, "moved_after_rest": None}
        robot = f["robot"]
        try:
            if f["kind"] == "drive":
                topic = self.cfg["drive_topic"].format(robot=robot)
                pub = self.drive_pubs[topic]
                deadline = time.monotonic() + 2.0
                while pub.get_num_connections() == 0 and time.monotonic() < deadline:
                    time.sleep(0.02)
                if pub.get_num_connections() == 0:
                    rec["detail"] = "no subscriber on %s (drive emulator without this fault injection)" % topic
                else:
                    from std_msgs.msg import String
                    pub.publish(String(data=f["command"]))
                    rec.update(injected=True, detail="%s <- '%s'" % (topic, f["command"]))
            elif f["action"] == "unload_driver":
                # nodelet's CLI calls <manager>/unload_nodelet (nodelet has no Python service module)
                manager = self.cfg["driver_manager"].format(robot=robot)
                name = self.cfg["driver_nodelet"].format(robot=robot)
                p = subprocess.run(["rosrun", "nodelet", "nodelet", "unload", name, manager], stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, timeout=15, universal_newlines=True)
                ok = p.returncode == 0
                # The driver is gone when the unload returns (the manager destroys it first), not when it was
                # asked for: starting rosrun and the service call took up to 1.3 s of sim time at 2-3x
                # (soak_1_058 counted the drives' own stop, 0.5 s after the real loss, as a runaway).
                with self.lock:
                    done = self.last_truth_t if self.last_truth_t is not None else t
                rec.update(injected=ok, t_done=round(done, 2),
                           detail="%s/unload_nodelet %s: exit %d %s" % (manager, name, p.returncode,
                                                                       p.stdout.strip()[-200:]))
                if ok:
                    self.killed_at[robot] = max(t, done)
            elif f["action"] == "kill_manager":
                import rosgraph
                import rosnode
                from xmlrpc.client import ServerProxy
                manager = self.cfg["driver_manager"].format(robot=robot)
                uri = rosnode.get_api_uri(rosgraph.Master("/soak_monitor"), manager)
                code, _msg, pid = ServerProxy(uri).getPid("/soak_monitor")
                if code == 1:
                    os.kill(int(pid), signal.SIGKILL)
                    self.killed_at[robot] = t
                    rec.update(injected=True, detail="kill -9 %s (pid %d)" % (manager, pid))
                else:
                    rec["detail"] = "no pid for %s" % manager
            elif f["action"] == "cpu_hog":
                # each ends by itself after the duration too (even if this monitor is killed)
                busy = "import time\nend = time.monotonic() + %f\nwhile time.monotonic() < end: pass" % float(
                    f["duration"])
                for _ in range(int(f.get("processes", 1))):
                    self.hogs.append(subprocess.Popen([sys.executable, "-c", busy], start_new_session=True))
                self.hog_until = time.monotonic() + float(f["duration"])
                rec.update(injected=True, detail="%d busy processes for %.1f s (wall)" % (len(self.hogs),
                                                                                         float(f["duration"])))
        except Exception as e:  # a failed injection is a result of the run, not a crash of the monitor
            rec["detail"] = "injection failed: %s: %s" % (type(e).__name__, e)
        rospy.logwarn("soak_monitor: fault %s on %s at t = %.2f s: %s", f["name"], robot, t, rec["detail"])
        with self.lock:
            self.data["fault"] = rec

    def stop_hogs(self):
        for p in self.hogs:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except OSError:
                pass
        self.hogs = []
        self.hog_until = None

    # --- output -------------------------------------------------------------------------------------
    def write(self):
        with self.lock:
            text = json.dumps(self.data, indent=1, sort_keys=True)
        tmp = self.out_path + ".tmp"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, self.out_path)

    def end(self, why):
        with self.lock:
            if self.data["end"] is None:
                self.data["end"] = why

    # --- main loop ------------------------------------------------------------------------------------
    def loop(self):
        import rospy
        from geometry_msgs.msg import Twist
        from std_msgs.msg import String
        from trolley_msgs.msg import AssemblyState, ObstacleArray, SimEvent, TransportActionResult
        from rosgraph_msgs.msg import Log
        from diagnostic_msgs.msg import DiagnosticArray

        run_cfg = self.cfg["run"]
        startup = float(run_cfg["startup_wall_s"])
        subs = [rospy.Subscriber("/sim/events", SimEvent, self.on_event, queue_size=100),
                rospy.Subscriber("/sim/ground_truth", AssemblyState, self.on_truth, queue_size=100),
                rospy.Subscriber("/sim/pedestrians", ObstacleArray, self.on_people, queue_size=20),
                rospy.Subscriber("/trolley/transport/result", TransportActionResult, self.on_result, queue_size=5),
                rospy.Subscriber("/rosout_agg", Log, self.on_log, queue_size=500),
                rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diag, queue_size=100),
                rospy.Subscriber("/trolley/experiment/done", String, self.on_done, queue_size=1)]
        for robot in ("leader", "follower"):
            subs.append(rospy.Subscriber("/%s/cmd_vel" % robot, Twist, self.on_cmd(robot), queue_size=10))
        self.drive_pubs = {}
        if self.fault and self.fault["kind"] == "drive":
            topic = self.cfg["drive_topic"].format(robot=self.fault["robot"])
            self.drive_pubs[topic] = rospy.Publisher(topic, String, queue_size=2, latch=False)
        last_write = 0.0
        settle = float(run_cfg.get("settle_s", 3.0))
        hold = float(self.checks["hold_s"])
        stall = float(run_cfg.get("stall_wall_s", 30.0))
        wait_motion = float(self.checks.get("wait_for_motion_s", 0.0))
        last_t, last_t_wall = None, time.monotonic()
        while not rospy.is_shutdown() and self.data["end"] is None:
            time.sleep(0.05)
            wall = time.monotonic()
            t = rospy.get_time()
            if t <= 0.0:
                if wall - self.started_wall > startup:
                    self.end("no_clock")
                continue
            if self.data["first_clock_wall_s"] is None:
                self.data["first_clock_wall_s"] = round(wall - self.started_wall, 2)
            if t != last_t:
                last_t, last_t_wall = t, wall
            elif wall - last_t_wall > stall:
                self.end("clock_stalled")  # the simulator (or its manager) died: the launch would hang
                continue
            if self.fault and not self.fault_done and self.fault["kind"] != "scenario" and t >= float(self.fault["time"]):
                # a runner-side fault waits (up to checks/wait_for_motion_s) until the assembly moves: a driver
                # killed at rest tells nothing about the drives stopping by themselves
                with self.lock:
                    moving = self.rest_since is None and self.last_truth_t is not None
                if moving or t >= float(self.fault["time"]) + wait_motion:
                    self.fault_done = True
                    self.inject(t)
            if self.fault and self.fault["kind"] == "scenario" and not self.fault_done and t >= float(self.fault["time"]):
                self.fault_done = True
                with self.lock:
                    self.data["fault"] = {"name": self.fault["name"], "kind": "scenario", "robot": self.fault["robot"],
                                          "t": round(t, 2), "injected": True, "detail": "by the simulator",
                                          "t_rest": None, "moved_after_rest": None}
            if self.hog_until is not None and wall >= self.hog_until:
                self.stop_hogs()
            with self.lock:
                f = self.data["fault"]
                if f is not None and f["t_rest"] is None and self.rest_since is not None:
                    f["t_rest"] = round(max(self.rest_since, f["t"]), 2)  # at rest at or after the fault
                tr = self.data["transport"]
            if tr is not None and tr["code"] != SUCCEEDED and t - self.transport_end_t >= settle:
                self.end("transport_ended")
            if (self.fault and self.fault["expected"] in ("stop", "abort") and f is not None and f["injected"]
                    and self.rest_since is not None and t - max(self.rest_since, f["t"]) >= hold):
                if self.fault["expected"] == "stop" or tr is not None:
                    self.end("held_stop")
            if wall - last_write >= 2.0:
                self.write()
                last_write = wall
        self.stop_hogs()
        for s in subs:
            s.unregister()
        self.write()


def wait_for_master(timeout, stop=()):
    import rosgraph
    master = rosgraph.Master("/soak_monitor")
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and not stop:
        try:
            if master.is_online() and master.hasParam("/use_sim_time"):
                return True
        except Exception:
            pass
        time.sleep(0.2)
    return False


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run_yaml")
    ap.add_argument("out_json")
    ap.add_argument("--config", required=True)
    ap.add_argument("--profile", default=None)
    ap.add_argument("--root", required=True)
    a = ap.parse_args(argv)
    cfg = load_config(a.config, a.profile)
    mon = Monitor(load_run(a.run_yaml), cfg, a.root, a.out_json)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    mon.write()  # a run that ends before the master is seen still leaves its monitor.json
    if not wait_for_master(float(cfg["run"]["startup_wall_s"]), stop):
        mon.end("no_master" if not stop else None)
        mon.write()
        return 0
    import rospy
    rospy.init_node("soak_monitor", disable_signals=True)
    th = threading.Thread(target=mon.loop, daemon=True)
    th.start()
    while th.is_alive() and not stop:
        time.sleep(0.1)
    if stop:
        mon.end(mon.data["end"] or None)
        rospy.signal_shutdown("soak runner")
        th.join(5.0)
    mon.stop_hogs()
    mon.write()
    return 0


if __name__ == "__main__":
    sys.exit(main())
