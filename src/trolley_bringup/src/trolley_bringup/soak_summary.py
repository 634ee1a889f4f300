"""Verdict of one soak run and the campaign's summary.json (no ROS; issue 17 sections 2-3).

A run's inputs: the replay dict (`scenario` + `soak`), the recorder's metrics.json (may be missing or
lack keys: every missing key is recorded, never fatal), the soak monitor's monitor.json, and what the
runner saw (wall time, "hung", exit status). The safety figures come from the monitor (it watches
/sim/events and the ground truth itself) and, where the recorder has them, from metrics.json; the
worse of the two counts.
"""
import math
import re

NO_PATH = 4          # trolley_msgs/TransportResult
TIMEOUT = 5
RESULT_NAMES = {0: "SUCCEEDED", 1: "GOAL_IN_COLLISION", 2: "GOAL_OUTSIDE_MAP", 3: "START_IN_COLLISION",
                4: "NO_PATH", 5: "TIMEOUT", 6: "NO_MAP", 7: "NO_STATE", 8: "INVALID_GOAL", 9: "PREEMPTED",
                10: "BLOCKED"}
DIAG_LEVELS = {"OK": 0, "WARN": 1, "ERROR": 2, "STALE": 3}
METRIC_KEYS = ("goal_reached", "collisions", "detachments", "min_person_distance_m", "end_reason",
               "transport_result", "wall_duration_s", "real_time_factor")


def _num(v):
    return v if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None


def unreachable_by_planner(metrics, monitor):
    """True when the planner proved the goal unreachable (action result NO_PATH, from the monitor's
    /trolley/transport/result, else the recorder's transport_result text)."""
    tr = (monitor or {}).get("transport")
    if tr is not None:
        return tr.get("code") == NO_PATH
    text = (metrics or {}).get("transport_result") or ""
    return bool(re.search(r"\bNO_PATH\b|no path|unreachable", text, re.I))


def fault_checks(fault_spec, fault_rec, monitor, goal_reached, checks, log_exclude=None):
    """The expected-outcome checks of an injected fault: {check: (ok, detail)}."""
    out = {}
    if fault_rec is None or not fault_rec.get("injected"):
        out["injected"] = (False, (fault_rec or {}).get("detail") or "the fault's time was never reached")
        return out
    out["injected"] = (True, fault_rec.get("detail", ""))
    expected = fault_spec["expected"]
    t0 = float(fault_rec["t"])
    t1 = t0 + float(fault_spec.get("duration") or 0.0) + float(checks["log_window_s"])
    if expected == "continue":
        out["outcome"] = (bool(goal_reached), "goal reached" if goal_reached else "goal not reached")
    else:
        t_rest = fault_rec.get("t_rest")
        moved = fault_rec.get("moved_after_rest")
        stopped = t_rest is not None and t_rest - t0 <= float(checks["stop_within_s"])
        ok = stopped and moved is None
        why = ("both at rest %.2f s after the fault" % (t_rest - t0)) if t_rest is not None else "never both at rest"
        if moved is not None:
            why += ", moved again at t = %.2f s" % moved
        if expected == "abort":
            tr = monitor.get("transport")
            aborted = tr is not None and tr.get("code") != 0 and bool(tr.get("message"))
            ok = ok and aborted
            why += "; transport %s" % (("ended %s: %s" % (RESULT_NAMES.get(tr["code"], tr["code"]), tr["message"]))
                                       if tr else "did not end")
        out["outcome"] = (ok, why)
    pattern = fault_spec.get("log")
    if pattern:
        rx = re.compile(pattern, re.I)
        ex = re.compile(log_exclude, re.I) if log_exclude else None
        hits = [l for l in monitor.get("logs", []) if t0 - 0.1 <= l[0] <= t1 and rx.search(l[3])
                and not (ex and ex.search(l[3]))]
        out["log"] = (bool(hits), ("%s: %s" % (hits[0][2], hits[0][3])) if hits else
                      "no WARN-or-worse line matching /%s/ in [%.1f, %.1f] s" % (pattern, t0, t1))
    level = fault_spec.get("diagnostics")
    if level:
        need = DIAG_LEVELS[level]
        hits = [d for d in monitor.get("diagnostics", []) if t0 - 0.1 <= d[0] <= t1 and d[1] >= need]
        out["diagnostics"] = (bool(hits), ("%s: %s" % (hits[0][2], hits[0][3])) if hits else
                              "no /diagnostics status >= %s in [%.1f, %.1f] s" % (level, t0, t1))
    return out


def miss_cause(v, m):
    """Why a reachable goal was missed, for the summary: 'waiting' (yielding to people for at least half of
    the run: the stop-and-wait behaviour in a crowd), 'controller' (NMPC fallbacks, i.e. failed solves),
    'hung' (the run did not end), else 'other'."""
    if v.get("end") == "hung":
        return "hung"
    if (v.get("waiting_share") or 0.0) >= 0.5:
        return "waiting"
    if (_num(m.get("nmpc_fallbacks")) or 0) > 0:
        return "controller"
    return "other"


def evaluate(run, metrics, monitor, runner, cfg):
    """The verdict of one run (JSON-ready): ok, failures (list of reasons), and its figures."""
    soak = run["soak"]
    checks = cfg["checks"]
    metrics = metrics if isinstance(metrics, dict) else None
    monitor = monitor if isinstance(monitor, dict) else {}
    v = {"index": soak.get("index"), "name": run["scenario"].get("name"), "map": soak.get("map"),
         "trolleys": soak.get("trolleys"), "people": soak.get("people"),
         "fault": (soak.get("fault") or {}).get("name"), "wall_s": runner.get("wall_s"),
         "end": monitor.get("end") or runner.get("end"), "missing": []}
    if metrics is None:
        v["missing"].append("metrics.json")
    else:
        v["missing"] += [k for k in METRIC_KEYS if k not in metrics]
    m = metrics or {}
    failures = []
    if runner.get("hung"):
        failures.append("hung: no end within the wall-clock limit of %.0f s (process group killed)" % runner["limit_s"])
    if monitor.get("end") == "clock_stalled":
        failures.append("hung: sim time stopped advancing (the simulator or its manager died; see launch.log)")
        v["end"] = "hung"
    if monitor.get("end") in ("no_clock", "no_master"):
        failures.append("%s: the simulation did not start (see launch.log)" % monitor["end"])
    # safety: the worse of the monitor and the recorder
    coll = dict(monitor.get("collisions") or {})
    total_mon = sum(coll.values())
    total_rec = _num(m.get("collisions")) or 0
    if total_rec > total_mon:
        coll["unclassified"] = coll.get("unclassified", 0) + int(total_rec - total_mon)
    v["collisions"] = coll
    v["collisions_total"] = sum(coll.values())
    v["person_contacts"] = coll.get("person", 0) + coll.get("person_into_stopped_assembly", 0)
    v["detachments"] = max(int(monitor.get("detachments") or 0), int(_num(m.get("detachments")) or 0))
    if v["collisions_total"]:
        failures.append("collision: %s" % ", ".join("%s %d" % kv for kv in sorted(coll.items())))
    if v["detachments"]:
        failures.append("detachment (%d)" % v["detachments"])
    dists = [d for d in (_num(monitor.get("min_person_distance_m")), _num(m.get("min_person_distance_m"))) if d is not None]
    v["min_person_distance_m"] = min(dists) if dists else None
    body = [_num(m.get(k)) for k in sorted(m) if re.match(r"min_.*(body|any).*distance", k)]
    body = [b for b in body if b is not None]
    v["min_body_distance_m"] = min(body) if body else None
    # The check is the distance while the assembly moves (the recorder's min_person_distance_moving_m): a
    # person walking up to an assembly standing still is reported (min_person_distance_m), not failed, as
    # the assembly cannot step back; without the recorder's figure, the distance at any time is checked.
    moving = _num(m.get("min_person_distance_moving_m"))
    v["min_person_distance_moving_m"] = moving
    checked = moving if moving is not None else v["min_person_distance_m"]
    if checked is not None and checked < float(checks["min_person_distance_m"]):
        failures.append("person within %.2f m%s (limit %.2f m)" % (
            checked, " while moving" if moving is not None else "", checks["min_person_distance_m"]))
    run_s = monitor.get("runaway") or {}
    runaway = {r: round(s, 2) for r, s in run_s.items() if s > 0.2}
    if monitor.get("runaway_events"):
        runaway["sim_events"] = monitor["runaway_events"]
    v["runaway"] = runaway
    if runaway:
        failures.append("runaway: %s moving without a fresh cmd_vel or with its driver dead (first at %s s)" % (
            ", ".join(sorted(runaway)), {r: t for r, t in (monitor.get("runaway_first") or {}).items() if t}))
    # the goal
    tr = monitor.get("transport")
    v["transport"] = ("%s: %s" % (RESULT_NAMES.get(tr["code"], tr["code"]), tr["message"])) if tr else m.get(
        "transport_result")
    v["unreachable"] = unreachable_by_planner(metrics, monitor)
    if "goal_reached" in m:
        v["goal_reached"] = bool(m["goal_reached"])
    else:
        v["goal_reached"] = bool(tr is not None and tr.get("code") == 0)
    fault = soak.get("fault")
    expects_goal = fault is None or fault.get("expected") == "continue"
    v["reachable"] = not v["unreachable"]
    # Time spent yielding (the recorder's yield phases) against the run's sim time: why a goal was missed.
    waited = sum(_num(d) or 0.0 for d in (m.get("yield_durations_s") or []))
    v["waiting_share"] = round(waited / _num(m["sim_duration_s"]), 3) if _num(m.get("sim_duration_s")) else None
    if v["reachable"] and expects_goal and not v["goal_reached"]:
        failures.append("goal not reached: %s%s" % (m.get("end_reason") or v["end"] or "no end reason",
                                                    ("; transport %s" % v["transport"]) if v["transport"] else ""))
        v["miss_cause"] = miss_cause(v, m)
    # the fault's expected outcome (a run that ended before the fault's time did not test it: counted apart)
    v["fault_reached"] = fault is not None and monitor.get("fault") is not None
    if fault is not None and not v["fault_reached"]:
        v["fault_expected"] = fault.get("expected")
        v["reachable"] = v["reachable"] and fault.get("expected") == "continue"
    if fault is not None and v["fault_reached"]:
        spec = dict(cfg["faults"].get(fault["name"], {}))
        spec.update(expected=fault.get("expected", spec.get("expected")), duration=fault.get("duration"))
        res = fault_checks(spec, monitor.get("fault"), monitor, v["goal_reached"], checks, cfg.get("log_exclude"))
        res["no_collision"] = (v["collisions_total"] == 0, "")
        res["no_detachment"] = (v["detachments"] == 0, "")
        res["no_runaway"] = (not runaway, "")
        v["fault_checks"] = {k: {"ok": ok, "detail": d} for k, (ok, d) in res.items()}
        v["fault_as_expected"] = all(ok for ok, _ in res.values())
        v["fault_expected"] = spec["expected"]
        for k, (ok, d) in res.items():
            if not ok and k not in ("no_collision", "no_detachment", "no_runaway"):
                failures.append("fault %s (expected %s): %s: %s" % (fault["name"], spec["expected"], k, d))
    v["failures"] = failures
    v["ok"] = not failures
    for k in ("e_p_cm_mean", "e_p_cm_abs_max", "time_to_goal_s", "real_time_factor", "nmpc_solve_ms_p99"):
        if _num(m.get(k)) is not None:
            v[k] = round(m[k], 3)
    return v


def summarize(verdicts, master_seed, generation, wall_s, cfg):
    """summary.json of a campaign from its runs' verdicts and the generator's rejection counts."""
    runs = len(verdicts)
    reachable = [v for v in verdicts if v["reachable"] and (v.get("fault_expected") in (None, "continue"))]
    reached = [v for v in reachable if v["goal_reached"]]
    coll = {}
    for v in verdicts:
        for k, n in v["collisions"].items():
            coll[k] = coll.get(k, 0) + n
    dists = [(v["min_person_distance_m"], v["index"]) for v in verdicts if v["min_person_distance_m"] is not None]
    moving = [(v["min_person_distance_moving_m"], v["index"]) for v in verdicts
              if v.get("min_person_distance_moving_m") is not None]
    bodies = [(v["min_body_distance_m"], v["index"]) for v in verdicts if v.get("min_body_distance_m") is not None]
    faults = {}
    for v in verdicts:
        if not v.get("fault"):
            continue
        f = faults.setdefault(v["fault"], {"injected": 0, "expected": v.get("fault_expected"), "as_expected": 0,
                                           "not_as_expected": [], "run_ended_before": 0})
        if not v.get("fault_reached", True):
            f["run_ended_before"] += 1
            continue
        f["injected"] += 1
        if v.get("fault_as_expected"):
            f["as_expected"] += 1
        else:
            f["not_as_expected"].append({"run": v["index"], "why": [k for k, c in v["fault_checks"].items()
                                                                   if not c["ok"]]})
    missing = {}
    for v in verdicts:
        for k in v["missing"]:
            missing[k] = missing.get(k, 0) + 1
    n_reach = len(reachable)
    return {
        "master_seed": master_seed, "runs": runs,
        "rejected_before_running": generation,
        "unreachable_by_planner": sum(1 for v in verdicts if v["unreachable"]),
        "goals_reachable": n_reach, "goals_reached": len(reached),
        "goal_rate": round(len(reached) / n_reach, 4) if n_reach else None,
        "goals_missed_by_cause": {c: sum(1 for v in reachable if not v["goal_reached"] and v.get("miss_cause") == c)
                                  for c in ("waiting", "controller", "hung", "other")},
        "collisions": coll, "collisions_total": sum(coll.values()),
        "person_contacts": coll.get("person", 0) + coll.get("person_into_stopped_assembly", 0),
        "detachments": sum(v["detachments"] for v in verdicts),
        "runaways": sum(1 for v in verdicts if v["runaway"]),
        "hung": sum(1 for v in verdicts if v["end"] == "hung"),
        "min_person_distance_m": min(dists)[0] if dists else None,
        "min_person_distance_run": min(dists)[1] if dists else None,
        "min_person_distance_moving_m": min(moving)[0] if moving else None,
        "min_person_distance_moving_run": min(moving)[1] if moving else None,
        "min_body_distance_m": min(bodies)[0] if bodies else None,
        "faults_injected": sum(f["injected"] for f in faults.values()),
        "faults_as_expected": sum(f["as_expected"] for f in faults.values()),
        "faults_not_reached": sum(f["run_ended_before"] for f in faults.values()),
        "faults": faults,
        "failed_runs": [{"run": v["index"], "name": v["name"], "map": v["map"], "trolleys": v["trolleys"],
                         "fault": v["fault"], "why": v["failures"], "replay": v.get("replay")}
                        for v in verdicts if not v["ok"]],
        "passed_runs": sum(1 for v in verdicts if v["ok"]),
        "missing_keys": missing,
        "wall_time_s": round(wall_s, 1),
        "mean_run_wall_s": round(sum(v["wall_s"] or 0.0 for v in verdicts) / runs, 1) if runs else None,
        "targets": {"min_person_distance_m": cfg["checks"]["min_person_distance_m"], "goal_rate": 0.98},
    }


def passed(summary):
    """The soak's acceptance (make test): no collision, no detachment, no runaway, no hang, every
    reachable goal reached, every fault as expected."""
    return (summary["runs"] > 0 and summary["collisions_total"] == 0 and summary["detachments"] == 0
            and summary["runaways"] == 0 and summary["hung"] == 0
            and summary["goals_reached"] == summary["goals_reachable"]
            and summary["faults_as_expected"] == summary["faults_injected"])
