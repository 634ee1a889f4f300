/// nmpc_bench: the closed loop of the tracking experiment (perfect-unicycle plant, no ROS).
/// Usage: nmpc_bench [--trolleys N] [--horizon T] [--mu-strategy adaptive|monotone] [--max-cpu-time s]
///        [--warm-mu-init m] [--real-time-iterations k] [--acceptable-iter k] [--acceptable-tol t]
///        [--max-time s] [--no-warm-start] [--no-analysis-cache] [--no-heap-retention] [--no-share-pass] [--load [N]]
///        [--people N] [--repetitions N] [--ipopt name value]...
/// Runs the closed loop (1) as measured (no timer around the linear solver), --repetitions times (default
/// 5; the loop is deterministic, its solve times are pooled), (2) again with every MUMPS call timed, for
/// the share of the solve time spent in MUMPS (skipped by --no-share-pass), (3) with --load, the
/// repetitions once more beside N busy child processes (default 1; each spins on a core).
/// Why repetitions: this machine's speed moves by up to 1.5x within a minute (the same binary gave a
/// median of 1.30 and 0.87 ms in consecutive single runs); pooled over 5 runs a slow spell of a few
/// seconds weighs a fifth, and the JSON names the slowest and fastest repetition's median. One more
/// closed loop before them is not measured (warm-up).
/// --people N: N people beside the path (2.0-2.2 m from it, --people-offset, alternately left and right, pacing +-0.5 m
/// along it), predicted by the NMPC as soft constraints (people.h).
/// Prints a summary and, as its last line, one JSON object.

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "trolley_nmpc/closed_loop.h"
#include "trolley_nmpc/linear_solver_stats.h"

namespace
{
double percentile(std::vector<double> v, double q)
{
  if (v.empty())
    return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - i) * (v[j] - v[i]);
}

void meanStd(const std::vector<double>& v, double& mean, double& sd)
{
  mean = v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  double acc = 0.0;
  for (double e : v)
    acc += (e - mean) * (e - mean);
  sd = v.size() > 1 ? std::sqrt(acc / (v.size() - 1)) : 0.0;
}

/// Busy child processes (the competing load of --load); killed by the destructor.
class BusyProcesses
{
public:
  explicit BusyProcesses(int count)
  {
    for (int i = 0; i < count; ++i)
    {
      const pid_t pid = fork();
      if (pid == 0)
      {
        // Dies with the benchmark even if it ends without running the destructor (abort, signal).
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        if (getppid() == 1)
          _exit(0);
        volatile unsigned long spin = 0;
        for (;;)
          spin = spin + 1;
      }
      if (pid > 0)
        pids_.push_back(pid);
      else
        std::fprintf(stderr, "nmpc_bench: fork failed, %zu of %d busy processes\n", pids_.size(), count);
    }
  }
  ~BusyProcesses()
  {
    for (pid_t pid : pids_)
    {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
  BusyProcesses(const BusyProcesses&) = delete;
  BusyProcesses& operator=(const BusyProcesses&) = delete;
  int count() const { return static_cast<int>(pids_.size()); }

private:
  std::vector<pid_t> pids_;
};

void writeArray(std::FILE* f, const char* name, const double* v, std::size_t n, bool comma = true)
{
  std::fprintf(f, "\"%s\": [", name);
  for (std::size_t i = 0; i < n; ++i)
    std::fprintf(f, "%s%.17g", i ? ", " : "", v[i]);
  std::fprintf(f, "]%s", comma ? ", " : "");
}

/// One JSON line per solve: the problem data (scripts/casadi_reference.py solves the same problems) and
/// this solve's figures.
void dumpProblem(std::FILE* f, const trolley_nmpc::NmpcProblem& p, const trolley_nmpc::SolveResult& r, double shift)
{
  const trolley_nmpc::Weights& w = p.weights;
  std::fprintf(f, "{\"horizon\": %d, \"dt\": %.17g, \"l\": %.17g, \"shift\": %.17g, ", p.horizon, p.dt, p.l, shift);
  writeArray(f, "x0", p.x0.data(), 6);
  writeArray(f, "u_prev", p.u_prev.data(), 4);
  writeArray(f, "v_max_leader", p.v_max_leader.data(), p.v_max_leader.size());
  writeArray(f, "v_max_follower", p.v_max_follower.data(), p.v_max_follower.size());
  std::fprintf(f, "\"max_reverse_speed\": %.17g, \"w_max_leader\": %.17g, \"w_max_follower\": %.17g, ",
               p.max_reverse_speed, p.w_max_leader, p.w_max_follower);
  writeArray(f, "du_first", p.du_first.data(), 4);
  writeArray(f, "du", p.du.data(), 4);
  const double weights[] = { w.p_leader, w.p_follower,       w.q_leader,      w.q_follower,
                             w.lambda_r, w.lambda_phi,       w.r_v,           w.r_w,
                             w.w_eps,    w.w_workspace,      w.w_bearing,     w.bearing_soft_limit,
                             w.w_turn,   w.turn_rate_static, w.turn_per_speed };
  std::fprintf(f, "\"weight_names\": \"p_leader p_follower q_leader q_follower lambda_r lambda_phi r_v r_w w_eps "
                  "w_workspace w_bearing bearing_soft_limit w_turn turn_rate_static turn_per_speed\", ");
  writeArray(f, "weights", weights, sizeof weights / sizeof weights[0]);
  std::vector<double> refs;
  for (const trolley_nmpc::StageReference& s : p.refs)
    refs.insert(refs.end(), { s.xL, s.yL, s.xF, s.yF });
  writeArray(f, "refs", refs.data(), refs.size());
  std::vector<double> planes;
  if (p.workspace)
    for (const auto& stage : p.halfplanes)
      for (const trolley_nmpc::HalfPlane& h : stage)
        planes.insert(planes.end(), { h.ax, h.ay, h.b });
  std::fprintf(f, "\"workspace\": %s, ", p.workspace ? "true" : "false");
  writeArray(f, "halfplanes", planes.data(), planes.size());
  std::fprintf(f,
               "\"warm_start\": %s, \"success\": %s, \"status\": \"%s\", \"iterations\": %d, \"solve_ms\": %.4f, "
               "\"cpu_ms\": %.4f, \"cost\": %.17g}\n",
               r.warm_start ? "true" : "false", r.success ? "true" : "false", r.status_text.c_str(), r.iterations,
               r.solve_ms, r.cpu_ms, r.cost);
}

/// N people spread along the first 85 % of the path, offset + 0-0.2 m to its side (alternately left and right), each pacing
/// +-0.5 m along the path's tangent (velocity reported: the prediction is not trivial).
std::function<std::vector<trolley_nmpc::PersonPrediction>(double)> benchPeople(
    const std::vector<trolley_nmpc::Pose2>& path, int n, double offset)
{
  const trolley_nmpc::ReferencePath rp(path);
  std::vector<trolley_nmpc::PathSample> base;
  for (int i = 0; i < n; ++i)
    base.push_back(rp.sample((i + 0.5) / n * 0.85 * rp.length()));  // none beside the goal (README)
  return [base, offset](double t) {
    std::vector<trolley_nmpc::PersonPrediction> people;
    for (std::size_t i = 0; i < base.size(); ++i)
    {
      const trolley_nmpc::PathSample& q = base[i];
      const double side = i % 2 == 0 ? 1.0 : -1.0, off = side * (offset + 0.1 * (i % 3));
      const double c = std::cos(q.theta), s = std::sin(q.theta);
      const double phase = 0.4 * t + static_cast<double>(i);
      const double along = 0.5 * std::sin(phase), speed = 0.2 * std::cos(phase);
      trolley_nmpc::PersonPrediction p;
      p.x = q.x - off * s + along * c;
      p.y = q.y + off * c + along * s;
      p.vx = speed * c;
      p.vy = speed * s;
      people.push_back(p);
    }
    return people;
  };
}

/// Solve and CPU times pooled over repetitions of the closed loop, and each repetition's median.
struct Timings
{
  std::vector<double> solve_ms, cpu_ms, medians;
  int failures{ 0 };
  void add(const trolley_nmpc::ClosedLoopResult& loop)
  {
    solve_ms.insert(solve_ms.end(), loop.solve_ms.begin(), loop.solve_ms.end());
    cpu_ms.insert(cpu_ms.end(), loop.cpu_ms.begin(), loop.cpu_ms.end());
    medians.push_back(percentile(loop.solve_ms, 0.5));
    failures += loop.failures;
  }
  double minMedian() const { return medians.empty() ? -1.0 : *std::min_element(medians.begin(), medians.end()); }
  double maxMedian() const { return medians.empty() ? -1.0 : *std::max_element(medians.begin(), medians.end()); }
};

/// One closed-loop run and the linear solver's counters over it.
struct Pass
{
  trolley_nmpc::ClosedLoopResult loop;
  trolley_nmpc::LinearSolverCounters mumps;  ///< difference over the run
};

Pass runPass(const trolley_nmpc::ClosedLoopConfig& cfg, bool timing)
{
  trolley_nmpc::setLinearSolverTiming(timing);
  const trolley_nmpc::LinearSolverCounters c0 = trolley_nmpc::linearSolverCounters();
  Pass p;
  p.loop = runClosedLoop(cfg, trolley_nmpc::assemblyAt(cfg.path.front(), cfg.assembly.stackLength()));
  const trolley_nmpc::LinearSolverCounters c1 = trolley_nmpc::linearSolverCounters();
  trolley_nmpc::setLinearSolverTiming(false);
  p.mumps.calls = c1.calls - c0.calls;
  p.mumps.analyses = c1.analyses - c0.analyses;
  p.mumps.analyses_reused = c1.analyses_reused - c0.analyses_reused;
  p.mumps.factorizations = c1.factorizations - c0.factorizations;
  p.mumps.solves = c1.solves - c0.solves;
  p.mumps.seconds = c1.seconds - c0.seconds;
  return p;
}
}  // namespace

int main(int argc, char** argv)
{
  trolley_nmpc::ClosedLoopConfig cfg;
  bool share_pass = true;
  int load = 0;
  std::string dump_path;
  int people = 0;
  double people_offset = 2.0;
  int repetitions = 5;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--load")
    {
      load = 1;
      if (i + 1 < argc && argv[i + 1][0] != '-')
        load = std::max(1, std::atoi(argv[++i]));
      continue;
    }
    if (a == "--dump-problems" && i + 1 < argc)
    {
      dump_path = argv[++i];
      continue;
    }
    if (a == "--no-share-pass")
    {
      share_pass = false;
      continue;
    }
    auto next = [&]() -> std::string {
      if (i + 1 >= argc)
      {
        std::fprintf(stderr, "nmpc_bench: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--trolleys")
      cfg.assembly.trolley_count = std::atoi(next().c_str());
    else if (a == "--horizon")
      cfg.params.horizon = std::atoi(next().c_str());
    else if (a == "--mu-strategy")
      cfg.params.mu_strategy = next();
    else if (a == "--max-cpu-time")
      cfg.params.max_cpu_time = std::atof(next().c_str());
    else if (a == "--ipopt")
    {
      const std::string name = next();
      cfg.ipopt_options.emplace_back(name, next());
    }
    else if (a == "--warm-mu-init")
      cfg.params.warm_start_mu_init = std::atof(next().c_str());
    else if (a == "--w-eps")
      cfg.params.w_eps = std::atof(next().c_str());
    else if (a == "--lambda-r")
      cfg.params.lambda_r = std::atof(next().c_str());
    else if (a == "--real-time-iterations")
      cfg.params.real_time_iterations = std::atoi(next().c_str());
    else if (a == "--max-time")
      cfg.max_time = std::atof(next().c_str());  // profiling (callgrind): a shorter run
    else if (a == "--acceptable-iter")
      cfg.params.acceptable_iter = std::atoi(next().c_str());
    else if (a == "--acceptable-tol")
      cfg.params.acceptable_tol = std::atof(next().c_str());
    else if (a == "--ipopt-getrusage")
      trolley_nmpc::setIpoptCpuClock(true);
    else if (a == "--band-ordering")
      trolley_nmpc::setBandOrdering(true);
    else if (a == "--no-analysis-cache")
      trolley_nmpc::setAnalysisCache(false);
    else if (a == "--no-heap-retention")
      trolley_nmpc::setHeapRetention(false);
    else if (a == "--no-warm-start")
      cfg.params.warm_start = false;
    else if (a == "--people")
      people = std::max(0, std::atoi(next().c_str()));
    else if (a == "--repetitions")
      repetitions = std::max(1, std::atoi(next().c_str()));
    else if (a == "--people-offset")
      people_offset = std::atof(next().c_str());
    else if (a == "--w-person")
      cfg.params.w_person = std::atof(next().c_str());
    else if (a == "--w-bearing-hard")
      cfg.params.w_bearing_hard = std::atof(next().c_str());
    else
    {
      std::fprintf(
          stderr,
          "usage: nmpc_bench [--trolleys N] [--horizon T] [--mu-strategy S] [--max-cpu-time s] [--no-warm-start]\n"
          "       [--warm-mu-init m] [--real-time-iterations k] [--acceptable-iter k] [--acceptable-tol t]\n"
          "       [--max-time s] [--no-analysis-cache] [--no-heap-retention] [--no-share-pass] [--load [N]]\n"
          "       [--dump-problems file.jsonl] [--people N] [--w-bearing-hard w] [--repetitions N]\n"
          "       [--ipopt name value]...\n");
      return 2;
    }
  }
  if (people > 0)
    cfg.params.people_avoidance = true;  // off by default (config/nmpc.yaml); --people measures the constraints
  try
  {
    cfg.assembly.validate();
    cfg.params.validate();
  }
  catch (const std::invalid_argument& e)
  {
    std::fprintf(stderr, "nmpc_bench: %s\n", e.what());
    return 2;
  }
  cfg.path = trolley_nmpc::trackingPath();
  if (people > 0)
    cfg.people = benchPeople(cfg.path, people, people_offset);
  const double l = cfg.assembly.stackLength();
  std::FILE* dump = nullptr;
  if (!dump_path.empty())
  {
    dump = std::fopen(dump_path.c_str(), "w");
    if (dump == nullptr)
    {
      std::fprintf(stderr, "nmpc_bench: cannot write --dump-problems %s\n", dump_path.c_str());
      return 2;
    }
    const double shift = cfg.params.control_period / cfg.params.dt;
    trolley_nmpc::setSolveObserver(
        [dump, shift](const trolley_nmpc::NmpcProblem& p, const trolley_nmpc::SolveResult& r) {
          dumpProblem(dump, p, r, shift);
        });
  }
  // One closed loop first, not measured: the caches, the heap (heap_retention) and the CPU's clock warm up
  // (the first run after a pause was the slow one of three, 1.3 ms against 0.85-0.9 ms).
  if (dump == nullptr)
    runPass(cfg, false);
  const Pass measured = runPass(cfg, false);
  if (dump != nullptr)
  {
    trolley_nmpc::setSolveObserver(nullptr);
    std::fclose(dump);
  }
  const trolley_nmpc::ClosedLoopResult& r = measured.loop;
  const double solves = std::max<double>(1.0, static_cast<double>(r.solve_ms.size()));
  // The repetitions: the same closed loop (every figure but the times identical), times pooled.
  Timings idle;
  idle.add(r);
  for (int k = 1; k < repetitions; ++k)
    idle.add(runPass(cfg, false).loop);
  // Share of the solve time inside MUMPS: from a second, identical run with every MUMPS call timed.
  double share = -1.0, timed_median = -1.0;
  if (share_pass)
  {
    const Pass timed = runPass(cfg, true);
    const double total_ms = std::accumulate(timed.loop.solve_ms.begin(), timed.loop.solve_ms.end(), 0.0);
    share = total_ms > 0.0 ? 1000.0 * timed.mumps.seconds / total_ms : 0.0;
    timed_median = percentile(timed.loop.solve_ms, 0.5);
  }
  Timings loaded;
  int load_count = 0;
  if (load > 0)
  {
    BusyProcesses busy(load);
    load_count = busy.count();
    for (int k = 0; k < repetitions; ++k)
      loaded.add(runPass(cfg, false).loop);
  }

  std::vector<double> iters(r.iterations.begin(), r.iterations.end());
  double te_mean = 0.0, te_sd = 0.0, ep_mean = 0.0, ep_sd = 0.0, it_mean = 0.0, it_sd = 0.0;
  meanStd(r.tracking_error, te_mean, te_sd);
  meanStd(r.e_p, ep_mean, ep_sd);
  meanStd(iters, it_mean, it_sd);
  double ep_max = 0.0;
  for (double e : r.e_p)
    ep_max = std::max(ep_max, std::abs(e));
  const double te_max = r.tracking_error.empty() ? 0.0
                                                 : *std::max_element(r.tracking_error.begin(), r.tracking_error.end());
  std::printf("trolleys %d (l = %.4f m), horizon %d, %d cycles, %zu solves, %d failures, %d fallbacks, "
              "%d bound violations %s\n",
              cfg.assembly.trolley_count, l, cfg.params.horizon, r.steps, r.solve_ms.size(), r.failures, r.fallbacks,
              r.bound_violations, r.first_violation.c_str());
  std::printf("people %d (max_people %d): min clearance %.3f m (social distance %.2f m)\n", people,
              cfg.params.max_people, r.min_person_clearance, cfg.params.social_distance);
  std::printf("reached %s, time within %.1f m of goal %.2f s, at rest %.2f s, final distance %.3f m\n",
              r.reached ? "yes" : "no", cfg.goal_radius, r.time_to_goal, r.time_to_rest, r.final_goal_distance);
  std::printf("MUMPS per solve: %.2f factorizations, %.2f back-solves, %.3f symbolic analyses (%.3f kept), "
              "%lld calls in all; time share %.3f (timed pass median %.4f ms)%s\n",
              measured.mumps.factorizations / solves, measured.mumps.solves / solves, measured.mumps.analyses / solves,
              measured.mumps.analyses_reused / solves, static_cast<long long>(measured.mumps.calls), share,
              timed_median, measured.mumps.calls == 0 ? " -- WARNING: dmumps_c not intercepted, counters empty" : "");
  if (load_count > 0)
    std::printf("under load (%d busy processes): median %.4f ms, p99 %.4f ms, CPU median %.4f ms, %d failures\n",
                load_count, percentile(loaded.solve_ms, 0.5), percentile(loaded.solve_ms, 0.99),
                percentile(loaded.cpu_ms, 0.5), loaded.failures);
  std::printf("%d repetitions: medians %.4f-%.4f ms\n", repetitions, idle.minMedian(), idle.maxMedian());
  std::printf(
      "{\"median_ms\": %.4f, \"p99_ms\": %.4f, \"linear_solver_share\": %.3f, \"kkt_factorizations_per_solve\": %.3f, "
      "\"symbolic_analyses_per_solve\": %.3f, \"iterations\": %.3f, "
      "\"load_processes\": %d, \"load_median_ms\": %.4f, \"load_p99_ms\": %.4f, \"load_cpu_ms_median\": %.4f, "
      "\"load_failures\": %d, "
      "\"solve_ms_median\": %.4f, \"solve_ms_p99\": %.4f, \"solve_ms_max\": %.4f, \"cpu_ms_median\": %.4f, "
      "\"cpu_ms_p99\": %.4f, \"iters_median\": %.1f, "
      "\"steps\": %d, \"time_to_goal_s\": %.3f, \"time_to_rest_s\": %.3f, \"track_err_cm_mean\": %.3f, "
      "\"track_err_cm_std\": %.3f, \"track_err_cm_max\": %.3f, \"e_p_cm_mean\": %.3f, \"e_p_cm_std\": %.3f, "
      "\"e_p_cm_absmax\": %.3f, \"failures\": %d, \"bound_violations\": %d, \"reached\": %s, "
      "\"people\": %d, \"min_person_clearance_m\": %.3f, \"repetitions\": %d, \"rep_median_ms_min\": %.4f, "
      "\"rep_median_ms_max\": %.4f}\n",
      percentile(idle.solve_ms, 0.5), percentile(idle.solve_ms, 0.99), share, measured.mumps.factorizations / solves,
      measured.mumps.analyses / solves, it_mean, load_count, load_count > 0 ? percentile(loaded.solve_ms, 0.5) : -1.0,
      load_count > 0 ? percentile(loaded.solve_ms, 0.99) : -1.0, load_count > 0 ? percentile(loaded.cpu_ms, 0.5) : -1.0,
      load_count > 0 ? loaded.failures : 0, percentile(idle.solve_ms, 0.5), percentile(idle.solve_ms, 0.99),
      idle.solve_ms.empty() ? 0.0 : *std::max_element(idle.solve_ms.begin(), idle.solve_ms.end()),
      percentile(idle.cpu_ms, 0.5), percentile(idle.cpu_ms, 0.99), percentile(iters, 0.5), r.steps, r.time_to_goal,
      r.time_to_rest, 100.0 * te_mean, 100.0 * te_sd, 100.0 * te_max, 100.0 * ep_mean, 100.0 * ep_sd, 100.0 * ep_max,
      r.failures, r.bound_violations, r.reached ? "true" : "false", people,
      std::isfinite(r.min_person_clearance) ? r.min_person_clearance : -1.0, repetitions, idle.minMedian(),
      idle.maxMedian());
  return r.reached && r.bound_violations == 0 ? 0 : 1;
}
