/// nmpc_bench: the closed loop of the tracking experiment (perfect-unicycle plant, no ROS).
/// Usage: nmpc_bench [--trolleys N] [--horizon T] [--mu-strategy adaptive|monotone] [--max-cpu-time s]
///        [--warm-mu-init m] [--real-time-iterations k] [--acceptable-iter k] [--acceptable-tol t]
///        [--max-time s] [--no-warm-start] [--ipopt name value]...
/// Prints a summary and, as its last line, one JSON object.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include "trolley_nmpc/closed_loop.h"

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
}  // namespace

int main(int argc, char** argv)
{
  trolley_nmpc::ClosedLoopConfig cfg;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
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
    else if (a == "--no-warm-start")
      cfg.params.warm_start = false;
    else
    {
      std::fprintf(stderr, "usage: nmpc_bench [--trolleys N] [--horizon T] [--mu-strategy S] [--max-cpu-time s] [--no-warm-start]\n"
                           "       [--warm-mu-init m] [--real-time-iterations k] [--acceptable-iter k] [--acceptable-tol t]\n"
                           "       [--max-time s] [--ipopt name value]...\n");
      return 2;
    }
  }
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
  const double l = cfg.assembly.stackLength();
  const trolley_nmpc::ClosedLoopResult r = runClosedLoop(cfg, trolley_nmpc::assemblyAt(cfg.path.front(), l));

  std::vector<double> iters(r.iterations.begin(), r.iterations.end());
  double te_mean = 0.0, te_sd = 0.0, ep_mean = 0.0, ep_sd = 0.0;
  meanStd(r.tracking_error, te_mean, te_sd);
  meanStd(r.e_p, ep_mean, ep_sd);
  double ep_max = 0.0;
  for (double e : r.e_p)
    ep_max = std::max(ep_max, std::abs(e));
  const double te_max = r.tracking_error.empty() ? 0.0 : *std::max_element(r.tracking_error.begin(), r.tracking_error.end());
  std::printf("trolleys %d (l = %.4f m), horizon %d, %d cycles, %zu solves, %d failures, %d fallbacks, "
              "%d bound violations %s\n",
              cfg.assembly.trolley_count, l, cfg.params.horizon, r.steps, r.solve_ms.size(), r.failures, r.fallbacks,
              r.bound_violations, r.first_violation.c_str());
  std::printf("reached %s, time within %.1f m of goal %.2f s, at rest %.2f s, final distance %.3f m\n",
              r.reached ? "yes" : "no", cfg.goal_radius, r.time_to_goal, r.time_to_rest, r.final_goal_distance);
  std::printf("{\"solve_ms_median\": %.4f, \"solve_ms_p99\": %.4f, \"solve_ms_max\": %.4f, \"cpu_ms_median\": %.4f, \"cpu_ms_p99\": %.4f, \"iters_median\": %.1f, "
              "\"steps\": %d, \"time_to_goal_s\": %.3f, \"time_to_rest_s\": %.3f, \"track_err_cm_mean\": %.3f, "
              "\"track_err_cm_std\": %.3f, \"track_err_cm_max\": %.3f, \"e_p_cm_mean\": %.3f, \"e_p_cm_std\": %.3f, "
              "\"e_p_cm_absmax\": %.3f, \"failures\": %d, \"bound_violations\": %d, \"reached\": %s}\n",
              percentile(r.solve_ms, 0.5), percentile(r.solve_ms, 0.99),
              r.solve_ms.empty() ? 0.0 : *std::max_element(r.solve_ms.begin(), r.solve_ms.end()),
              percentile(r.cpu_ms, 0.5), percentile(r.cpu_ms, 0.99), percentile(iters, 0.5), r.steps, r.time_to_goal, r.time_to_rest, 100.0 * te_mean, 100.0 * te_sd,
              100.0 * te_max, 100.0 * ep_mean, 100.0 * ep_sd, 100.0 * ep_max, r.failures, r.bound_violations,
              r.reached ? "true" : "false");
  return r.reached && r.bound_violations == 0 ? 0 : 1;
}
