/// Obstacles in the sector ahead against the planned route (path_front.h).

#include "trolley_fsa/path_front.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolley_fsa
{
namespace
{
/// Projection of p on the segment a-b: parameter in [0, 1] and the distance.
double projectOnSegment(const PathPoint& a, const PathPoint& b, double x, double y, double& u)
{
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  u = len2 > 1e-18 ? std::clamp(((x - a.x) * dx + (y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
  return std::hypot(a.x + u * dx - x, a.y + u * dy - y);
}

/// Distance between the segments p-q and r-s (0 when they cross).
double segmentDistance(const PathPoint& p, const PathPoint& q, const PathPoint& r, const PathPoint& s)
{
  auto cross = [](const PathPoint& o, const PathPoint& a, const PathPoint& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
  };
  const double d1 = cross(r, s, p), d2 = cross(r, s, q), d3 = cross(p, q, r), d4 = cross(p, q, s);
  if (((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)))
    return 0.0;
  double u = 0.0;
  return std::min({ projectOnSegment(r, s, p.x, p.y, u), projectOnSegment(r, s, q.x, q.y, u),
                    projectOnSegment(p, q, r.x, r.y, u), projectOnSegment(p, q, s.x, s.y, u) });
}

constexpr double kMaxSpeed = 3.0;      // [m/s] a tracker velocity beyond this is a spike, not a walker
constexpr double kBackwardCost = 0.5;  // [m per m] of a projection behind the last one
/// A velocity as the prediction takes it (non-finite: standing, capped at kMaxSpeed) and a horizon >= 0.
void sanitizeMotion(double& vx, double& vy, double& horizon)
{
  if (!std::isfinite(vx) || !std::isfinite(vy))
    vx = vy = 0.0;
  const double speed = std::hypot(vx, vy);
  if (speed > kMaxSpeed)
  {
    vx *= kMaxSpeed / speed;
    vy *= kMaxSpeed / speed;
  }
  horizon = std::isfinite(horizon) ? std::max(0.0, horizon) : 0.0;
}
}  // namespace

std::vector<double> cumulativeLength(const std::vector<PathPoint>& route)
{
  std::vector<double> s;
  s.reserve(route.size());
  for (std::size_t i = 0; i < route.size(); ++i)
    s.push_back(i == 0 ? 0.0 : s.back() + std::hypot(route[i].x - route[i - 1].x, route[i].y - route[i - 1].y));
  return s;
}

RouteProgress projectOnRoute(const std::vector<PathPoint>& route, const std::vector<double>& stations, double x,
                             double y, const RouteProgress& previous, double window)
{
  RouteProgress best;
  if (route.size() < 2 || stations.size() != route.size())
    return best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < route.size(); ++i)
  {
    if (previous.valid && (stations[i + 1] < previous.station - window || stations[i] > previous.station + window))
      continue;
    double u = 0.0;
    const double d = projectOnSegment(route[i], route[i + 1], x, y, u);
    const double station = stations[i] + u * (stations[i + 1] - stations[i]);
    // The route is driven in its order: a projection behind the last one costs extra, so where two
    // legs are equally near (a cusp's return leg beside its outbound leg) the one further on wins.
    const double cost = d + (previous.valid ? kBackwardCost * std::max(0.0, previous.station - station) : 0.0);
    if (cost < best_cost)
    {
      best_cost = cost;
      best.valid = true;
      best.segment = i;
      best.offset = d;
      best.station = station;
      best.point = { route[i].x + u * (route[i + 1].x - route[i].x), route[i].y + u * (route[i + 1].y - route[i].y) };
    }
  }
  return best;
}

std::vector<PathPoint> routeAhead(const std::vector<PathPoint>& route, const std::vector<double>& stations,
                                  const RouteProgress& from, double length)
{
  std::vector<PathPoint> ahead;
  if (!from.valid || from.segment + 1 >= route.size() || stations.size() != route.size())
    return ahead;
  ahead.push_back(from.point);
  const double end = from.station + std::max(0.0, length);
  for (std::size_t i = from.segment + 1; i < route.size(); ++i)
  {
    if (stations[i] >= end)
    {
      const double seg = stations[i] - stations[i - 1];
      const double u = seg > 1e-12 ? (end - stations[i - 1]) / seg : 1.0;
      const PathPoint& a = route[i - 1];
      ahead.push_back({ a.x + u * (route[i].x - a.x), a.y + u * (route[i].y - a.y) });
      break;
    }
    ahead.push_back(route[i]);
  }
  return ahead;
}

double distanceToPolyline(const std::vector<PathPoint>& line, double x, double y)
{
  if (line.empty())
    return std::numeric_limits<double>::infinity();
  if (line.size() == 1)
    return std::hypot(line[0].x - x, line[0].y - y);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < line.size(); ++i)
  {
    double u = 0.0;
    best = std::min(best, projectOnSegment(line[i], line[i + 1], x, y, u));
  }
  return best;
}

double predictedClearance(const std::vector<PathPoint>& line, double x, double y, double radius, double vx, double vy,
                          double horizon)
{
  sanitizeMotion(vx, vy, horizon);
  const double r = std::isfinite(radius) ? std::max(0.0, radius) : 0.0;
  // The centre moves along the segment a-b; its distance to the polyline is the segment-to-segment
  // distance (0 where they cross), exact however fast the obstacle is.
  const PathPoint a{ x, y }, b{ x + vx * horizon, y + vy * horizon };
  if (line.size() < 2)
    return line.empty() ? std::numeric_limits<double>::infinity()
                        : std::min(distanceToPolyline({ a, b }, line[0].x, line[0].y),
                                   std::hypot(a.x - line[0].x, a.y - line[0].y)) -
                              r;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < line.size() && best > 0.0; ++i)
    best = std::min(best, segmentDistance(a, b, line[i], line[i + 1]));
  return best - r;
}

double velocityAlong(const std::vector<PathPoint>& line, double x, double y, double vx, double vy)
{
  double best = std::numeric_limits<double>::infinity(), along = 0.0;
  for (std::size_t i = 0; i + 1 < line.size(); ++i)
  {
    double u = 0.0;
    const double d = projectOnSegment(line[i], line[i + 1], x, y, u);
    const double dx = line[i + 1].x - line[i].x, dy = line[i + 1].y - line[i].y, len = std::hypot(dx, dy);
    if (d < best && len > 1e-9)
    {
      best = d;
      along = (vx * dx + vy * dy) / len;
    }
  }
  return std::isfinite(along) ? along : 0.0;
}

double corridorExit(const std::vector<PathPoint>& line, double x, double y, double radius, double vx, double vy,
                    double reach, double horizon, double step)
{
  sanitizeMotion(vx, vy, horizon);
  const double r = std::isfinite(radius) ? std::max(0.0, radius) : 0.0;
  step = std::isfinite(step) && step > 1e-3 ? step : 0.1;
  bool was_inside = false;
  double exit = 0.0;  // the time it was last seen leaving (valid while outside after having been inside)
  for (int i = 0;; ++i)
  {
    const double t = std::min(i * step, horizon);
    const bool inside = distanceToPolyline(line, x + vx * t, y + vy * t) - r <= reach;
    if (inside)
    {
      was_inside = true;
      exit = std::numeric_limits<double>::infinity();
    }
    else if (was_inside && std::isinf(exit))
      exit = t;
    if (t >= horizon)
      break;
  }
  return was_inside ? exit : 0.0;
}

}  // namespace trolley_fsa
