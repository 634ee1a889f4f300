"""Randomized soak scenarios (issue 17 section 2), without ROS.

From a master seed and a run index, `generate()` draws one scenario: a map of maps/, a start and a
goal pose of the assembly reference point whose exact footprint (config/assembly.yaml: both robots
and the stack for N trolleys) keeps a clearance from every wall, N, people with routes in the free
space, a simulator noise seed, the speed profile, and at most one fault (config/soak.yaml `faults`).
Run k of seed S is the same whatever the number of runs (its generator is seeded by "S:k").

Pairs that cannot be connected are rejected before running, and counted: the planner's footprint
(with its safety margin) contains a disc of radius stack_half_width + safety_margin around the
reference point, so if the start and goal lie in different connected components of the cells with
that clearance (less one cell), no path exists. Pairs that pass may still be found unreachable by
the planner (NO_PATH at run time); the runner counts those apart (soak_summary).

A run is saved (and replayed) as one YAML file: the simulator's `scenario:` mapping (the format of
config/scenarios/*.yaml) plus a `soak:` mapping the simulator ignores (map, trolleys, speed limits,
the fault and its expected outcome, seeds), and a JSON file with the `soak:` part beside it.
"""
import copy
import heapq
import json
import math
import os
import random

import numpy as np
import yaml

SIM_FAULT_TYPES = ("localization_jump", "localization_dropout", "lidar_dropout", "slip_burst",
                   "marker_occlusion")
OUTCOMES = ("continue", "stop", "abort")
ROBOTS = ("leader", "follower")


# ------------------------------------------------------------------------------------------------
# Configuration
# ------------------------------------------------------------------------------------------------
def _merge(base, over):
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out


def load_config(path, profile=None):
    """config/soak.yaml, with the named profile's overrides merged in. Raises ValueError naming a
    bad key."""
    with open(path) as f:
        cfg = yaml.safe_load(f) or {}
    if profile:
        profiles = cfg.get("profiles", {}) or {}
        if profile not in profiles:
            raise ValueError("%s: profile '%s' is not one of %s" % (path, profile, sorted(profiles)))
        cfg = _merge(cfg, profiles[profile])
    validate_config(cfg, path)
    return cfg


def validate_config(cfg, source="config"):
    """Raises ValueError naming the first bad key of the soak configuration."""
    def need(cond, key, what):
        if not cond:
            raise ValueError("%s: '%s' %s" % (source, key, what))

    for key in ("run", "generate", "checks", "faults"):
        need(isinstance(cfg.get(key), dict), key, "must be a mapping")
    g = cfg["generate"]
    need(isinstance(g.get("maps"), list) and g["maps"], "generate/maps", "must be a non-empty list")
    for key in ("trolleys", "people", "goal_distance"):
        v = g.get(key)
        need(isinstance(v, list) and len(v) == 2 and all(isinstance(x, (int, float)) for x in v) and v[0] <= v[1]
             and v[0] >= 0, "generate/" + key, "must be [min, max] with 0 <= min <= max")
    need(g["trolleys"][0] >= 1, "generate/trolleys", "must start at >= 1")
    share = cfg.get("faults_share", 0.0)
    need(isinstance(share, (int, float)) and 0.0 <= share <= 1.0, "faults_share", "must be in [0, 1]")
    for name, f in cfg["faults"].items():
        need(isinstance(f, dict), "faults/" + name, "must be a mapping")
        need(f.get("kind") in ("scenario", "drive", "process"), "faults/%s/kind" % name,
             "must be scenario, drive or process")
        need(f.get("expected") in OUTCOMES, "faults/%s/expected" % name, "must be one of %s" % (OUTCOMES,))
        if f["kind"] == "scenario":
            need(name in SIM_FAULT_TYPES, "faults/" + name, "is not a simulator fault type %s" % (SIM_FAULT_TYPES,))
        if f["kind"] == "drive":
            need(isinstance(f.get("command"), str), "faults/%s/command" % name, "must be a string")
        need(f.get("localization", "lidar") in ("lidar", "truth"), "faults/%s/localization" % name,
             "must be lidar or truth")
        if f["kind"] == "process":
            need(f.get("action") in ("unload_driver", "kill_manager", "cpu_hog"), "faults/%s/action" % name,
                 "must be unload_driver, kill_manager or cpu_hog")
    for name in cfg.get("fault_types", []) or []:
        need(name in cfg["faults"], "fault_types", "names '%s', which is not under faults" % name)
    for key in ("real_time_factor", "startup_wall_s", "wall_timeout_margin_s"):
        v = cfg["run"].get(key)
        need(isinstance(v, (int, float)) and math.isfinite(v) and v > 0, "run/" + key, "must be a number > 0")


def load_assembly(root):
    with open(os.path.join(root, "config", "assembly.yaml")) as f:
        return yaml.safe_load(f)


def stack_length(asm, n):
    """kappa(N) [m] from the assembly's table; ValueError outside it."""
    table = asm["stack_length_table"]
    if not 1 <= n <= len(table):
        raise ValueError("trolleys = %d is outside stack_length_table (1..%d)" % (n, len(table)))
    return float(table[n - 1])


# ------------------------------------------------------------------------------------------------
# The map
# ------------------------------------------------------------------------------------------------
def read_pgm(path):
    """Binary (P5) or ASCII (P2) 8-bit PGM as a uint8 array, first row = top of the image."""
    with open(path, "rb") as f:
        data = f.read()
    tokens, pos = [], 0
    while len(tokens) < 4:
        while pos < len(data) and data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            while pos < len(data) and data[pos:pos + 1] not in (b"\n", b"\r"):
                pos += 1
            continue
        start = pos
        while pos < len(data) and not data[pos:pos + 1].isspace():
            pos += 1
        tokens.append(data[start:pos])
    magic, w, h, maxval = tokens[0], int(tokens[1]), int(tokens[2]), int(tokens[3])
    if magic == b"P5":
        pixels = np.frombuffer(data[pos + 1:pos + 1 + w * h], dtype=np.uint8)
    elif magic == b"P2":
        pixels = np.array(data[pos:].split()[:w * h], dtype=int).astype(np.uint8)
    else:
        raise ValueError("%s: not a PGM (magic %r)" % (path, magic))
    if maxval > 255 or pixels.size != w * h:
        raise ValueError("%s: truncated or 16-bit PGM (%d of %d pixels)" % (path, pixels.size, w * h))
    return pixels.reshape(h, w)


class GridMap:
    """A map_server map: `free` (row 0 = smallest y), `clearance` = distance of each cell centre
    to the nearest non-free cell's edge [m] (unknown cells count as walls, as in the simulator)."""

    def __init__(self, yaml_path):
        from scipy import ndimage

        with open(yaml_path) as f:
            meta = yaml.safe_load(f)
        self.name = os.path.splitext(os.path.basename(yaml_path))[0]
        self.resolution = float(meta["resolution"])
        self.origin = (float(meta["origin"][0]), float(meta["origin"][1]))
        img = read_pgm(os.path.join(os.path.dirname(yaml_path), meta["image"]))[::-1]
        p = (255.0 - img) / 255.0 if not meta.get("negate", 0) else img / 255.0
        self.free = p < float(meta.get("free_thresh", 0.196))
        self.height, self.width = self.free.shape
        self.clearance = ndimage.distance_transform_edt(self.free) * self.resolution - 0.5 * self.resolution
        self._labels = {}

    def size(self):
        return self.width * self.resolution, self.height * self.resolution

    def cells(self, x, y):
        i = np.floor((np.asarray(x, dtype=float) - self.origin[0]) / self.resolution).astype(int)
        j = np.floor((np.asarray(y, dtype=float) - self.origin[1]) / self.resolution).astype(int)
        return i, j

    def clearance_at(self, x, y):
        """Clearance [m] at world points (negative: outside the map or in a wall)."""
        i, j = self.cells(x, y)
        inside = (i >= 0) & (j >= 0) & (i < self.width) & (j < self.height)
        out = np.full(np.shape(i), -1.0)
        out[inside] = self.clearance[j[inside], i[inside]]
        return out

    def labels(self, radius):
        """Connected components (8-connected) of the cells with clearance >= radius."""
        key = round(radius, 4)
        if key not in self._labels:
            from scipy import ndimage
            self._labels[key] = ndimage.label(self.clearance >= radius, structure=np.ones((3, 3)))[0]
        return self._labels[key]

    def component(self, x, y, radius):
        i, j = self.cells(x, y)
        if not (0 <= i < self.width and 0 <= j < self.height):
            return 0
        return int(self.labels(radius)[j, i])

    def geodesic(self, start_xy, radius, step=0.25):
        """Dijkstra distances [m] from start over a coarse grid (cells `step` apart) of the cells with
        clearance >= radius; returns a function (x, y) -> distance (inf where not reached)."""
        k = max(1, int(round(step / self.resolution)))
        ok = self.clearance[k // 2::k, k // 2::k] >= radius
        h, w = ok.shape
        cs = k * self.resolution
        ox, oy = self.origin[0] + (k // 2 + 0.5) * self.resolution, self.origin[1] + (k // 2 + 0.5) * self.resolution

        def cell(x, y):
            return int(round((y - oy) / cs)), int(round((x - ox) / cs))

        dist = np.full((h, w), np.inf)
        j0, i0 = cell(*start_xy)
        if 0 <= j0 < h and 0 <= i0 < w:
            ok[j0, i0] = True
            dist[j0, i0] = 0.0
            heap = [(0.0, j0, i0)]
            steps = [(dj, di, cs * math.hypot(dj, di)) for dj in (-1, 0, 1) for di in (-1, 0, 1) if dj or di]
            while heap:
                d, j, i = heapq.heappop(heap)
                if d > dist[j, i]:
                    continue
                for dj, di, c in steps:
                    jj, ii = j + dj, i + di
                    if 0 <= jj < h and 0 <= ii < w and ok[jj, ii] and d + c < dist[jj, ii]:
                        dist[jj, ii] = d + c
                        heapq.heappush(heap, (d + c, jj, ii))

        def at(x, y):
            j, i = cell(x, y)
            best = np.inf
            for dj in (-1, 0, 1):  # the goal's own coarse cell may sit just outside the clearance
                for di in (-1, 0, 1):
                    if 0 <= j + dj < h and 0 <= i + di < w:
                        best = min(best, dist[j + dj, i + di] + cs * math.hypot(dj, di))
            return best
        return at


# ------------------------------------------------------------------------------------------------
# The assembly's footprint
# ------------------------------------------------------------------------------------------------
def footprint_points(asm, n, spacing):
    """Points (assembly frame, x toward the leader) covering the stack and both robots [m]."""
    l = stack_length(asm, n)
    ov = float(asm["stack_overhang"])
    hw_s = 0.5 * float(asm["trolley"]["width"])
    rl, rw = float(asm["robot"]["length"]), float(asm["robot"]["width"])

    def rect(x0, x1, y0, y1):
        xs = np.linspace(x0, x1, max(2, int(math.ceil((x1 - x0) / spacing)) + 1))
        ys = np.linspace(y0, y1, max(2, int(math.ceil((y1 - y0) / spacing)) + 1))
        return np.array([(a, b) for a in xs for b in ys])

    parts = [rect(-0.5 * l - ov, 0.5 * l + ov, -hw_s, hw_s)]
    for c in (0.5 * l, -0.5 * l):
        parts.append(rect(c - 0.5 * rl, c + 0.5 * rl, -0.5 * rw, 0.5 * rw))
    return np.concatenate(parts)


def transform(points, pose):
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return (pose[0] + c * points[:, 0] - s * points[:, 1], pose[1] + s * points[:, 0] + c * points[:, 1])


def footprint_clearance(grid, fp, pose):
    """Smallest clearance [m] of the footprint points fp at pose (x, y, yaw)."""
    wx, wy = transform(fp, pose)
    return float(np.min(grid.clearance_at(wx, wy)))


def distance_to_points(x, y, px, py):
    return float(np.min(np.hypot(np.asarray(px) - x, np.asarray(py) - y)))


# ------------------------------------------------------------------------------------------------
# Sampling
# ------------------------------------------------------------------------------------------------
def draw_yaw(rng, cardinal_share):
    if rng.random() < cardinal_share:
        return rng.choice([0.0, 0.5 * math.pi, math.pi, -0.5 * math.pi])
    return rng.uniform(-math.pi, math.pi)


def sample_pose(rng, grid, fp, clearance, cardinal_share, attempts, near=None, distance=None):
    """A pose whose footprint keeps `clearance` from every wall; with `near` = (x, y) its position is
    `distance` = [min, max] from it. None when `attempts` samples all failed."""
    free_j, free_i = np.nonzero(grid.clearance >= min(clearance, 0.2))
    if len(free_i) == 0:
        return None
    for _ in range(attempts):
        if near is None:
            k = rng.randrange(len(free_i))
            x = grid.origin[0] + (free_i[k] + rng.random()) * grid.resolution
            y = grid.origin[1] + (free_j[k] + rng.random()) * grid.resolution
        else:
            d, a = rng.uniform(distance[0], distance[1]), rng.uniform(-math.pi, math.pi)
            x, y = near[0] + d * math.cos(a), near[1] + d * math.sin(a)
        if grid.clearance_at(x, y) < 0.5 * float(fp[:, 1].max() - fp[:, 1].min()):
            continue  # cheap early-out: the reference point itself is inside the stack
        yaw = draw_yaw(rng, cardinal_share)
        if footprint_clearance(grid, fp, (x, y, yaw)) >= clearance:
            return (round(float(x), 3), round(float(y), 3), yaw if yaw in (0.0, math.pi, -0.5 * math.pi, 0.5 * math.pi)
                    else round(float(yaw), 4))
    return None


def segment_ok(grid, a, b, radius, avoid, keep_out, step=0.1):
    n = max(2, int(math.ceil(math.hypot(b[0] - a[0], b[1] - a[1]) / step)) + 1)
    xs, ys = np.linspace(a[0], b[0], n), np.linspace(a[1], b[1], n)
    if np.min(grid.clearance_at(xs, ys)) < radius:
        return False
    for px, py in avoid:
        d = np.hypot(xs[:, None] - px[None, :], ys[:, None] - py[None, :])
        if d.min() < keep_out:
            return False
    return True


def point_segment_distance(p, a, b):
    ax, ay, bx, by = a[0], a[1], b[0], b[1]
    den = (bx - ax) ** 2 + (by - ay) ** 2
    t = 0.0 if den <= 0.0 else max(0.0, min(1.0, ((p[0] - ax) * (bx - ax) + (p[1] - ay) * (by - ay)) / den))
    return math.hypot(p[0] - ax - t * (bx - ax), p[1] - ay - t * (by - ay))


def sample_people(rng, grid, total, pc, avoid, region, corridor=None):
    """People groups with routes in the free space of region = (x0, y0, x1, y1) (around the
    transport), kept away from the footprints in `avoid`. People of a one-way route stay at its
    last waypoint for good: it keeps pc["park_clearance"] from the corridor = (start, goal) line,
    so that nobody stands in the transport's way forever."""
    groups, left = [], total
    radius = float(pc["radius"])
    wall = radius + float(pc["clearance"])
    x0, y0, x1, y1 = region
    cx = grid.origin[0] + (np.arange(grid.width) + 0.5) * grid.resolution
    cy = grid.origin[1] + (np.arange(grid.height) + 0.5) * grid.resolution
    inside = (cy[:, None] >= y0) & (cy[:, None] <= y1) & (cx[None, :] >= x0) & (cx[None, :] <= x1)
    free_j, free_i = np.nonzero((grid.clearance >= wall) & inside)
    if len(free_i) == 0:
        return groups
    tries = 0
    while left > 0 and tries < 200:
        tries += 1
        count = min(left, rng.randint(*pc["group_size"]))
        route = []
        for _w in range(rng.randint(*pc["waypoints"])):
            for _ in range(300):
                if not route:
                    k = rng.randrange(len(free_i))
                    p = (grid.origin[0] + (free_i[k] + 0.5) * grid.resolution,
                         grid.origin[1] + (free_j[k] + 0.5) * grid.resolution)
                else:
                    d, a = rng.uniform(*pc["leg_length"]), rng.uniform(-math.pi, math.pi)
                    p = (route[-1][0] + d * math.cos(a), route[-1][1] + d * math.sin(a))
                if grid.clearance_at(p[0], p[1]) < wall or not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
                    continue
                if any(distance_to_points(p[0], p[1], px, py) < float(pc["keep_out"]) for px, py in avoid):
                    continue
                if route and not segment_ok(grid, route[-1], p, radius + 0.05, avoid, float(pc["segment_keep_out"])):
                    continue
                route.append((round(float(p[0]), 2), round(float(p[1]), 2)))
                break
        if len(route) < 2:
            continue
        loop = rng.random() < float(pc["loop_share"])
        if loop and not segment_ok(grid, route[-1], route[0], radius + 0.05, avoid, float(pc["segment_keep_out"])):
            loop = False
        if not loop and corridor is not None and point_segment_distance(route[-1], *corridor) < float(
                pc.get("park_clearance", 0.0)):
            continue
        groups.append({"count": count, "speed": round(rng.uniform(*pc["speed"]), 2),
                       "speed_sigma": float(pc["speed_sigma"]), "spacing": round(rng.uniform(*pc["spacing"]), 2),
                       "loop": loop, "start_time": round(rng.uniform(*pc["start_time"]), 1),
                       "route": [list(p) for p in route]})
        left -= count
    return groups


def draw_fault(rng, cfg, name, t_lo, t_hi):
    """One fault of type `name` (config/soak.yaml faults/<name>) at a random time in [t_lo, t_hi]."""
    spec = cfg["faults"][name]

    def span(key, default):
        v = spec.get(key, default)
        return round(rng.uniform(v[0], v[1]), 3) if isinstance(v, list) else v

    robot = rng.choice(spec.get("robots", list(ROBOTS)))
    f = {"name": name, "kind": spec["kind"], "robot": robot, "time": round(rng.uniform(t_lo, t_hi), 2),
         "duration": span("duration", [1.0, 1.0]), "expected": spec["expected"]}
    if spec["kind"] == "scenario":
        sim = {"type": name, "robot": robot, "time": f["time"], "duration": f["duration"]}
        if name == "localization_jump":
            a = rng.uniform(-math.pi, math.pi)
            sim.update(dx=round(spec.get("jump", 0.5) * math.cos(a), 3), dy=round(spec.get("jump", 0.5) * math.sin(a), 3),
                       dyaw=span("dyaw", [0.0, 0.0]))
        if name == "slip_burst":
            sim["factor"] = span("factor", [5.0, 5.0])
        f["sim"] = sim
    elif spec["kind"] == "drive":
        values = {"duration": f["duration"]}
        for key in ("fraction", "delay"):
            if key in spec:
                values[key] = span(key, None)
        if "code" in spec:
            values["code"] = rng.choice(spec["code"])
        f["values"] = values
        f["command"] = spec["command"].format(**values)
    else:
        f["action"] = spec["action"]
        if spec["action"] == "cpu_hog":
            f["processes"] = int(spec.get("processes", 1))
    return f


def run_rng(master_seed, index):
    return random.Random("soak:%d:%d" % (master_seed, index))


def generate(root, cfg, master_seed, index, faults_share=None, maps_cache=None):
    """The scenario of run `index` of campaign `master_seed`: (run, stats) where run is the dict
    saved as the replay file ({"scenario": ..., "soak": ...}) and stats counts the rejected draws
    ({"rejected_unreachable": n, "rejected_no_pose": n})."""
    rng = run_rng(master_seed, index)
    g = cfg["generate"]
    asm = load_assembly(root)
    maps_cache = {} if maps_cache is None else maps_cache
    share = cfg.get("faults_share", 0.0) if faults_share is None else faults_share
    stats = {"rejected_unreachable": 0, "rejected_no_pose": 0}
    margin = float(asm.get("safety_margin", 0.1))
    clearance = margin + float(g["start_clearance"])
    for _map_try in range(50):
        map_name = rng.choice(g["maps"])
        if map_name not in maps_cache:
            maps_cache[map_name] = GridMap(os.path.join(root, "maps", map_name + ".yaml"))
        grid = maps_cache[map_name]
        n = rng.randint(g["trolleys"][0], min(g["trolleys"][1], len(asm["stack_length_table"])))
        res = grid.resolution
        fp = footprint_points(asm, n, 0.5 * res)
        # the disc of this radius about the reference point lies inside the planner's footprint
        disc = 0.5 * float(asm["trolley"]["width"]) + margin - res
        found = None
        for _pair in range(int(g["pair_attempts"])):
            start = sample_pose(rng, grid, fp, clearance, float(g["cardinal_yaw_share"]), int(g["sample_attempts"]))
            if start is None:
                stats["rejected_no_pose"] += 1
                break
            goal = sample_pose(rng, grid, fp, clearance, float(g["cardinal_yaw_share"]), int(g["sample_attempts"]) // 4,
                               near=start[:2], distance=g["goal_distance"])
            if goal is None:
                stats["rejected_no_pose"] += 1
                continue
            cs, cg = grid.component(start[0], start[1], disc), grid.component(goal[0], goal[1], disc)
            if cs == 0 or cs != cg:
                stats["rejected_unreachable"] += 1
                continue
            found = (start, goal)
            break
        if found:
            break
    else:
        raise RuntimeError("soak: no start/goal pair found in 50 maps (generate/* too strict?)")
    start, goal = found
    geo = float(grid.geodesic(start[:2], disc)(goal[0], goal[1]))
    straight = math.hypot(goal[0] - start[0], goal[1] - start[1])
    length = geo if math.isfinite(geo) else 1.5 * straight
    # a U-turn costs a loop of a few metres; people ahead make the assembly wait
    turn = abs(math.atan2(math.sin(goal[2] - start[2]), math.cos(goal[2] - start[2])))
    n_people_max = g["people"][1]
    duration = round(float(g["base_duration"]) + (length + float(g["turn_length"]) * turn) / float(g["expected_speed"])
                     + float(g["wait_per_person"]) * n_people_max, 0)
    profile_name = rng.choice(sorted(g["speed_profiles"]))
    limits = dict(g["speed_profiles"][profile_name])
    avoid = [transform(fp, start), transform(fp, goal)]
    m = float(g["person"]["region_margin"])
    region = (min(start[0], goal[0]) - m, min(start[1], goal[1]) - m, max(start[0], goal[0]) + m,
              max(start[1], goal[1]) + m)
    people = sample_people(rng, grid, rng.randint(*g["people"]), g["person"], avoid, region,
                           corridor=(start[:2], goal[:2]))
    sim_seed = rng.randrange(1, 2 ** 31 - 1)
    fault = None
    if rng.random() < share:
        names = list(cfg.get("fault_types") or sorted(cfg["faults"]))
        name = rng.choice(names)
        t_lo = float(g["fault_time"][0])
        t_hi = max(t_lo + 1.0, t_lo + float(g["fault_time"][1]) * length / float(g["expected_speed"]))
        fault = draw_fault(rng, cfg, name, t_lo, t_hi)
    name = "soak_%d_%03d" % (master_seed, index)
    scenario = {"name": name, "map": map_name + ".yaml", "trolley_count": n, "seed": sim_seed,
                "duration": float(duration),
                "start": {"x": start[0], "y": start[1], "yaw": start[2]},
                "goal": {"x": goal[0], "y": goal[1], "yaw": goal[2]},
                "speed_limits": limits, "people": people,
                "faults": [fault["sim"]] if fault and fault["kind"] == "scenario" else []}
    soak = {"master_seed": master_seed, "index": index, "map": map_name, "trolleys": n,
            "speed_profile": profile_name, "leader_v_max": limits["leader_v_max"],
            "follower_v_max": limits["follower_v_max"], "fault": fault,
            "people": sum(p["count"] for p in people),
            "straight_distance_m": round(straight, 2), "geodesic_distance_m": round(length, 2)}
    return {"scenario": scenario, "soak": soak}, stats


# ------------------------------------------------------------------------------------------------
# Replay files
# ------------------------------------------------------------------------------------------------
class _Dumper(yaml.SafeDumper):
    def ignore_aliases(self, data):  # no anchors: the simulator's parser and a reader see plain values
        return True


def _repr_float(dumper, value):
    # repr() keeps every bit of the double (math.pi round-trips exactly)
    text = repr(value) if math.isfinite(value) else (".nan" if value != value else (".inf" if value > 0 else "-.inf"))
    return dumper.represent_scalar("tag:yaml.org,2002:float", text)


_Dumper.add_representer(float, _repr_float)


def save_run(run, yaml_path):
    """Writes the replay YAML and its JSON sidecar (same stem): returns both paths."""
    os.makedirs(os.path.dirname(os.path.abspath(yaml_path)), exist_ok=True)
    with open(yaml_path, "w") as f:
        f.write("# soak run %s (scripts/soak --replay %s)\n" % (run["scenario"]["name"], os.path.basename(yaml_path)))
        yaml.dump(run, f, Dumper=_Dumper, default_flow_style=None, sort_keys=False, width=120)
    json_path = os.path.splitext(yaml_path)[0] + ".json"
    with open(json_path, "w") as f:
        json.dump(run["soak"], f, indent=2, sort_keys=True)
    return yaml_path, json_path


def load_run(path):
    """A replay file: a soak YAML (scenario + soak), its JSON sidecar, or any plain scenario YAML
    (config/scenarios/*.yaml: map and trolleys from the scenario, no runner fault)."""
    if path.endswith(".json"):
        yaml_path = os.path.splitext(path)[0] + ".yaml"
        if not os.path.exists(yaml_path):
            raise ValueError("%s: no scenario %s beside it" % (path, yaml_path))
        path = yaml_path
    with open(path) as f:
        data = yaml.safe_load(f) or {}
    if "scenario" not in data or not isinstance(data["scenario"], dict):
        raise ValueError("%s: top-level key 'scenario' is missing" % path)
    sc = data["scenario"]
    soak = data.get("soak")
    if not isinstance(soak, dict):
        limits = sc.get("speed_limits", {})
        sim_faults = sc.get("faults", []) or []
        soak = {"master_seed": 0, "index": 0, "map": os.path.splitext(sc.get("map", ""))[0],
                "trolleys": int(sc.get("trolley_count", 3)),
                "leader_v_max": limits.get("leader_v_max", 0.6), "follower_v_max": limits.get("follower_v_max", 0.7),
                "fault": None, "people": sum(int(p.get("count", 1)) for p in sc.get("people", []) or []),
                "scenario_faults": len(sim_faults)}
    return {"scenario": sc, "soak": soak}
