"""Unit tests of the metrics (no ROS)."""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "src"))
from trolley_bringup import metrics  # noqa: E402

ASSEMBLY = {"l": 1.593, "trolley_count": 3, "stack_half_len": 0.9, "stack_half_wid": 0.28,
            "robot_half_len": 0.3, "robot_half_wid": 0.25}


def test_densified_circle_is_close_to_the_true_circle():
    ang = np.linspace(0, math.pi / 2, 12)
    xy = np.stack([5 * np.cos(ang), 5 * np.sin(ang)], axis=1)
    dense = metrics.densify_path(xy, 0.01)
    r = np.linalg.norm(dense, axis=1)
    assert abs(r - 5).max() < 2e-3  # cubic interpolation, not chords (chord sag would be 1.3 cm)


def test_distance_to_polyline():
    poly = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    d = metrics.distance_to_polyline([[0.5, 0.2], [2.0, 0.5], [-1.0, 0.0]], poly)
    assert np.allclose(d, [0.2, 1.0, 1.0])


def _straight_run(offset, steps=200):
    run = metrics.Run(ASSEMBLY)
    l = ASSEMBLY["l"]
    for k in range(steps):
        x = 0.05 * k
        v = 0.5 if k < steps - 1 else 0.0
        run.truth.append((0.1 * k, x + l / 2, offset, 0.0, x - l / 2, offset, 0.0, v, v, 0.01, 0.0, 0.0))
    run.path = [(0.2 * i, 0.0, 0.0) for i in range(60)]
    return run


def test_compute_tracking_error_and_time():
    run = _straight_run(0.03)
    out = metrics.compute(run, (9.95, 0.03), t_goal=19.9)
    assert abs(out["track_err_cm_mean"] - 3.0) < 1e-6
    assert abs(out["e_p_cm_mean"] - 1.0) < 1e-9
    assert out["goal_reached"]
    assert abs(out["time_to_goal_s"] - 19.9) < 1e-9
    assert abs(out["mean_speed_mps"] - 0.5) < 0.01


def test_yields_and_events_counted_and_person_distance():
    run = _straight_run(0.0)
    run.behavior = [(0.0, metrics.WAITING, "no obstacle data yet", -1), (1.0, metrics.NAVIGATION, "", -1),
                    (2.0, metrics.DECELERATION, "person 3 in front", 3),
                    (3.0, metrics.WAITING, "person 3 in front", 3), (5.0, metrics.NAVIGATION, "", -1),
                    (9.0, metrics.WAITING, "at goal", -1)]
    run.events = [(4.0, metrics.COLLISION, "leader hit wall", "leader", "wall"),
                  (5.0, metrics.COLLISION, "person_1 touches wall", "person_1", "wall")]
    run.add_people(20.0, [(3, 9.95 + 1.0, 0.0, 0.25)])
    out = metrics.compute(run, (9.95, 0.0), t_goal=19.9)
    assert out["yields"] == 1
    assert out["yield_durations_s"] == [3.0]
    assert out["collisions"] == 1 and out["detachments"] == 0 and out["other_contacts"] == 1
    # person 1.0 m ahead of the midpoint: inside the leader's chassis (centre at +l/2, half length
    # 0.3), so its distance is 0 minus its radius
    assert abs(out["min_person_distance_m"] - (-0.25)) < 1e-9


def test_tracking_is_evaluated_until_arrival_and_the_stop_reported_apart():
    run = _straight_run(0.0)
    # the reference point ends 0.2 m beyond the path's end, sideways: not a tracking error
    run.path = [(0.2 * i, 0.0, 0.0) for i in range(40)]  # ends at x = 7.8
    out = metrics.compute(run, (7.8, 0.0), t_goal=19.9, t_near=15.1)
    assert out["track_err_cm_max"] < 1e-6
    assert abs(out["time_to_goal_s"] - 15.1) < 1e-9 and abs(out["time_to_rest_s"] - 19.9) < 1e-9
    assert out["final_goal_distance_m"] > 2.0


def test_localization_error_against_interpolated_truth():
    run = _straight_run(0.0)
    l = ASSEMBLY["l"]
    # leader estimates 2 cm to the side and 1 deg off, stamped between truth samples
    for k in range(0, 190, 3):
        t = 0.1 * k + 0.05
        run.loc["leader"].append((t, 0.05 * (k + 0.5) + l / 2, 0.02, math.radians(1.0)))
    run.loc["follower"].append((-5.0, 0.0, 0.0, 0.0))  # before the truth: skipped
    out = metrics.compute(run, (9.95, 0.0))
    assert abs(out["loc_leader_pos_err_cm_rms"] - 2.0) < 1e-6
    assert abs(out["loc_leader_pos_err_cm_max"] - 2.0) < 1e-6
    assert abs(out["loc_leader_yaw_err_deg_rms"] - 1.0) < 1e-6
    assert out["loc_leader_samples"] == 64
    assert "loc_follower_pos_err_cm_rms" not in out


def test_passing_counted_and_object_collisions_apart():
    run = _straight_run(0.0)
    run.behavior = [(0.0, metrics.NAVIGATION, "", -1), (2.0, metrics.PASSING, "passing person 4", 4),
                    (4.5, metrics.NAVIGATION, "", -1), (6.0, metrics.PASSING, "passing person 5", 5),
                    (7.0, metrics.LIMITED, "person 5 beside", 5)]
    run.events = [(4.0, metrics.COLLISION, "leader collides with object_cart", "leader", "object_cart"),
                  (5.0, metrics.COLLISION, "person_1 collides with object_cart", "person_1", "object_cart")]
    out = metrics.compute(run, (9.95, 0.0), t_goal=19.9)
    assert out["passings"] == 2 and abs(out["passing_time_s"] - 3.5) < 1e-9
    assert out["yields"] == 0
    assert out["collisions"] == 1 and out["object_collisions"] == 1 and out["other_contacts"] == 1


def test_replan_latency_from_static_classification_to_the_next_path():
    run = _straight_run(0.0)
    run.path_times = [1.0, 9.0, 12.4]
    run.statics = [(7.2, 11)]
    run.feedback = [(1.0, 1, 0, "executing"), (7.5, metrics.REPLANNING, 0, "path blocked by static obstacle 11"),
                    (9.0, 1, 1, "replanned"), (12.4, 1, 2, "replanned")]
    out = metrics.compute(run, (9.95, 0.0), t_goal=19.9)
    assert out["replans"] == 2 and out["replanning_phases"] == 1 and out["static_obstacles"] == 1
    assert abs(out["replan_latency_s"] - 1.8) < 1e-9
    # without a replan counted, a path after a static obstacle is no replan
    run.feedback = [(1.0, 1, 0, "executing")]
    out = metrics.compute(run, (9.95, 0.0), t_goal=19.9)
    assert out["replans"] == 0 and out["replan_latency_s"] is None
    # no feedback at all (a planner without replanning): still defined
    run2 = _straight_run(0.0)
    out = metrics.compute(run2, (9.95, 0.0), t_goal=19.9)
    assert out["replans"] == 0 and out["replan_latency_s"] is None and out["transport_result_code"] is None


def test_blocked_result_and_the_motion_after_it():
    run = metrics.Run(ASSEMBLY)
    l = ASSEMBLY["l"]
    for k in range(200):  # drives 5 s at 0.5 m/s, then stands
        t = 0.05 * k
        x = 0.5 * min(t, 5.0)
        v = 0.5 if t < 5.0 else 0.0
        run.truth.append((t, x + l / 2, 0.0, 0.0, x - l / 2, 0.0, 0.0, v, v, 0.0, 0.0, 0.0))
    run.result = (5.5, 10, "blocked: no path around static obstacle 3")
    out = metrics.compute(run, (9.0, 0.0))
    assert out["transport_result_code"] == 10 and out["transport_result_name"] == "BLOCKED"
    assert out["moved_after_result_m"] < 1e-9 and out["max_speed_after_result_mps"] == 0.0
    assert out["still_after_result_s"] > 3.0
    assert not out["goal_reached"]
    run.result = (2.0, 10, "blocked")  # moving 1 s after it: reported
    out = metrics.compute(run, (9.0, 0.0))
    assert abs(out["moved_after_result_m"] - 1.0) < 1e-6 and out["max_speed_after_result_mps"] == 0.5


def test_compare_pass_yield_summary():
    from trolley_bringup import compare_pass_yield as cpy
    ok = {"goal_reached": True, "collisions": 0, "detachments": 0, "min_person_distance_moving_m": 0.7,
          "min_person_distance_m": 0.2, "passings": 3}
    rows = [(11, True, dict(ok, time_to_goal_s=40.0)), (11, False, dict(ok, time_to_goal_s=60.0, passings=0)),
            (12, True, dict(ok, time_to_goal_s=44.0, min_person_distance_moving_m=0.55)),
            (12, False, dict(ok, time_to_goal_s=50.0))]
    out, code = cpy.summary(rows)
    assert out["seeds"] == [11, 12] and out["pass"]["time_to_goal_s"] == [40.0, 44.0]
    assert abs(out["ratio"] - 42.0 / 55.0) < 1e-12 and out["min_person_distance_m"] == 0.55
    assert out["pass"]["min_person_distance_any_time_m"] == 0.2
    assert out["targets_met"] and code == 0
    rows[2] = (12, True, dict(ok, time_to_goal_s=44.0, collisions=1))  # a contact fails the targets
    out, code = cpy.summary(rows)
    assert not out["targets_met"] and code == 1 and out["contacts"] == 1
    rows[1] = (11, False, {"goal_reached": False, "outcome": "aborted"})  # a yield run failed: not judged
    out, code = cpy.summary(rows)
    assert out["ratio"] is None and code == 2


def test_person_distance_while_moving_leaves_out_an_assembly_standing_still():
    run = _straight_run(0.0)  # moves at 0.5 m/s until its last sample, which stands
    t_last = run.truth[-1][0]
    x_last = run.truth[-1][1]  # the leader
    run.add_people(5.0, [(1, 0.05 * 50 + ASSEMBLY["l"] / 2 + 0.3 + 1.0, 0.0, 0.25)])  # 1 m ahead, moving
    run.add_people(t_last, [(2, x_last + 0.3 + 0.35, 0.0, 0.25)])  # 0.1 m from it, standing
    out = metrics.compute(run, (9.95, 0.0), t_goal=t_last)
    assert abs(out["min_person_distance_m"] - 0.1) < 1e-6
    assert abs(out["min_person_distance_moving_m"] - 0.75) < 1e-6
    assert out["min_person_distance_moving_body"] == "leader"
