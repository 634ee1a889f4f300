"""Unit tests of the soak's pure-Python parts (no ROS): scenario generation from a seed, free-space
sampling against the map, the reachability pre-check, replay files, verdicts and the summary."""
import math
import os
import random
import socket
import sys

import numpy as np
import pytest
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
sys.path.insert(0, os.path.join(HERE, "..", "src"))
from trolley_bringup import soak_scenario as sc  # noqa: E402
from trolley_bringup import soak_summary as sm  # noqa: E402
from trolley_bringup.soak_runner import udp_ports_in_use  # noqa: E402

CONFIG = os.path.join(ROOT, "config", "soak.yaml")


@pytest.fixture(scope="module")
def cfg():
    return sc.load_config(CONFIG)


@pytest.fixture(scope="module")
def maps():
    return {}


@pytest.fixture(scope="module")
def runs(cfg, maps):
    return [sc.generate(ROOT, cfg, 11, k, faults_share=1.0, maps_cache=maps)[0] for k in range(8)]


# --- generation ----------------------------------------------------------------------------------
def test_generation_is_deterministic_per_seed_and_index(cfg, maps, runs):
    again = sc.generate(ROOT, cfg, 11, 5, faults_share=1.0, maps_cache={})[0]
    assert again == runs[5]  # run 5 does not depend on runs 0..4 nor on the map cache
    other = sc.generate(ROOT, cfg, 12, 5, faults_share=1.0, maps_cache=maps)[0]
    assert other["scenario"] != runs[5]["scenario"]
    assert len({r["scenario"]["seed"] for r in runs}) == len(runs)


def test_generated_values_are_in_the_configured_ranges(cfg, runs):
    g = cfg["generate"]
    for r in runs:
        s, k = r["scenario"], r["soak"]
        assert k["map"] in g["maps"] and s["map"] == k["map"] + ".yaml"
        assert g["trolleys"][0] <= s["trolley_count"] == k["trolleys"] <= g["trolleys"][1]
        assert g["people"][0] <= k["people"] <= g["people"][1]
        assert k["people"] == sum(p["count"] for p in s["people"])
        d = math.hypot(s["goal"]["x"] - s["start"]["x"], s["goal"]["y"] - s["start"]["y"])
        assert g["goal_distance"][0] - 1e-6 <= d <= g["goal_distance"][1] + 1e-6
        assert -math.pi <= s["start"]["yaw"] <= math.pi and -math.pi <= s["goal"]["yaw"] <= math.pi
        assert s["duration"] > 15.0
        assert k["fault"] is not None  # faults_share 1.0
        assert k["fault"]["name"] in cfg["faults"]
        assert k["fault"]["expected"] == cfg["faults"][k["fault"]["name"]]["expected"]


def test_start_goal_and_people_respect_the_map(cfg, maps, runs):
    asm = sc.load_assembly(ROOT)
    g = cfg["generate"]
    pc = g["person"]
    need = float(asm["safety_margin"]) + float(g["start_clearance"])
    for r in runs:
        s, k = r["scenario"], r["soak"]
        grid = maps[k["map"]]
        fp = sc.footprint_points(asm, k["trolleys"], 0.5 * grid.resolution)
        poses = [(p["x"], p["y"], p["yaw"]) for p in (s["start"], s["goal"])]
        for pose in poses:
            assert sc.footprint_clearance(grid, fp, pose) >= need - 1e-9
        bodies = [sc.transform(fp, pose) for pose in poses]
        for grp in s["people"]:
            assert len(grp["route"]) >= 2
            for x, y in grp["route"]:
                assert grid.clearance_at(x, y) >= pc["radius"] + pc["clearance"] - grid.resolution
                for px, py in bodies:
                    assert sc.distance_to_points(x, y, px, py) >= pc["keep_out"] - 0.01
            if not grp["loop"]:
                corridor = ((s["start"]["x"], s["start"]["y"]), (s["goal"]["x"], s["goal"]["y"]))
                assert sc.point_segment_distance(grp["route"][-1], *corridor) >= pc["park_clearance"]
            legs = list(zip(grp["route"][:-1], grp["route"][1:])) + ([(grp["route"][-1], grp["route"][0])]
                                                                      if grp["loop"] else [])
            for a, b in legs:
                assert sc.segment_ok(grid, a, b, pc["radius"], bodies, pc["segment_keep_out"] - 0.02)


def test_a_wrong_footprint_is_detected_by_the_clearance():
    grid = sc.GridMap(os.path.join(ROOT, "maps", "narrow_space.yaml"))
    asm = sc.load_assembly(ROOT)
    fp = sc.footprint_points(asm, 5, 0.025)
    assert sc.footprint_clearance(grid, fp, (2.5, 2.2, 0.0)) > 0.3   # the paper's start: clear
    assert sc.footprint_clearance(grid, fp, (6.0, 2.2, 0.0)) < 0.0  # on the first obstacle (x 6.0 m)


def _two_rooms(tmp_path, door=False):
    """10 x 5 m at 0.05 m: two rooms split by a wall at x = 5 m (with a 2 m door if door)."""
    img = np.full((100, 200), 254, dtype=np.uint8)
    img[:, :2] = img[:, -2:] = 0
    img[:2, :] = img[-2:, :] = 0
    img[:, 98:102] = 0
    if door:
        img[30:70, 98:102] = 254
    pgm = tmp_path / ("rooms%d.pgm" % door)
    pgm.write_bytes(b"P5\n# two rooms\n200 100\n255\n" + img.tobytes())
    meta = tmp_path / ("rooms%d.yaml" % door)
    meta.write_text("image: %s\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n" % pgm.name)
    return sc.GridMap(str(meta))


def test_sampling_and_precheck_on_a_synthetic_map(tmp_path):
    asm = sc.load_assembly(ROOT)
    fp = sc.footprint_points(asm, 3, 0.025)
    rng = random.Random(3)
    walled, open_ = _two_rooms(tmp_path), _two_rooms(tmp_path, door=True)
    disc = 0.28 + 0.10 - 0.05
    assert walled.component(2.5, 2.5, disc) != walled.component(7.5, 2.5, disc)  # proven unreachable
    assert open_.component(2.5, 2.5, disc) == open_.component(7.5, 2.5, disc)
    assert 5.0 <= open_.geodesic((2.5, 2.5), disc)(7.5, 2.5) <= 6.0
    assert math.isinf(walled.geodesic((2.5, 2.5), disc)(7.5, 2.5))
    for _ in range(20):
        p = sc.sample_pose(rng, walled, fp, 0.3, 0.25, 2000)
        assert p is not None
        assert sc.footprint_clearance(walled, fp, p) >= 0.3
        xs, _ = sc.transform(fp, p)
        assert xs.max() < 4.9 or xs.min() > 5.1  # never across the wall


def test_pgm_reader_reads_comments_and_rejects_a_truncated_file(tmp_path):
    good = tmp_path / "a.pgm"
    good.write_bytes(b"P5\n# c1\n# c2\n3 2\n255\n" + bytes([0, 254, 205, 254, 254, 0]))
    img = sc.read_pgm(str(good))
    assert img.shape == (2, 3) and img[0, 1] == 254 and img[1, 2] == 0
    bad = tmp_path / "b.pgm"
    bad.write_bytes(b"P5\n3 2\n255\n" + bytes([0, 254]))
    with pytest.raises(ValueError, match="truncated"):
        sc.read_pgm(str(bad))


# --- faults ---------------------------------------------------------------------------------------
def test_every_fault_type_draws_with_its_fields(cfg):
    rng = random.Random(1)
    for name, spec in cfg["faults"].items():
        f = sc.draw_fault(rng, cfg, name, 6.0, 20.0)
        assert 6.0 <= f["time"] <= 20.0 and f["robot"] in sc.ROBOTS and f["expected"] == spec["expected"]
        if spec["kind"] == "scenario":
            assert f["sim"]["type"] == name and f["sim"]["time"] == f["time"]
            if name == "localization_jump":
                assert math.hypot(f["sim"]["dx"], f["sim"]["dy"]) == pytest.approx(spec["jump"], abs=2e-3)
        elif spec["kind"] == "drive":
            assert f["command"].split()[0] == name and "{" not in f["command"]
        else:
            assert f["action"] == spec["action"]
    f = sc.draw_fault(rng, cfg, "follower_manager_killed", 6.0, 7.0)
    assert f["robot"] == "follower"  # killing the leader's manager would kill the simulator


def test_scenario_faults_go_to_the_simulator_and_the_others_to_the_runner(cfg, maps):
    seen = set()
    for k in range(24):
        r = sc.generate(ROOT, cfg, 5, k, faults_share=1.0, maps_cache=maps)[0]
        f = r["soak"]["fault"]
        seen.add(f["kind"])
        if f["kind"] == "scenario":
            assert r["scenario"]["faults"] == [f["sim"]]
        else:
            assert r["scenario"]["faults"] == []
    assert seen == {"scenario", "drive", "process"}
    r = sc.generate(ROOT, cfg, 5, 0, faults_share=0.0, maps_cache=maps)[0]
    assert r["soak"]["fault"] is None and r["scenario"]["faults"] == []


# --- configuration -----------------------------------------------------------------------------------
def test_config_rejects_bad_values_naming_the_key(tmp_path):
    with open(CONFIG) as f:
        base = yaml.safe_load(f)
    for key, patch in (("faults_share", {"faults_share": 1.5}),
                       ("generate/trolleys", {"generate": dict(base["generate"], trolleys=[5, 2])}),
                       ("faults/emcy/expected", {"faults": dict(base["faults"], emcy=dict(base["faults"]["emcy"],
                                                                                         expected="maybe"))})):
        bad = dict(base, **patch)
        p = tmp_path / "bad.yaml"
        p.write_text(yaml.safe_dump(bad))
        with pytest.raises(ValueError, match=key):
            sc.load_config(str(p))
    with pytest.raises(ValueError, match="profile"):
        sc.load_config(CONFIG, "no_such_profile")
    quick = sc.load_config(CONFIG, "quick")
    assert quick["generate"]["maps"] == ["tracking_area", "populated_hall"]
    assert quick["generate"]["person"]["radius"] == base["generate"]["person"]["radius"]  # merged, not replaced


# --- replay files -------------------------------------------------------------------------------------
def test_replay_files_round_trip_exactly(tmp_path, runs):
    r = dict(runs[0])
    r["scenario"] = dict(r["scenario"], start=dict(r["scenario"]["start"], yaw=math.pi))
    y, j = sc.save_run(r, str(tmp_path / "fail" / "x.yaml"))
    assert sc.load_run(y) == r
    assert sc.load_run(j) == r
    assert sc.load_run(y)["scenario"]["start"]["yaw"] == math.pi  # bit-exact
    text = open(y).read()
    assert "&id" not in text and "*id" not in text  # no YAML aliases for the simulator's parser
    plain = sc.load_run(os.path.join(ROOT, "config", "scenarios", "narrow_space.yaml"))
    assert plain["soak"]["map"] == "narrow_space" and plain["soak"]["trolleys"] == 5
    assert plain["soak"]["fault"] is None and plain["soak"]["leader_v_max"] == 0.6
    with pytest.raises(ValueError, match="scenario"):
        p = tmp_path / "empty.yaml"
        p.write_text("foo: 1\n")
        sc.load_run(str(p))


# --- verdicts and the summary -----------------------------------------------------------------------------
def _run(fault=None, index=0):
    return {"scenario": {"name": "soak_1_%03d" % index},
            "soak": {"index": index, "map": "tracking_area", "trolleys": 3, "people": 2, "fault": fault}}


RUNNER = {"wall_s": 30.0, "hung": False, "limit_s": 300.0}


def test_a_clean_run_passes_and_missing_keys_are_recorded(cfg):
    m = {"goal_reached": True, "collisions": 0, "detachments": 0, "min_person_distance_m": 0.8}
    v = sm.evaluate(_run(), m, {"collisions": {}, "detachments": 0, "runaway": {}}, RUNNER, cfg)
    assert v["ok"] and v["goal_reached"] and v["min_person_distance_m"] == 0.8
    assert "end_reason" in v["missing"] and "metrics.json" not in v["missing"]
    v = sm.evaluate(_run(), None, None, dict(RUNNER, hung=True), cfg)  # nothing at all: no crash
    assert not v["ok"] and "metrics.json" in v["missing"]
    assert any(f.startswith("hung") for f in v["failures"])


def test_safety_failures_take_the_worse_of_monitor_and_recorder(cfg):
    mon = {"collisions": {"wall": 1}, "detachments": 0, "runaway": {"leader": 2.5},
           "runaway_first": {"leader": 12.0}, "min_person_distance_m": 0.9}
    m = {"goal_reached": True, "collisions": 3, "detachments": 1, "min_person_distance_m": 0.2}
    v = sm.evaluate(_run(), m, mon, RUNNER, cfg)
    assert v["collisions"] == {"wall": 1, "unclassified": 2} and v["detachments"] == 1
    assert v["min_person_distance_m"] == 0.2 and v["runaway"] == {"leader": 2.5}
    joined = " ".join(v["failures"])
    for word in ("collision", "detachment", "person within", "runaway"):
        assert word in joined


def test_the_person_distance_is_checked_while_the_assembly_moves(cfg):
    clean = {"collisions": {}, "detachments": 0, "runaway": {}}
    # A person walked up to the standing assembly (0.21 m) but kept 0.48 m while it moved: reported, passed.
    m = {"goal_reached": True, "min_person_distance_m": 0.21, "min_person_distance_moving_m": 0.48}
    v = sm.evaluate(_run(), m, dict(clean, min_person_distance_m=0.22), RUNNER, cfg)
    assert v["ok"] and v["min_person_distance_m"] == 0.21 and v["min_person_distance_moving_m"] == 0.48
    # Too close while moving: failed, and said so.
    m["min_person_distance_moving_m"] = 0.25
    v = sm.evaluate(_run(), m, clean, RUNNER, cfg)
    assert not v["ok"] and "person within 0.25 m while moving" in " ".join(v["failures"])
    # No moving figure (the recorder died): the distance at any time is checked.
    v = sm.evaluate(_run(), {"goal_reached": True}, dict(clean, min_person_distance_m=0.21), RUNNER, cfg)
    assert not v["ok"] and "person within 0.21 m (limit" in " ".join(v["failures"])
    s = sm.summarize([sm.evaluate(_run(index=i), {"goal_reached": True, "min_person_distance_m": d,
                                                  "min_person_distance_moving_m": dm}, clean, RUNNER, cfg)
                      for i, (d, dm) in enumerate([(0.3, 0.9), (0.6, 0.5)])], 1, {}, 1.0, cfg)
    assert s["min_person_distance_m"] == 0.3 and s["min_person_distance_moving_m"] == 0.5
    assert s["min_person_distance_moving_run"] == 1


def test_missed_goals_are_classified_by_cause(cfg):
    clean = {"collisions": {}, "detachments": 0, "runaway": {}}
    waiting = {"goal_reached": False, "sim_duration_s": 174.0, "yield_durations_s": [25.2, 57.0, 12.5, 39.7, 36.9]}
    failing = {"goal_reached": False, "sim_duration_s": 200.0, "yield_durations_s": [3.0], "nmpc_fallbacks": 19}
    vs = [sm.evaluate(_run(index=i), m, clean, RUNNER, cfg) for i, m in
          enumerate([waiting, failing, {"goal_reached": False}, {"goal_reached": True, "sim_duration_s": 50.0}])]
    assert [v.get("miss_cause") for v in vs] == ["waiting", "controller", "other", None]
    assert vs[0]["waiting_share"] == 0.984 and vs[3]["waiting_share"] == 0.0
    s = sm.summarize(vs, 1, {}, 1.0, cfg)
    assert s["goals_missed_by_cause"] == {"waiting": 1, "controller": 1, "hung": 0, "other": 1}


def test_no_path_is_unreachable_not_a_failure(cfg):
    mon = {"transport": {"code": 4, "message": "search exhausted"}, "collisions": {}, "runaway": {}}
    v = sm.evaluate(_run(), {"goal_reached": False, "collisions": 0, "detachments": 0}, mon, RUNNER, cfg)
    assert v["unreachable"] and not v["reachable"] and v["ok"]
    v = sm.evaluate(_run(), {"goal_reached": False, "transport_result": "NO_PATH: exhausted"}, None, RUNNER, cfg)
    assert v["unreachable"] and v["ok"]
    mon["transport"]["code"] = 3  # START_IN_COLLISION for a start sampled free: a failure
    v = sm.evaluate(_run(), {"goal_reached": False, "end_reason": "time limit"}, mon, RUNNER, cfg)
    assert not v["ok"] and "goal not reached" in v["failures"][0]


def test_fault_outcomes_are_checked(cfg):
    stop = {"name": "driver_killed", "kind": "process", "robot": "leader", "time": 10.0, "duration": 0.0,
            "expected": "stop"}
    mon = {"collisions": {}, "detachments": 0, "runaway": {},
           "fault": {"name": "driver_killed", "t": 10.0, "injected": True, "detail": "unloaded",
                     "t_rest": 11.2, "moved_after_rest": None},
           "logs": [[10.5, 8, "/leader_manager", "leader odom stale 0.6 s: coordinated stop"],
                    [10.0, 4, "/x", "drive emulator: injected 'x'"]],
           "diagnostics": [[10.8, 2, "ekf: inputs", "leader odom stale"]]}
    v = sm.evaluate(_run(stop), {"goal_reached": False}, mon, RUNNER, cfg)
    assert v["fault_as_expected"] and v["ok"], v["failures"]
    assert v["reachable"] and v["fault_expected"] == "stop"
    late = dict(mon, fault=dict(mon["fault"], t_rest=14.5))
    v = sm.evaluate(_run(stop), {"goal_reached": False}, late, RUNNER, cfg)
    assert not v["fault_as_expected"] and "outcome" in " ".join(v["failures"])
    quiet = dict(mon, logs=[[10.0, 4, "/x", "drive emulator: injected 'x'"]], diagnostics=[])
    v = sm.evaluate(_run(stop), {"goal_reached": False}, quiet, RUNNER, cfg)
    assert {k for k, c in v["fault_checks"].items() if not c["ok"]} == {"log", "diagnostics"}
    failed = dict(mon, fault={"name": "driver_killed", "t": 10.0, "injected": False, "detail": "no manager"})
    v = sm.evaluate(_run(stop), {"goal_reached": False}, failed, RUNNER, cfg)
    assert not v["fault_checks"]["injected"]["ok"] and not v["ok"]
    never = dict(mon, fault=None)  # the run ended before the fault's time: not a test of the fault
    v = sm.evaluate(_run(stop), {"goal_reached": False}, never, RUNNER, cfg)
    assert not v["fault_reached"] and "fault_checks" not in v and not v["reachable"]
    s = sm.summarize([v], 1, {}, 1.0, cfg)
    assert s["faults_injected"] == 0 and s["faults_not_reached"] == 1
    cont = {"name": "slip_burst", "kind": "scenario", "robot": "follower", "time": 8.0, "duration": 2.0,
            "expected": "continue"}
    mon2 = {"collisions": {}, "runaway": {}, "fault": {"name": "slip_burst", "t": 8.0, "injected": True}}
    assert sm.evaluate(_run(cont), {"goal_reached": True}, mon2, RUNNER, cfg)["fault_as_expected"]
    assert not sm.evaluate(_run(cont), {"goal_reached": False}, mon2, RUNNER, cfg)["fault_as_expected"]


def test_summary_aggregates_the_runs(cfg):
    clean = {"collisions": {}, "detachments": 0, "runaway": {}}
    vs = [sm.evaluate(_run(index=0), {"goal_reached": True, "min_person_distance_m": 0.7}, clean, RUNNER, cfg),
          sm.evaluate(_run(index=1), {"goal_reached": False}, dict(clean, transport={"code": 4, "message": "x"}),
                      RUNNER, cfg),
          sm.evaluate(_run(index=2), {"goal_reached": True, "min_person_distance_m": 0.4},
                      dict(clean, collisions={"person": 1}), RUNNER, cfg)]
    walked_in = sm.evaluate(_run(index=3), {"goal_reached": True},
                            dict(clean, collisions={"person_into_stopped_assembly": 2}), RUNNER, cfg)
    assert walked_in["person_contacts"] == 2 and not walked_in["ok"]  # still a collision, labelled apart
    s = sm.summarize(vs, 1, {"rejected_unreachable": 3, "rejected_no_pose": 0}, 100.0, cfg)
    assert s["runs"] == 3 and s["unreachable_by_planner"] == 1
    assert s["goals_reachable"] == 2 and s["goals_reached"] == 2 and s["goal_rate"] == 1.0
    assert s["collisions"] == {"person": 1} and s["person_contacts"] == 1
    assert s["min_person_distance_m"] == 0.4 and s["min_person_distance_run"] == 2
    assert s["rejected_before_running"]["rejected_unreachable"] == 3
    assert [f["run"] for f in s["failed_runs"]] == [2] and s["passed_runs"] == 2
    assert not sm.passed(s)
    assert sm.passed(sm.summarize(vs[:2], 1, {}, 10.0, cfg))


def test_udp_port_check_sees_a_bound_socket():
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    try:
        assert udp_ports_in_use({port}) == {port}
    finally:
        s.close()
    assert udp_ports_in_use({port}) == set()
