#include "trolley_sim/world.h"

#include <functional>

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolley_sim
{

double distanceToBox(const OrientedBox& b, const Vec2& p, Vec2* away)
{
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const double dx = p.x - b.centre.x, dy = p.y - b.centre.y;
  const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
  const double qx = std::clamp(lx, -b.half_length, b.half_length);
  const double qy = std::clamp(ly, -b.half_width, b.half_width);
  double ex = lx - qx, ey = ly - qy;
  double d = std::hypot(ex, ey);
  if (away)
  {
    if (d < 1e-9)
    {
      ex = lx;
      ey = ly;
      const double n = std::hypot(ex, ey);
      ex = n > 1e-9 ? ex / n : 1.0;
      ey = n > 1e-9 ? ey / n : 0.0;
    }
    else
    {
      ex /= d;
      ey /= d;
    }
    away->x = c * ex - s * ey;
    away->y = s * ex + c * ey;
  }
  return d;
}

namespace
{
void boxCorners(const OrientedBox& b, Vec2 out[4])
{
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const double sx[4] = { 1, -1, -1, 1 }, sy[4] = { 1, 1, -1, -1 };
  for (int i = 0; i < 4; ++i)
  {
    const double lx = sx[i] * b.half_length, ly = sy[i] * b.half_width;
    out[i] = { b.centre.x + c * lx - s * ly, b.centre.y + s * lx + c * ly };
  }
}

bool separated(const OrientedBox& a, const Vec2 ca[4], const Vec2 cb[4])
{
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  const Vec2 axes[2] = { { c, s }, { -s, c } };
  for (const Vec2& ax : axes)
  {
    double amin = std::numeric_limits<double>::max(), amax = -amin, bmin = amin, bmax = -amin;
    for (int i = 0; i < 4; ++i)
    {
      const double pa = ca[i].x * ax.x + ca[i].y * ax.y, pb = cb[i].x * ax.x + cb[i].y * ax.y;
      amin = std::min(amin, pa);
      amax = std::max(amax, pa);
      bmin = std::min(bmin, pb);
      bmax = std::max(bmax, pb);
    }
    if (amax < bmin || bmax < amin)
      return true;
  }
  return false;
}
}  // namespace

bool boxesOverlap(const OrientedBox& a, const OrientedBox& b)
{
  Vec2 ca[4], cb[4];
  boxCorners(a, ca);
  boxCorners(b, cb);
  return !separated(a, ca, cb) && !separated(b, cb, ca);
}

World::World(const trolley::Grid& grid, double wall_height, int occupied_threshold, bool unknown_is_obstacle)
  : grid_(grid)
  , wall_height_(wall_height)
{
  walls_.assign(grid_.data.size(), 0);
  for (std::size_t i = 0; i < grid_.data.size(); ++i)
  {
    const int8_t v = grid_.data[i];
    walls_[i] = (v < 0 ? unknown_is_obstacle : v >= occupied_threshold) ? 1 : 0;
  }
}

bool World::wallAt(double x, double y) const
{
  int cx, cy;
  grid_.worldToCell(x, y, cx, cy);
  return wall(cx, cy);
}

bool World::firstWallCell(const Vec2& c, double r, const std::function<bool(const OrientedBox&)>& hits,
                          Vec2* where) const
{
  if (grid_.empty())
    return false;
  int cx0, cy0, cx1, cy1;
  grid_.worldToCell(c.x - r, c.y - r, cx0, cy0);
  grid_.worldToCell(c.x + r, c.y + r, cx1, cy1);
  if (cx0 > cx1)
    std::swap(cx0, cx1);
  if (cy0 > cy1)
    std::swap(cy0, cy1);
  const double half = 0.5 * grid_.resolution;
  for (int cy = cy0; cy <= cy1; ++cy)
    for (int cx = cx0; cx <= cx1; ++cx)
    {
      if (!wall(cx, cy))
        continue;
      Vec2 p;
      grid_.cellToWorld(cx, cy, p.x, p.y);
      if (hits(OrientedBox{ p, grid_.origin_yaw, half, half }))
      {
        if (where)
          *where = p;
        return true;
      }
    }
  return false;
}

bool World::boxHitsWall(const OrientedBox& b, Vec2* where) const
{
  // Every wall cell whose centre lies within the box's circumradius plus a cell, tested exactly.
  const double r = std::hypot(b.half_length, b.half_width) + grid_.resolution;
  return firstWallCell(
      b.centre, r, [&b](const OrientedBox& cell) { return boxesOverlap(b, cell); }, where);
}

bool World::discHitsWall(const Vec2& c, double radius, Vec2* where) const
{
  return firstWallCell(
      c, radius + grid_.resolution, [&c, radius](const OrientedBox& cell) { return distanceToBox(cell, c) < radius; },
      where);
}

void World::buildDistanceField(double max_range)
{
  if (grid_.empty() || (max_range <= field_range_ && !nearest_.empty()))
    return;
  field_range_ = max_range;
  const int w = grid_.width, h = grid_.height;
  nearest_.assign(static_cast<std::size_t>(w) * h, -1);
  auto d2 = [w](int a, int b) {
    const long dx = a % w - b % w, dy = a / w - b / w;
    return dx * dx + dy * dy;
  };
  for (int i = 0; i < w * h; ++i)
    if (walls_[static_cast<std::size_t>(i)])
      nearest_[static_cast<std::size_t>(i)] = i;
  // Two-pass nearest-site propagation (8-neighbour vector distance transform, approximate).
  const int dxs[4] = { -1, 1, 0, -1 }, dys[4] = { 0, -1, -1, -1 };
  auto relax = [&](int x, int y, int sign) {
    const int i = y * w + x;
    int32_t best = nearest_[static_cast<std::size_t>(i)];
    long best_d = best >= 0 ? d2(i, best) : std::numeric_limits<long>::max();
    for (int k = 0; k < 4; ++k)
    {
      const int nx = x + sign * dxs[k], ny = y + sign * dys[k];
      if (nx < 0 || ny < 0 || nx >= w || ny >= h)
        continue;
      const int32_t s = nearest_[static_cast<std::size_t>(ny * w + nx)];
      if (s < 0)
        continue;
      const long dd = d2(i, s);
      if (dd < best_d)
      {
        best_d = dd;
        best = s;
      }
    }
    nearest_[static_cast<std::size_t>(i)] = best;
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      relax(x, y, 1);
  for (int y = h - 1; y >= 0; --y)
    for (int x = w - 1; x >= 0; --x)
      relax(x, y, -1);
}

double World::wallDistance(const Vec2& p, Vec2* away) const
{
  const double cap = field_range_ > 0.0 ? field_range_ : 1e6;
  if (grid_.empty() || nearest_.empty())
    return cap;
  int cx, cy;
  if (!grid_.worldToCell(p.x, p.y, cx, cy))
  {
    if (away)
      *away = { 0.0, 0.0 };
    return 0.0;
  }
  const int32_t s = nearest_[static_cast<std::size_t>(cy) * grid_.width + cx];
  if (s < 0)
    return cap;
  Vec2 q;
  grid_.cellToWorld(s % grid_.width, s / grid_.width, q.x, q.y);
  // Distance to the wall cell's surface rather than its centre.
  const OrientedBox cell{ q, grid_.origin_yaw, 0.5 * grid_.resolution, 0.5 * grid_.resolution };
  const double d = distanceToBox(cell, p, away);
  return std::min(d, cap);
}

}  // namespace trolley_sim
