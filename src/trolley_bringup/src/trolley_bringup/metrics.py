"""The paper's figures computed from a recorded run (no ROS in this module).

A run is a set of time series: ground truth of both robots (from the simulator), the global path,
NMPC statuses, behavior modes, pedestrians and simulator events. `compute()` turns them into the
figures of the paper's tables (tracking error, e_p, bearings, time to goal, mean speed, yields,
minimum distance to people, collisions, detachments, NMPC solve time).
"""
import math

import numpy as np

# trolley_msgs/Behavior modes
NAVIGATION, LIMITED, DECELERATION, WAITING, PASSING = 0, 1, 2, 3, 4
# trolley_msgs/TransportResult codes (names for the reports) and TransportFeedback phases
RESULT_NAMES = {0: "SUCCEEDED", 1: "GOAL_IN_COLLISION", 2: "GOAL_OUTSIDE_MAP", 3: "START_IN_COLLISION", 4: "NO_PATH",
                5: "TIMEOUT", 6: "NO_MAP", 7: "NO_STATE", 8: "INVALID_GOAL", 9: "PREEMPTED", 10: "BLOCKED"}
REPLANNING, BLOCKED_WAITING = 2, 3
# trolley_msgs/SimEvent types
COLLISION, DETACHED = 0, 1
ASSEMBLY_BODIES = {"leader", "follower", "stack"}


def densify_path(xy, step=0.01):
    """Cubic interpolation of the waypoints (not-a-knot cubic spline in the chord-length
    parameter, as scipy's interp1d(kind="cubic") the paper's evaluation uses) every `step` m."""
    from scipy.interpolate import CubicSpline

    xy = np.asarray(xy, dtype=float)
    if len(xy) < 2:
        return xy
    keep = np.concatenate([[True], np.linalg.norm(np.diff(xy, axis=0), axis=1) > 1e-6])
    xy = xy[keep]
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    dense_s = np.append(np.arange(0.0, s[-1], step), s[-1])
    if len(xy) < 4:
        return np.stack([np.interp(dense_s, s, xy[:, k]) for k in range(2)], axis=1)
    spline = CubicSpline(s, xy, axis=0)
    return spline(dense_s)


def distance_to_polyline(points, poly):
    """Distance of each point to the polyline (segments between consecutive vertices)."""
    points = np.asarray(points, dtype=float)
    poly = np.asarray(poly, dtype=float)
    if len(poly) == 1:
        return np.linalg.norm(points - poly[0], axis=1)
    a = poly[:-1]
    ab = poly[1:] - a
    len2 = np.maximum((ab ** 2).sum(axis=1), 1e-12)
    out = np.empty(len(points))
    chunk = max(1, 2000000 // max(len(a), 1))  # bounded memory, vectorised
    for s0 in range(0, len(points), chunk):
        p = points[s0:s0 + chunk, None, :]
        t = np.clip(((p - a[None]) * ab[None]).sum(axis=2) / len2[None], 0.0, 1.0)
        d = np.linalg.norm(a[None] + t[:, :, None] * ab[None] - p, axis=2)
        out[s0:s0 + chunk] = d.min(axis=1)
    return out


def box_distance(px, py, cx, cy, yaw, half_len, half_wid):
    """Distance of a point to an oriented rectangle (0 inside)."""
    c, s = math.cos(yaw), math.sin(yaw)
    lx = c * (px - cx) + s * (py - cy)
    ly = -s * (px - cx) + c * (py - cy)
    dx = max(abs(lx) - half_len, 0.0)
    dy = max(abs(ly) - half_wid, 0.0)
    return math.hypot(dx, dy)


BODIES = ("leader", "follower", "stack")


def box_distances(px, py, cx, cy, yaw, half_len, half_wid):
    """Vectorised box_distance: arrays of points and of box poses (broadcast)."""
    c, s = np.cos(yaw), np.sin(yaw)
    lx = c * (px - cx) + s * (py - cy)
    ly = -s * (px - cx) + c * (py - cy)
    return np.hypot(np.maximum(np.abs(lx) - half_len, 0.0), np.maximum(np.abs(ly) - half_wid, 0.0))


def person_distances(run, t_end=None, max_dt=0.1, min_speed=None):
    """Clearance between every person and each body of the assembly, as the simulator models them
    (trolley_sim's robotBody / stack body: each robot's chassis box centred on its base_link and
    aligned with it; the stack box centred on the midpoint of the rotation centres, along the axis
    from the follower to the leader, l/2 + overhang long each way, trolley width wide): the distance
    from the person's disc (radius) to the box, negative when they overlap.

    Each people sample is paired with the truth sample nearest in time (within max_dt [s]; others are
    skipped), up to t_end; with min_speed [m/s], only the samples where a robot moves faster than that
    (a person walking up to an assembly standing still is the person's doing, not the assembly's). Returns {body: (distance [m], person id, t [s])} for the bodies that had
    any person near in time, plus "any": the minimum over the bodies."""
    if not run.truth or not run.people:
        return {}
    tr = np.asarray([s[:7] for s in run.truth], dtype=float)
    order = np.argsort(tr[:, 0], kind="stable")
    tr = tr[order]
    t_truth = tr[:, 0]
    tr_v = np.asarray([s[7:9] for s in run.truth], dtype=float)[order]
    rows = []  # (t, id, x, y, radius, truth index)
    for tp, people in run.people:
        if t_end is not None and tp > t_end:
            continue
        k = int(np.searchsorted(t_truth, tp))
        cand = [i for i in (k - 1, k) if 0 <= i < len(t_truth)]
        if not cand:
            continue
        i = min(cand, key=lambda j: abs(t_truth[j] - tp))
        if abs(t_truth[i] - tp) > max_dt:
            continue
        if min_speed is not None and max(abs(tr_v[i, 0]), abs(tr_v[i, 1])) <= min_speed:
            continue
        for pid, x, y, rad in people:
            rows.append((tp, pid, x, y, rad, i))
    if not rows:
        return {}
    arr = np.asarray([(r[0], r[2], r[3], r[4], r[5]) for r in rows], dtype=float)
    ids = [r[1] for r in rows]
    px, py, rad, idx = arr[:, 1], arr[:, 2], arr[:, 3], arr[:, 4].astype(int)
    xL, yL, thL, xF, yF, thF = (tr[idx, k] for k in range(1, 7))
    a = run.assembly
    d = {
        "leader": box_distances(px, py, xL, yL, thL, a["robot_half_len"], a["robot_half_wid"]) - rad,
        "follower": box_distances(px, py, xF, yF, thF, a["robot_half_len"], a["robot_half_wid"]) - rad,
        "stack": box_distances(px, py, 0.5 * (xL + xF), 0.5 * (yL + yF), np.arctan2(yL - yF, xL - xF),
                               a["stack_half_len"], a["stack_half_wid"]) - rad,
    }
    out = {}
    for body in BODIES:
        j = int(np.argmin(d[body]))
        out[body] = (float(d[body][j]), ids[j], float(arr[j, 0]))
    out["any"] = min((out[b] for b in BODIES), key=lambda v: v[0])
    return out


class Run:
    """Time series of one run, filled by the recorder node (or a test)."""

    def __init__(self, assembly):
        self.assembly = assembly  # dict: l, stack_half_len, stack_half_wid, robot_half_len, robot_half_wid
        self.truth = []       # (t, xL, yL, thL, xF, yF, thF, vL, vF, e_p, phiL, phiF)
        self.path = []        # [(x, y, th)] latest global path
        self.nmpc = []        # (t, solve_ms, fallback)
        self.behavior = []    # (t, mode, reason)
        self.people = []      # (t, [(id, x, y, radius)])
        self.events = []      # (t, type, description)
        self.loc = {"leader": [], "follower": []}  # (t, x, y, th): /<robot>/localization/pose
        self.statics = []     # (t, obstacle id): an obstacle first reported CLASS_STATIC (/trolley/obstacles)
        self.path_times = []  # t of every /trolley/global_path received (reception, sim time)
        self.feedback = []    # (t, phase, replans, status): /trolley/transport feedback, on every change
        self.result = None    # (t, result_code, message): the Transport action's result

    def add_people(self, t, people):
        self.people.append((t, people))


def localization_errors(run):
    """Localization error per robot: each /<robot>/localization/pose against /sim/ground_truth
    interpolated at its stamp (samples outside the truth's time span are skipped). Returns
    {"loc_<robot>_pos_err_cm_rms", "_pos_err_cm_max", "_yaw_err_deg_rms", "_yaw_err_deg_max",
    "_samples"} for the robots that published poses."""
    out = {}
    tr = np.asarray(run.truth, dtype=float)
    loc = getattr(run, "loc", {}) or {}
    if len(tr) < 2:
        return out
    for robot, cols in (("leader", (1, 2, 3)), ("follower", (4, 5, 6))):
        est = np.asarray(loc.get(robot) or [], dtype=float)
        if len(est) == 0:
            continue
        est = est[(est[:, 0] >= tr[0, 0]) & (est[:, 0] <= tr[-1, 0])]
        if len(est) == 0:
            continue
        x = np.interp(est[:, 0], tr[:, 0], tr[:, cols[0]])
        y = np.interp(est[:, 0], tr[:, 0], tr[:, cols[1]])
        th = np.unwrap(tr[:, cols[2]])
        yaw = np.interp(est[:, 0], tr[:, 0], th)
        ep = np.hypot(est[:, 1] - x, est[:, 2] - y)
        ey = np.abs(np.arctan2(np.sin(est[:, 3] - yaw), np.cos(est[:, 3] - yaw)))
        key = "loc_%s_" % robot
        out[key + "pos_err_cm_rms"] = 100 * float(np.sqrt(np.mean(ep ** 2)))
        out[key + "pos_err_cm_max"] = 100 * float(ep.max())
        out[key + "yaw_err_deg_rms"] = math.degrees(float(np.sqrt(np.mean(ey ** 2))))
        out[key + "yaw_err_deg_max"] = math.degrees(float(ey.max()))
        out[key + "samples"] = int(len(ep))
    return out


def yield_intervals(behavior):
    """(start, end) of every stop for an obstacle: Deceleration/Waiting entered because of an
    obstacle (obstacle_id >= 0), not at the goal nor because data was stale."""
    out, since = [], None
    for b in behavior:
        tb, mode, reason = b[0], b[1], b[2]
        caused_by_obstacle = b[3] >= 0 if len(b) > 3 else "goal" not in reason
        stopping = mode in (DECELERATION, WAITING) and caused_by_obstacle
        if stopping and since is None:
            since = tb
        elif not stopping and since is not None:
            out.append((since, tb))
            since = None
    if since is not None and behavior:
        out.append((since, behavior[-1][0]))
    return out


def passing_intervals(behavior):
    """(start, end) of every stretch in PASSING mode (issue 19: a person passed at the social distance)."""
    out, since = [], None
    for b in behavior:
        if b[1] == PASSING and since is None:
            since = b[0]
        elif b[1] != PASSING and since is not None:
            out.append((since, b[0]))
            since = None
    if since is not None and behavior:
        out.append((since, behavior[-1][0]))
    return out


def replanning_figures(run):
    """Replanning around static obstacles (issue 19): the replans the Transport feedback counted, the
    phases it went through, and the replan latency: from an obstacle's first CLASS_STATIC report to the
    next global path published after it (only once the feedback has counted a replan, or the action
    ended BLOCKED: a path published for another reason is no replan). Returns a dict."""
    feedback = getattr(run, "feedback", []) or []
    statics = getattr(run, "statics", []) or []
    paths = sorted(getattr(run, "path_times", []) or [])
    out = {"replans": max((f[2] for f in feedback), default=0),
           "static_obstacles": len(statics),
           "replanning_phases": sum(1 for i, f in enumerate(feedback)
                                    if f[1] == REPLANNING and (i == 0 or feedback[i - 1][1] != REPLANNING)),
           "blocked_waiting_phases": sum(1 for i, f in enumerate(feedback)
                                         if f[1] == BLOCKED_WAITING and (i == 0 or feedback[i - 1][1] != BLOCKED_WAITING))}
    if feedback:
        out["feedback_statuses"] = list(dict.fromkeys(f[3] for f in feedback if f[3]))[:10]
    latencies = []
    if out["replans"] > 0:
        for t_static, _ in statics:
            after = [t for t in paths if t >= t_static]
            if after:
                latencies.append(after[0] - t_static)
    out["replan_latency_s"] = min(latencies) if latencies else None
    out["replan_latencies_s"] = [round(x, 3) for x in latencies]
    if statics:
        out["first_static_t_s"] = statics[0][0]
    return out


def result_figures(run, truth):
    """The Transport action's result (code, name, message) and how far the reference point moved after
    it and how fast ([m], [m/s]: an assembly that reported BLOCKED must stand still)."""
    res = getattr(run, "result", None)
    if res is None:
        return {"transport_result_code": None}
    t_res, code, message = res
    out = {"transport_result_code": code, "transport_result_name": RESULT_NAMES.get(code, str(code)),
           "transport_result": message, "transport_result_t_s": t_res}
    if len(truth):
        # one second after the result for the coordinated stop, then it must not move
        after = truth[truth[:, 0] >= t_res + 1.0]
        if len(after) > 1:
            ref = 0.5 * (after[:, [1, 2]] + after[:, [4, 5]])
            out["moved_after_result_m"] = float(np.linalg.norm(ref[-1] - ref[0]))
            out["max_speed_after_result_mps"] = float(np.max(np.maximum(np.abs(after[:, 7]), np.abs(after[:, 8]))))
            out["still_after_result_s"] = float(after[-1, 0] - after[0, 0])
    return out


def compute(run, goal_xy, goal_tolerance=0.3, t_start=None, t_goal=None, t_near=None):
    """The paper's figures as a dict (JSON-ready).

    t_goal: time the assembly came to rest at the goal (the run's end); t_near: first time the
    reference point was within the goal tolerance (the paper's time-to-goal criterion)."""
    tr = np.asarray(run.truth, dtype=float)
    out = {"samples": int(len(tr))}
    if len(tr) == 0:
        out["goal_reached"] = False
        return out
    t = tr[:, 0]
    ref = 0.5 * (tr[:, [1, 2]] + tr[:, [4, 5]])
    speed = 0.5 * (np.abs(tr[:, 7]) + np.abs(tr[:, 8]))
    if t_start is None:
        moving = np.nonzero(speed > 0.01)[0]
        t_start = t[moving[0]] if len(moving) else t[0]
    sel = (t >= t_start) & ((t <= t_goal) if t_goal is not None else True)
    # Tracking is evaluated along the path, as in the paper's experiment: from the start until the
    # reference point reaches the goal region (goal_tolerance); how precisely the assembly then
    # comes to rest is `final_goal_distance_m`.
    t_arrive = t_near if (t_near is not None and (t_goal is None or t_near <= t_goal)) else t_goal
    track = (t >= t_start) & ((t <= t_arrive) if t_arrive is not None else True)
    if run.path:
        dense = densify_path([(p[0], p[1]) for p in run.path])
        err = distance_to_polyline(ref[track], dense) if track.any() else np.zeros(0)
        if len(err):
            out.update(track_err_cm_mean=100 * float(err.mean()), track_err_cm_std=100 * float(err.std()),
                       track_err_cm_max=100 * float(err.max()))
        out["path_length_m"] = float(np.linalg.norm(np.diff(dense, axis=0), axis=1).sum()) if len(dense) > 1 else 0.0
    e_p = tr[sel, 9]
    if len(e_p):
        out.update(e_p_cm_mean=100 * float(e_p.mean()), e_p_cm_std=100 * float(e_p.std()),
                   e_p_cm_abs_max=100 * float(np.abs(e_p).max()))
    for k, name in ((10, "phi_leader"), (11, "phi_follower")):
        if sel.any():
            out[name + "_deg_min"] = math.degrees(float(tr[sel, k].min()))
            out[name + "_deg_max"] = math.degrees(float(tr[sel, k].max()))
    final = ref[-1]
    out["final_goal_distance_m"] = float(np.linalg.norm(final - np.asarray(goal_xy)))
    out["goal_reached"] = bool(t_goal is not None)
    if t_goal is not None:
        out["time_to_goal_s"] = float(t_arrive - t_start)
        out["time_to_rest_s"] = float(t_goal - t_start)
        travelled = float(np.linalg.norm(np.diff(ref[sel], axis=0), axis=1).sum()) if sel.sum() > 1 else 0.0
        out["distance_travelled_m"] = travelled
        out["mean_speed_mps"] = travelled / max(t_goal - t_start, 1e-9)
        arrive = (t >= t_start) & (t <= t_arrive)
        if arrive.sum() > 1:
            out["mean_speed_to_goal_mps"] = float(np.linalg.norm(np.diff(ref[arrive], axis=0), axis=1).sum()) / max(
                t_arrive - t_start, 1e-9)
    yields = [b - a for a, b in yield_intervals(run.behavior)]
    out["yields"] = len(yields)
    out["yield_durations_s"] = [round(y, 2) for y in yields]
    passes = [b - a for a, b in passing_intervals(run.behavior)]
    out["passings"] = len(passes)
    out["passing_time_s"] = round(float(sum(passes)), 2)
    out.update(replanning_figures(run))
    out.update(result_figures(run, tr))
    # clearance of the people to ANY body of the assembly (leader, follower, stack), and per body
    near = person_distances(run)
    out["min_person_distance_m"] = near["any"][0] if near else None
    out["min_person_distance_by_body_m"] = {b: near[b][0] for b in BODIES if b in near}
    # ... while the assembly moves (a robot faster than 0.05 m/s): the issue 19 target (>= 0.5 m)
    moving = person_distances(run, min_speed=0.05)
    out["min_person_distance_moving_m"] = moving["any"][0] if moving else None
    if moving:
        out["min_person_distance_moving_body"] = next(b for b in BODIES if moving[b] == moving["any"])
        out["min_person_distance_moving_t_s"] = moving["any"][2]
    if near:
        out["min_person_distance_body"] = next(b for b in BODIES if near[b] == near["any"])
        out["min_person_distance_person_id"] = near["any"][1]
        out["min_person_distance_t_s"] = near["any"][2]
    # collisions of the assembly (robots, stack); contacts among people and walls are counted apart
    mine = [e for e in run.events if e[1] == COLLISION and (len(e) < 5 or set(e[3:5]) & ASSEMBLY_BODIES)]
    out["collisions"] = len(mine)
    out["object_collisions"] = sum(1 for e in mine if any(str(b).startswith("object_") for b in e[3:5]))
    out["other_contacts"] = sum(1 for e in run.events if e[1] == COLLISION) - len(mine)
    out["detachments"] = sum(1 for e in run.events if e[1] == DETACHED)
    out["events"] = [e[2] for e in run.events][:20]
    out.update(localization_errors(run))
    solve = np.asarray([n[1] for n in run.nmpc], dtype=float)
    if len(solve):
        out.update(nmpc_solve_ms_median=float(np.median(solve)), nmpc_solve_ms_p99=float(np.percentile(solve, 99)),
                   nmpc_cycles=int(len(solve)), nmpc_fallbacks=int(sum(1 for n in run.nmpc if n[2])))
    return out
