#include "trolley_mapping/refine.h"

#include <cmath>

namespace trolley_mapping
{

loc::Scan2D toScan2D(const Points2& points)
{
  loc::Scan2D s;
  s.points.reserve(points.size());
  s.valid.reserve(points.size());
  for (const Eigen::Vector2d& p : points)
    s.push(static_cast<float>(p.x()), static_cast<float>(p.y()), p.allFinite());
  return s;
}

Points2 surfacePoints(const Pose2& pose, const Points2& points, const Eigen::Vector2d& sensor, double shift)
{
  Points2 out;
  out.reserve(points.size());
  for (const Eigen::Vector2d& p : points)
  {
    const Eigen::Vector2d ray = p - sensor;
    const double n = ray.norm();
    out.push_back(pose.apply(n > 1e-6 ? Eigen::Vector2d(p + ray * (shift / n)) : p));
  }
  return out;
}

trolley::Grid rasterize(const Points2& points, double resolution, double margin)
{
  trolley::Grid g;
  g.resolution = resolution;
  if (points.empty())
    return g;
  Eigen::Vector2d lo = points.front(), hi = points.front();
  for (const Eigen::Vector2d& p : points)
  {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  g.origin_x = std::floor((lo.x() - margin) / resolution) * resolution;
  g.origin_y = std::floor((lo.y() - margin) / resolution) * resolution;
  g.width = static_cast<int>(std::ceil((hi.x() + margin - g.origin_x) / resolution)) + 1;
  g.height = static_cast<int>(std::ceil((hi.y() + margin - g.origin_y) / resolution)) + 1;
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, 0);
  for (const Eigen::Vector2d& p : points)
  {
    int cx, cy;
    if (g.worldToCell(p.x(), p.y(), cx, cy))
      g.data[static_cast<std::size_t>(cy) * g.width + cx] = 100;
  }
  return g;
}

Submap makeSubmap(const Points2& points, double resolution, double max_distance)
{
  Submap s;
  if (points.empty())
    return s;
  loc::DistanceFieldParams p;
  p.max_distance = max_distance;
  s.field = std::make_unique<loc::DistanceField>(rasterize(points, resolution, max_distance + resolution), p);
  return s;
}

}  // namespace trolley_mapping
