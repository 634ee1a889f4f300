#include "trolley_hybrid_astar/replan_supervisor.h"

#include <cstdio>

namespace trolley_hybrid_astar
{

namespace
{
std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0)
{
  char buf[160];
  std::snprintf(buf, sizeof(buf), f, a, b, c);
  return buf;
}
}  // namespace

ReplanSupervisor::ReplanSupervisor(PlannerCore& core, TransportMonitor& monitor, const ReplanParams& params)
  : core_(core)
  , monitor_(monitor)
  , params_(params)
  , layer_(params)
{
  params_.validate();
}

void ReplanSupervisor::setStaticMap(const trolley::Grid& map)
{
  core_.setMap(layer_.compose(map));  // throws on a malformed grid before anything changes
  static_map_ = map;
  dirty_ = false;
}

void ReplanSupervisor::observe(const std::vector<ObservedObstacle>& obstacles, double stamp)
{
  if (params_.enabled && layer_.update(obstacles, stamp))
    dirty_ = true;
}

bool ReplanSupervisor::sync(double now)
{
  if (layer_.expire(now))
    dirty_ = true;
  if (!dirty_ || static_map_.empty())
    return false;
  core_.setMap(layer_.compose(static_map_));
  dirty_ = false;
  return true;
}

std::string ReplanSupervisor::describe(const Pose2& at, double along) const
{
  // The blocked waypoint is the reference point: the object is within the footprint's reach of it.
  double gap = 0.0;
  const LayerObstacle* o = layer_.nearest(at.x, at.y, &gap);
  const double reach = core_.checker() ? core_.checker()->footprint().circumscribedRadius() : 0.0;
  if (o && gap <= reach + 0.5)
    return "static obstacle " + std::to_string(o->id) + fmt(" at (%.1f, %.1f) (%.1f m ahead)", o->x, o->y, along);
  return fmt("an obstacle near waypoint (%.1f, %.1f) (%.1f m ahead)", at.x, at.y, along);
}

bool ReplanSupervisor::replan(const Pose2& ref, double v_leader, double v_follower, double stop_speed,
                              std::size_t limit, PlanResult& out)
{
  const std::vector<Pose2> path = monitor_.path();
  const std::size_t progress = monitor_.progress();
  const ReplanStart st = replanStart(path, progress, ref, v_leader, v_follower, stop_speed, params_);
  if (st.moving() && st.index >= limit)
  {
    out = PlanResult();
    out.code = PlanCode::NO_PATH;
    out.message = "the blockage is within the lookahead of the moving assembly: stopping before it first";
    return false;
  }
  out = core_.plan(st.pose, monitor_.goal());
  if (out.code != PlanCode::SUCCEEDED)
    return false;
  monitor_.setPath(st.moving() ? splice(path, progress, st.index, out.path) : out.path);
  return true;
}

ReplanSupervisor::Result ReplanSupervisor::onBlocked(const TransportMonitor::Check& check, const Pose2& ref,
                                                     double v_leader, double v_follower, double stop_speed, double now)
{
  Result r;
  const std::vector<Pose2> path = monitor_.path();
  if (check.blocked < 0 || static_cast<std::size_t>(check.blocked) >= path.size())
    return r;
  const std::size_t blocked = static_cast<std::size_t>(check.blocked);
  const std::vector<double> s = arcLengths(path);
  const double along = s[blocked] - s[std::min(check.progress, blocked)];
  blockage_ = describe(path[blocked], along);
  if (replan(ref, v_leader, v_follower, stop_speed, blocked, r.plan))
  {
    patience_.succeeded();
    r.outcome = Outcome::kReplanned;
    r.status = "path blocked by " + blockage_ + "; replanned around it (" +
               fmt("%.1f m, %.0f ms)", r.plan.length_m, r.plan.plan_ms);
    return r;
  }
  monitor_.setPath(truncateBefore(path, check.progress, blocked, params_.stop_distance));
  patience_.failed(now);
  r.outcome = patience_.exhausted(now, params_) ? Outcome::kBlocked : Outcome::kWaiting;
  r.status = "path blocked by " + blockage_ + "; no way around (" + toString(r.plan.code) + ": " + r.plan.message +
             "); " + (r.outcome == Outcome::kBlocked ? "patience 0 s: giving up" : "stopping before it and waiting");
  return r;
}

ReplanSupervisor::Result ReplanSupervisor::whileWaiting(const Pose2& ref, double v_leader, double v_follower,
                                                        double stop_speed, double now)
{
  Result r;
  if (!patience_.waiting())
    return r;
  if (patience_.exhausted(now, params_))
  {
    r.outcome = Outcome::kBlocked;
    r.status = "path blocked by " + blockage_ +
               fmt(" and no way around for %.1f s (patience %.1f s)", patience_.waited(now), params_.patience);
    return r;
  }
  // Still rolling towards the end of the truncated path: retry once there is a path to start on,
  // or once standing.
  if (!patience_.retryDue(now, params_) || (monitor_.path().empty() && !standing(v_leader, v_follower, stop_speed)))
    return r;
  const double waited = patience_.waited(now);
  if (replan(ref, v_leader, v_follower, stop_speed, monitor_.path().size(), r.plan))
  {
    patience_.succeeded();
    r.outcome = Outcome::kReplanned;
    r.status = "way found after waiting " + fmt("%.1f s (blocked by ", waited) + blockage_ + "); transport continues";
    return r;
  }
  patience_.failed(now);
  r.status = "still blocked by " + blockage_ + fmt(" (%.1f of %.1f s patience): ", waited, params_.patience) +
             toString(r.plan.code) + ": " + r.plan.message;
  return r;
}

const char* toString(ReplanSupervisor::Outcome o)
{
  switch (o)
  {
    case ReplanSupervisor::Outcome::kNone:
      return "none";
    case ReplanSupervisor::Outcome::kReplanned:
      return "replanned";
    case ReplanSupervisor::Outcome::kWaiting:
      return "waiting";
    case ReplanSupervisor::Outcome::kBlocked:
      return "blocked";
  }
  return "?";
}

}  // namespace trolley_hybrid_astar
