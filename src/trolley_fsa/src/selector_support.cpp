/// @file selector_support.cpp
/// The behavior selector's names, polar coordinates, the sweep of the protective fields and its side
/// of passing people (issue 19): the path ahead and the per-obstacle assessment (the geometry is
/// passing.cpp), and inching (issue 17/19). No ROS.

#include <algorithm>
#include <cmath>

#include "trolley_fsa/behavior_selector.h"
#include "selector_text.h"

namespace trolley_fsa
{
namespace
{
using detail::format;
constexpr double kTwoPi = 2.0 * M_PI;
bool finite(double v)
{
  return std::isfinite(v);
}
}  // namespace

const char* inputProblemName(InputProblem p)
{
  switch (p)
  {
    case InputProblem::kNone:
      return "none";
    case InputProblem::kNoObstacles:
      return "no obstacle data";
    case InputProblem::kObstaclesStale:
      return "obstacle data stale";
    case InputProblem::kNoState:
      return "no assembly state";
    case InputProblem::kStateInvalid:
      return "assembly state invalid";
    case InputProblem::kStateStale:
      return "assembly state stale";
    case InputProblem::kStateUnusable:
      return "assembly state unusable";
  }
  return "?";
}

const char* modeName(Mode m)
{
  switch (m)
  {
    case Mode::kNavigation:
      return "Navigation";
    case Mode::kLimitedNavigation:
      return "Limited Navigation";
    case Mode::kDeceleration:
      return "Deceleration";
    case Mode::kWaiting:
      return "Waiting";
    case Mode::kPassing:
      return "Passing";
  }
  return "?";
}

void polar(double xl, double yl, double xf, double yf, double x, double y, double& rho, double& delta)
{
  const double back = std::atan2(yf - yl, xf - xl);  // leader -> follower: along the stack
  rho = std::hypot(x - xl, y - yl);
  delta = std::fmod(std::atan2(y - yl, x - xl) - back, kTwoPi);
  if (delta < 0.0)
    delta += kTwoPi;
}

std::vector<AssemblySample> BehaviorSelector::sweep(const SelectorInput& in, bool& from_plan) const
{
  const SelectorParams& p = params_;
  const AssemblySample current{ 0.0, { in.xl, in.yl, in.theta_leader }, { in.xf, in.yf, in.theta_follower } };
  // Heading step: a chassis corner (the farthest point from its rotation centre) moves by at most
  // sweep_resolution between samples.
  const trolley::Box& b = geometry_.robot;
  const double reach = std::hypot(std::max(std::fabs(b.x_min), std::fabs(b.x_max)),
                                  std::max(std::fabs(b.y_min), std::fabs(b.y_max)));
  const double max_turn = p.sweep_resolution / std::max(reach, 1e-3);
  from_plan = false;
  const std::size_t n = in.leader_plan.size();
  bool usable = in.have_plan && n >= 2 && in.follower_plan.size() == n &&
                (in.plan_times.empty() || in.plan_times.size() == n) && finite(in.plan_stamp);
  const double age = in.now - in.plan_stamp;
  usable = usable && age <= p.plan_timeout && age >= -p.plan_timeout;
  std::vector<double> times = in.plan_times;
  if (usable && times.empty())
    for (std::size_t k = 0; k < n; ++k)
      times.push_back(static_cast<double>(k) * p.plan_dt);
  for (std::size_t k = 0; usable && k < n; ++k)
  {
    const Pose2& l = in.leader_plan[k];
    const Pose2& f = in.follower_plan[k];
    usable = finite(times[k]) && (k == 0 || times[k] > times[k - 1]) && finite(l.x) && finite(l.y) && finite(l.theta) &&
             finite(f.x) && finite(f.y) && finite(f.theta);
  }
  // A plan that ends before the horizon (the NMPC's T dt is shorter) leaves the rest to its end pose.
  if (usable)
  {
    from_plan = true;
    return sweepFromPlan(current, in.leader_plan, in.follower_plan, times, std::max(0.0, age), p.sweep_horizon,
                         p.sweep_resolution, max_turn);
  }
  return sweepFromVelocity(current, in.v_leader, in.omega_leader, in.v_follower, in.omega_follower, p.sweep_horizon,
                           p.sweep_resolution, max_turn);
}

bool BehaviorSelector::reversing(const SelectorInput& in) const
{
  const SelectorParams& p = params_;
  if (!finite(in.xl) || !finite(in.yl) || !finite(in.theta_leader))
    return reversing_;
  // The plan: where the leader goes along its own heading over the plan (the NMPC stops at a cusp and
  // then plans backward, so the ROI turns before the robots do).
  const double age = in.now - in.plan_stamp;
  const std::size_t n = in.leader_plan.size();
  if (in.have_plan && n >= 2 && finite(in.plan_stamp) && age <= p.plan_timeout && age >= -p.plan_timeout)
  {
    const Pose2& a = in.leader_plan.front();
    const Pose2& b = in.leader_plan.back();
    const double along = (b.x - a.x) * std::cos(in.theta_leader) + (b.y - a.y) * std::sin(in.theta_leader);
    if (finite(along) && std::fabs(along) > p.stop_speed * p.sweep_horizon)
      return along < 0.0;
  }
  const double v = 0.5 * (in.v_leader + in.v_follower);
  if (finite(v) && std::fabs(v) > p.stop_speed)
    return v < 0.0;
  return reversing_;
}

std::vector<PathPoint> BehaviorSelector::pathAhead(const SelectorInput& in) const
{
  const SelectorParams& p = params_;
  std::vector<PathPoint> path{ { in.xl, in.yl } };
  const double age = in.now - in.plan_stamp;
  bool usable = in.have_plan && in.leader_plan.size() >= 2 && std::isfinite(in.plan_stamp) && age <= p.plan_timeout &&
                age >= -p.plan_timeout;
  for (const Pose2& q : in.leader_plan)
    usable = usable && std::isfinite(q.x) && std::isfinite(q.y);
  if (usable)
    for (const Pose2& q : in.leader_plan)
      if (std::hypot(q.x - path.back().x, q.y - path.back().y) > 1e-3)
        path.push_back({ q.x, q.y });
  // Straight on beyond the plan (or from the leader along the stack's direction without one).
  double dx = in.xl - in.xf, dy = in.yl - in.yf;
  if (path.size() >= 2)
  {
    dx = path.back().x - path[path.size() - 2].x;
    dy = path.back().y - path[path.size() - 2].y;
  }
  const double len = std::hypot(dx, dy);
  if (!(len > 1e-9))
    return {};
  const double reach = p.rho_max + p.hysteresis_rho + p.pass_check_length + 1.0;
  path.push_back({ path.back().x + reach * dx / len, path.back().y + reach * dy / len });
  return path;
}

std::vector<PathPoint> BehaviorSelector::routeAhead(const SelectorInput& in)
{
  const SelectorParams& p = params_;
  if (in.route != route_)
  {
    route_ = in.route;
    route_progress_ = RouteProgress();
    // Checked once per route, not every step: a route with a non-finite point gets no stations (unusable).
    const bool finite_route = route_ && std::all_of(route_->begin(), route_->end(), [](const PathPoint& q) {
                                return std::isfinite(q.x) && std::isfinite(q.y);
                              });
    route_stations_ = finite_route ? cumulativeLength(*route_) : std::vector<double>();
  }
  if (!p.path_front || !route_ || route_->size() < 2 || route_stations_.size() != route_->size())
    return {};
  // The stack's midpoint is the route's point; it moves a few centimetres per step, so its projection is
  // searched within kWindow of the last one (a cusp's return leg passes the same place farther on).
  constexpr double kWindow = 2.0;  // [m]
  const double mx = 0.5 * (in.xl + in.xf), my = 0.5 * (in.yl + in.yf);
  RouteProgress progress = projectOnRoute(*route_, route_stations_, mx, my, route_progress_, kWindow);
  if (route_progress_.valid && (!progress.valid || progress.offset > p.route_max_offset))
    progress = projectOnRoute(*route_, route_stations_, mx, my, RouteProgress(), kWindow);  // lost: search all
  if (!progress.valid || progress.offset > p.route_max_offset)
  {
    route_progress_ = RouteProgress();
    return {};
  }
  route_progress_ = progress;
  const double half_length = 0.5 * std::hypot(in.xl - in.xf, in.yl - in.yf);
  const double length = half_length + std::max(0.0, geometry_.robot.x_max) + p.rho_max + p.hysteresis_rho;
  return trolley_fsa::routeAhead(*route_, route_stations_, progress, length);
}

PassAssessment BehaviorSelector::assessObstacle(const SelectorInput& in, const ObstacleInput& o, double rho,
                                                const std::vector<PathPoint>& path) const
{
  if (o.classification != 1)  // people only: an unknown object may be anything
    return PassAssessment();
  if (reversing_)  // reversing (a cusp manoeuvre): the ROI is behind the follower, no path ahead to pass on
  {
    PassAssessment a;
    a.why_not = "reversing";
    return a;
  }
  const trolley::Box& b = geometry_.robot;
  const double width = std::max(b.y_max - b.y_min, 2.0 * geometry_.stack_half_width);
  const double gap = rho - std::max(0.0, b.x_max);  // leader's front to the person's edge
  const auto prev = passes_.find(o.id);
  return assessPass(*in.map, path, { o.x, o.y, o.radius, o.vx, o.vy }, width, gap, std::max(0.0, in.v_leader),
                    prev == passes_.end() ? 0 : prev->second, params_.passLimits());
}

bool BehaviorSelector::inch(const FrontSeen& front, bool blocked, bool protective, double now, std::string& why_not)
{
  // Inching (not in the paper): people who stand or mill about in the corridor ahead of a waiting
  // assembly wait for it as much as it waits for them (the freezing-robot deadlock: in the soak's crowded
  // runs it waited until its time ran out). Held for inch_after by the front alone, with everything in it
  // at least inch_distance away (+ hysteresis_rho to start), also the nearest's position predicted over
  // inch_time_horizon, and no static object in it (walkers who come nearer stop it again), the assembly
  // creeps on in Limited Navigation at inch_speed_scale, so that it shows where it goes; it stops again
  // (Deceleration) once anything in front is nearer than inch_distance, and the protective field stops it
  // for anyone near a swept body, as always.
  // The hold is timed from the first obstacle in front; a front clear for less than clear_time (a track
  // that flickers, one walker replacing another) does not restart it, as it does not resume Waiting either.
  const SelectorParams& p = params_;
  if (blocked || (!front.any && now - front_last_ > p.clear_time))
    front_since_ = -1.0;
  else if (front.any && front_since_ < 0.0)
    front_since_ = now;
  if (front.any)
    front_last_ = now;
  bool go = false;
  if (p.inch_after > 0.0 && front.any && front_since_ >= 0.0 && !blocked && !protective)
  {
    // Where the nearest will be: its speed toward the ROI origin over inch_time_horizon (a walker heading for
    // the assembly is waited for, a standing person's noisy tracked velocity does not stop it every step).
    const double rho_needed = p.inch_distance + (inching_ ? 0.0 : p.hysteresis_rho);
    const double rho_predicted = front.rho - std::max(0.0, front.approach) * p.inch_time_horizon;
    if (front.has_static)
      why_not = "not inched: a static object in front";
    else if (front.rho < rho_needed)
      why_not = format("not inched: nearer than %.1f m", rho_needed);
    else if (rho_predicted < rho_needed)
      why_not = format("not inched: coming closer at %.1f m/s", front.approach);
    else if (now - front_since_ < p.inch_after)
      why_not = format("inching in %.1f s", p.inch_after - (now - front_since_));
    else
      go = mode_ == Mode::kWaiting || mode_ == Mode::kLimitedNavigation;  // Limited: inching, or a flicker's return
  }
  inching_ = go;
  return go;
}

}  // namespace trolley_fsa
