"""Unit tests of the recorder's checks (no ROS): the assembly input, the scenario-map check, the
start-up failures of spawn_nodelet, the wall-clock watchdog; and the person distance to every body."""
import math
import os
import sys
import tempfile

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "src"))
from trolley_bringup import metrics, run_checks  # noqa: E402
from trolley_bringup.run_checks import ConfigError  # noqa: E402

ASSEMBLY_YAML = {"trolley_count": 3, "stack_length_table": [1.2063, 1.3996, 1.5929, 1.7862, 1.9795],
                 "trolley": {"width": 0.56}, "stack_overhang": 0.1, "robot": {"length": 0.6, "width": 0.5}}


def _assembly(**over):
    d = dict(ASSEMBLY_YAML)
    d.update(over)
    return d


# --- the assembly: table[n - 1] gave negative indices for 0 and -3 and an IndexError for 40 ----------
def test_assembly_from_dict_reads_the_bodies():
    a = run_checks.assembly_from_dict(_assembly())
    assert a["trolley_count"] == 3 and abs(a["l"] - 1.5929) < 1e-12
    assert abs(a["stack_half_len"] - (0.5 * 1.5929 + 0.1)) < 1e-12
    assert a["stack_half_wid"] == 0.28 and a["robot_half_len"] == 0.3 and a["robot_half_wid"] == 0.25


@pytest.mark.parametrize("n", [0, -3, 40])
def test_trolley_count_outside_the_table_is_an_error_naming_the_key(n):
    with pytest.raises(ConfigError) as e:
        run_checks.assembly_from_dict(_assembly(trolley_count=n))
    assert "/trolley/assembly/trolley_count: is %d" % n in str(e.value)
    assert "1..5 trolleys" in str(e.value)


@pytest.mark.parametrize("bad, key", [({"trolley_count": "abc"}, "trolley_count: expected an integer"),
                                      ({"trolley_count": 2.0}, "trolley_count: expected an integer"),
                                      ({"stack_length_table": [1.2, float("nan"), 1.5]},
                                       "stack_length_table[1]: expected a finite number"),
                                      ({"stack_length_table": [1.2, -1.0, 1.5]}, "stack_length_table[1]: must be > 0"),
                                      ({"robot": {"length": "abc", "width": 0.5}},
                                       "robot/length: expected a number, got str 'abc'"),
                                      ({"stack_overhang": -0.1}, "stack_overhang: must be >= 0")])
def test_bad_assembly_values_are_errors_naming_the_key(bad, key):
    with pytest.raises(ConfigError) as e:
        run_checks.assembly_from_dict(_assembly(**bad))
    assert key in str(e.value)


def test_missing_assembly_is_an_error():
    with pytest.raises(ConfigError) as e:
        run_checks.assembly_from_dict({})
    assert "/trolley/assembly is not set" in str(e.value)


# --- the scenario's map against the map served on /map --------------------------------------------------
def test_map_check_accepts_the_scenario_map_and_identical_copies_and_rejects_another():
    with tempfile.TemporaryDirectory() as d:
        maps = os.path.join(d, "maps")
        os.makedirs(maps)
        for name, text in (("a.yaml", "image: a.pgm\n"), ("b.yaml", "image: b.pgm\n")):
            with open(os.path.join(maps, name), "w") as f:
                f.write(text)
        for folder in (maps, d):
            with open(os.path.join(folder, "a.pgm"), "wb") as f:
                f.write(b"P5 1 1 255 \x00")
        copy = os.path.join(d, "a.yaml")
        with open(copy, "w") as f:
            f.write("image: a.pgm\n")
        assert run_checks.check_map("a.yaml", os.path.join(maps, "a.yaml"), maps) is None
        assert run_checks.check_map("a.yaml", os.path.join(maps, "..", "maps", "a.yaml"), maps) is None
        assert run_checks.check_map(os.path.join(maps, "a.yaml"), os.path.join(maps, "a.yaml"), "") is None
        assert run_checks.check_map("a.yaml", copy, maps) is None  # same contents elsewhere
        with open(os.path.join(d, "a.pgm"), "wb") as f:
            f.write(b"P5 1 1 255 ")  # same YAML, another (truncated) image: not the same map
        assert run_checks.check_map("a.yaml", copy, maps) is not None
        msg = run_checks.check_map("a.yaml", os.path.join(maps, "b.yaml"), maps)
        assert msg is not None and "is not the map the map server loads" in msg and "map:=a" in msg
        assert run_checks.check_map("", os.path.join(maps, "b.yaml"), maps) is None  # nothing to compare


def test_scenario_file_errors_name_the_file_and_field():
    with tempfile.TemporaryDirectory() as d:
        p = os.path.join(d, "s.yaml")
        with open(p, "w") as f:
            f.write("scenario:\n  duration: .nan\n  goal: {x: 1.0, y: 2.0}\n")
        with pytest.raises(ConfigError) as e:
            run_checks.load_scenario(p)
        assert "scenario/duration: expected a finite number" in str(e.value) and p in str(e.value)
        with pytest.raises(ConfigError) as e:
            run_checks.load_scenario(os.path.join(d, "missing.yaml"))
        assert "cannot be read" in str(e.value)


# --- start-up failures recorded by spawn_nodelet ---------------------------------------------------------
def test_startup_failures_of_this_launch_only():
    tree = {"sim": {"reason": "/sim (trolley_sim/SimNodelet) failed to start: bad", "launch_pid": 10},
            "bad": {"bad_map_server": {"reason": "/bad/bad_map_server (x) failed to start: y", "launch_pid": 10}},
            "old": {"reason": "/old (x) failed to start: stale", "launch_pid": 3}}
    got = run_checks.startup_failures(tree, launch_pid=10)
    assert got == ["/bad/bad_map_server (x) failed to start: y", "/sim (trolley_sim/SimNodelet) failed to start: bad"]
    assert len(run_checks.startup_failures(tree)) == 3
    assert run_checks.startup_failures({}) == [] and run_checks.startup_failures(None) == []


# --- the wall-clock watchdog: the recorder used to wait on sim time forever ------------------------------
def test_watchdog_no_clock_at_all():
    w = run_checks.Watchdog(wall_start=100.0, wall_limit=1000.0, clock_stall_timeout=20.0, clock_start_timeout=60.0)
    assert w.check(150.0, 0.0) is None
    assert w.check(161.0, 0.0) == "no /clock within 60 s of the start: simulator not running?"


def test_watchdog_clock_stops():
    w = run_checks.Watchdog(100.0, 1000.0, 20.0, 60.0)
    for k in range(50):  # 1 sim second per wall second
        assert w.check(100.0 + k, 1.0 + k) is None
    assert w.check(165.0, 50.0) is None          # stopped 16 s ago
    assert w.check(170.0, 50.0) == "no /clock for 20 s: simulator dead?"


def test_watchdog_wall_limit():
    w = run_checks.Watchdog(0.0, 300.0, 20.0, 60.0)
    t = 0.0
    while t < 300.0:
        assert w.check(t, 1.0 + t) is None
        t += 1.0
    assert w.check(301.0, 302.0) == "wall-clock limit of 300 s reached"


def test_default_wall_limit_is_generous():
    assert run_checks.default_wall_limit(90.0, 2.0) == 3.0 * 90.0 / 2.0 + 120.0
    assert run_checks.default_wall_limit(90.0, 0.0) == 3.0 * 90.0 + 120.0  # as fast as possible counts as 1x


def test_failure_result_is_an_explicit_abort():
    r = run_checks.failure_result("x", "no /clock for 20 s: simulator dead?")
    assert r["outcome"] == "aborted" and r["exit_code"] == 2 and r["goal_reached"] is False
    assert r["failure_reason"] == "no /clock for 20 s: simulator dead?"


# --- minimum distance from any person to ANY body -------------------------------------------------------
BODY = {"l": 2.0, "trolley_count": 5, "stack_half_len": 1.1, "stack_half_wid": 0.28,
        "robot_half_len": 0.3, "robot_half_wid": 0.25}


def _still_run(samples=20):
    """The assembly at rest along x: leader at (1, 0), follower at (-1, 0), stack between them."""
    run = metrics.Run(BODY)
    for k in range(samples):
        run.truth.append((0.02 * k, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0))
    return run


def test_person_distance_to_each_body_and_overall():
    run = _still_run()
    # person 1 beside the stack's middle (0, 1): 1 - 0.28 - 0.25 from the stack; far from the robots
    run.add_people(0.1, [(1, 0.0, 1.0, 0.25)])
    # person 2 behind the follower (-2, 0): 1 - 0.3 - 0.25 from the follower, 2 - 1.1 - 0.25 from the stack
    run.add_people(0.2, [(2, -2.0, 0.0, 0.25)])
    d = metrics.person_distances(run)
    assert abs(d["stack"][0] - (1.0 - 0.28 - 0.25)) < 1e-9 and d["stack"][1] == 1
    assert abs(d["follower"][0] - (1.0 - 0.3 - 0.25)) < 1e-9 and d["follower"][1] == 2
    assert abs(d["leader"][0] - (math.hypot(0.7, 0.75) - 0.25)) < 1e-9  # person 1 to the leader's corner
    assert d["any"] == d["follower"]
    out = metrics.compute(run, (0.0, 0.0))
    assert abs(out["min_person_distance_m"] - 0.45) < 1e-9
    assert out["min_person_distance_body"] == "follower" and out["min_person_distance_person_id"] == 2
    assert set(out["min_person_distance_by_body_m"]) == {"leader", "follower", "stack"}
    assert abs(out["min_person_distance_by_body_m"]["stack"] - 0.47) < 1e-9


def test_person_beside_the_stack_counts_though_far_from_both_robots():
    # the figure is the distance to ANY body: a person 0.3 m beside the stack is 0.3 m away, although
    # 1.0 m from both robots' centres
    run = _still_run()
    run.add_people(0.1, [(7, 0.0, 0.28 + 0.25 + 0.3, 0.25)])
    out = metrics.compute(run, (0.0, 0.0))
    assert abs(out["min_person_distance_m"] - 0.3) < 1e-9
    assert out["min_person_distance_body"] == "stack"


def test_people_are_paired_with_the_truth_nearest_in_time():
    run = metrics.Run(BODY)
    # the leader moves 1 m/s along x; a person stands at (3, 0)
    for k in range(100):
        t = 0.02 * k
        run.truth.append((t, 1.0 + t, 0.0, 0.0, -1.0 + t, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0))
    run.add_people(1.0, [(1, 3.0, 0.0, 0.25)])   # leader at x = 2.0 then: 3 - 2.3 - 0.25
    d = metrics.person_distances(run)
    assert abs(d["leader"][0] - 0.45) < 1e-6
    run.add_people(5.0, [(2, 0.0, 0.0, 0.25)])   # no truth within 0.1 s: ignored
    assert metrics.person_distances(run)["any"][1] == 1
