#include "trolley_hybrid_astar/collision_checker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

namespace trolley_hybrid_astar
{

namespace
{
/// 1D squared Euclidean distance transform (Felzenszwalb & Huttenlocher 2012), in place.
void edt1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v, std::vector<double>& z, int n)
{
  const double inf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -inf;
  z[1] = inf;
  for (int q = 1; q < n; ++q)
  {
    if (f[q] == inf)
      continue;
    if (f[v[k]] == inf)
    {
      v[k] = q;
      continue;
    }
    double s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k]);
    while (k > 0 && s <= z[k])
    {
      --k;
      s = ((f[q] + q * q) - (f[v[k]] + v[k] * v[k])) / (2.0 * q - 2.0 * v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = inf;
  }
  k = 0;
  for (int q = 0; q < n; ++q)
  {
    while (z[k + 1] < q)
      ++k;
    const double dq = q - v[k];
    d[q] = f[v[k]] == inf ? inf : dq * dq + f[v[k]];
  }
}
}  // namespace

GridCollisionChecker::GridCollisionChecker(const trolley::Grid& grid, const AssemblyFootprint& footprint,
                                           int occupied_threshold, bool unknown_is_occupied, int heading_bins)
  : footprint_(footprint)
{
  if (grid.empty() || static_cast<std::size_t>(grid.width) * grid.height != grid.data.size())
    throw std::invalid_argument("occupancy grid is empty or its data size does not match width x height");
  if (!std::isfinite(grid.resolution) || grid.resolution <= 0.0 || !std::isfinite(grid.origin_x) ||
      !std::isfinite(grid.origin_y) || !std::isfinite(grid.origin_yaw))
    throw std::invalid_argument("occupancy grid has a non-finite or non-positive resolution/origin");
  if (heading_bins < 1)
    throw std::invalid_argument("heading_bins must be >= 1");
  width_ = grid.width;
  height_ = grid.height;
  res_ = grid.resolution;
  origin_x_ = grid.origin_x;
  origin_y_ = grid.origin_y;
  origin_yaw_ = grid.origin_yaw;
  cos_yaw_ = std::cos(origin_yaw_);
  sin_yaw_ = std::sin(origin_yaw_);
  heading_bins_ = heading_bins;

  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  occ_.resize(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const int8_t v = grid.data[i];
    occ_[i] = v < 0 ? (unknown_is_occupied ? 1 : 0) : (v >= occupied_threshold ? 1 : 0);
  }
  row_prefix_.assign(static_cast<std::size_t>(width_ + 1) * height_, 0);
  for (int y = 0; y < height_; ++y)
  {
    int32_t* row = &row_prefix_[static_cast<std::size_t>(y) * (width_ + 1)];
    for (int x = 0; x < width_; ++x)
      row[x + 1] = row[x] + occ_[static_cast<std::size_t>(y) * width_ + x];
  }

  // Distance transform: columns then rows.
  const double inf = std::numeric_limits<double>::infinity();
  const int m = std::max(width_, height_);
  std::vector<double> f(m), d(m), z(m + 1), tmp(n);
  std::vector<int> v(m);
  for (int x = 0; x < width_; ++x)
  {
    for (int y = 0; y < height_; ++y)
      f[y] = occ_[static_cast<std::size_t>(y) * width_ + x] ? 0.0 : inf;
    edt1d(f, d, v, z, height_);
    for (int y = 0; y < height_; ++y)
      tmp[static_cast<std::size_t>(y) * width_ + x] = d[y];
  }
  dist_.resize(n);
  for (int y = 0; y < height_; ++y)
  {
    for (int x = 0; x < width_; ++x)
      f[x] = tmp[static_cast<std::size_t>(y) * width_ + x];
    edt1d(f, d, v, z, width_);
    for (int x = 0; x < width_; ++x)
      dist_[static_cast<std::size_t>(y) * width_ + x] =
          static_cast<float>(d[x] == inf ? 1e9 : std::sqrt(d[x]) * res_);
  }

  const double half_diag = res_ * std::sqrt(0.5);
  free_radius_ = footprint_.circumscribedRadius() + 2.0 * half_diag;
  occupied_radius_ = footprint_.inscribedRadius() - half_diag;

  // Conservative footprint per heading bin: each part inflated by the rotation within the bin and
  // the position within a cell, rasterised about the centre of cell (0, 0).
  const double half_bin = M_PI / heading_bins_;
  const double delta = 2.0 * footprint_.circumscribedRadius() * std::sin(0.5 * half_bin) + half_diag;
  bin_spans_.resize(heading_bins_);
  for (int b = 0; b < heading_bins_; ++b)
  {
    const double th = b * 2.0 * half_bin;
    std::map<int, std::pair<int, int>> rows;
    for (const auto& part : footprint_.parts())
    {
      trolley::Box box = part.box;
      box.x_min -= delta;
      box.x_max += delta;
      box.y_min -= delta;
      box.y_max += delta;
      auto c = AssemblyFootprint::corners(box, 0.5 * res_, 0.5 * res_, th);
      for (auto& p : c)
      {
        p.x /= res_;
        p.y /= res_;
      }
      std::vector<Span> spans;
      rasterize(c, spans);
      for (const auto& s : spans)
      {
        auto it = rows.find(s.dy);
        if (it == rows.end())
          rows[s.dy] = { s.x0, s.x1 };
        else
          it->second = { std::min(it->second.first, s.x0), std::max(it->second.second, s.x1) };
      }
    }
    for (const auto& r : rows)
      bin_spans_[b].push_back({ r.first, r.second.first, r.second.second });
  }
}

void GridCollisionChecker::toLocal(double x, double y, double theta, double& lx, double& ly, double& lth) const
{
  const double dx = x - origin_x_, dy = y - origin_y_;
  lx = cos_yaw_ * dx + sin_yaw_ * dy;
  ly = -sin_yaw_ * dx + cos_yaw_ * dy;
  lth = theta - origin_yaw_;
}

void GridCollisionChecker::toMap(double lx, double ly, double lth, double& x, double& y, double& theta) const
{
  x = origin_x_ + cos_yaw_ * lx - sin_yaw_ * ly;
  y = origin_y_ + sin_yaw_ * lx + cos_yaw_ * ly;
  theta = lth + origin_yaw_;
}

bool GridCollisionChecker::insideMap(double x, double y) const
{
  double lx, ly, lth;
  toLocal(x, y, 0.0, lx, ly, lth);
  return std::isfinite(lx) && std::isfinite(ly) && lx >= 0.0 && ly >= 0.0 && lx < width_ * res_ &&
         ly < height_ * res_;
}

bool GridCollisionChecker::cellOccupied(int cx, int cy) const
{
  if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_)
    return true;
  return occ_[static_cast<std::size_t>(cy) * width_ + cx] != 0;
}

double GridCollisionChecker::obstacleDistance(double x, double y) const
{
  if (!insideMap(x, y))
    return 0.0;
  double lx, ly, lth;
  toLocal(x, y, 0.0, lx, ly, lth);
  const int cx = std::min(width_ - 1, static_cast<int>(lx / res_));
  const int cy = std::min(height_ - 1, static_cast<int>(ly / res_));
  return dist_[static_cast<std::size_t>(cy) * width_ + cx];
}

bool GridCollisionChecker::rowFree(int cy, int x0, int x1) const
{
  if (cy < 0 || cy >= height_ || x0 < 0 || x1 >= width_)
    return false;
  const int32_t* row = &row_prefix_[static_cast<std::size_t>(cy) * (width_ + 1)];
  return row[x1 + 1] == row[x0];
}

void GridCollisionChecker::rasterize(const std::array<Point2, 4>& p, std::vector<Span>& spans)
{
  // p in cell units. Every cell whose closed square meets the convex polygon is listed.
  double vmin = p[0].y, vmax = p[0].y;
  for (const auto& q : p)
  {
    vmin = std::min(vmin, q.y);
    vmax = std::max(vmax, q.y);
  }
  const int j0 = static_cast<int>(std::floor(vmin)), j1 = static_cast<int>(std::floor(vmax));
  for (int j = j0; j <= j1; ++j)
  {
    const double lo = j, hi = j + 1.0;
    double umin = std::numeric_limits<double>::infinity(), umax = -umin;
    for (int e = 0; e < 4; ++e)
    {
      Point2 a = p[e], b = p[(e + 1) % 4];
      if ((a.y < lo && b.y < lo) || (a.y > hi && b.y > hi))
        continue;
      // Clip the edge to lo <= v <= hi.
      auto clip = [&](Point2 s, const Point2& o) {
        if (s.y < lo || s.y > hi)
        {
          const double bound = s.y < lo ? lo : hi;
          const double t = (bound - s.y) / (o.y - s.y);
          s.x += t * (o.x - s.x);
          s.y = bound;
        }
        return s;
      };
      const Point2 ca = clip(a, b), cb = clip(b, a);
      umin = std::min({ umin, ca.x, cb.x });
      umax = std::max({ umax, ca.x, cb.x });
    }
    if (umin <= umax)
      spans.push_back({ j, static_cast<int>(std::floor(umin)), static_cast<int>(std::floor(umax)) });
  }
}

bool GridCollisionChecker::polygonFree(const std::array<Point2, 4>& c) const
{
  thread_local std::vector<Span> spans;
  spans.clear();
  rasterize(c, spans);
  for (const auto& s : spans)
    if (!rowFree(s.dy, s.x0, s.x1))
      return false;
  return true;
}

bool GridCollisionChecker::exactLocal(double lx, double ly, double lth) const
{
  for (const auto& part : footprint_.parts())
  {
    auto c = AssemblyFootprint::corners(part.box, lx, ly, lth);
    for (auto& p : c)
    {
      p.x /= res_;
      p.y /= res_;
    }
    if (!polygonFree(c))
      return false;
  }
  return true;
}

bool GridCollisionChecker::isFree(double x, double y, double theta) const
{
  double lx, ly, lth;
  toLocal(x, y, theta, lx, ly, lth);
  if (!(lx >= 0.0 && ly >= 0.0 && lx < width_ * res_ && ly < height_ * res_) || !std::isfinite(lth))
    return false;
  const int cx = static_cast<int>(lx / res_), cy = static_cast<int>(ly / res_);
  const double d = dist_[static_cast<std::size_t>(cy) * width_ + cx];
  if (d < occupied_radius_)
    return false;
  if (d > free_radius_)
  {
    const double border = std::min({ lx, ly, width_ * res_ - lx, height_ * res_ - ly });
    if (border > footprint_.circumscribedRadius())
      return true;
  }
  const double bin_width = 2.0 * M_PI / heading_bins_;
  int b = static_cast<int>(std::lround(lth / bin_width)) % heading_bins_;
  if (b < 0)
    b += heading_bins_;
  bool coarse_free = true;
  for (const auto& s : bin_spans_[b])
    if (!rowFree(cy + s.dy, cx + s.x0, cx + s.x1))
    {
      coarse_free = false;
      break;
    }
  if (coarse_free)
    return true;
  return exactLocal(lx, ly, lth);
}

bool GridCollisionChecker::isFreeExact(double x, double y, double theta) const
{
  double lx, ly, lth;
  toLocal(x, y, theta, lx, ly, lth);
  if (!std::isfinite(lx) || !std::isfinite(ly) || !std::isfinite(lth))
    return false;
  return exactLocal(lx, ly, lth);
}

CollisionInfo GridCollisionChecker::firstCollision(double x, double y, double theta) const
{
  CollisionInfo info;
  double lx, ly, lth;
  toLocal(x, y, theta, lx, ly, lth);
  if (!std::isfinite(lx) || !std::isfinite(ly) || !std::isfinite(lth))
  {
    info.collides = true;
    info.outside_map = true;
    info.part = "stack";
    return info;
  }
  for (const auto& part : footprint_.parts())
  {
    auto c = AssemblyFootprint::corners(part.box, lx, ly, lth);
    for (auto& p : c)
    {
      p.x /= res_;
      p.y /= res_;
    }
    std::vector<Span> spans;
    rasterize(c, spans);
    for (const auto& s : spans)
      for (int cx = s.x0; cx <= s.x1; ++cx)
        if (cellOccupied(cx, s.dy))
        {
          info.collides = true;
          info.outside_map = cx < 0 || s.dy < 0 || cx >= width_ || s.dy >= height_;
          info.part = part.name;
          info.cell_x = cx;
          info.cell_y = s.dy;
          return info;
        }
  }
  return info;
}

}  // namespace trolley_hybrid_astar
