#include "trolley_nmpc/nmpc_solver.h"

#include <IpSolveStatistics.hpp>

#include "trolley_nmpc/corridor.h"
#include "trolley_nmpc/linear_solver_stats.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <limits>
#include <cmath>

namespace trolley_nmpc
{
namespace
{
SolveObserver& solveObserver()
{
  static SolveObserver observer;
  return observer;
}

bool allFinite(const std::vector<double>& z)
{
  return std::all_of(z.begin(), z.end(), [](double v) { return std::isfinite(v); });
}
}  // namespace

std::string statusText(int s)
{
  switch (s)
  {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception:
      return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown:
      return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory:
      return "Insufficient_Memory";
    case Ipopt::Internal_Error:
      return "Internal_Error";
    default:
      return "Unknown_Status_" + std::to_string(s);
  }
}

State predict(const State& x, const Input& u, double dt)
{
  return { x[0] + dt * u[0] * std::cos(x[2]), x[1] + dt * u[0] * std::sin(x[2]), x[2] + dt * u[1],
           x[3] + dt * u[2] * std::cos(x[5]), x[4] + dt * u[2] * std::sin(x[5]), x[5] + dt * u[3] };
}

NmpcSolver::NmpcSolver(const NmpcParams& params) : app_(IpoptApplicationFactory()), tnlp_(new NmpcTnlp(problem_))
{
  applyHeapRetention();
  app_->Options()->SetIntegerValue("print_level", 0);
  app_->Options()->SetStringValue("sb", "yes");
  app_->Options()->SetStringValue("print_user_options", "no");
  app_->Options()->SetStringValue("hessian_approximation", "exact");
  app_->Options()->SetStringValue("linear_solver", "mumps");
  app_->Options()->SetStringValue("fixed_variable_treatment", "relax_bounds");
  // Small, well-scaled KKT systems (n = 220): MUMPS' MC64 permutation/scaling and the mandatory
  // iterative-refinement step cost more than they help (measured with nmpc_bench).
  app_->Options()->SetIntegerValue("mumps_permuting_scaling", 0);
  app_->Options()->SetIntegerValue("mumps_scaling", 0);
  app_->Options()->SetIntegerValue("min_refinement_steps", 0);
  // SCOTCH nested dissection: fewer, larger fronts than AMF (Ipopt's choice) on this KKT matrix, so
  // MUMPS' per-front overhead in every factorization and back-solve drops (-27 % instructions per
  // warm solve). Its analysis costs more, but the analysis is done once (linear_solver_stats.h).
  app_->Options()->SetIntegerValue("mumps_pivot_order", 3);
  // Warm starts: keep the shifted iterate (only used with warm_start_init_point yes).
  for (const char* name : { "warm_start_bound_push", "warm_start_bound_frac", "warm_start_slack_bound_push",
                            "warm_start_slack_bound_frac", "warm_start_mult_bound_push" })
    app_->Options()->SetNumericValue(name, 1e-6);
  app_->Initialize("");  // no options file
  configure(params);
}

void NmpcSolver::configure(const NmpcParams& params)
{
  app_->Options()->SetNumericValue("tol", params.tol);
  app_->Options()->SetNumericValue("acceptable_tol", params.acceptable_tol);
  app_->Options()->SetIntegerValue("acceptable_iter", params.acceptable_iter);
  app_->Options()->SetNumericValue("acceptable_constr_viol_tol", params.acceptable_constr_viol_tol);
  app_->Options()->SetNumericValue("constr_viol_tol", 1e-6);
  max_iter_ = params.max_iter;
  rti_iterations_ = params.real_time_iterations;
  rti_max_violation_ = params.real_time_max_violation;
  rti_recovery_ = params.real_time_recovery;
  // Ipopt 3.11 does not reset its max_cpu_time clock in ReOptimizeTNLP (every later solve would stop
  // at iteration 0), so the time bound is enforced by the TNLP's intermediate_callback instead. Ipopt's
  // CPU clock is the steady clock in this process (linear_solver_stats.h, setIpoptCpuClock), so the
  // limit must never be reached however long the process runs.
  app_->Options()->SetNumericValue("max_cpu_time", 1e20);
  time_budget_ = params.max_cpu_time;
  cold_budget_ = std::max(params.cold_start_time, params.max_cpu_time);
  mu_strategy_ = params.mu_strategy;
  warm_start_enabled_ = params.warm_start;
  warm_mu_init_ = params.warm_start_mu_init;
}

bool NmpcSolver::setOption(const std::string& name, const std::string& value)
{
  return app_->Options()->SetStringValue(name, value);
}
bool NmpcSolver::setOption(const std::string& name, double value)
{
  return app_->Options()->SetNumericValue(name, value);
}
bool NmpcSolver::setOption(const std::string& name, int value)
{
  return app_->Options()->SetIntegerValue(name, value);
}

void NmpcSolver::reset()
{
  have_previous_ = false;
  pending_shift_ = 0.0;
  tnlp_->clearSolution();
}

namespace
{
/// The workspace slack s_k that makes stage k's corridor rows hold at state x (their largest violation,
/// 0 when none): the rows are a . p - s_k <= b for the leader, the follower and the stack midpoint.
double corridorSlack(const NmpcProblem& p, int k, const State& x)
{
  const double pts[3][2] = { { x[0], x[1] }, { x[3], x[4] }, { 0.5 * (x[0] + x[3]), 0.5 * (x[1] + x[4]) } };
  double s = 0.0;
  for (int j = 0; j < 6; ++j)
  {
    const HalfPlane& h = p.halfplanes[k - 1][j];
    if (h.b < kUnbounded)
      s = std::max(s, h.ax * pts[j / 2][0] + h.ay * pts[j / 2][1] - h.b);
  }
  return s;
}
}  // namespace

void NmpcSolver::coldStart(const NmpcProblem& p, std::vector<double>& z) const
{
  z.assign(static_cast<std::size_t>(p.numVariables()), 0.0);
  State x = p.x0;
  // Feed-forward guess: both robots move like the references' stack (midpoint speed, axis turn rate),
  // within the bounds and the rate limits from the last command. From rest, a guess of zero inputs
  // lets the solver settle on turning the robots in place under the stack; this one starts it on
  // the assembly driving along the path.
  auto axis = [](double xl, double yl, double xf, double yf) { return std::atan2(yl - yf, xl - xf); };
  double mx = 0.5 * (x[0] + x[3]), my = 0.5 * (x[1] + x[4]), th = axis(x[0], x[1], x[3], x[4]);
  Input u = p.u_prev;
  for (int k = 0; k < p.horizon; ++k)
  {
    const StageReference& r = p.refs[k];
    const double rmx = 0.5 * (r.xL + r.xF), rmy = 0.5 * (r.yL + r.yF), rth = axis(r.xL, r.yL, r.xF, r.yF);
    const double v_ff = std::hypot(rmx - mx, rmy - my) / p.dt;
    const double w_ff = std::remainder(rth - th, 2.0 * M_PI) / p.dt;
    mx = rmx;
    my = rmy;
    th = rth;
    const Input& du = k == 0 ? p.du_first : p.du;
    const double ff[4] = { v_ff, w_ff, v_ff, w_ff };
    const double hi[4] = { p.v_max_leader[k], p.w_max_leader, p.v_max_follower[k], p.w_max_follower };
    for (int j = 0; j < 4; ++j)
    {
      const double lo = (j == 0 || j == 2) ? -std::min(hi[j], p.max_reverse_speed) : -hi[j];
      u[j] = std::clamp(std::clamp(ff[j], u[j] - du[j], u[j] + du[j]), lo, hi[j]);
    }
    for (int j = 0; j < 4; ++j)
      z[p.iu(k, j)] = u[j];
    x = predict(x, u, p.dt);
    for (int j = 0; j < 6; ++j)
      z[p.ix(k + 1, j)] = x[j];
    // eps = |r - l|: a = eps - (r - l), b = eps + (r - l) (one of them 0).
    const double e = std::hypot(x[0] - x[3], x[1] - x[4]) - p.l;
    z[p.ie(k + 1, 0)] = std::abs(e) - e;
    z[p.ie(k + 1, 1)] = std::abs(e) + e;
    // The corridor slack of the guess: its rows hold at the start. With 0 (as before), a guess that
    // swings a body past a wall of the corridor started Ipopt 0.9 m infeasible, and from there it crept
    // (step sizes 1e-2) to max_iter in every cycle: the soak's soak_1_002 (10 trolleys, narrow space, a
    // 0.45 m forward nudge before a cusp) never moved.
    if (p.workspace)
      z[p.is(k + 1)] = corridorSlack(p, k + 1, x);
  }
}

void NmpcSolver::warmStart(const NmpcProblem& p, double shift)
{
  const TnlpSolution& prev = previous_;
  const int t = p.horizon;
  const double a = std::clamp(shift, 0.0, static_cast<double>(t));
  // Value of a stage-indexed quantity at stage k + a (linear between stages, held past `last`).
  auto at = [a](int k, int first, int last, auto index, const std::vector<double>& v) {
    const double pos = std::min(k + a, static_cast<double>(last));
    const int k0 = std::max(first, static_cast<int>(std::floor(pos)));
    const int k1 = std::min(k0 + 1, last);
    const double f = pos - k0;
    return (1.0 - f) * v[index(k0)] + f * v[index(k1)];
  };
  std::vector<double> z(prev.x.size()), zl(prev.z_l.size()), zu(prev.z_u.size()), lam(prev.lambda.size());
  // Inputs and their bound multipliers: shifted; states: rolled out from the new x_0.
  for (int k = 0; k < t; ++k)
    for (int j = 0; j < 4; ++j)
    {
      auto idx = [&p, j](int kk) { return p.iu(kk, j); };
      const int i = p.iu(k, j);
      const double lim = j == 0   ? p.v_max_leader[k]
                         : j == 1 ? p.w_max_leader
                         : j == 2 ? p.v_max_follower[k]
                                  : p.w_max_follower;
      double lo = -lim, hi = lim;
      if (k == 0)  // the first step's box from the last applied command (merged into u_0's bounds)
      {
        lo = std::max(lo, p.u_prev[j] - p.du_first[j]);
        hi = std::min(hi, p.u_prev[j] + p.du_first[j]);
      }
      z[i] = lo <= hi ? std::clamp(at(k, 0, t - 1, idx, prev.x), lo, hi) : at(k, 0, t - 1, idx, prev.x);
      zl[i] = at(k, 0, t - 1, idx, prev.z_l);
      zu[i] = at(k, 0, t - 1, idx, prev.z_u);
    }
  State x = p.x0;
  for (int k = 1; k <= t; ++k)
  {
    const Input u{ z[p.iu(k - 1, 0)], z[p.iu(k - 1, 1)], z[p.iu(k - 1, 2)], z[p.iu(k - 1, 3)] };
    x = predict(x, u, p.dt);
    for (int j = 0; j < 6; ++j)
    {
      z[p.ix(k, j)] = x[j];
      zl[p.ix(k, j)] = zu[p.ix(k, j)] = 0.0;
    }
    // Distance slack: eps shifted, at least |r - l| of the rolled-out states, split so that the distance
    // row holds at the start (a = eps - (r - l), b = eps + (r - l)); bound multipliers shifted.
    auto ea = [&p](int kk) { return p.ie(kk, 0); };
    auto eb = [&p](int kk) { return p.ie(kk, 1); };
    const double e = std::hypot(x[0] - x[3], x[1] - x[4]) - p.l;
    const double eps = std::max(0.5 * (at(k, 1, t, ea, prev.x) + at(k, 1, t, eb, prev.x)), std::abs(e));
    z[p.ie(k, 0)] = eps - e;
    z[p.ie(k, 1)] = eps + e;
    zl[p.ie(k, 0)] = at(k, 1, t, ea, prev.z_l);
    zl[p.ie(k, 1)] = at(k, 1, t, eb, prev.z_l);
    zu[p.ie(k, 0)] = zu[p.ie(k, 1)] = 0.0;
    if (p.workspace)
    {
      auto is = [&p](int kk) { return p.is(kk); };
      z[p.is(k)] = std::max(at(k, 1, t, is, prev.x), corridorSlack(p, k, x));  // rows hold at the start
      zl[p.is(k)] = at(k, 1, t, is, prev.z_l);
      zu[p.is(k)] = 0.0;
    }
  }
  // Constraint multipliers, per stage block.
  for (int k = 0; k < t; ++k)
  {
    for (int j = 0; j < 6; ++j)
      lam[p.cDyn(k, j)] = at(
          k, 0, t - 1, [&p, j](int kk) { return p.cDyn(kk, j); }, prev.lambda);
    if (k >= 1)
      for (int j = 0; j < 4; ++j)
        lam[p.cRate(k, j)] = at(
            k, 1, t - 1, [&p, j](int kk) { return p.cRate(kk, j); }, prev.lambda);
  }
  for (int k = 1; k <= t; ++k)
  {
    lam[p.cDist(k)] = at(
        k, 1, t, [&p](int kk) { return p.cDist(kk); }, prev.lambda);
    if (p.workspace)
      for (int j = 0; j < 6; ++j)
        lam[p.cWork(k, j)] = at(
            k, 1, t, [&p, j](int kk) { return p.cWork(kk, j); }, prev.lambda);
  }
  tnlp_->setStart(std::move(z), std::move(zl), std::move(zu), std::move(lam), true);
}

double NmpcSolver::constraintViolation(const std::vector<double>& z)
{
  const int n = problem_.numVariables(), m = problem_.numConstraints();
  std::vector<double> xl(n), xu(n), gl(m), gu(m), g(m);
  if (!tnlp_->get_bounds_info(n, xl.data(), xu.data(), m, gl.data(), gu.data()) ||
      !tnlp_->eval_g(n, z.data(), true, m, g.data()))
    return std::numeric_limits<double>::infinity();
  double v = 0.0;
  for (int i = 0; i < n; ++i)
    v = std::max({ v, xl[i] - z[i], z[i] - xu[i] });
  for (int j = 0; j < m; ++j)
    v = std::max({ v, gl[j] - g[j], g[j] - gu[j] });
  return v;
}

std::string NmpcSolver::inconsistentBounds()
{
  const int n = problem_.numVariables(), m = problem_.numConstraints();
  std::vector<double>&xl = bounds_x_l_, &xu = bounds_x_u_, &gl = bounds_g_l_, &gu = bounds_g_u_;
  xl.resize(n);
  xu.resize(n);
  gl.resize(m);
  gu.resize(m);
  if (!tnlp_->get_bounds_info(n, xl.data(), xu.data(), m, gl.data(), gu.data()))
    return "sizes";
  char buf[96];
  for (int i = 0; i < n; ++i)
    if (!(xl[i] <= xu[i]))
    {
      std::snprintf(buf, sizeof(buf), "variable %d: lower %g > upper %g", i, xl[i], xu[i]);
      return buf;
    }
  for (int j = 0; j < m; ++j)
    if (!(gl[j] <= gu[j]))
    {
      std::snprintf(buf, sizeof(buf), "constraint %d: lower %g > upper %g", j, gl[j], gu[j]);
      return buf;
    }
  return std::string();
}

Ipopt::ApplicationReturnStatus NmpcSolver::runIpopt(double budget_s, bool reoptimize, SolveResult& result)
{
  // Times, iterations and CPU accumulate over the calls of one solve (the recovery is a second call).
  tnlp_->clearSolution();
  tnlp_->startClock(budget_s);
  const LinearSolverCounters l0 = linearSolverCounters();
  const std::clock_t c0 = std::clock();
  const auto t0 = std::chrono::steady_clock::now();
  const Ipopt::ApplicationReturnStatus status = reoptimize ? app_->ReOptimizeTNLP(tnlp_) : app_->OptimizeTNLP(tnlp_);
  result.solve_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  result.cpu_ms += 1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const LinearSolverCounters l1 = linearSolverCounters();
  result.kkt_factorizations += static_cast<int>(l1.factorizations - l0.factorizations);
  result.symbolic_analyses += static_cast<int>(l1.analyses - l0.analyses);
  if (Ipopt::IsValid(app_->Statistics()))
    result.iterations += app_->Statistics()->IterationCount();
  result.status = static_cast<int>(status);
  result.status_text = statusText(result.status);
  if (tnlp_->timedOut())
    result.status_text = "time budget exceeded (" + result.status_text + ")";
  return status;
}

void setSolveObserver(SolveObserver observer)
{
  solveObserver() = std::move(observer);
}

SolveResult NmpcSolver::solve(const NmpcProblem& problem, double shift)
{
  SolveResult result = solveOnce(problem, shift);
  if (solveObserver())
    solveObserver()(problem, result);
  return result;
}

SolveResult NmpcSolver::solveOnce(const NmpcProblem& problem, double shift)
{
  SolveResult result;
  if (!problem.consistent())
  {
    result.status = Ipopt::Invalid_Problem_Definition;
    result.status_text = "problem data inconsistent or not finite";
    return result;
  }
  problem_ = problem;
  const int n = problem_.numVariables(), m = problem_.numConstraints();
  const std::string bad_bounds = inconsistentBounds();
  if (!bad_bounds.empty())
  {
    // Never handed to Ipopt: 3.11's TNLPAdapter throws on them and then crashes in FinalizeSolution.
    result.status = Ipopt::Invalid_Problem_Definition;
    result.status_text = "problem bounds inconsistent: " + bad_bounds;
    return result;
  }
  const bool same_structure = optimized_once_ && n == structure_n_ && m == structure_m_;
  // After a failed solve the last good solution is shifted further (by the cycles since it).
  pending_shift_ += shift;
  const bool warm = warm_start_enabled_ && same_structure && have_previous_ &&
                    previous_.x.size() == static_cast<std::size_t>(n) && pending_shift_ < problem_.horizon;
  result.warm_start = warm;
  if (warm)
    warmStart(problem_, pending_shift_);
  else
  {
    std::vector<double> z;
    coldStart(problem_, z);
    tnlp_->setStart(std::move(z), {}, {}, {}, false);
  }
  app_->Options()->SetStringValue("warm_start_init_point", warm ? "yes" : "no");
  // The barrier update strategy is part of the algorithm Ipopt 3.11 builds in the first
  // OptimizeTNLP; ReOptimizeTNLP keeps it whatever mu_strategy says later, so cold and warm starts
  // share it. Monotone: one KKT back-solve per iteration (adaptive: the quality-function oracle
  // solves for an affine and a centering direction, two back-solves per iteration).
  app_->Options()->SetStringValue("mu_strategy", mu_strategy_);
  app_->Options()->SetNumericValue("mu_init", warm ? warm_mu_init_ : 0.1);
  // Real-time iteration: warm-started solves stop after `real_time_iterations` iterations.
  const bool rti = warm && rti_iterations_ > 0;
  app_->Options()->SetIntegerValue("max_iter", rti ? rti_iterations_ : max_iter_);

  Ipopt::ApplicationReturnStatus status = runIpopt(warm ? time_budget_ : cold_budget_, same_structure, result);
  optimized_once_ = true;
  structure_n_ = n;
  structure_m_ = m;
  bool converged = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  bool truncated = false;  // a real-time iterate was not applied
  if (rti && status == Ipopt::Maximum_Iterations_Exceeded && tnlp_->solution().available)
  {
    truncated = true;
    // A truncated iterate is used when it satisfies every constraint to rti_max_violation.
    converged = constraintViolation(tnlp_->solution().x) <= rti_max_violation_;
    const double left_s = time_budget_ - 1e-3 * result.solve_ms;
    if (!converged && rti_recovery_ && left_s > 0.0 && allFinite(tnlp_->solution().x))
    {
      // Recovery: iterate on from the iterate (inputs kept, states rolled out from x_0) to
      // convergence, within what is left of this cycle's budget. Not converged within it: a
      // failure (the previous plan is applied) and the iterate is the next start (below); an
      // iterate cut mid-way is not applied: far from the optimum it can command a hard turn.
      previous_ = tnlp_->solution();
      have_previous_ = true;
      pending_shift_ = 0.0;
      warmStart(problem_, 0.0);
      app_->Options()->SetIntegerValue("max_iter", max_iter_);
      status = runIpopt(left_s, true, result);
      converged = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
      result.status_text = "real-time iterate infeasible, recovered: " + result.status_text;
    }
    else
      result.status_text = converged ? "Real_Time_Iterate" : result.status_text + " (iterate infeasible)";
  }
  const TnlpSolution& sol = tnlp_->solution();
  if (truncated && !converged && sol.available && allFinite(sol.x))
  {
    // Not applied, but the next cycle continues the iterations from it (as real-time iteration
    // schemes do) instead of restarting from the older solution, which would not get closer.
    have_previous_ = true;
    previous_ = sol;
    pending_shift_ = 0.0;
  }
  if (!sol.available || !converged)
    return result;  // keep the last good solution for the next warm start
  const std::vector<double>& z = sol.x;
  if (!allFinite(z))
  {
    result.status_text += " (non-finite solution)";
    return result;
  }
  const NmpcProblem& p = problem_;
  result.success = true;
  result.cost = sol.objective;
  result.states.push_back(p.x0);
  for (int k = 0; k < p.horizon; ++k)
  {
    result.inputs.push_back({ z[p.iu(k, 0)], z[p.iu(k, 1)], z[p.iu(k, 2)], z[p.iu(k, 3)] });
    State x;
    for (int j = 0; j < 6; ++j)
      x[j] = z[p.ix(k + 1, j)];
    result.states.push_back(x);
    result.max_slack = std::max(result.max_slack, p.eps(z.data(), k + 1));
    if (p.workspace)
      result.max_slack = std::max(result.max_slack, z[p.is(k + 1)]);
  }
  have_previous_ = true;
  previous_ = sol;
  pending_shift_ = 0.0;
  return result;
}

}  // namespace trolley_nmpc
