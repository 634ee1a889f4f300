#include "trolley_localization/scan2d.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <unordered_set>

namespace trolley
{
namespace localization
{

std::size_t Scan2D::validCount() const
{
  return static_cast<std::size_t>(std::count(valid.begin(), valid.end(), uint8_t{ 1 }));
}

float CloudView::at(const float* base, std::size_t stride, std::size_t i)
{
  float v;
  std::memcpy(&v, reinterpret_cast<const uint8_t*>(base) + i * stride, sizeof(float));
  return v;
}

uint16_t CloudView::ringAt(std::size_t i) const
{
  uint16_t v;
  std::memcpy(&v, reinterpret_cast<const uint8_t*>(ring) + i * ring_stride, sizeof(uint16_t));
  return v;
}

void ScanFilterParams::validate() const
{
  auto fail = [](const std::string& key, const std::string& what) {
    throw std::invalid_argument("scan parameter '" + key + "' " + what);
  };
  if (!mount.finite() || !std::isfinite(mount_z))
    fail("mount", "must be finite");
  if (!std::isfinite(z_min) || !std::isfinite(z_max) || z_max <= z_min)
    fail("z_max",
         "must be finite and > z_min, got z_min " + std::to_string(z_min) + ", z_max " + std::to_string(z_max));
  for (int r : rings)
    if (r < 0 || r > 65535)
      fail("rings", "entries must be in [0, 65535], got " + std::to_string(r));
  if (!std::isfinite(range_min) || range_min < 0.0)
    fail("range_min", "must be >= 0, got " + std::to_string(range_min));
  if (!std::isfinite(range_max) || range_max <= range_min)
    fail("range_max", "must be > range_min, got " + std::to_string(range_max));
  if (!std::isfinite(voxel) || voxel < 0.0)
    fail("voxel", "must be >= 0, got " + std::to_string(voxel));
  if (max_points < 0)
    fail("max_points", "must be >= 0, got " + std::to_string(max_points));
}

void decimate(Scan2D& scan, double voxel, int max_points)
{
  std::size_t n = 0;
  if (voxel > 0.0)
  {
    std::unordered_set<uint64_t> seen;
    seen.reserve(scan.size());
    const double inv = 1.0 / voxel;
    for (std::size_t i = 0; i < scan.size(); ++i)
    {
      if (!scan.valid[i])
        continue;
      const auto kx = static_cast<int64_t>(std::floor(scan.points[i].x * inv));
      const auto ky = static_cast<int64_t>(std::floor(scan.points[i].y * inv));
      const uint64_t key = (static_cast<uint64_t>(kx) << 32) ^ (static_cast<uint64_t>(ky) & 0xffffffffu);
      if (seen.insert(key).second)
        scan.points[n++] = scan.points[i];
    }
  }
  else
  {
    for (std::size_t i = 0; i < scan.size(); ++i)
      if (scan.valid[i])
        scan.points[n++] = scan.points[i];
  }
  scan.points.resize(n);
  if (max_points > 0 && n > static_cast<std::size_t>(max_points))
  {
    const double step = static_cast<double>(n) / max_points;
    for (int k = 0; k < max_points; ++k)
      scan.points[static_cast<std::size_t>(k)] = scan.points[static_cast<std::size_t>(k * step)];
    scan.points.resize(static_cast<std::size_t>(max_points));
  }
  scan.valid.assign(scan.points.size(), 1);
}

namespace
{
ScanBuildResult finish(Scan2D& out, const ScanFilterParams& p, ScanBuildResult r)
{
  r.selected = out.size();
  decimate(out, p.voxel, p.max_points);
  r.output = out.size();
  if (r.input == 0)
    r.status = ScanBuildStatus::kEmptyInput;
  else if (r.output == 0)
    r.status = ScanBuildStatus::kNoReturns;
  return r;
}
}  // namespace

ScanBuildResult scanFromCloud(const CloudView& cloud, const ScanFilterParams& p, Scan2D& out)
{
  ScanBuildResult r;
  out.clear();
  r.input = (cloud.x && cloud.y && cloud.z) ? cloud.size : 0;
  std::vector<uint8_t> ring_ok;
  const bool use_rings = !p.rings.empty() && cloud.ring != nullptr;
  if (use_rings)
  {
    ring_ok.assign(65536, 0);
    for (int ring : p.rings)
      ring_ok[static_cast<std::size_t>(ring)] = 1;
  }
  const double c = std::cos(p.mount.yaw), s = std::sin(p.mount.yaw);
  const double zlo = p.z_min - p.mount_z, zhi = p.z_max - p.mount_z;  // band in the sensor frame
  const double r2min = p.range_min * p.range_min, r2max = p.range_max * p.range_max;
  for (std::size_t i = 0; i < r.input; ++i)
  {
    if (use_rings && !ring_ok[cloud.ringAt(i)])
      continue;
    const float x = cloud.xAt(i), y = cloud.yAt(i), z = cloud.zAt(i);
    if (!(z >= zlo && z <= zhi))  // also drops NaN
      continue;
    const double r2 = static_cast<double>(x) * x + static_cast<double>(y) * y;
    if (!(r2 >= r2min && r2 <= r2max))
      continue;
    out.push(static_cast<float>(p.mount.x + c * x - s * y), static_cast<float>(p.mount.y + s * x + c * y));
  }
  return finish(out, p, r);
}

ScanBuildResult scanFromRanges(const std::vector<float>& ranges, double angle_min, double angle_increment,
                               double scan_range_min, double scan_range_max, const ScanFilterParams& p, Scan2D& out)
{
  ScanBuildResult r;
  out.clear();
  r.input = ranges.size();
  const double lo = std::max(p.range_min, std::isfinite(scan_range_min) ? scan_range_min : 0.0);
  const double hi = std::min(p.range_max, std::isfinite(scan_range_max) ? scan_range_max : p.range_max);
  for (std::size_t i = 0; i < ranges.size(); ++i)
  {
    const double rng = ranges[i];
    if (!(rng >= lo && rng <= hi))
      continue;
    const double a = angle_min + static_cast<double>(i) * angle_increment;
    double bx, by;
    transformPoint(p.mount, rng * std::cos(a), rng * std::sin(a), bx, by);
    out.push(static_cast<float>(bx), static_cast<float>(by));
  }
  return finish(out, p, r);
}

}  // namespace localization
}  // namespace trolley
