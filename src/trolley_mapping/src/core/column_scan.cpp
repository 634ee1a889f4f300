#include "trolley_mapping/column_scan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace trolley_mapping
{
namespace loc = trolley::localization;

void ColumnMergeParams::validate() const
{
  if (columns < 8 || columns > 65536)
    throw std::invalid_argument("mapping parameter 'scan/columns' must be in [8, 65536], got " +
                                std::to_string(columns));
  if (!std::isfinite(gap) || gap <= 0.0)
    throw std::invalid_argument("mapping parameter 'scan/merge_gap' must be > 0, got " + std::to_string(gap));
}

Points2 mergeColumns(const Points2& points, const Eigen::Vector2d& sensor, double sensor_yaw,
                     const ColumnMergeParams& p)
{
  struct Ret
  {
    int bin;
    double range;
    Eigen::Vector2d p;
  };
  std::vector<Ret> rets;
  rets.reserve(points.size());
  const double step = 2.0 * M_PI / p.columns;
  for (const Eigen::Vector2d& q : points)
  {
    if (!q.allFinite())
      continue;
    const Eigen::Vector2d d = q - sensor;
    const double a = trolley::wrapAngle(std::atan2(d.y(), d.x()) - sensor_yaw);
    int bin = static_cast<int>(std::lround(a / step)) % p.columns;
    if (bin < 0)
      bin += p.columns;
    rets.push_back({ bin, d.norm(), q });
  }
  std::sort(rets.begin(), rets.end(),
            [](const Ret& a, const Ret& b) { return a.bin != b.bin ? a.bin < b.bin : a.range < b.range; });
  Points2 out;
  out.reserve(rets.size());
  std::size_t i = 0;
  while (i < rets.size())
  {
    Eigen::Vector2d sum = rets[i].p;
    std::size_t j = i + 1;
    while (j < rets.size() && rets[j].bin == rets[i].bin && rets[j].range - rets[j - 1].range <= p.gap)
      sum += rets[j++].p;
    out.push_back(sum / static_cast<double>(j - i));
    i = j;
  }
  return out;
}

loc::ScanBuildResult mergedScanFromCloud(const loc::CloudView& cloud, const loc::ScanFilterParams& filter,
                                         const ColumnMergeParams& merge, Points2& out)
{
  out.clear();
  loc::ScanFilterParams raw = filter;
  if (merge.enabled)
  {
    raw.voxel = 0.0;
    raw.max_points = 0;
  }
  loc::Scan2D scan;
  loc::ScanBuildResult r = loc::scanFromCloud(cloud, raw, scan);
  if (!r.ok())
    return r;
  if (merge.enabled)
  {
    Points2 pts;
    pts.reserve(scan.size());
    for (std::size_t i = 0; i < scan.size(); ++i)
      if (scan.valid[i])
        pts.emplace_back(scan.points[i].x, scan.points[i].y);
    const Points2 merged = mergeColumns(pts, Eigen::Vector2d(filter.mount.x, filter.mount.y), filter.mount.yaw, merge);
    scan.clear();
    for (const Eigen::Vector2d& q : merged)
      scan.push(static_cast<float>(q.x()), static_cast<float>(q.y()));
    loc::decimate(scan, filter.voxel, filter.max_points);
  }
  for (std::size_t i = 0; i < scan.size(); ++i)
    if (scan.valid[i])
      out.emplace_back(scan.points[i].x, scan.points[i].y);
  r.output = out.size();
  return r;
}

}  // namespace trolley_mapping
