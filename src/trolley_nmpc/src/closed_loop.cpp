#include "trolley_nmpc/closed_loop.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace trolley_nmpc
{

State integrateUnicycles(const State& x, const Input& u, double duration)
{
  State out = x;
  auto robot = [duration](double& px, double& py, double& th, double v, double w) {
    if (std::abs(w) < 1e-9)
    {
      px += v * duration * std::cos(th);
      py += v * duration * std::sin(th);
    }
    else
    {
      const double th1 = th + w * duration;
      px += v / w * (std::sin(th1) - std::sin(th));
      py -= v / w * (std::cos(th1) - std::cos(th));
      th = th1;
      return;
    }
  };
  robot(out[0], out[1], out[2], u[0], u[1]);
  robot(out[3], out[4], out[5], u[2], u[3]);
  return out;
}

State assemblyAt(const Pose2& q, double l)
{
  const double c = std::cos(q.theta), s = std::sin(q.theta);
  return { q.x + 0.5 * l * c, q.y + 0.5 * l * s, q.theta, q.x - 0.5 * l * c, q.y - 0.5 * l * s, q.theta };
}

ClosedLoopResult runClosedLoop(const ClosedLoopConfig& config, const State& initial)
{
  ClosedLoopResult res;
  NmpcController controller(config.params, config.assembly);
  controller.setPath(config.path);
  if (!config.map.empty())
    controller.setMap(config.map);
  for (const auto& opt : config.ipopt_options)
  {
    char* end = nullptr;
    const long i = std::strtol(opt.second.c_str(), &end, 10);
    if (end != nullptr && *end == '\0' && !opt.second.empty())
    {
      controller.solver().setOption(opt.first, static_cast<int>(i));
      continue;
    }
    const double d = std::strtod(opt.second.c_str(), &end);
    if (end != nullptr && *end == '\0' && !opt.second.empty())
      controller.solver().setOption(opt.first, d);
    else
      controller.solver().setOption(opt.first, opt.second);
  }
  const NmpcParams& p = config.params;
  const double tc = p.control_period;
  const Pose2 goal = controller.path().goal();
  State x = initial;
  Input last{};
  const double tol = 1e-6;
  const double vmax[4] = { p.v_max_leader, p.w_max_leader, p.v_max_follower, p.w_max_follower };
  const double amax[4] = { p.a_max_leader, p.alpha_max_leader, p.a_max_follower, p.alpha_max_follower };
  const char* names[4] = { "vL", "wL", "vF", "wF" };
  for (double t = 0.0; t <= config.max_time; t += tc)
  {
    State measured = x;
    BehaviorRequest behavior;
    if (config.disturb)
      config.disturb(t, measured, behavior);
    if (config.people)
      controller.setPeople(config.people(t));
    CycleOutput out = controller.step(measured, behavior);
    res.min_person_clearance = std::min(res.min_person_clearance, out.min_person_clearance);
    ++res.steps;
    if (out.solved)
    {
      res.solve_ms.push_back(out.solve_ms);
      res.cpu_ms.push_back(out.cpu_ms);
      res.iterations.push_back(out.iterations);
    }
    else if (out.ipopt_status != -100)
      ++res.failures;
    if (out.fallback)
      ++res.fallbacks;
    for (int j = 0; j < 4; ++j)
    {
      const double u = out.command[j];
      if (!std::isfinite(u) || std::abs(u) > vmax[j] + tol || std::abs(u - last[j]) > amax[j] * tc + tol)
      {
        if (res.bound_violations == 0)
          res.first_violation = "t=" + std::to_string(t) + " " + names[j] + "=" + std::to_string(u) + " previous " +
                                std::to_string(last[j]);
        ++res.bound_violations;
      }
    }
    last = out.command;
    res.commands.push_back(out.command);
    res.states.push_back(x);
    const double mx = 0.5 * (x[0] + x[3]), my = 0.5 * (x[1] + x[4]);
    res.tracking_error.push_back(controller.path().distance(mx, my));
    res.e_p.push_back(std::hypot(x[0] - x[3], x[1] - x[4]) - controller.stackLength());
    res.max_bearing = std::max(
        { res.max_bearing, std::abs(leaderBearing(x.data())), std::abs(followerBearing(x.data())) });
    if (res.time_to_goal < 0.0 && std::hypot(mx - goal.x, my - goal.y) <= config.goal_radius)
      res.time_to_goal = t;
    out.plan.clear();
    const bool at_rest = out.at_goal &&
                         std::all_of(out.command.begin(), out.command.end(), [](double v) { return v == 0.0; });
    res.outputs.push_back(std::move(out));
    if (at_rest)
    {
      res.reached = true;
      res.time_to_rest = t;
      break;
    }
    x = integrateUnicycles(x, last, tc);
  }
  res.final_state = x;
  res.final_goal_distance = std::hypot(0.5 * (x[0] + x[3]) - goal.x, 0.5 * (x[1] + x[4]) - goal.y);
  return res;
}

}  // namespace trolley_nmpc
