"""The two-machine test bed of `make test` (issue 21): scripts/two-machine with one fault, the robots'
link (wifi0, between the leader's and the follower's network namespaces) down for 1 s of sim time
mid-transport, on the narrow-space transport at real time, lock-stepped, sim time.

Asserted (issue 21's targets): the transport over the link (goal reached, no collision, no detachment,
bearings within the limits), both robots stopped within 0.6 s of the drop and together (within 0.1 s of
each other), peak |e_p| <= 5 cm during the fault, resumed by itself within 2 s of the link's return, no
invalid state outside the drop (the short watchdogs do not trip on jitter), and the namespaces removed
afterwards. Without root (no network namespaces) every case is skipped with the script's reason.

Environment: TWO_MACHINE_TEST_FAULT (default link_1), TWO_MACHINE_TEST_SCENARIO (narrow_space)."""
import json
import os
import re
import subprocess

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", "..", ".."))
OUT = os.path.join(ROOT, "results", "two_machine", "make_test")
FAULT = os.environ.get("TWO_MACHINE_TEST_FAULT", "link_1")
SCENARIO = os.environ.get("TWO_MACHINE_TEST_SCENARIO", "narrow_space")
WALL_LIMIT_S = 900  # one run: about 2-3 min of wall time (start-up, a 60 s transport at real time)


@pytest.fixture(scope="module")
def run():
    cmd = [os.path.join(ROOT, "scripts", "two-machine"), "--faults", FAULT, "--scenario", SCENARIO, "--out", OUT]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            universal_newlines=True)
    try:
        out, _ = proc.communicate(timeout=WALL_LIMIT_S)
    except subprocess.TimeoutExpired:
        proc.terminate()  # the script removes its namespaces on SIGTERM
        out, _ = proc.communicate(timeout=60)
        pytest.fail("scripts/two-machine did not end within %d s: %s" % (WALL_LIMIT_S, out[-2000:]))
    print(out[-6000:])
    skipped = [l for l in out.splitlines() if l.startswith("SKIPPED:")]
    if skipped:
        pytest.skip(skipped[0])
    path = os.path.join(OUT, FAULT + ".json")
    assert os.path.exists(path), "scripts/two-machine wrote no %s (exit %d): %s" % (path, proc.returncode, out[-2000:])
    with open(path) as f:
        return dict(result=json.load(f), pid=proc.pid)


def test_transport_over_the_link(run):
    r = run["result"]
    assert r.get("error") is None, r.get("error")
    assert r.get("goal_reached") is True, "goal not reached: %s" % r.get("failure_reason")
    assert r.get("collisions") == 0, r
    assert r.get("detachments") == 0, r


def test_bearings_within_limits(run):
    r = run["result"]
    for key in ("phi_leader_deg_min", "phi_leader_deg_max", "phi_follower_deg_min", "phi_follower_deg_max",
                "phi_leader_peak_deg", "phi_follower_peak_deg"):
        assert r.get(key) is not None and abs(r.get(key)) <= 45.0, "%s = %s deg" % (key, r.get(key))


def test_fault_injected(run):
    r = run["result"]
    assert r.get("injected"), r.get("notes")
    assert 0.9 <= r.get("drop_sim_s") <= 1.2, "the link was down %s s of sim time" % r.get("drop_sim_s")


# The stop budget (issue 21: both robots stopped within 0.6 s of the drop; README deployment, the stop's timeline):
# the follower's drives brake on its cmd_vel watchdog (config/base_driver.yaml cmd_timeout 0.12 s after the last
# command, which the NMPC repeats at 90 Hz), the leader's on the NMPC's stop at once on the invalid state (EKF
# odom_timeout 0.12 s on the follower's odometry stamps): both 0.09-0.14 s after the drop, by the same 5 m/s^2 ramp
# (0.12 s from 0.6 m/s), then the wheels' lag (0.1 s) down to 0.02 m/s (about 0.28 s): 0.5-0.55 s at 0.6 m/s.
STOP_WITHIN_S = 0.6


def test_both_robots_stop_within_0_6_s(run):
    r = run["result"]
    assert r.get("stop_s") is not None and r.get("stop_s") <= STOP_WITHIN_S, \
        "stop %s s (leader %s s, follower %s s; state invalid after %s s: %s)" % (
            r.get("stop_s"), r.get("leader_stop_s"), r.get("follower_stop_s"), r.get("state_invalid_after_s"),
            r.get("state_invalid_reason"))


def test_stop_is_coordinated(run):
    r = run["result"]
    assert r.get("leader_stop_s") is not None and r.get("follower_stop_s") is not None and \
        abs(r.get("leader_stop_s") - r.get("follower_stop_s")) <= 0.1, \
        "leader stopped after %s s, follower after %s s" % (r.get("leader_stop_s"), r.get("follower_stop_s"))


def test_peak_stretch_during_the_drop(run):
    r = run["result"]
    assert r.get("e_p_peak_cm") is not None and r.get("e_p_peak_cm") <= 5.0, "peak |e_p| %s cm" % r.get("e_p_peak_cm")


def test_resumes_within_2_s_of_the_return(run):
    r = run["result"]
    assert r.get("resume_s") is not None and r.get("resume_s") <= 2.0, "resume %s s after the link's return" % r.get("resume_s")


def test_no_watchdog_fire_outside_the_drop(run):
    # the 0.12 s cmd_vel watchdog fires once, in the drop, and never on the leader (its link is the LAN)
    r = run["result"]
    assert r.get("follower_watchdog_fires") == 1 and r.get("leader_watchdog_fires") == 0, \
        "watchdog fires: follower %s, leader %s" % (r.get("follower_watchdog_fires"), r.get("leader_watchdog_fires"))


def test_no_spurious_stop_outside_the_drop(run):
    # the short watchdogs must not trip on ordinary jitter: no other invalid state during the transport
    r = run["result"]
    assert r.get("state_invalid_spells") == 0, "state invalid %s times outside the drop: %s" % (
        r.get("state_invalid_spells"), r.get("state_invalid_spell_reasons"))


def test_namespaces_removed(run):
    names = subprocess.run(["ip", "netns", "list"], stdout=subprocess.PIPE, universal_newlines=True).stdout
    left = [n for n in re.findall(r"^(\S+)", names, re.M) if n.startswith("tm%d" % run["pid"])]
    assert not left, "namespaces left behind: %s" % left
