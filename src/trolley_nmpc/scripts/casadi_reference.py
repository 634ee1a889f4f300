#!/usr/bin/env python3
"""CasADi + IPOPT reference for the NMPC solve time (issue 20: "at least 4x faster than the same
formulation in CasADi + IPOPT tuned").

Solves exactly the problems of one `nmpc_bench` run: `nmpc_bench --dump-problems problems.jsonl` writes
every NmpcProblem the closed loop solved (data, warm/cold, the C++ solve time), and this script builds
the same transcription as NmpcTnlp (nmpc_problem.h: same variables in the same order, same cost, same
constraint rows and bounds) in CasADi with SX expressions (exact derivatives by AD), then solves the
problems in order with the same starts: cold solves from the same feed-forward guess
(NmpcSolver::coldStart), warm solves from the previous CasADi solution shifted by control_period / dt
stages (NmpcSolver::warmStart: inputs and multipliers interpolated, states rolled out, distance slacks
made consistent), and the same IPOPT options (tol, acceptable_*, warm_start_* pushes, warm mu_init).
Tuning tried here: mu_strategy adaptive (the issue's figure) and monotone (the C++ default); the
faster one is "tuned". Times: the wall time of the solver call (Python and CasADi overhead included)
and IPOPT's t_wall_total as CasADi reports it (solver only); the ratio uses the smaller.

Usage:
  rosrun trolley_nmpc nmpc_bench --dump-problems /tmp/problems.jsonl
  python3 casadi_reference.py /tmp/problems.jsonl [--repeat 3] [--mu adaptive|monotone|both] [--limit N]
Needs `pip install casadi` (the wheels bundle IPOPT with MUMPS).
"""

import argparse
import json
import os
import math
import statistics
import sys
import time

# One thread for MUMPS / BLAS inside the CasADi wheel (as libipopt here): threads only add
# synchronisation on a 2-core machine for a KKT system of ~500 rows.
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402


def layout(t, workspace):
    """Index helpers of nmpc_problem.h."""
    return dict(
        n=(13 if workspace else 12) * t,
        m=(17 if workspace else 11) * t - 4,
        ix=lambda k, j: (k - 1) * 6 + j,
        iu=lambda k, j: 6 * t + 4 * k + j,
        ie=lambda k, s: 10 * t + 2 * (k - 1) + s,
        is_=lambda k: 12 * t + k - 1,
    )


def bearing(x, dx, dy, theta):
    c, s = ca.cos(theta), ca.sin(theta)
    return ca.atan2(s * dx - c * dy, c * dx + s * dy)


def excess(phi, limit):
    return phi - ca.fmin(ca.fmax(phi, -limit), limit)


def build(prob, opts):
    """The NLP of NmpcTnlp with x0, refs, l and half-planes as parameters; weights as in the dump."""
    t = prob["horizon"]
    ws = prob["workspace"]
    L = layout(t, ws)
    w = dict(zip(prob["weight_names"].split(), prob["weights"]))
    dt = prob["dt"]
    z = ca.SX.sym("z", L["n"])
    x0 = ca.SX.sym("x0", 6)
    refs = ca.SX.sym("refs", 4 * t)
    lpar = ca.SX.sym("l")
    planes = ca.SX.sym("planes", 18 * t if ws else 0)
    params = ca.vertcat(x0, refs, lpar, planes)

    def state(k):
        return x0 if k == 0 else z[L["ix"](k, 0):L["ix"](k, 0) + 6]

    def inp(k):
        return z[L["iu"](k, 0):L["iu"](k, 0) + 4]

    f = 0
    for k in range(t):
        u = inp(k)
        f += w["r_v"] * (u[0] ** 2 + u[2] ** 2) + w["r_w"] * (u[1] ** 2 + u[3] ** 2)
        for r in range(2):
            e = ca.fmax(0, ca.fabs(u[2 * r + 1]) - w["turn_rate_static"] - w["turn_per_speed"] * u[2 * r])
            f += w["w_turn"] * e ** 2
    for k in range(1, t + 1):
        xk = state(k)
        wl = w["q_leader"] + (w["p_leader"] if k == t else 0.0)
        wf = w["q_follower"] + (w["p_follower"] if k == t else 0.0)
        rx = refs[4 * (k - 1):4 * k]
        f += wl * ((xk[0] - rx[0]) ** 2 + (xk[1] - rx[1]) ** 2) + wf * ((xk[3] - rx[2]) ** 2 + (xk[4] - rx[3]) ** 2)
        dx, dy = xk[0] - xk[3], xk[1] - xk[4]
        g = dx ** 2 + dy ** 2 - lpar ** 2
        phif = bearing(xk, dx, dy, xk[5])
        phil = bearing(xk, dx, dy, xk[2])
        eps = 0.5 * (z[L["ie"](k, 0)] + z[L["ie"](k, 1)])
        f += w["lambda_r"] * g ** 2 + w["lambda_phi"] * phif ** 2 + w["w_eps"] * eps ** 2
        f += w["w_bearing"] * (excess(phil, w["bearing_soft_limit"]) ** 2 + excess(phif, w["bearing_soft_limit"]) ** 2)
        if ws:
            f += w["w_workspace"] * z[L["is_"](k)] ** 2
    rows = [None] * L["m"]
    for k in range(t):
        xk, xn, u = state(k), state(k + 1), inp(k)
        step = ca.vertcat(u[0] * ca.cos(xk[2]), u[0] * ca.sin(xk[2]), u[1],
                          u[2] * ca.cos(xk[5]), u[2] * ca.sin(xk[5]), u[3])
        for j in range(6):
            rows[6 * k + j] = xn[j] - xk[j] - dt * step[j]
        if k >= 1:
            up = inp(k - 1)
            for j in range(4):
                rows[7 * t + 4 * (k - 1) + j] = u[j] - up[j]
    for k in range(1, t + 1):
        xk = state(k)
        r = ca.sqrt((xk[0] - xk[3]) ** 2 + (xk[1] - xk[4]) ** 2)
        rows[6 * t + k - 1] = r + 0.5 * (z[L["ie"](k, 0)] - z[L["ie"](k, 1)])
        if ws:
            pts = [(xk[0], xk[1]), (xk[3], xk[4]), (0.5 * (xk[0] + xk[3]), 0.5 * (xk[1] + xk[4]))]
            for j in range(6):
                h = planes[18 * (k - 1) + 3 * j:18 * (k - 1) + 3 * j + 3]
                rows[11 * t - 4 + 6 * (k - 1) + j] = h[0] * pts[j // 2][0] + h[1] * pts[j // 2][1] - z[L["is_"](k)]
    nlp = {"x": z, "p": params, "f": f, "g": ca.vertcat(*rows)}
    return ca.nlpsol("nmpc", "ipopt", nlp, opts), L


def bounds(prob, L):
    t = prob["horizon"]
    inf = ca.inf
    lbx, ubx = np.full(L["n"], -inf), np.full(L["n"], inf)
    for k in range(t):
        b = [prob["v_max_leader"][k], prob["w_max_leader"], prob["v_max_follower"][k], prob["w_max_follower"]]
        for j in range(4):
            lo = -min(b[j], prob["max_reverse_speed"]) if j in (0, 2) else -b[j]
            hi = b[j]
            if k == 0:
                lo = max(lo, prob["u_prev"][j] - prob["du_first"][j])
                hi = min(hi, prob["u_prev"][j] + prob["du_first"][j])
            lbx[L["iu"](k, j)], ubx[L["iu"](k, j)] = lo, hi
    for k in range(1, t + 1):
        lbx[L["ie"](k, 0)] = lbx[L["ie"](k, 1)] = 0.0
        if prob["workspace"]:
            lbx[L["is_"](k)] = 0.0
    lbg, ubg = np.zeros(L["m"]), np.zeros(L["m"])
    for k in range(1, t + 1):
        lbg[6 * t + k - 1] = ubg[6 * t + k - 1] = prob["l"]
    for k in range(1, t):
        for j in range(4):
            lbg[7 * t + 4 * (k - 1) + j], ubg[7 * t + 4 * (k - 1) + j] = -prob["du"][j], prob["du"][j]
    if prob["workspace"]:
        hp = prob["halfplanes"]
        for k in range(1, t + 1):
            for j in range(6):
                lbg[11 * t - 4 + 6 * (k - 1) + j] = -inf
                ubg[11 * t - 4 + 6 * (k - 1) + j] = hp[18 * (k - 1) + 3 * j + 2]
    return lbx, ubx, lbg, ubg


def predict(x, u, dt):
    return [x[0] + dt * u[0] * math.cos(x[2]), x[1] + dt * u[0] * math.sin(x[2]), x[2] + dt * u[1],
            x[3] + dt * u[2] * math.cos(x[5]), x[4] + dt * u[2] * math.sin(x[5]), x[5] + dt * u[3]]


def cold_start(prob, L):
    """NmpcSolver::coldStart: feed-forward inputs moving both robots like the references' stack."""
    t, dt = prob["horizon"], prob["dt"]
    z = np.zeros(L["n"])
    x = list(prob["x0"])
    axis = lambda xl, yl, xf, yf: math.atan2(yl - yf, xl - xf)
    mx, my, th = 0.5 * (x[0] + x[3]), 0.5 * (x[1] + x[4]), axis(x[0], x[1], x[3], x[4])
    u = list(prob["u_prev"])
    refs = prob["refs"]
    for k in range(t):
        xl, yl, xf, yf = refs[4 * k:4 * k + 4]
        rmx, rmy, rth = 0.5 * (xl + xf), 0.5 * (yl + yf), axis(xl, yl, xf, yf)
        v_ff = math.hypot(rmx - mx, rmy - my) / dt
        w_ff = math.remainder(rth - th, 2 * math.pi) / dt
        mx, my, th = rmx, rmy, rth
        du = prob["du_first"] if k == 0 else prob["du"]
        ff = [v_ff, w_ff, v_ff, w_ff]
        hi = [prob["v_max_leader"][k], prob["w_max_leader"], prob["v_max_follower"][k], prob["w_max_follower"]]
        for j in range(4):
            lo = -min(hi[j], prob["max_reverse_speed"]) if j in (0, 2) else -hi[j]
            u[j] = min(max(min(max(ff[j], u[j] - du[j]), u[j] + du[j]), lo), hi[j])
            z[L["iu"](k, j)] = u[j]
        x = predict(x, u, dt)
        for j in range(6):
            z[L["ix"](k + 1, j)] = x[j]
        e = math.hypot(x[0] - x[3], x[1] - x[4]) - prob["l"]
        z[L["ie"](k + 1, 0)], z[L["ie"](k + 1, 1)] = abs(e) - e, abs(e) + e
    return z


def warm_start(prob, L, prev, shift, lbx, ubx):
    """NmpcSolver::warmStart on CasADi's (x, lam_x = z_U - z_L, lam_g)."""
    t, dt = prob["horizon"], prob["dt"]
    a = min(max(shift, 0.0), float(t))
    px, plx, plg = prev

    def at(k, first, last, index, v):
        pos = min(k + a, float(last))
        k0 = max(first, int(math.floor(pos)))
        k1 = min(k0 + 1, last)
        f = pos - k0
        return (1 - f) * v[index(k0)] + f * v[index(k1)]

    z, lx, lg = np.zeros(L["n"]), np.zeros(L["n"]), np.zeros(L["m"])
    for k in range(t):
        for j in range(4):
            idx = lambda kk, j=j: L["iu"](kk, j)
            i = L["iu"](k, j)
            v = at(k, 0, t - 1, idx, px)
            z[i] = min(max(v, lbx[i]), ubx[i]) if lbx[i] <= ubx[i] else v
            lx[i] = at(k, 0, t - 1, idx, plx)
    x = list(prob["x0"])
    for k in range(1, t + 1):
        u = [z[L["iu"](k - 1, j)] for j in range(4)]
        x = predict(x, u, dt)
        for j in range(6):
            z[L["ix"](k, j)] = x[j]
        ea, eb = (lambda kk: L["ie"](kk, 0)), (lambda kk: L["ie"](kk, 1))
        e = math.hypot(x[0] - x[3], x[1] - x[4]) - prob["l"]
        eps = max(0.5 * (at(k, 1, t, ea, px) + at(k, 1, t, eb, px)), abs(e))
        z[ea(k)], z[eb(k)] = eps - e, eps + e
        lx[ea(k)], lx[eb(k)] = at(k, 1, t, ea, plx), at(k, 1, t, eb, plx)
        if prob["workspace"]:
            s = lambda kk: L["is_"](kk)
            z[s(k)], lx[s(k)] = at(k, 1, t, s, px), at(k, 1, t, s, plx)
    for k in range(t):
        for j in range(6):
            lg[6 * k + j] = at(k, 0, t - 1, lambda kk, j=j: 6 * kk + j, plg)
        if k >= 1:
            for j in range(4):
                lg[7 * t + 4 * (k - 1) + j] = at(k, 1, t - 1, lambda kk, j=j: 7 * t + 4 * (kk - 1) + j, plg)
    for k in range(1, t + 1):
        lg[6 * t + k - 1] = at(k, 1, t, lambda kk: 6 * t + kk - 1, plg)
        if prob["workspace"]:
            for j in range(6):
                lg[11 * t - 4 + 6 * (k - 1) + j] = at(k, 1, t, lambda kk, j=j: 11 * t - 4 + 6 * (kk - 1) + j, plg)
    return z, lx, lg


def ipopt_options(mu_strategy, warm):
    o = {"print_level": 0, "sb": "yes", "tol": 1e-4, "acceptable_tol": 1e-2, "acceptable_iter": 1,
         "acceptable_constr_viol_tol": 1e-4, "constr_viol_tol": 1e-6, "max_iter": 50, "linear_solver": "mumps",
         "hessian_approximation": "exact", "mu_strategy": mu_strategy, "mumps_permuting_scaling": 0,
         "mumps_scaling": 0, "min_refinement_steps": 0, "fixed_variable_treatment": "relax_bounds"}
    if warm:
        o.update({"warm_start_init_point": "yes", "mu_init": 3e-4})
        for name in ("warm_start_bound_push", "warm_start_bound_frac", "warm_start_slack_bound_push",
                     "warm_start_slack_bound_frac", "warm_start_mult_bound_push"):
            o[name] = 1e-6
    else:
        o["mu_init"] = 0.1
    return {"ipopt": o, "print_time": False, "record_time": True}


def run(problems, mu_strategy):
    first = problems[0]
    cold_solver, L = build(first, ipopt_options(mu_strategy, False))
    warm_solver, _ = build(first, ipopt_options(mu_strategy, True))
    wall, cpu, ipopt_ms, iters, failures, prev = [], [], [], [], 0, None
    cost_diff = []  # |f_casadi - f_cpp| / max(1, |f_cpp|) on the problems both solved
    for prob in problems:
        lbx, ubx, lbg, ubg = bounds(prob, L)
        p = np.concatenate([prob["x0"], prob["refs"], [prob["l"]],
                            np.array(prob["halfplanes"]).reshape(-1) if prob["workspace"] else []])
        warm = prob["warm_start"] and prev is not None
        if warm:
            z0, lx0, lg0 = warm_start(prob, L, prev, prob["shift"], lbx, ubx)
            args = dict(x0=z0, lam_x0=lx0, lam_g0=lg0)
            solver = warm_solver
        else:
            args = dict(x0=cold_start(prob, L))
            solver = cold_solver
        c0 = time.process_time()
        t0 = time.perf_counter()
        sol = solver(p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg, **args)
        t1 = time.perf_counter()
        c1 = time.process_time()
        st = solver.stats()
        ok = st["success"] or st["return_status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
        if warm:  # the C++ figure is dominated by warm solves as well; cold ones are reported apart
            wall.append(1e3 * (t1 - t0))
            cpu.append(1e3 * (c1 - c0))
            ipopt_ms.append(1e3 * st.get("t_wall_total", t1 - t0))
            iters.append(st["iter_count"])
        if ok and prob["success"]:
            cost_diff.append(abs(float(sol["f"]) - prob["cost"]) / max(1.0, abs(prob["cost"])))
        if ok:
            prev = (np.array(sol["x"]).ravel(), np.array(sol["lam_x"]).ravel(), np.array(sol["lam_g"]).ravel())
        else:
            failures += 1
    return wall, cpu, ipopt_ms, iters, failures, cost_diff


def pct(v, q):
    s = sorted(v)
    pos = q * (len(s) - 1)
    i = int(math.floor(pos))
    j = min(i + 1, len(s) - 1)
    return s[i] + (pos - i) * (s[j] - s[i])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("problems")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--mu", default="both", choices=["adaptive", "monotone", "both"])
    ap.add_argument("--limit", type=int, default=0, help="solve only the first N problems (profiling)")
    args = ap.parse_args()
    problems = [json.loads(line) for line in open(args.problems) if line.strip()]
    if args.limit > 0:
        problems = problems[:args.limit]
    cpp_warm = [p["solve_ms"] for p in problems if p["warm_start"]]
    out = {"casadi": ca.__version__, "solves": len(problems), "cpp_warm_median_ms": statistics.median(cpp_warm)}
    best = best_cpu = None
    cpp_cpu = [p["cpu_ms"] for p in problems if p["warm_start"] and "cpu_ms" in p]
    if cpp_cpu:
        out["cpp_warm_cpu_median_ms"] = statistics.median(cpp_cpu)
    for mu in (["adaptive", "monotone"] if args.mu == "both" else [args.mu]):
        for rep in range(args.repeat):
            wall, cpu, ipopt_ms, iters, failures, cost_diff = run(problems, mu)
            key = "%s_%d" % (mu, rep)
            res = {"wall_median_ms": statistics.median(wall), "wall_p99_ms": pct(wall, 0.99),
                   "cpu_median_ms": statistics.median(cpu),
                   "ipopt_median_ms": statistics.median(ipopt_ms), "ipopt_p99_ms": pct(ipopt_ms, 0.99),
                   "iters_median": statistics.median(iters), "iters_mean": statistics.mean(iters), "failures": failures,
                   "cost_rel_diff_median": statistics.median(cost_diff), "cost_rel_diff_max": max(cost_diff)}
            out[key] = res
            print(key, json.dumps(res), file=sys.stderr)
            m = min(res["wall_median_ms"], res["ipopt_median_ms"])
            best = m if best is None else min(best, m)
            best_cpu = res["cpu_median_ms"] if best_cpu is None else min(best_cpu, res["cpu_median_ms"])
    out["casadi_tuned_median_ms"] = best
    out["casadi_tuned_cpu_median_ms"] = best_cpu
    out["ratio_vs_cpp_dump_run"] = best / out["cpp_warm_median_ms"]
    if cpp_cpu:
        out["cpu_ratio_vs_cpp_dump_run"] = best_cpu / out["cpp_warm_cpu_median_ms"]
    print(json.dumps(out))


if __name__ == "__main__":
    main()
