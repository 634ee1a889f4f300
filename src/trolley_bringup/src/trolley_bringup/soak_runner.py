"""The soak campaign's runner (scripts/soak; issue 17 sections 2-3).

Generates the runs (soak_scenario), runs each headless through launch/sim.launch on its own ROS
master port, one after the other, with the soak monitor (soak_monitor) against the same master,
enforces a wall-clock limit per run (the whole process group is killed: "hung"), judges each run
(soak_summary) and writes <out>/summary.json, each run's files under <out>/runs/<name>/ and every
failing run's replay files under <out>/failures/ (scripts/soak --replay <out>/failures/<name>.yaml).
"""
import argparse
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time

from trolley_bringup import soak_scenario, soak_summary


def udp_ports_in_use(ports):
    """The given UDP ports bound by any process (from /proc/net/udp and udp6)."""
    busy = set()
    for name in ("/proc/net/udp", "/proc/net/udp6"):
        try:
            with open(name) as f:
                next(f)
                for line in f:
                    port = int(line.split()[1].rsplit(":", 1)[1], 16)
                    if port in ports:
                        busy.add(port)
        except (OSError, StopIteration, ValueError, IndexError):
            continue
    return busy


def netns_available():
    """True when this user may run a command in a new network namespace (unshare --net, as root)."""
    try:
        return subprocess.run(["unshare", "--net", "--", "sh", "-c", "ip link set lo up"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, timeout=10).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


# Runs the command in a new network namespace with only the loopback up: the run's master, its UDP CAN
# gateways (fixed ports) and every node are invisible to other launches on this machine, and theirs to it.
NETNS_PREFIX = ["unshare", "--net", "--", "sh", "-c", 'ip link set lo up && exec "$@"', "soak-netns"]


def wait_netns(pid, timeout=10.0):
    """Waits until process pid has left this process's network namespace (unshare done): joining
    it earlier would join ours. True when it has."""
    mine = os.readlink("/proc/self/ns/net")
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if os.readlink("/proc/%d/ns/net" % pid) != mine:
                return True
        except OSError:
            return False
        time.sleep(0.01)
    return False


def tcp_port_free(port):
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        s.bind(("127.0.0.1", port))
        return True
    except OSError:
        return False
    finally:
        s.close()


def fmt_s(s):
    s = int(max(0, s))
    return "%dh%02dm" % (s // 3600, (s % 3600) // 60) if s >= 3600 else "%dm%02ds" % (s // 60, s % 60)


class Progress(object):
    """A one-line progress bar with an ETA on a terminal, a line per run otherwise."""

    def __init__(self, total, stream=sys.stderr):
        self.total, self.stream = total, stream
        self.tty = stream.isatty()
        self.t0 = time.monotonic()
        self.done = self.ok = 0
        self.walls = []

    def show(self, current=""):
        el = time.monotonic() - self.t0
        eta = (sum(self.walls) / len(self.walls)) * (self.total - self.done) if self.walls else None
        width = 24
        fill = int(width * self.done / max(1, self.total))
        line = "soak [%s%s] %d/%d  pass %d fail %d  elapsed %s  ETA %s  %s" % (
            "#" * fill, "." * (width - fill), self.done, self.total, self.ok, self.done - self.ok, fmt_s(el),
            fmt_s(eta) if eta is not None else "?", current)
        if self.tty:
            self.stream.write("\r\033[K" + line[:200])
            self.stream.flush()
        return line

    def finished(self, verdict):
        self.done += 1
        self.ok += 1 if verdict["ok"] else 0
        self.walls.append(verdict["wall_s"] or 0.0)
        line = self.show()
        status = "ok" if verdict["ok"] else "FAIL: " + "; ".join(verdict["failures"])[:300]
        msg = "run %s %s (%s, N=%s, %s people%s) %.0f s: %s" % (
            verdict["index"], verdict["name"], verdict["map"], verdict["trolleys"], verdict["people"],
            (", fault " + verdict["fault"]) if verdict["fault"] else "", verdict["wall_s"] or 0.0, status)
        if self.tty:
            self.stream.write("\r\033[K" + msg + "\n" + line[:200])
        else:
            self.stream.write(msg + "\n" + line + "\n")
        self.stream.flush()


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def kill_group(proc, grace):
    """SIGINT to the process group, then SIGKILL after `grace` seconds."""
    if proc.poll() is not None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # leftovers of an exited launch
        except OSError:
            pass
        return
    try:
        os.killpg(proc.pid, signal.SIGINT)
    except OSError:
        return
    try:
        proc.wait(grace)
    except subprocess.TimeoutExpired:
        pass
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except OSError:
        pass
    try:
        proc.wait(5.0)
    except subprocess.TimeoutExpired:
        pass


class Runner(object):
    def __init__(self, root, cfg, config_path, profile, out):
        self.root, self.cfg, self.config_path, self.profile, self.out = root, cfg, config_path, profile, out
        want = self.cfg["run"].get("isolate_network", True)
        self.netns = bool(want) and netns_available()
        if want and not self.netns:
            print("soak: cannot create network namespaces (unshare --net needs root): runs share the machine's "
                  "network; another launch on the same ports would interfere", file=sys.stderr)

    def launch_args(self, run, scenario_file, out_dir):
        s, rc = run["soak"], self.cfg["run"]
        # A fault of the localization's output (the simulator's pose stream dropped or jumped) needs the
        # simulator's localization in the loop: with our localizer that stream only seeds its first pose.
        fault = s.get("fault") or {}
        loc = (self.cfg["faults"].get(fault.get("name"), {}) or {}).get("localization", "lidar") if fault else "lidar"
        return ["launch/sim.launch", "localization:=%s" % loc, "scenario:=%s" % run["scenario"]["name"], "scenario_file:=%s" % scenario_file,
                "map:=%s" % s["map"], "trolleys:=%d" % int(s["trolleys"]), "metrics:=true", "output_dir:=%s" % out_dir,
                "real_time_factor:=%s" % rc["real_time_factor"], "lockstep:=%s" % str(rc["lockstep"]).lower(),
                "joint_states:=false", "actuation:=%s" % rc.get("actuation", "driver"),
                "leader_v_max:=%s" % s["leader_v_max"], "follower_v_max:=%s" % s["follower_v_max"]]

    def pick_port(self, index):
        rc = self.cfg["run"]
        base, span = int(rc["master_port_base"]), int(rc["master_port_span"])
        for k in range(span):
            port = base + (index + k) % span
            if tcp_port_free(port) and tcp_port_free(port + 1):
                return port
        raise RuntimeError("soak: no free ROS master port in %d..%d" % (base, base + span - 1))

    def run_one(self, run, progress=None):
        """Runs one scenario; returns its verdict (and saves the replay files if it failed)."""
        rc = self.cfg["run"]
        name = run["scenario"]["name"]
        run_dir = os.path.join(self.out, "runs", name)
        shutil.rmtree(run_dir, ignore_errors=True)
        os.makedirs(run_dir)
        scenario_file = os.path.join(run_dir, "scenario.yaml")
        soak_scenario.save_run(run, scenario_file)
        # the drivers' UDP ports are fixed: without a network namespace, wait until no other launch holds them
        ports = set() if self.netns else set(int(p) for p in rc.get("udp_ports", []))
        deadline = time.monotonic() + float(rc.get("udp_wait_wall_s", 60.0))
        busy = udp_ports_in_use(ports)
        while busy and time.monotonic() < deadline:
            time.sleep(1.0)
            busy = udp_ports_in_use(ports)
        port = self.pick_port(int(run["soak"].get("index", 0)))
        env = dict(os.environ)
        log_dir = os.path.join(run_dir, "ros_log")  # the nodes' own logs, kept with a failing run
        env.update(ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_LOG_DIR=log_dir,
                   ROS_HOME=os.path.join(log_dir, "home"), PYTHONUNBUFFERED="1")
        env.pop("ROS_IP", None)
        env["ROS_HOSTNAME"] = "127.0.0.1"
        duration = float(run["scenario"].get("duration", 120.0))
        limit = (float(rc["startup_wall_s"]) + float(rc.get("wall_per_sim_s", 1.0)) * 2.0 * duration
                 + float(rc["wall_timeout_margin_s"]))
        log_path = os.path.join(run_dir, "launch.log")
        monitor_json = os.path.join(run_dir, "monitor.json")
        t0 = time.monotonic()
        with open(log_path, "w") as log:
            if busy:
                log.write("soak: UDP ports %s still in use after %.0f s; running anyway\n" % (sorted(busy),
                                                                                           rc.get("udp_wait_wall_s")))
                log.flush()
            prefix = NETNS_PREFIX if self.netns else []
            launch = subprocess.Popen(prefix + ["roslaunch", "-p", str(port)] + self.launch_args(run, scenario_file, run_dir),
                                      cwd=self.root, env=env, stdout=log, stderr=subprocess.STDOUT,
                                      start_new_session=True)
            mon_cmd = [sys.executable, "-m", "trolley_bringup.soak_monitor", scenario_file, monitor_json,
                       "--config", self.config_path, "--root", self.root]
            if self.profile:
                mon_cmd += ["--profile", self.profile]
            if self.netns:  # into the launch's namespace (unshare execs roslaunch in the same process)
                wait_netns(launch.pid)
                mon_cmd = ["nsenter", "--net=/proc/%d/ns/net" % launch.pid, "--"] + mon_cmd
            monitor = subprocess.Popen(mon_cmd, cwd=self.root, env=env, stdout=log, stderr=subprocess.STDOUT,
                                       start_new_session=True)
            hung = False
            self.current = (launch, monitor)  # stopped by stop_current() on SIGINT / SIGTERM
            label = "run %s: %s N=%s people %s%s" % (run["soak"].get("index"), run["soak"]["map"],
                                                     run["soak"]["trolleys"], run["soak"].get("people"),
                                                     (" fault " + run["soak"]["fault"]["name"]) if run["soak"].get("fault") else "")
            while True:
                if launch.poll() is not None:
                    break  # the recorder ended the launch (or something made it exit)
                if monitor.poll() is not None:
                    break  # the monitor ended the run (transport ended, stop held, no clock)
                if time.monotonic() - t0 > limit:
                    hung = True
                    break
                if progress is not None:
                    progress.show(label + " %.0f s" % (time.monotonic() - t0))
                time.sleep(0.5)
            wall = time.monotonic() - t0
            self.current = None
            kill_group(launch, float(rc["shutdown_wall_s"]))
            if monitor.poll() is None:
                try:
                    os.killpg(monitor.pid, signal.SIGTERM)
                    monitor.wait(10.0)
                except (OSError, subprocess.TimeoutExpired):
                    pass
            kill_group(monitor, 2.0)
        shutil.rmtree(os.path.join(log_dir, "home"), ignore_errors=True)
        metrics = read_json(os.path.join(run_dir, "metrics.json"))
        mon = read_json(monitor_json)
        runner = {"wall_s": round(wall, 1), "hung": hung, "limit_s": limit, "rc": launch.returncode,
                  "end": "hung" if hung else None}
        with open(os.path.join(run_dir, "runner.json"), "w") as f:
            json.dump(runner, f, indent=2, sort_keys=True)
        verdict = self.judge(run, metrics, mon, runner)
        self.save_verdict(run, run_dir, verdict)
        keep = rc.get("keep_logs", "failures")
        if keep == "none" or (keep == "failures" and verdict["ok"]):
            os.remove(log_path)
            shutil.rmtree(log_dir, ignore_errors=True)
        if verdict["ok"] and os.path.exists(os.path.join(run_dir, "series.json")):
            os.remove(os.path.join(run_dir, "series.json"))  # the bulky time series only of failures
        return verdict


    def stop_current(self):
        """Ends the run in progress (its launch's and monitor's process groups)."""
        cur, self.current = getattr(self, "current", None), None
        if cur:
            for proc in cur:
                kill_group(proc, 5.0)

    def judge(self, run, metrics, mon, runner):
        verdict = soak_summary.evaluate(run, metrics, mon, runner, self.cfg)
        if runner.get("hung"):
            verdict["end"] = "hung"
        return verdict

    def save_verdict(self, run, run_dir, verdict):
        name = run["scenario"]["name"]
        if not verdict["ok"]:
            yaml_path, _ = soak_scenario.save_run(run, os.path.join(self.out, "failures", name + ".yaml"))
            verdict["replay"] = os.path.relpath(yaml_path, self.root)
        with open(os.path.join(run_dir, "verdict.json"), "w") as f:
            json.dump(verdict, f, indent=2, sort_keys=True)

    def resummarize(self):
        """Judges every run under <out>/runs again from its files (after a change of the checks) and
        rewrites summary.json; the generator's rejection counts and the wall time are kept."""
        old = read_json(os.path.join(self.out, "summary.json")) or {}
        shutil.rmtree(os.path.join(self.out, "failures"), ignore_errors=True)
        verdicts = []
        for name in sorted(os.listdir(os.path.join(self.out, "runs"))):
            run_dir = os.path.join(self.out, "runs", name)
            run = soak_scenario.load_run(os.path.join(run_dir, "scenario.yaml"))
            runner = read_json(os.path.join(run_dir, "runner.json"))
            if runner is None:  # written by an older runner: the figures are in its verdict
                prev = read_json(os.path.join(run_dir, "verdict.json")) or {}
                runner = {"wall_s": prev.get("wall_s"), "hung": prev.get("end") == "hung", "limit_s": 0.0}
            verdict = self.judge(run, read_json(os.path.join(run_dir, "metrics.json")),
                                 read_json(os.path.join(run_dir, "monitor.json")), runner)
            self.save_verdict(run, run_dir, verdict)
            verdicts.append(verdict)
        summary = soak_summary.summarize(verdicts, old.get("master_seed"), old.get("rejected_before_running", {}),
                                         float(old.get("wall_time_s") or 0.0), self.cfg)
        summary["runs_requested"] = old.get("runs_requested", len(verdicts))
        with open(os.path.join(self.out, "summary.json"), "w") as f:
            json.dump(summary, f, indent=2, sort_keys=True)
        with open(os.path.join(self.out, "runs.json"), "w") as f:
            json.dump(verdicts, f, indent=1, sort_keys=True)
        return summary


def report(summary, out):
    brief = {k: summary[k] for k in ("runs", "goals_reachable", "goals_reached", "collisions_total", "detachments",
                                     "person_contacts", "runaways", "hung", "min_person_distance_m", "faults_injected",
                                     "faults_as_expected", "passed_runs", "wall_time_s")}
    print("soak: summary %s" % json.dumps(brief, sort_keys=True))
    print("soak: %s (%s)" % ("PASSED" if soak_summary.passed(summary) else "FAILED", os.path.join(out, "summary.json")))
    for f in summary["failed_runs"]:
        print("soak: failed run %s (%s): %s -> scripts/soak --replay %s" % (f["run"], f["map"], "; ".join(f["why"]),
                                                                             f["replay"]))
    return 0 if soak_summary.passed(summary) else 1


def campaign(runner, cfg, runs, seed, faults_share, first=0):
    out = runner.out
    os.makedirs(out, exist_ok=True)
    for sub in ("runs", "failures"):
        shutil.rmtree(os.path.join(out, sub), ignore_errors=True)
    t0 = time.monotonic()
    progress = Progress(runs)
    verdicts, generation = [], {"rejected_unreachable": 0, "rejected_no_pose": 0}
    stopped = []

    def on_term(*_):
        raise KeyboardInterrupt()
    signal.signal(signal.SIGTERM, on_term)
    maps_cache = {}
    summary = None
    for k in range(first, first + runs):
        if stopped:
            break
        run, stats = soak_scenario.generate(runner.root, cfg, seed, k, faults_share=faults_share, maps_cache=maps_cache)
        for key, n in stats.items():
            generation[key] = generation.get(key, 0) + n
        try:
            verdict = runner.run_one(run, progress)
        except KeyboardInterrupt:
            runner.stop_current()
            sys.stderr.write("\nsoak: interrupted during run %d; the summary holds the %d runs before it\n"
                             % (k, k - first))
            break
        verdicts.append(verdict)
        progress.finished(verdict)
        summary = soak_summary.summarize(verdicts, seed, generation, time.monotonic() - t0, cfg)
        summary["runs_requested"] = runs
        with open(os.path.join(out, "summary.json"), "w") as f:
            json.dump(summary, f, indent=2, sort_keys=True)
        with open(os.path.join(out, "runs.json"), "w") as f:
            json.dump(verdicts, f, indent=1, sort_keys=True)
    if progress.tty:
        sys.stderr.write("\n")
    if summary is None:
        summary = soak_summary.summarize([], seed, generation, time.monotonic() - t0, cfg)
    return summary


def main(argv=None):
    ap = argparse.ArgumentParser(prog="scripts/soak", description="Randomized soak and fault campaign (issue 17).")
    ap.add_argument("--runs", type=int, default=20, help="number of randomized runs")
    ap.add_argument("--seed", type=int, default=1, help="master seed (run k of seed S is always the same)")
    ap.add_argument("--first", type=int, default=0, help="index of the first run (continue a campaign in another "
                    "--out; merge the runs/ directories and --resummarize)")
    ap.add_argument("--out", default="results/soak", help="output directory")
    ap.add_argument("--replay", default=None, help="rerun one saved run (<out>/failures/<name>.yaml or .json, "
                                                  "or any config/scenarios/*.yaml)")
    ap.add_argument("--faults-share", type=float, default=None, help="share of runs with a fault (config: faults_share)")
    ap.add_argument("--jobs", type=int, default=1, help="parallel runs (only 1: the drivers' UDP ports are fixed)")
    ap.add_argument("--profile", default=None, help="named overrides of config/soak.yaml (profiles/...)")
    ap.add_argument("--config", default=None, help="default: <root>/config/soak.yaml")
    ap.add_argument("--root", default=os.getcwd(), help="the workspace (default: the current directory)")
    ap.add_argument("--dry-run", action="store_true", help="generate and save the scenarios, run nothing")
    ap.add_argument("--resummarize", action="store_true", help="judge the runs under --out again (after a change "
                                                               "of config/soak.yaml checks) and rewrite summary.json")
    a = ap.parse_args(argv)
    root = os.path.abspath(a.root)
    config_path = os.path.abspath(a.config or os.path.join(root, "config", "soak.yaml"))
    try:
        cfg = soak_scenario.load_config(config_path, a.profile)
    except (OSError, ValueError) as e:
        print("soak: %s" % e, file=sys.stderr)
        return 2
    if a.jobs != 1:
        print("soak: --jobs %d: only 1 is supported (runs one after the other: a run's pace and its NMPC budget "
              "assume the machine; without network namespaces, parallel runs would also share the drivers' fixed "
              "UDP ports 20001/20002/20011/20012)" % a.jobs, file=sys.stderr)
        return 2
    if a.runs < 1 and not a.replay:
        print("soak: --runs must be >= 1", file=sys.stderr)
        return 2
    if a.first < 0:
        print("soak: --first must be >= 0", file=sys.stderr)
        return 2
    if a.faults_share is not None and not 0.0 <= a.faults_share <= 1.0:
        print("soak: --faults-share must be in [0, 1]", file=sys.stderr)
        return 2
    out = os.path.abspath(os.path.join(root, a.out) if not os.path.isabs(a.out) else a.out)
    runner = Runner(root, cfg, config_path, a.profile, out)
    if a.replay:
        try:
            run = soak_scenario.load_run(a.replay)
        except (OSError, ValueError) as e:
            print("soak: --replay: %s" % e, file=sys.stderr)
            return 2
        runner.out = os.path.join(out, "replay")
        v = runner.run_one(run)
        print(json.dumps(v, indent=2, sort_keys=True))
        print("soak: replay of %s: %s" % (a.replay, "ok" if v["ok"] else "FAILED: " + "; ".join(v["failures"])))
        return 0 if v["ok"] else 1
    if a.dry_run:
        for k in range(a.first, a.first + a.runs):
            run, stats = soak_scenario.generate(root, cfg, a.seed, k, faults_share=a.faults_share)
            path, _ = soak_scenario.save_run(run, os.path.join(out, "generated", run["scenario"]["name"] + ".yaml"))
            s = run["soak"]
            print("%s: %s N=%d people %d fault %s rejected %s" % (path, s["map"], s["trolleys"], s["people"],
                                                                 (s["fault"] or {}).get("name"), stats))
        return 0
    if a.resummarize:
        if not os.path.isdir(os.path.join(out, "runs")):
            print("soak: --resummarize: no %s/runs" % out, file=sys.stderr)
            return 2
        return report(runner.resummarize(), out)
    return report(campaign(runner, cfg, a.runs, a.seed, a.faults_share, a.first), out)


if __name__ == "__main__":
    sys.exit(main())
