#ifndef TROLLEY_LOCALIZATION_TEST_SYNTHETIC_H
#define TROLLEY_LOCALIZATION_TEST_SYNTHETIC_H

/// @file synthetic.h
/// Test helpers: synthetic occupancy grids and an exact 2D ray caster (Amanatides-Woo cell walk).

#include <cmath>
#include <random>

#include "trolley_common/grid.h"
#include "trolley_localization/pose2.h"
#include "trolley_localization/scan2d.h"

namespace trolley
{
namespace localization
{
namespace test
{

/// A w x h [m] room with walls one cell thick at resolution res, origin (0, 0), free inside.
inline Grid room(double w, double h, double res)
{
  Grid g;
  g.resolution = res;
  g.width = static_cast<int>(std::lround(w / res));
  g.height = static_cast<int>(std::lround(h / res));
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, 0);
  for (int x = 0; x < g.width; ++x)
    for (int y = 0; y < g.height; ++y)
      if (x == 0 || y == 0 || x == g.width - 1 || y == g.height - 1)
        g.data[static_cast<std::size_t>(y) * g.width + x] = 100;
  return g;
}

/// Marks the cells whose centres are in [x0, x1] x [y0, y1] [m] occupied.
inline void box(Grid& g, double x0, double y0, double x1, double y1)
{
  for (int x = 0; x < g.width; ++x)
    for (int y = 0; y < g.height; ++y)
    {
      double cx, cy;
      g.cellToWorld(x, y, cx, cy);
      if (cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1)
        g.data[static_cast<std::size_t>(y) * g.width + x] = 100;
    }
}

/// Range from (x, y) along angle a to the first occupied cell's boundary, up to max_range [m].
inline double castRay(const Grid& g, double x, double y, double a, double max_range)
{
  const double dx = std::cos(a), dy = std::sin(a);
  double u = (x - g.origin_x) / g.resolution, v = (y - g.origin_y) / g.resolution;
  int cx = static_cast<int>(std::floor(u)), cy = static_cast<int>(std::floor(v));
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double tdx = std::fabs(dx) > 1e-12 ? g.resolution / std::fabs(dx) : 1e30;
  const double tdy = std::fabs(dy) > 1e-12 ? g.resolution / std::fabs(dy) : 1e30;
  double tx = std::fabs(dx) > 1e-12 ? ((dx > 0 ? (cx + 1 - u) : (u - cx)) * g.resolution) / std::fabs(dx) : 1e30;
  double ty = std::fabs(dy) > 1e-12 ? ((dy > 0 ? (cy + 1 - v) : (v - cy)) * g.resolution) / std::fabs(dy) : 1e30;
  double t = 0.0;
  while (t < max_range)
  {
    if (!g.inside(cx, cy))
      return max_range;
    if (g.at(cx, cy) >= 65)
      return t;
    if (tx < ty)
    {
      t = tx;
      tx += tdx;
      cx += sx;
    }
    else
    {
      t = ty;
      ty += tdy;
      cy += sy;
    }
  }
  return max_range;
}

/// A scan of `beams` beams from base pose `pose` (sensor at the base origin), range noise sigma,
/// returns at max_range dropped.
inline Scan2D simulateScan(const Grid& g, const Pose2& pose, int beams, double max_range, double sigma,
                           std::mt19937_64& rng)
{
  std::normal_distribution<double> noise(0.0, sigma);
  Scan2D s;
  for (int i = 0; i < beams; ++i)
  {
    const double a = -M_PI + 2.0 * M_PI * i / beams;
    const double r = castRay(g, pose.x, pose.y, pose.yaw + a, max_range);
    if (r >= max_range)
      continue;
    const double rn = r + (sigma > 0 ? noise(rng) : 0.0);
    s.push(static_cast<float>(rn * std::cos(a)), static_cast<float>(rn * std::sin(a)));
  }
  return s;
}

}  // namespace test
}  // namespace localization
}  // namespace trolley

#endif  // TROLLEY_LOCALIZATION_TEST_SYNTHETIC_H
