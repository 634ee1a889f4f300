#include "trolley_mapping/refine.h"

#include <cmath>
#include <unordered_map>
#include <vector>

#include <Eigen/Eigenvalues>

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

Points2 surfaceNormals(const Points2& points, const Eigen::Vector2d& sensor, double radius)
{
  std::unordered_map<long long, std::vector<int>> cells;
  const auto key = [&](int ix, int iy) { return (static_cast<long long>(ix) << 32) ^ static_cast<unsigned int>(iy); };
  const auto cellOf = [&](const Eigen::Vector2d& p, int& ix, int& iy) {
    ix = static_cast<int>(std::floor(p.x() / radius));
    iy = static_cast<int>(std::floor(p.y() / radius));
  };
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    int ix, iy;
    cellOf(points[i], ix, iy);
    cells[key(ix, iy)].push_back(static_cast<int>(i));
  }
  Points2 normals(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    const Eigen::Vector2d& p = points[i];
    Eigen::Vector2d toward = sensor - p;
    toward /= std::max(1e-9, toward.norm());
    int ix, iy;
    cellOf(p, ix, iy);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    int n = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
      {
        const auto it = cells.find(key(ix + dx, iy + dy));
        if (it == cells.end())
          continue;
        for (int j : it->second)
          if ((points[static_cast<std::size_t>(j)] - p).squaredNorm() <= radius * radius)
          {
            mean += points[static_cast<std::size_t>(j)];
            cov += points[static_cast<std::size_t>(j)] * points[static_cast<std::size_t>(j)].transpose();
            ++n;
          }
      }
    normals[i] = toward;
    if (n < 3)
      continue;
    mean /= n;
    cov = cov / n - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    const Eigen::Vector2d ev = eig.eigenvalues();
    if (!(ev(1) > 0.0) || ev(0) > 0.1 * ev(1))
      continue;  // no dominant direction
    Eigen::Vector2d nrm = eig.eigenvectors().col(0);
    if (nrm.dot(toward) < 0.0)
      nrm = -nrm;
    normals[i] = nrm;
  }
  return normals;
}

Points2 surfacePoints(const Pose2& pose, const Points2& points, const Points2& normals, double shift, int fill)
{
  Points2 out;
  out.reserve(points.size() * static_cast<std::size_t>(1 + std::max(0, fill)));
  for (std::size_t i = 0; i < points.size(); ++i)
  {
    if (i >= normals.size())
    {
      out.push_back(pose.apply(points[i]));
      continue;
    }
    for (int k = 0; k <= std::max(0, fill); ++k)
      out.push_back(pose.apply(Eigen::Vector2d(points[i] - (k + 1) * shift * normals[i])));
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
