/// @file passing.cpp
/// Passability of a person ahead (passing.h). No ROS.

#include "trolley_fsa/passing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "selector_text.h"

namespace trolley_fsa
{
namespace
{
using detail::format;

/// One side's figures.
struct Side
{
  int sigma{ 0 };
  double room{ 0.0 };
  double shift{ 0.0 };
  bool usable{ false };
  std::string why_not;
};
}  // namespace

double freeDistance(const trolley::Grid& grid, double x, double y, double ux, double uy, double limit)
{
  if (grid.empty() || !(grid.resolution > 0.0))
    return 0.0;
  const double step = std::min(grid.resolution, 0.05);
  for (double s = 0.0; s < limit; s += step)
  {
    int cx = 0, cy = 0;
    grid.worldToCell(x + s * ux, y + s * uy, cx, cy);
    if (grid.occupied(cx, cy))
      return s;
  }
  return limit;
}

PassAssessment assessPass(const trolley::Grid& grid, const std::vector<PathPoint>& path, const PassPerson& person,
                          double width, double gap, double speed, int previous_side, const PassLimits& lim)
{
  PassAssessment a;
  const bool finite = std::isfinite(person.x) && std::isfinite(person.y) && std::isfinite(person.vx) &&
                      std::isfinite(person.vy) && std::isfinite(person.radius) && std::isfinite(gap) &&
                      std::isfinite(speed);
  if (!finite)
  {
    a.why_not = "no usable position or velocity";
    return a;
  }
  if (grid.empty())
  {
    a.why_not = "no map";
    return a;
  }
  // Nearest segment of the path: station, tangent, lateral offset.
  double best = std::numeric_limits<double>::infinity(), along = 0.0, tx = 1.0, ty = 0.0;
  bool have_segment = false;
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
  {
    const double sx = path[i + 1].x - path[i].x, sy = path[i + 1].y - path[i].y;
    const double len = std::hypot(sx, sy);
    if (!(len > 1e-9) || !std::isfinite(len))
      continue;
    const double ux = sx / len, uy = sy / len;
    const double px = person.x - path[i].x, py = person.y - path[i].y;
    const double u = std::clamp(px * ux + py * uy, 0.0, len);
    const double dist = std::hypot(px - u * ux, py - u * uy);
    if (dist < best)
    {
      best = dist;
      a.station = along + u;
      a.lateral = ux * py - uy * px;
      tx = ux;
      ty = uy;
      have_segment = true;
    }
    along += len;
  }
  if (!have_segment)
  {
    a.why_not = "no path ahead";
    return a;
  }
  const double nx = -ty, ny = tx;  // left normal
  const double r = std::max(0.0, person.radius);
  const double v_t = person.vx * tx + person.vy * ty, v_n = person.vx * nx + person.vy * ny;
  const double closing = speed - v_t;
  a.time_to_meet = closing > 0.05 ? std::max(0.0, gap) / closing : std::numeric_limits<double>::infinity();

  const double step = std::max(grid.resolution, 0.15);  // finer than any obstacle worth a look-up
  const int k_max = static_cast<int>(std::ceil(lim.check_length / step));
  Side sides[2];
  for (int i = 0; i < 2; ++i)
  {
    Side& sd = sides[i];
    sd.sigma = i == 0 ? 1 : -1;
    const bool keeping = previous_side == sd.sigma;
    const double e = r + std::max(0.0, sd.sigma * v_n * lim.time_horizon);
    const double needed = e + lim.social_distance + lim.wall_margin + width;
    const double limit = needed + lim.hysteresis + 0.5;
    double wall = limit;
    for (int k = -k_max; k <= k_max && wall > 0.0; ++k)
    {
      const double qx = person.x + k * step * tx, qy = person.y + k * step * ty;
      wall = std::min(wall, freeDistance(grid, qx, qy, sd.sigma * nx, sd.sigma * ny, wall));
    }
    sd.room = wall - needed;
    // Centre of the assembly needed at sigma * (d + sigma (e + social + width / 2)) >= 0 from the path.
    sd.shift = std::max(0.0, sd.sigma * a.lateral + e + lim.social_distance + 0.5 * width);
    const double margin = keeping ? 0.0 : lim.hysteresis;
    if (sd.room < margin)
    {
      sd.why_not = format("no room beside (%.2f m short)", margin - sd.room);
      continue;
    }
    // Still to move aside: there must be time to (head-on people, a fast approach).
    if (sd.shift > 0.0 && std::isfinite(a.time_to_meet) &&
        (a.time_to_meet < lim.min_time || sd.shift + margin > lim.lateral_speed * a.time_to_meet))
    {
      sd.why_not = format("met in %.1f s, too soon to move %.2f m aside", a.time_to_meet, sd.shift);
      continue;
    }
    sd.usable = true;
  }
  // The side being passed while it stays usable, else the usable one that needs the smaller shift.
  const Side* pick = nullptr;
  const Side* keep = nullptr;
  for (const Side& sd : sides)
  {
    if (!sd.usable)
      continue;
    if (sd.sigma == previous_side)
      keep = &sd;
    if (!pick || sd.shift < pick->shift)
      pick = &sd;
  }
  if (keep)
    pick = keep;
  if (!pick)
  {
    // Report the more promising side: the one with more room, on a tie the smaller shift.
    const bool first = sides[0].room > sides[1].room + 1e-9 ||
                       (std::fabs(sides[0].room - sides[1].room) <= 1e-9 && sides[0].shift <= sides[1].shift);
    const Side& s = first ? sides[0] : sides[1];
    a.room = s.room;
    a.shift = s.shift;
    a.why_not = s.why_not;
    return a;
  }
  a.passable = true;
  a.side = pick->sigma;
  a.room = pick->room;
  a.shift = pick->shift;
  return a;
}

}  // namespace trolley_fsa
