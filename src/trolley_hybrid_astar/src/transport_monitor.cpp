#include "trolley_hybrid_astar/transport_monitor.h"

#include <cmath>
#include <limits>

namespace trolley_hybrid_astar
{

void TransportMonitor::start(const Pose2& goal, double tolerance)
{
  goal_ = goal;
  tolerance_ = tolerance;
  clearPath();
  map_changed_ = false;
}

void TransportMonitor::setPath(const std::vector<Pose2>& path)
{
  path_ = path;
  progress_ = 0;
  cumulative_.assign(path_.size(), 0.0);
  for (std::size_t k = 1; k < path_.size(); ++k)
    cumulative_[k] = cumulative_[k - 1] + std::hypot(path_[k].x - path_[k - 1].x, path_[k].y - path_[k - 1].y);
}

void TransportMonitor::clearPath()
{
  path_.clear();
  cumulative_.clear();
  progress_ = 0;
}

TransportMonitor::Check TransportMonitor::check(const Pose2& ref, double v_leader, double v_follower, double stop_speed,
                                                const BlockedFn& blocked)
{
  Check c;
  if (path_.empty())
    return c;
  // Progress: nearest waypoint in a window ahead of the last one (paths may pass a place twice).
  double best = std::numeric_limits<double>::infinity();
  std::size_t best_k = progress_;
  for (std::size_t k = progress_; k < path_.size() && k < progress_ + kWindow; ++k)
  {
    const double d = std::hypot(path_[k].x - ref.x, path_[k].y - ref.y);
    if (d < best)
    {
      best = d;
      best_k = k;
    }
  }
  progress_ = best_k;
  c.progress = progress_;
  c.distance_remaining = cumulative_.back() - cumulative_[progress_] + best;
  c.to_goal = std::hypot(goal_.x - ref.x, goal_.y - ref.y);
  if (c.to_goal <= tolerance_ && std::fabs(v_leader) < stop_speed && std::fabs(v_follower) < stop_speed)
  {
    c.verdict = Verdict::kReached;
    return c;
  }
  if (map_changed_)
  {
    map_changed_ = false;
    c.verdict = Verdict::kReplanMapped;
    return c;
  }
  c.blocked = blocked(path_, progress_);
  c.verdict = c.blocked >= 0 ? Verdict::kReplanBlocked : Verdict::kOnTrack;
  return c;
}

const char* toString(TransportMonitor::Verdict v)
{
  switch (v)
  {
    case TransportMonitor::Verdict::kIdle:
      return "idle";
    case TransportMonitor::Verdict::kOnTrack:
      return "on track";
    case TransportMonitor::Verdict::kReached:
      return "goal reached";
    case TransportMonitor::Verdict::kReplanMapped:
      return "replan: map changed";
    case TransportMonitor::Verdict::kReplanBlocked:
      return "replan: path blocked";
  }
  return "?";
}

}  // namespace trolley_hybrid_astar
