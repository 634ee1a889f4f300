#include "trolley_mapping/refine.h"

#include <cmath>
#include <vector>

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

Submap makeOccupancySubmap(const std::vector<SubmapScan>& scans, double resolution, double max_distance)
{
  Submap out;
  bool any = false;
  Eigen::Vector2d lo(0, 0), hi(0, 0);
  for (const SubmapScan& s : scans)
    for (const Eigen::Vector2d& q : s.second)
    {
      if (!any)
        lo = hi = q;
      any = true;
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  if (!any)
    return out;
  for (const SubmapScan& s : scans)
  {
    lo = lo.cwiseMin(s.first);
    hi = hi.cwiseMax(s.first);
  }
  LogOddsParams lp;
  lp.hit_probability = 0.6;
  lp.miss_probability = 0.4;
  lp.occupied_probability = 0.55;
  lp.free_probability = 0.45;
  lp.max_range = 1e3;
  LogOddsGrid grid = LogOddsGrid::covering(lo, hi, max_distance + 0.1, resolution, lp);
  for (const SubmapScan& s : scans)
    grid.insertScan(s.first, s.second, max_distance + 0.5);
  loc::DistanceFieldParams dp;
  dp.max_distance = max_distance;
  out.field = std::make_unique<loc::DistanceField>(grid.toGrid(), dp);
  return out;
}

}  // namespace trolley_mapping
