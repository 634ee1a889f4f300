"""The recorder's checks without ROS (unit-tested in test/unit/test_recorder.py): the assembly and
scenario inputs, the scenario-map check, start-up failures recorded by spawn_nodelet, the wall-clock
watchdog, and the outcome of a run that could not start."""
import json
import math
import os

GOAL_REACHED, GOAL_NOT_REACHED, ABORTED = "goal_reached", "goal_not_reached", "aborted"
EXIT_CODES = {GOAL_REACHED: 0, GOAL_NOT_REACHED: 1, ABORTED: 2}
STARTUP_FAILURES = "/trolley/startup/failures"


class ConfigError(ValueError):
    """A bad recorder input (assembly, scenario, map); the message names the key or file."""


def _number(value, name, positive=False, non_negative=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError("%s: expected a number, got %s %r" % (name, type(value).__name__, value))
    v = float(value)
    if not math.isfinite(v):
        raise ConfigError("%s: expected a finite number, got %r" % (name, value))
    if positive and v <= 0.0:
        raise ConfigError("%s: must be > 0, got %r" % (name, value))
    if non_negative and v < 0.0:
        raise ConfigError("%s: must be >= 0, got %r" % (name, value))
    return v


def load_scenario(path):
    """The `scenario:` mapping of config/scenarios/<name>.yaml ({} without a file)."""
    if not path:
        return {}
    import yaml
    try:
        with open(path) as f:
            data = yaml.safe_load(f) or {}
    except (IOError, OSError) as e:
        raise ConfigError("scenario file %s: cannot be read: %s" % (path, e))
    except yaml.YAMLError as e:
        raise ConfigError("scenario file %s: malformed YAML: %s" % (path, e))
    if not isinstance(data, dict):
        raise ConfigError("scenario file %s: expected a mapping, got %s" % (path, type(data).__name__))
    sc = data.get("scenario", data)
    if not isinstance(sc, dict):
        raise ConfigError("scenario file %s: 'scenario' must be a mapping" % path)
    if "duration" in sc:
        _number(sc["duration"], "%s: scenario/duration" % path, positive=True)
    goal = sc.get("goal", {})
    if not isinstance(goal, dict):
        raise ConfigError("%s: scenario/goal must be a mapping {x, y, yaw}" % path)
    for k in ("x", "y", "yaw"):
        if k in goal:
            _number(goal[k], "%s: scenario/goal/%s" % (path, k))
    return sc


def assembly_from_dict(p, ns="/trolley/assembly"):
    """Half sizes of the assembly's bodies from the /trolley/assembly dict (config/assembly.yaml),
    checked like trolley_common's readAssembly(): a bad or missing trolley count or table entry is a
    ConfigError naming the key (never table[n - 1] with n = 0 or -3, nor an IndexError for 40)."""
    if not isinstance(p, dict) or not p:
        raise ConfigError("%s is not set (is config/assembly.yaml loaded?)" % ns)
    n = p.get("trolley_count")
    if isinstance(n, bool) or not isinstance(n, int):
        raise ConfigError("%s/trolley_count: expected an integer, got %r" % (ns, n))
    table = p.get("stack_length_table")
    if not isinstance(table, list) or not table:
        raise ConfigError("%s/stack_length_table: expected a list of lengths, got %r" % (ns, table))
    if n < 1 or n > len(table):
        raise ConfigError("%s/trolley_count: is %d but %s/stack_length_table has lengths for 1..%d trolleys"
                          % (ns, n, ns, len(table)))
    lengths = [_number(v, "%s/stack_length_table[%d]" % (ns, i), positive=True) for i, v in enumerate(table)]
    l = lengths[n - 1]

    def sub(key, name, default, **check):
        d = p
        for part in key.split("/")[:-1]:
            d = d.get(part, {})
            if not isinstance(d, dict):
                raise ConfigError("%s/%s: expected a mapping" % (ns, part))
        return _number(d.get(key.split("/")[-1], default), "%s/%s" % (ns, key), **check)

    return {"l": l, "trolley_count": n,
            "stack_half_len": 0.5 * l + sub("stack_overhang", "", 0.1, non_negative=True),
            "stack_half_wid": 0.5 * sub("trolley/width", "", 0.56, positive=True),
            "robot_half_len": 0.5 * sub("robot/length", "", 0.6, positive=True),
            "robot_half_wid": 0.5 * sub("robot/width", "", 0.5, positive=True)}


def check_map(scenario_map, map_file, maps_dir):
    """Compares the scenario's `map:` (a file name in maps_dir, or an absolute path) with the map the
    map server loads (map_file). Returns None when they are the same file, else the message.

    A different map is an ERROR (the run is aborted): the simulator builds its walls (and so the
    collisions, the LiDAR scans and the people's routes) from the scenario's map while the planner,
    the detector and the NMPC see map_file, so every figure of such a run is meaningless. A copy
    elsewhere is accepted when the YAML and its image have identical contents."""
    if not scenario_map or not map_file:
        return None
    want = scenario_map if os.path.isabs(scenario_map) else os.path.join(maps_dir or "", scenario_map)
    if os.path.realpath(want) == os.path.realpath(map_file):
        return None
    if _same_map_files(want, map_file):
        return None
    return ("the scenario's map %s (%s) is not the map the map server loads (%s): the simulator's walls "
            "and the planner's map differ, so the run's figures would be meaningless; launch with "
            "map:=%s (or map_file:=%s)" % (scenario_map, want, map_file,
                                            os.path.splitext(os.path.basename(scenario_map))[0], want))


def _same_map_files(a, b):
    """True when two map YAMLs and the images they name have identical contents."""
    import filecmp
    import yaml
    try:
        if not (os.path.exists(a) and os.path.exists(b) and filecmp.cmp(a, b, shallow=False)):
            return False
        with open(a) as f:
            image = (yaml.safe_load(f) or {}).get("image", "")
        if not image or os.path.isabs(image):
            return True
        return filecmp.cmp(os.path.join(os.path.dirname(a), image), os.path.join(os.path.dirname(b), image),
                           shallow=False)
    except (OSError, yaml.YAMLError, AttributeError):
        return False


def startup_failures(tree, launch_pid=None):
    """Reasons recorded by spawn_nodelet under /trolley/startup/failures (nested by node name, each
    {reason, launch_pid}); with launch_pid only those of that launch (a long-running master may keep
    entries of earlier launches)."""
    out = []

    def walk(d):
        if not isinstance(d, dict):
            return
        if isinstance(d.get("reason"), str):
            pid = d.get("launch_pid")
            if launch_pid is None or pid is None or pid == launch_pid:
                out.append(d["reason"])
        for k, v in sorted(d.items()):
            if k not in ("reason", "launch_pid"):
                walk(v)

    walk(tree)
    return out


def default_wall_limit(duration, real_time_factor, margin=120.0):
    """Generous wall-clock limit of a run [s]: 3 x the scenario's duration at the requested pace
    (a real-time factor of 0, as fast as possible, counts as 1) plus a start-up margin."""
    rtf = real_time_factor if real_time_factor and real_time_factor > 0.0 else 1.0
    return 3.0 * duration / rtf + margin


class Watchdog(object):
    """Decides, on wall time, that a run cannot end by itself: the wall-clock limit passed, /clock
    never started, or /clock stopped advancing (the simulator, or the manager hosting it, died)."""

    def __init__(self, wall_start, wall_limit, clock_stall_timeout=20.0, clock_start_timeout=60.0):
        self.wall_start = wall_start
        self.wall_limit = wall_limit
        self.clock_stall_timeout = clock_stall_timeout
        self.clock_start_timeout = clock_start_timeout
        self.last_sim = None
        self.last_advance = wall_start

    def check(self, wall_now, sim_now):
        """wall_now [s, monotonic], sim_now [s] (0 before the first /clock). The abort reason or None."""
        if sim_now > 0.0 and (self.last_sim is None or sim_now > self.last_sim):
            self.last_sim = sim_now
            self.last_advance = wall_now
        if self.wall_limit > 0.0 and wall_now - self.wall_start > self.wall_limit:
            return "wall-clock limit of %.0f s reached" % self.wall_limit
        if self.last_sim is None:
            if wall_now - self.wall_start > self.clock_start_timeout:
                return "no /clock within %.0f s of the start: simulator not running?" % self.clock_start_timeout
        elif wall_now - self.last_advance > self.clock_stall_timeout:
            return "no /clock for %.0f s: simulator dead?" % self.clock_stall_timeout
        return None


def failure_result(scenario, reason, map_file=""):
    """metrics.json of a run that could not start (no figures)."""
    return {"scenario": scenario, "outcome": ABORTED, "failure_reason": reason, "end_reason": reason,
            "exit_code": EXIT_CODES[ABORTED], "goal_reached": False, "samples": 0, "map_file": map_file}


def write_metrics(directory, result):
    os.makedirs(directory, exist_ok=True)
    with open(os.path.join(directory, "metrics.json"), "w") as f:
        json.dump(result, f, indent=2, sort_keys=True)
