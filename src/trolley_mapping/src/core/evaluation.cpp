#include "trolley_mapping/evaluation.h"

#include <algorithm>
#include <cmath>

#include "trolley_localization/distance_field.h"

namespace trolley_mapping
{
namespace
{
bool occ(const trolley::Grid& g, int cx, int cy)
{
  return g.inside(cx, cy) && g.at(cx, cy) >= 65;
}
bool isFree(const trolley::Grid& g, int cx, int cy)
{
  return g.inside(cx, cy) && g.at(cx, cy) >= 0 && g.at(cx, cy) < 20;
}

/// True when an occupied cell of g lies within r [m] of (x, y) (cell centres).
bool occupiedNear(const trolley::Grid& g, double x, double y, double r)
{
  int cx, cy;
  g.worldToCell(x, y, cx, cy);
  const int n = static_cast<int>(std::ceil(r / g.resolution)) + 1;
  for (int j = cy - n; j <= cy + n; ++j)
    for (int i = cx - n; i <= cx + n; ++i)
    {
      if (!occ(g, i, j))
        continue;
      double ox, oy;
      g.cellToWorld(i, j, ox, oy);
      if (std::hypot(ox - x, oy - y) <= r + 1e-9)
        return true;
    }
  return false;
}

/// True when a free cell of g lies within r [m] of (x, y).
bool freeNear(const trolley::Grid& g, double x, double y, double r)
{
  int cx, cy;
  g.worldToCell(x, y, cx, cy);
  const int n = static_cast<int>(std::ceil(r / g.resolution)) + 1;
  for (int j = cy - n; j <= cy + n; ++j)
    for (int i = cx - n; i <= cx + n; ++i)
      if (isFree(g, i, j))
      {
        double ox, oy;
        g.cellToWorld(i, j, ox, oy);
        if (std::hypot(ox - x, oy - y) <= r + 1e-9)
          return true;
      }
  return false;
}
}  // namespace

MapComparison compareMaps(const trolley::Grid& built, const trolley::Grid& truth, double tolerance)
{
  MapComparison c;
  if (built.empty() || truth.empty())
    return c;
  for (int cy = 0; cy < built.height; ++cy)
    for (int cx = 0; cx < built.width; ++cx)
    {
      if (!occ(built, cx, cy))
        continue;
      ++c.built_occupied;
      double x, y;
      built.cellToWorld(cx, cy, x, y);
      c.built_correct += occupiedNear(truth, x, y, tolerance) ? 1 : 0;
    }
  for (int cy = 0; cy < truth.height; ++cy)
    for (int cx = 0; cx < truth.width; ++cx)
    {
      if (!occ(truth, cx, cy))
        continue;
      bool surface = false;
      const int nb[4][2] = { { 1, 0 }, { -1, 0 }, { 0, 1 }, { 0, -1 } };
      for (const auto& d : nb)
        if (truth.inside(cx + d[0], cy + d[1]) && truth.at(cx + d[0], cy + d[1]) == 0)
        {
          double fx, fy;
          truth.cellToWorld(cx + d[0], cy + d[1], fx, fy);
          // seen: the built map knows the free cell in front of the surface
          surface = surface || freeNear(built, fx, fy, 0.5 * truth.resolution);
        }
      if (!surface)
        continue;
      ++c.true_seen;
      double x, y;
      truth.cellToWorld(cx, cy, x, y);
      c.true_found += occupiedNear(built, x, y, tolerance) ? 1 : 0;
    }
  c.precision = c.built_occupied > 0 ? static_cast<double>(c.built_correct) / c.built_occupied : 0.0;
  c.recall = c.true_seen > 0 ? static_cast<double>(c.true_found) / c.true_seen : 0.0;
  const double matched = 0.5 * static_cast<double>(c.built_correct + c.true_found);
  const double uni = static_cast<double>(c.built_occupied + c.true_seen) - matched;
  c.iou = uni > 0.0 ? matched / uni : 0.0;
  return c;
}

WallError wallError(const Points2& points, const trolley::Grid& truth, double outlier_distance)
{
  WallError w;
  if (truth.empty())
    return w;
  trolley::localization::DistanceFieldParams p;
  p.max_distance = std::max(1.0, 2.0 * outlier_distance);
  const trolley::localization::DistanceField field(truth, p);
  std::vector<double> abs_d;
  double s2 = 0.0, s = 0.0;
  for (const Eigen::Vector2d& q : points)
  {
    ++w.points;
    const double d = field.signedDistance(q.x(), q.y());
    if (std::fabs(d) > outlier_distance)
    {
      ++w.outliers;
      continue;
    }
    s += d;
    s2 += d * d;
    abs_d.push_back(std::fabs(d));
  }
  if (!abs_d.empty())
  {
    w.rms = std::sqrt(s2 / abs_d.size());
    w.mean = s / abs_d.size();
    std::sort(abs_d.begin(), abs_d.end());
    w.p95 = abs_d[static_cast<std::size_t>(0.95 * (abs_d.size() - 1))];
  }
  return w;
}

TrajectoryError trajectoryError(const std::vector<Pose2>& estimate, const std::vector<Pose2>& truth)
{
  TrajectoryError e;
  const std::size_t n = std::min(estimate.size(), truth.size());
  double s2 = 0.0, y2 = 0.0;
  for (std::size_t i = 0; i < n; ++i)
  {
    const double d = distance(estimate[i], truth[i]);
    s2 += d * d;
    e.max = std::max(e.max, d);
    const double dy = trolley::wrapAngle(estimate[i].yaw - truth[i].yaw);
    y2 += dy * dy;
  }
  e.poses = static_cast<int>(n);
  if (n > 0)
  {
    e.rms = std::sqrt(s2 / n);
    e.yaw_rms = std::sqrt(y2 / n);
  }
  return e;
}

}  // namespace trolley_mapping
