"""Pass versus yield (issue 19's target on the populated hall): runs one scenario (default
config/scenarios/populated_hall_crowd.yaml) through launch/sim.launch with pass_people:=true and
pass_people:=false on the same seeds, one run at a time, each on its own ROS master port (and in its own
network namespace where that is allowed), and prints ONE JSON line: time to goal of both (per seed and
mean), their ratio (pass / yield; target <= 0.8), the minimum distance of any body to any person while it moves
(target >= 0.5 m; at any time, standing too, reported beside it), contacts and detachments (target 0) of both, and whether the targets are met (exit status 0
when they are, 1 when not, 2 when a run could not be judged). Used by scripts/compare-pass-yield."""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time

import yaml

from trolley_bringup.soak_runner import NETNS_PREFIX, kill_group, netns_available, read_json, tcp_port_free

TARGET_RATIO, TARGET_DISTANCE = 0.8, 0.5


def scenario_with_seed(src, seed, dst):
    with open(src) as f:
        doc = yaml.safe_load(f)
    doc["scenario"]["seed"] = int(seed)
    with open(dst, "w") as f:
        yaml.safe_dump(doc, f, sort_keys=False)
    return doc["scenario"]


def run_once(root, scenario_file, scen, trolleys, pass_people, out_dir, rtf, port, netns, extra):
    shutil.rmtree(out_dir, ignore_errors=True)
    os.makedirs(out_dir)
    env = dict(os.environ)
    log_dir = os.path.join(out_dir, "ros_log")
    env.update(ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_LOG_DIR=log_dir, ROS_HOME=os.path.join(log_dir, "home"),
               ROS_HOSTNAME="127.0.0.1", PYTHONUNBUFFERED="1")
    env.pop("ROS_IP", None)
    args = ["roslaunch", "-p", str(port), "launch/sim.launch", "scenario:=%s" % scen["name"],
            "scenario_file:=%s" % scenario_file, "map:=%s" % os.path.splitext(scen["map"])[0],
            "trolleys:=%d" % trolleys, "metrics:=true", "output_dir:=%s" % out_dir, "real_time_factor:=%s" % rtf,
            "joint_states:=false", "pass_people:=%s" % ("true" if pass_people else "false")] + list(extra)
    limit = 180.0 + 3.0 * 2.0 * float(scen.get("duration", 120.0)) / max(float(rtf), 0.5)
    t0 = time.monotonic()
    with open(os.path.join(out_dir, "launch.log"), "w") as log:
        proc = subprocess.Popen((NETNS_PREFIX if netns else []) + args, cwd=root, env=env, stdout=log,
                                stderr=subprocess.STDOUT, start_new_session=True)
        while proc.poll() is None and time.monotonic() - t0 < limit:
            time.sleep(0.5)
        kill_group(proc, 20.0)
    m = read_json(os.path.join(out_dir, "metrics.json")) or {"outcome": "no metrics.json (hung or crashed)"}
    m["wall_s"] = round(time.monotonic() - t0, 1)
    return m


def summary(rows):
    """The JSON line from the runs: rows = [(seed, pass_people, metrics)]."""
    def side(flag):
        ms = [m for _, p, m in rows if p == flag]
        times = [m.get("time_to_goal_s") for m in ms]
        dists = [m.get("min_person_distance_moving_m") for m in ms if m.get("min_person_distance_moving_m") is not None]
        dists_all = [m.get("min_person_distance_m") for m in ms if m.get("min_person_distance_m") is not None]
        done = all(m.get("goal_reached") for m in ms) and bool(ms)
        return {"time_to_goal_s": times,
                "time_to_goal_s_mean": sum(times) / len(times) if done else None,
                "goal_reached": done,
                "min_person_distance_m": min(dists) if dists else None,  # while moving
                "min_person_distance_any_time_m": min(dists_all) if dists_all else None,
                "contacts": sum(int(m.get("collisions") or 0) for m in ms),
                "detachments": sum(int(m.get("detachments") or 0) for m in ms),
                "passings": [m.get("passings") for m in ms], "yields": [m.get("yields") for m in ms],
                "outcomes": [m.get("outcome") for m in ms]}
    p, y = side(True), side(False)
    ratio = (p["time_to_goal_s_mean"] / y["time_to_goal_s_mean"]
             if p["time_to_goal_s_mean"] is not None and y["time_to_goal_s_mean"] else None)
    out = {"seeds": sorted(set(s for s, _, _ in rows)), "pass": p, "yield": y, "ratio": ratio,
           "min_person_distance_m": p["min_person_distance_m"], "contacts": p["contacts"],
           "detachments": p["detachments"]}
    judged = ratio is not None
    out["targets_met"] = bool(judged and ratio <= TARGET_RATIO and p["contacts"] == 0 and p["detachments"] == 0
                              and p["min_person_distance_m"] is not None
                              and p["min_person_distance_m"] >= TARGET_DISTANCE)
    return out, (0 if out["targets_met"] else (1 if judged else 2))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", required=True)
    ap.add_argument("--scenario", default="config/scenarios/populated_hall_crowd.yaml")
    ap.add_argument("--seeds", default="", help="comma-separated (default: the scenario's seed and the next two: "
                    "one seed is too noisy, two yield-only runs of seed 11 differed by 19 %% in time to goal)")
    ap.add_argument("--trolleys", type=int, default=0, help="default: the scenario's trolley_count")
    ap.add_argument("--real-time-factor", default="2.0")
    ap.add_argument("--out", default="/tmp/compare-pass-yield")
    ap.add_argument("--port", type=int, default=11811)
    ap.add_argument("extra", nargs="*", help="more launch arguments (name:=value)")
    a = ap.parse_args(argv)
    src = os.path.join(a.root, a.scenario) if not os.path.isabs(a.scenario) else a.scenario
    with open(src) as f:
        base = yaml.safe_load(f)["scenario"]
    seeds = [int(s) for s in a.seeds.split(",") if s.strip()] or [int(base.get("seed", 1)) + k for k in range(3)]
    trolleys = a.trolleys or int(base.get("trolley_count", 5))
    netns = netns_available()
    rows = []
    for seed in seeds:
        for pass_people in (True, False):
            name = "seed%d_%s" % (seed, "pass" if pass_people else "yield")
            out_dir = os.path.join(a.out, name)
            os.makedirs(a.out, exist_ok=True)
            scen_file = os.path.join(a.out, "scenario_seed%d.yaml" % seed)
            scen = scenario_with_seed(src, seed, scen_file)
            port = a.port
            while not (tcp_port_free(port) and tcp_port_free(port + 1)):
                port += 2
            m = run_once(a.root, scen_file, scen, trolleys, pass_people, out_dir, a.real_time_factor, port, netns,
                         a.extra)
            print("compare-pass-yield: %s: %s, time to goal %s s, min person distance %s m, contacts %s (%s s wall)"
                  % (name, m.get("outcome"), m.get("time_to_goal_s"), m.get("min_person_distance_m"),
                     m.get("collisions"), m.get("wall_s")), file=sys.stderr)
            rows.append((seed, pass_people, m))
    out, code = summary(rows)
    print(json.dumps(out, sort_keys=True))
    return code


if __name__ == "__main__":
    sys.exit(main())
