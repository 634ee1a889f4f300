#include "trolley_hybrid_astar/replan.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolley_hybrid_astar
{

const trolley::ParamTable<ReplanParams>& replanParamTable()
{
  using P = ReplanParams;
  using trolley::Bounds;
  const Bounds pos = Bounds::positive(), nonneg = Bounds::nonNegative();
  static const auto t =
      trolley::ParamTable<P>()
          .add("enabled", &P::enabled, "replan around the detector's CLASS_STATIC objects")
          .add("inflation", &P::inflation, "m", "added to an object's radius in the local layer", nonneg)
          .add("clear_time", &P::clear_time, "s", "not reported as static for this long: leaves the layer", pos)
          .add("move_tolerance", &P::move_tolerance, "m",
               "a layer object that moved, grew or shrank more is stamped anew", pos)
          .add("max_obstacles", &P::max_obstacles, "-", "static objects in the layer at most", Bounds::atLeast(1))
          .add("lookahead_time", &P::lookahead_time, "s", "a replan while moving starts this far ahead on the path",
               nonneg)
          .add("stop_distance", &P::stop_distance, "m", "a truncated path ends this far before the blockage", nonneg)
          .add("retry_period", &P::retry_period, "s", "while blocked, replan this often", pos)
          .add("patience", &P::patience, "s", "blocked for this long: result BLOCKED", nonneg);
  return t;
}

void ReplanParams::validate() const
{
  replanParamTable().check(*this, "replanning parameter ");
}

// ---- local layer --------------------------------------------------------------------------------

bool LocalLayer::update(const std::vector<ObservedObstacle>& obstacles, double stamp)
{
  bool changed = false;
  for (const ObservedObstacle& o : obstacles)
  {
    if (!o.is_static || !std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.radius) || o.radius < 0.0)
      continue;
    auto it = std::find_if(obstacles_.begin(), obstacles_.end(), [&](const LayerObstacle& l) { return l.id == o.id; });
    if (it == obstacles_.end())
    {
      if (static_cast<int>(obstacles_.size()) >= params_.max_obstacles)
        continue;
      obstacles_.push_back({ o.id, o.x, o.y, o.radius, stamp, stamp });
      changed = true;
      continue;
    }
    it->last_seen = std::max(it->last_seen, stamp);
    if (std::hypot(o.x - it->x, o.y - it->y) > params_.move_tolerance ||
        std::fabs(o.radius - it->radius) > params_.move_tolerance)
    {
      it->x = o.x;
      it->y = o.y;
      it->radius = o.radius;
      changed = true;
    }
  }
  return changed;
}

bool LocalLayer::expire(double now)
{
  const std::size_t before = obstacles_.size();
  obstacles_.erase(std::remove_if(obstacles_.begin(), obstacles_.end(),
                                  [&](const LayerObstacle& l) { return now - l.last_seen > params_.clear_time; }),
                   obstacles_.end());
  return obstacles_.size() != before;
}

const LayerObstacle* LocalLayer::nearest(double x, double y, double* distance) const
{
  const LayerObstacle* best = nullptr;
  double best_d = std::numeric_limits<double>::infinity();
  for (const LayerObstacle& l : obstacles_)
  {
    const double d = std::hypot(l.x - x, l.y - y) - l.radius - params_.inflation;
    if (d < best_d)
    {
      best_d = d;
      best = &l;
    }
  }
  if (distance)
    *distance = std::max(0.0, best_d);
  return best;
}

trolley::Grid LocalLayer::compose(const trolley::Grid& map) const
{
  trolley::Grid g = map;
  if (g.empty() || !(g.resolution > 0.0))
    return g;
  for (const LayerObstacle& l : obstacles_)
  {
    const double r = l.radius + params_.inflation;
    // The disc's centre cell (possibly outside the grid: floor of the local coordinates).
    double dx = l.x - g.origin_x, dy = l.y - g.origin_y;
    const double c = std::cos(g.origin_yaw), s = std::sin(g.origin_yaw);
    const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
    const int cx = static_cast<int>(std::floor(lx / g.resolution));
    const int cy = static_cast<int>(std::floor(ly / g.resolution));
    const int n = static_cast<int>(std::ceil(r / g.resolution)) + 1;
    for (int y = std::max(0, cy - n); y <= std::min(g.height - 1, cy + n); ++y)
      for (int x = std::max(0, cx - n); x <= std::min(g.width - 1, cx + n); ++x)
      {
        const double ex = (x + 0.5) * g.resolution - lx, ey = (y + 0.5) * g.resolution - ly;
        if (ex * ex + ey * ey <= r * r)
          g.data[static_cast<std::size_t>(y) * g.width + x] = 100;
      }
  }
  return g;
}

// ---- path helpers -------------------------------------------------------------------------------

std::vector<double> arcLengths(const std::vector<Pose2>& path)
{
  std::vector<double> s(path.size(), 0.0);
  for (std::size_t k = 1; k < path.size(); ++k)
    s[k] = s[k - 1] + std::hypot(path[k].x - path[k - 1].x, path[k].y - path[k - 1].y);
  return s;
}

std::size_t indexAhead(const std::vector<Pose2>& path, std::size_t from, double distance)
{
  if (path.empty())
    return 0;
  double s = 0.0;
  std::size_t k = std::min(from, path.size() - 1);
  while (k + 1 < path.size() && s < distance)
  {
    s += std::hypot(path[k + 1].x - path[k].x, path[k + 1].y - path[k].y);
    ++k;
  }
  return k;
}

std::vector<Pose2> truncateBefore(const std::vector<Pose2>& path, std::size_t from, std::size_t blocked,
                                  double stop_distance)
{
  if (path.empty() || from >= path.size() || blocked <= from)
    return {};
  blocked = std::min(blocked, path.size() - 1);
  const std::vector<double> s = arcLengths(path);
  std::size_t j = blocked;
  while (j > from && s[blocked] - s[j] < stop_distance)
    --j;
  if (s[blocked] - s[j] < stop_distance || j == from)
    return {};  // within stop_distance already (or only the current waypoint left): stop here
  return std::vector<Pose2>(path.begin() + static_cast<std::ptrdiff_t>(from),
                            path.begin() + static_cast<std::ptrdiff_t>(j) + 1);
}

std::vector<Pose2> splice(const std::vector<Pose2>& path, std::size_t from, std::size_t to,
                          const std::vector<Pose2>& tail)
{
  std::vector<Pose2> out;
  if (from < path.size() && from <= to)
    out.assign(path.begin() + static_cast<std::ptrdiff_t>(from),
               path.begin() + static_cast<std::ptrdiff_t>(std::min(to, path.size() - 1)) + 1);
  out.insert(out.end(), tail.begin() + (tail.empty() || out.empty() ? 0 : 1), tail.end());
  return out;
}

bool standing(double v_leader, double v_follower, double stop_speed)
{
  return std::fabs(v_leader) < stop_speed && std::fabs(v_follower) < stop_speed;
}

ReplanStart replanStart(const std::vector<Pose2>& path, std::size_t progress, const Pose2& current, double v_leader,
                        double v_follower, double stop_speed, const ReplanParams& params)
{
  ReplanStart r;
  r.pose = current;
  if (standing(v_leader, v_follower, stop_speed) || path.empty() || progress >= path.size())
    return r;
  const double v = 0.5 * (std::fabs(v_leader) + std::fabs(v_follower));
  r.index = indexAhead(path, progress, v * params.lookahead_time);
  r.pose = path[r.index];
  return r;
}

// ---- patience -----------------------------------------------------------------------------------

void BlockagePatience::reset()
{
  waiting_ = false;
  replans_ = 0;
}

void BlockagePatience::failed(double now)
{
  if (!waiting_)
    since_ = now;
  waiting_ = true;
  last_try_ = now;
}

void BlockagePatience::succeeded()
{
  waiting_ = false;
  ++replans_;
}

}  // namespace trolley_hybrid_astar
