"""scripts/two_machine_lib.py without ROS: fault names, the stop / resume / peak figures of a fault
and the targets, on synthetic records."""
import os
import sys

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import two_machine_lib as tml  # noqa: E402


def test_parse_fault():
    assert tml.parse_fault("none") == ("none", 0.0)
    assert tml.parse_fault("reboot") == ("reboot", 0.0)
    assert tml.parse_fault("link_0.3") == ("link", 0.3)
    assert tml.parse_fault("link_5") == ("link", 5.0)
    for bad in ("link", "link_", "link_-1", "link_0", "link_abc", "drop_1", "link_1000"):
        with pytest.raises(ValueError, match="link_<seconds>"):
            tml.parse_fault(bad)


def record(v_of_t, e_p_of_t=lambda t: 0.0, t_drop=10.0, t_ret=11.0, dt=0.02, t_end=20.0):
    truth, t = [], 0.0
    while t <= t_end:
        vl, vf = v_of_t(t)
        truth.append((t, vl, vf, e_p_of_t(t), 0.1, -0.1))
        t += dt
    return dict(truth=truth, events=[(t_drop, 100.0, "drop: wifi0 down"), (t_ret, 101.0, "return: wifi0 up")],
                validity=[(10.5, False, "follower odom stale 0.5 s")], nmpc=[], results=[], tcp={})


def test_stop_resume_and_peak():
    # both at 0.5 m/s, stop linearly over 0.3 s from t = 10.2, still until 11.5, moving again from 11.5
    def v(t):
        if t < 10.2:
            return 0.5, 0.5
        if t < 10.5:
            return 0.5 * (10.5 - t) / 0.3, 0.5 * (10.5 - t) / 0.3
        if t < 11.5:
            return 0.0, 0.0
        return 0.3, 0.3
    f = tml.fault_figures(record(v, e_p_of_t=lambda t: 0.03 if 10.0 <= t <= 10.6 else 0.0))
    assert f["injected"]
    assert f["stop_s"] == pytest.approx(0.5, abs=0.03)
    assert f["stopped_while_down"]
    assert f["resume_s"] == pytest.approx(0.5, abs=0.03)
    assert f["e_p_peak_cm"] == pytest.approx(3.0)
    assert f["state_invalid_after_s"] == pytest.approx(0.5)
    assert f["drop_sim_s"] == pytest.approx(1.0)


def test_no_stop_no_resume():
    f = tml.fault_figures(record(lambda t: (0.5, 0.5)))
    assert f["stop_s"] is None and f["resume_s"] is None and not f["stopped_while_down"]


def test_not_injected():
    f = tml.fault_figures(dict(events=[(1.0, 1.0, "fault not injected: the run ended")]))
    assert not f["injected"]


def test_jitter_figures_outside_the_fault():
    cmd = [(10.0 + k / 30.0, 0.5, 0.0) for k in range(300)]
    cmd = [c for c in cmd if not 12.0 < c[0] < 12.15] + [(30.0, 0.5, 0.0), (30.2, 0.5, 0.0)]  # a 0.17 s gap, then the fault
    cmd = [(1.0, 0.0, 0.0)] + cmd  # a start-up gap (before the first valid state at 6.0): not jitter
    mon = dict(cmd={"follower": cmd}, follower_odom=[(10.0, 10.03, 0.5), (10.02, 10.09, 0.5), (30.0, 31.0, 0.0)],
               validity=[(5.0, False, "no odometry yet"), (6.0, True, "ok"), (15.0, False, "follower odom stale 0.13 s"),
                         (15.1, True, "ok"), (30.0, False, "follower odom stale 0.12 s"), (31.0, True, "ok")],
               truth=[(0.0,) + (0.0,) * 5, (40.0,) + (0.0,) * 5])
    j = tml.jitter_figures(mon, window=[29.9, 31.0])
    assert j["cmd_gap_max_s"] == pytest.approx(1.0 / 6.0, abs=0.01)
    assert j["cmd_gaps_over_0.1s"] == 1
    assert j["odom_age_max_s"] == pytest.approx(0.07)
    assert j["state_invalid_spells"] == 1  # the start-up and the fault's own spell do not count
    assert j["state_invalid_spell_reasons"] == ["follower odom stale 0.13 s"]
    assert tml.jitter_figures(dict(validity=[(1.0, False, "x")]))["state_invalid_spells"] == 0


def test_jitter_figures_without_a_fault():
    mon = dict(cmd={"follower": [(1.0, 0.0, 0.0), (1.03, 0.0, 0.0), (1.11, 0.0, 0.0), (1.14, 0.0, 0.0)]})
    j = tml.jitter_figures(mon)
    assert j["cmd_gap_max_s"] == pytest.approx(0.08)
    assert j["cmd_gaps_over_0.1s"] == 0


def test_timeline_of_a_stop(tmp_path):
    # drop at 10.0 (the ip call took 0.01 s); the follower's last odometry stamped 9.96, received 9.99; state
    # invalid 10.09; the NMPC's event stop at 10.1 (last timer cycle 10.083); the leader's drives brake from 10.12,
    # the follower's (watchdog at 10.13) from 10.14, both at 5 m/s^2 from 0.5 m/s; true speeds below 0.02 later
    r = 0.085

    def wheels(t_brake):
        rows, t = [], 9.9
        while t < 10.6:
            v = 0.5 if t <= t_brake else max(0.0, 0.5 - 5.0 * (t - t_brake))
            rows.append((t, t, v / r))
            t = round(t + 0.01, 2)
        return rows

    def v_true(t, t_brake):
        return 0.5 if t <= t_brake + 0.05 else max(0.0, 0.5 - 1.5 * (t - t_brake - 0.05))

    truth = [(round(9.9 + 0.02 * k, 2), v_true(9.9 + 0.02 * k, 10.12), v_true(9.9 + 0.02 * k, 10.14), 0.0, 0.0, 0.0)
             for k in range(60)]
    mon = dict(events=[(10.0, 100.0, "drop: wifi0 down", 9.99, (9.99, 99.99)), (11.0, 101.0, "return: wifi0 up")],
               follower_odom=[(9.94, 9.97, 0.5), (9.96, 9.99, 0.5), (10.5, 11.01, 0.0)],
               validity=[(9.0, True, "ok"), (10.09, False, "follower odom stale 0.13 s")],
               nmpc=[(9.0, "ok", 9.0, 9.0), (10.1, "stopping: state invalid", 10.083, 10.1)],
               cmd={"leader": [(10.07, 0.5, 0.0), (10.1, 0.36, 0.0), (10.12, 0.2, 0.0)]},
               wheels={"leader": wheels(10.12), "follower": wheels(10.14)}, truth=truth)
    (tmp_path / "follower.log").write_text(
        "[ WARN] [1798178745.438549063, 10.130000000]: follower base driver: watchdog: no cmd_vel for 0.150 s\n")
    tl = tml.timeline(mon, str(tmp_path))
    assert tl["drop_mark_sim_s"] == pytest.approx(0.01)
    assert tl["last_odom_stamp"] == pytest.approx(-0.04) and tl["last_odom_received"] == pytest.approx(-0.01)
    assert tl["state_invalid"] == pytest.approx(0.09)
    assert tl["nmpc_stop"] == pytest.approx(0.1) and tl["nmpc_stop_cycle"] == pytest.approx(0.083)
    assert tl["leader_cmd_first_stop"] == pytest.approx(0.1)
    assert tl["follower_watchdog"] == pytest.approx(0.13)
    assert tl["leader_brake"] == pytest.approx(0.13) and tl["follower_brake"] == pytest.approx(0.15)  # first lower command
    assert tl["leader_wheels_zero"] == pytest.approx(0.22, abs=0.011)
    assert tl["follower_wheels_zero"] == pytest.approx(0.24, abs=0.011)
    assert tl["leader_stopped"] < tl["follower_stopped"]
    assert tml.timeline(dict(events=[]), str(tmp_path)) == {}
