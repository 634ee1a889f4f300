"""The fixed-seed soak of `make test` (issue 17 section 2): a few short randomized runs with faults
(scripts/soak --profile quick, config/soak.yaml), then its summary.json is asserted: no collision,
no detachment, no runaway robot, no hung run, every reachable goal reached, every injected fault in
its expected outcome. Each failing run's replay file is named in the assertion message.

Environment: SOAK_TEST_RUNS (default 3), SOAK_TEST_SEED (default 3)."""
import json
import os
import subprocess

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
OUT = os.path.join(ROOT, "results", "soak_test")
# Runs 0-2 of seed 3. Run 2 (soak_3_002, tracking area, localization dropout) detached in 2 of 4
# attempts before the NMPC's actuation latency compensation (leader bearing past 45 deg in a tight
# bend; src/trolley_nmpc/README.md): it is the regression run for that.
RUNS = int(os.environ.get("SOAK_TEST_RUNS", "3"))
SEED = int(os.environ.get("SOAK_TEST_SEED", "3"))


@pytest.fixture(scope="module")
def summary():
    cmd = [os.path.join(ROOT, "scripts", "soak"), "--profile", "quick", "--runs", str(RUNS), "--seed", str(SEED),
           "--out", OUT]
    proc = subprocess.run(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=900,
                          universal_newlines=True)
    print(proc.stdout[-4000:])
    path = os.path.join(OUT, "summary.json")
    assert os.path.exists(path), "scripts/soak wrote no summary (exit %d): %s" % (proc.returncode, proc.stdout[-2000:])
    with open(path) as f:
        return json.load(f)


def failures(s, word):
    return "; ".join("run %s (%s): %s [replay: %s]" % (f["run"], f["map"], " / ".join(w for w in f["why"] if word in w),
                                                       f["replay"])
                     for f in s["failed_runs"] if any(word in w for w in f["why"]))


def test_all_runs_ran(summary):
    assert summary["runs"] == RUNS
    assert summary["hung"] == 0, failures(summary, "hung")


def test_no_collision(summary):
    assert summary["collisions_total"] == 0, "%s: %s" % (summary["collisions"], failures(summary, "collision"))


def test_no_detachment(summary):
    assert summary["detachments"] == 0, failures(summary, "detachment")


def test_no_runaway(summary):
    assert summary["runaways"] == 0, failures(summary, "runaway")


def test_reachable_goals_reached(summary):
    assert summary["goals_reached"] == summary["goals_reachable"], failures(summary, "goal")


def test_min_person_distance(summary):
    # While the assembly moves (soak_summary.evaluate: a person walking up to it at rest is reported only).
    d = summary["min_person_distance_moving_m"]
    assert d is None or d >= summary["targets"]["min_person_distance_m"], failures(summary, "person")


def test_faults_as_expected(summary):
    assert summary["faults_injected"] > 0
    assert summary["faults_as_expected"] == summary["faults_injected"], failures(summary, "fault")
