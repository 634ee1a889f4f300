"""The figures and targets of scripts/two-machine (issue 21), without ROS: from a run's metrics.json
(trolley_bringup's metrics recorder) and monitor.json (scripts/two_machine_monitor.py).

Per fault: stop time (from the drop to both robots' true speeds < STOP_SPEED), each robot's own
stop time, peak |e_p| and bearings from the drop to one second after the transport resumed (or to
FAULT_TAIL s after the link's return when it did not; also split at the return: the stop phase and
the resume phase), resume time (from the link's return, or the
follower's restart, to both robots faster than RESUME_SPEED), and the goal."""
import json
import math
import os
import re
import shutil

STOP_SPEED = 0.02     # [m/s] "stopped" (issue 21)
RESUME_SPEED = 0.05   # [m/s] both robots faster than this after the return: the transport resumed
FAULT_TAIL = 5.0      # [s] after the return: the fault window's end when the transport did not resume
BEARING_LIMIT = 45.0  # [deg] the passive joints' limit
# targets (issue 21): a drop of about 1 s
SHORT_DROP = (0.5, 2.0)   # [s] drops in this range get the 1 s targets
STOP_WITHIN = 0.6     # [s] both robots stopped within this of the drop
E_P_PEAK = 0.05       # [m] peak |e_p| during the fault
RESUME_WITHIN = 2.0   # [s] transport resumed within this of the link's return


def parse_fault(name):
    """'none' -> ('none', 0); 'link_1' / 'link_0.3' -> ('link', seconds); 'reboot' -> ('reboot', 0)."""
    if name in ("none", "reboot"):
        return name, 0.0
    m = re.match(r"^link_([0-9]+(\.[0-9]+)?)$", name)
    if not m or not 0.0 < float(m.group(1)) <= 600.0:
        raise ValueError("fault %r: expected none, reboot or link_<seconds> (0 < seconds <= 600), e.g. link_1" % name)
    return "link", float(m.group(1))


def _load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def fault_figures(mon):
    """Stop, peak and resume figures of one fault from the monitor's record (see module doc)."""
    events = mon.get("events", [])
    drop = next((e for e in events if e[2].startswith("drop")), None)
    ret = next((e for e in events if e[2].startswith("return")), None)
    out = dict(injected=drop is not None and ret is not None, notes=[e[2] for e in events])
    if not out["injected"]:
        return out
    t_drop, t_ret = drop[0], ret[0]
    truth = [s for s in mon.get("truth", []) if s[0] >= t_drop]
    out.update(t_drop_s=t_drop, t_return_s=t_ret, drop_sim_s=t_ret - t_drop, drop_wall_s=ret[1] - drop[1])

    def first(pred, since):
        return next((s[0] for s in truth if s[0] >= since and pred(s)), None)

    t_stop = first(lambda s: abs(s[1]) < STOP_SPEED and abs(s[2]) < STOP_SPEED, t_drop)
    t_stop_l = first(lambda s: abs(s[1]) < STOP_SPEED, t_drop)
    t_stop_f = first(lambda s: abs(s[2]) < STOP_SPEED, t_drop)
    out.update(stop_s=None if t_stop is None else t_stop - t_drop,
               leader_stop_s=None if t_stop_l is None else t_stop_l - t_drop,
               follower_stop_s=None if t_stop_f is None else t_stop_f - t_drop,
               stopped_while_down=t_stop is not None and t_stop <= t_ret)
    t_resume = None
    if t_stop is not None:
        t_resume = first(lambda s: abs(s[1]) > RESUME_SPEED and abs(s[2]) > RESUME_SPEED, max(t_stop, t_ret))
    out.update(resume_s=None if t_resume is None else t_resume - t_ret)
    end = (t_resume + 1.0) if t_resume is not None else (t_ret + FAULT_TAIL if t_stop is not None else t_ret + 2.0)
    win = [s for s in truth if s[0] <= end]
    if win:
        out.update(e_p_peak_cm=100.0 * max(abs(s[3]) for s in win),
                   phi_leader_peak_deg=math.degrees(max(abs(s[4]) for s in win)),
                   phi_follower_peak_deg=math.degrees(max(abs(s[5]) for s in win)), window_s=[t_drop, end])
    stop_phase = [s for s in win if s[0] <= t_ret]
    resume_phase = [s for s in win if s[0] > t_ret]
    if stop_phase:
        out["e_p_peak_stop_cm"] = 100.0 * max(abs(s[3]) for s in stop_phase)
    if resume_phase:
        out["e_p_peak_resume_cm"] = 100.0 * max(abs(s[3]) for s in resume_phase)
    inval = [v for v in mon.get("validity", []) if t_drop <= v[0] <= end and not v[1]]
    if inval:
        out.update(state_invalid_after_s=inval[0][0] - t_drop, state_invalid_reason=inval[0][2])
    stops = [n for n in mon.get("nmpc", []) if t_drop <= n[0] <= end and n[1].startswith("stopping")]
    if stops:
        out.update(nmpc_stop_after_s=stops[0][0] - t_drop, nmpc_stop_reason=stops[0][1])
    tcp = mon.get("tcp", {})
    if "before" in tcp and "after_3s" in tcp:
        before, after = set(tcp["before"]), set(tcp["after_3s"])
        out.update(tcp_robot_links_before=len(before), tcp_robot_links_after=len(after),
                   tcp_links_survived=len(before & after), tcp_links_new=len(after - before))
    return out


def jitter_figures(mon, window=None):
    """How close ordinary jitter comes to the watchdogs (config/base_driver.yaml cmd_timeout, leader.launch
    odom_timeout), outside the fault's window [t0, t1] (sim time): the largest gap between the follower's
    cmd_vel as the world receives them (the leader publishes them to the follower and the world alike), the
    largest age of the follower's odometry on arrival (stamp to receipt), and the /trolley/state invalid
    spells (each one a coordinated stop of both robots)."""
    lo, hi = window if window else (float("inf"), float("-inf"))

    def outside(t):
        return not lo - 0.5 <= t <= hi + 0.5

    out = {}
    first_valid = next((v[0] for v in mon.get("validity", []) if v[1]), None)
    cmd = [c[0] for c in mon.get("cmd", {}).get("follower", [])]
    # not the start-up (before the first valid state: the NMPC's first commands come before the goal)
    gaps = [b - a for a, b in zip(cmd, cmd[1:]) if outside(a) and outside(b) and not (window and a < lo and b > hi)
            and (first_valid is None or a >= first_valid)]
    if gaps:
        out["cmd_gap_max_s"] = max(gaps)
        out["cmd_gaps_over_0.1s"] = sum(1 for g in gaps if g > 0.1)
    ages = [o[1] - o[0] for o in mon.get("follower_odom", []) if outside(o[1])]
    if ages:
        out["odom_age_max_s"] = max(ages)
    spells = [v for v in mon.get("validity", []) if not v[1] and outside(v[0])]
    t_end = mon["truth"][-1][0] - 0.5 if mon.get("truth") else float("inf")
    # not the start-up (before the first valid state) nor the shutdown (the world's streams end with the run)
    spells = [v for v in spells if first_valid is not None and first_valid < v[0] < t_end]
    out["state_invalid_spells"] = len({round(v[0], 1) for v in spells})
    if spells:
        out["state_invalid_spell_reasons"] = sorted({v[2] for v in spells})[:5]
    return out


BRAKE_WHEEL_DECEL = 25.0  # [rad/s^2 of the wheel] a commanded wheel speed falling faster: braking (the NMPC's
                          # a_max 0.8 m/s^2 is 9.4 rad/s^2 at the 0.085 m wheel, the blind stop's 5 m/s^2 59 rad/s^2)
BRAKE_WINDOW = 0.03       # [s] over which the commanded wheel speed must fall that fast
WHEEL_ZERO = 0.02 / 0.085  # [rad/s] commanded wheel speed at which a robot's drives command "stopped"


def watchdog_fires(run_dir, robot):
    """The driver's watchdog lines ("<robot> base driver: watchdog: ...", config/base_driver.yaml cmd_timeout)
    in the launches' logs: the sim time of each ("[ WARN] [wall, sim]: ..."), None where a line has none."""
    out = []
    marker = "%s base driver: watchdog:" % robot
    stamp = re.compile(r"\[\s*WARN\]\s*\[\s*([0-9.]+),\s*([0-9.]+)\]")
    for name in ("leader.log", "follower.log", "follower_restarted.log"):
        try:
            with open(os.path.join(run_dir, name), errors="replace") as f:
                for line in f:
                    if marker in line:
                        m = stamp.search(line)
                        out.append(float(m.group(2)) if m else None)
        except OSError:
            pass
    return out


def timeline(mon, run_dir):
    """Where the stop time of a fault goes (issue 21), each instant in sim time after the drop [s]:
    the follower's last odometry the world saw before the drop (its stamp; the leader's EKF got the same
    message over the link), /trolley/state invalid, the NMPC's first stopping cycle (its stamp: the cycle's
    ROS time) and the cycle it belongs to, the leader's first cmd_vel after it, the follower driver's watchdog
    line, each robot's drives starting to brake (commanded wheel speed falling faster than BRAKE_WHEEL_DECEL)
    and commanding zero (WHEEL_ZERO), and each robot's true speed below STOP_SPEED."""
    events = mon.get("events", [])
    drop = next((e for e in events if e[2].startswith("drop")), None)
    if drop is None:
        return {}
    t0 = drop[0]
    out = {}
    if len(drop) > 4 and drop[4]:
        out["drop_mark_sim_s"] = drop[0] - drop[4][0]  # sim time the ip call + mark took
        out["drop_mark_wall_s"] = drop[1] - drop[4][1]
    if len(drop) > 3 and drop[3] is not None:
        out["clock_vs_truth_s"] = drop[0] - drop[3]  # the monitor's clock minus the newest truth stamp at the mark

    def rel(t):
        return None if t is None else round(t - t0, 3)

    odom = [o for o in mon.get("follower_odom", []) if o[1] <= t0]
    if odom:
        out["last_odom_stamp"] = rel(odom[-1][0])
        out["last_odom_received"] = rel(odom[-1][1])
    inval = next((v[0] for v in mon.get("validity", []) if v[0] >= t0 and not v[1]), None)
    out["state_invalid"] = rel(inval)
    stop = next((n for n in mon.get("nmpc", []) if n[0] >= t0 and n[1].startswith("stopping")), None)
    if stop is not None:
        out["nmpc_stop"] = rel(stop[0])
        if len(stop) > 2:
            out["nmpc_stop_cycle"] = rel(stop[2])
    cmds = mon.get("cmd", {}).get("leader", [])
    if stop is not None:
        out["leader_cmd_first_stop"] = rel(next((c[0] for c in cmds if c[0] >= stop[0]), None))
    fires = sorted(t for t in watchdog_fires(run_dir, "follower") if t is not None and t >= t0 - 0.05)
    out["follower_watchdog"] = rel(fires[0] if fires else None)
    for robot in ("leader", "follower"):
        rows = [w for w in mon.get("wheels", {}).get(robot, []) if w[0] >= t0 - 0.1]
        brake = zero = None
        for i, a in enumerate(rows):
            # falling faster than BRAKE_WHEEL_DECEL over BRAKE_WINDOW: one sample's step of the NMPC's own
            # commands is no brake
            b = next((r for r in rows[i + 1:] if r[0] >= a[0] + BRAKE_WINDOW - 1e-6), None)
            if b is None:
                break
            if brake is None and a[0] >= t0 - 1e-6 and (abs(a[2]) - abs(b[2])) / (b[0] - a[0]) > BRAKE_WHEEL_DECEL:
                # the first command visibly below the level the window starts at
                brake = next(r[0] for r in rows[i + 1:] if abs(r[2]) < abs(a[2]) - 0.05)
            if brake is not None and abs(a[2]) < WHEEL_ZERO:
                zero = a[0]
                break
        out["%s_brake" % robot] = rel(brake)
        out["%s_wheels_zero" % robot] = rel(zero)
    truth = [s for s in mon.get("truth", []) if s[0] >= t0]
    for i, robot in ((1, "leader"), (2, "follower")):
        out["%s_stopped" % robot] = rel(next((s[0] for s in truth if abs(s[i]) < STOP_SPEED), None))
    if truth:
        out["v_at_drop"] = [round(truth[0][1], 3), round(truth[0][2], 3)]
    return out


def count_watchdog_fires(run_dir):
    """How many watchdog lines each robot's driver logged."""
    return {robot: len(watchdog_fires(run_dir, robot)) for robot in ("leader", "follower")}


def evaluate(fault, run_dir, error, wall_s, scenario, rtf, drop_side):
    """One result line: the run's figures, the fault's figures and the targets that failed."""
    kind, duration = parse_fault(fault)
    res = dict(fault=fault, scenario=scenario, rtf_requested=rtf, wall_s=round(wall_s, 1), error=error,
               load_average_1min=os.getloadavg()[0])
    if kind == "link":
        res["drop_side"] = drop_side
    failed = []
    if error:
        failed.append("run error: " + error)
    m = _load(os.path.join(run_dir, "metrics.json"))
    if m is None:
        failed.append("no metrics.json from the recorder (%s)" % run_dir)
        m = {}
    for key in ("outcome", "goal_reached", "failure_reason", "collisions", "detachments", "e_p_cm_mean", "e_p_cm_std",
                "e_p_cm_abs_max", "phi_leader_deg_min", "phi_leader_deg_max", "phi_follower_deg_min",
                "phi_follower_deg_max", "time_to_goal_s", "track_err_cm_mean", "yields", "real_time_factor",
                "transport_result", "nmpc_solve_ms_median"):
        if key in m:
            res[key] = m[key]
    if m:
        if m.get("collisions", 1) != 0:
            failed.append("collisions: %s" % m.get("collisions"))
        if m.get("detachments", 1) != 0:
            failed.append("detachments: %s" % m.get("detachments"))
        phi = max(abs(m.get(k, 0.0)) for k in ("phi_leader_deg_min", "phi_leader_deg_max", "phi_follower_deg_min",
                                               "phi_follower_deg_max"))
        if phi > BEARING_LIMIT:
            failed.append("bearing %.1f deg beyond %.0f" % (phi, BEARING_LIMIT))
    mon = _load(os.path.join(run_dir, "monitor.json"))
    fires = count_watchdog_fires(run_dir)
    res.update(leader_watchdog_fires=fires["leader"], follower_watchdog_fires=fires["follower"])
    if mon is not None:
        window = None
        if kind != "none":
            f0 = fault_figures(mon)
            window = f0.get("window_s")
        res.update(jitter_figures(mon, window))
        if kind == "none" and res.get("state_invalid_spells", 0) > 0:
            failed.append("state invalid %d times without a fault (a watchdog too short for the jitter?): %s" % (
                res["state_invalid_spells"], res.get("state_invalid_spell_reasons")))
    if kind != "none":
        if mon is None:
            failed.append("no monitor.json")
            mon = {}
        f = fault_figures(mon)
        res.update(f)
        if f.get("injected"):
            res["timeline_s"] = timeline(mon, run_dir)
        aborts = [r for r in mon.get("results", []) if r[1] != 3]  # actionlib: 3 = SUCCEEDED
        if aborts:
            res["action_result"] = dict(status=aborts[0][1], result_code=aborts[0][2], message=aborts[0][3])
            # an aborted transport leaves both robots standing, also once the link is back
            t_abort = aborts[0][0]
            res["abort_after_drop_s"] = t_abort - f["t_drop_s"] if f.get("injected") else None
            after = [s for s in mon.get("truth", []) if s[0] >= t_abort + 1.0]
            if after:
                res["v_max_after_abort"] = max(max(abs(s[1]), abs(s[2])) for s in after)
                if res["v_max_after_abort"] > RESUME_SPEED:
                    failed.append("moved after the abort: %.2f m/s" % res["v_max_after_abort"])
        if not f["injected"]:
            failed.append("fault not injected: " + "; ".join(f["notes"]))
        elif kind == "link" and SHORT_DROP[0] <= duration <= SHORT_DROP[1]:
            if f["stop_s"] is None or f["stop_s"] > STOP_WITHIN:
                failed.append("stop time %s s > %.1f s (leader %s s, follower %s s)" % (
                    _r(f["stop_s"]), STOP_WITHIN, _r(f["leader_stop_s"]), _r(f["follower_stop_s"])))
            if f.get("e_p_peak_cm", 1e9) > 100.0 * E_P_PEAK:
                failed.append("peak |e_p| %.1f cm > %.0f cm" % (f.get("e_p_peak_cm", float("nan")), 100 * E_P_PEAK))
            if f["resume_s"] is None or f["resume_s"] > RESUME_WITHIN:
                failed.append("resume %s s after the return > %.1f s" % (_r(f["resume_s"]), RESUME_WITHIN))
        elif kind == "reboot" or (kind == "link" and duration > SHORT_DROP[1]):
            if not f["stopped_while_down"]:
                failed.append("no stop while the follower was cut off (stop %s s)" % _r(f["stop_s"]))
            if f.get("e_p_peak_stop_cm", 1e9) > 100.0 * E_P_PEAK:
                failed.append("stop not coordinated: peak |e_p| %.1f cm > %.0f cm while cut off" % (
                    f.get("e_p_peak_stop_cm", float("nan")), 100 * E_P_PEAK))
            if f.get("e_p_peak_resume_cm", 0.0) > 100.0 * E_P_PEAK:
                failed.append("resume not coordinated: peak |e_p| %.1f cm > %.0f cm after the return" % (
                    f["e_p_peak_resume_cm"], 100 * E_P_PEAK))
            if f["resume_s"] is None and "action_result" not in res:
                failed.append("neither resumed nor a clear abort")
        for key in ("phi_leader_peak_deg", "phi_follower_peak_deg"):
            if f.get(key, 0.0) > BEARING_LIMIT:
                failed.append("%s %.1f > %.0f" % (key, f[key], BEARING_LIMIT))
    goal_needed = kind == "none" or (kind == "link" and duration <= SHORT_DROP[1])
    if m and goal_needed and not m.get("goal_reached", False):
        failed.append("goal not reached: %s" % m.get("failure_reason"))
    if m and not goal_needed and not m.get("goal_reached", False) and "action_result" not in res:
        failed.append("goal not reached and no clear abort: %s" % m.get("failure_reason"))
    res["failed_targets"] = failed
    return res


def _r(x):
    return None if x is None else round(x, 3)


def prune_logs(run_dir):
    """Keeps metrics.json, monitor.json and the launches' logs of a passing run; drops the ROS homes."""
    for name in os.listdir(run_dir):
        if name.startswith("ros_home_"):
            shutil.rmtree(os.path.join(run_dir, name), ignore_errors=True)
