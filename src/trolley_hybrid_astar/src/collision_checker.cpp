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
      dist_[static_cast<std::size_t>(y) * width_ + x] = static_cast<float>(d[x] == inf ? 1e9 : std::sqrt(d[x]) * res_);
  }

  // Exact test pieces: the union of the parts as few rectangles. A robot box that reaches beyond
  // the stack's end only adds its cap there when it lies within the stack's width elsewhere.
  const trolley::Box stack = footprint_.parts().front().box;
  exact_pieces_.push_back(stack);
  for (std::size_t k = 1; k < footprint_.parts().size(); ++k)
  {
    const trolley::Box r = footprint_.parts()[k].box;
    const bool within_width = r.y_min >= stack.y_min && r.y_max <= stack.y_max;
    if (within_width && r.x_min >= stack.x_min && r.x_max > stack.x_max)
      exact_pieces_.push_back({ stack.x_max, r.x_max, r.y_min, r.y_max });
    else if (within_width && r.x_max <= stack.x_max && r.x_min < stack.x_min)
      exact_pieces_.push_back({ r.x_min, stack.x_min, r.y_min, r.y_max });
    else if (!(within_width && r.x_min >= stack.x_min && r.x_max <= stack.x_max))
      exact_pieces_.push_back(r);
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
  return std::isfinite(lx) && std::isfinite(ly) && lx >= 0.0 && ly >= 0.0 && lx < width_ * res_ && ly < height_ * res_;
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

namespace
{
/// Visits the row spans of every cell whose closed square meets the rectangle `p` (cell units,
/// corners counter-clockwise): visit(row, first_col, last_col) returns false to stop early.
/// The lowest corner starts the right chain (next corner) and the left chain (previous corner);
/// the opposite corner is the highest. Returns false when a visit stopped.
template <typename Visit>
bool forEachSpan(const std::array<Point2, 4>& p, Visit&& visit)
{
  int ib = 0;
  for (int k = 1; k < 4; ++k)
    if (p[k].y < p[ib].y)
      ib = k;
  const Point2& b = p[ib];
  const Point2& r = p[(ib + 1) % 4];
  const Point2& t = p[(ib + 2) % 4];
  const Point2& l = p[(ib + 3) % 4];
  auto seg = [](const Point2& a, const Point2& c, double v, bool right) {
    const double dy = c.y - a.y;
    if (std::fabs(dy) < 1e-12)
      return right ? std::max(a.x, c.x) : std::min(a.x, c.x);
    return a.x + (v - a.y) * (c.x - a.x) / dy;
  };
  auto xr = [&](double v) { return v <= r.y ? seg(b, r, v, true) : seg(r, t, v, true); };
  auto xl = [&](double v) { return v <= l.y ? seg(b, l, v, false) : seg(l, t, v, false); };
  const int j0 = static_cast<int>(std::floor(b.y)), j1 = static_cast<int>(std::floor(t.y));
  for (int j = j0; j <= j1; ++j)
  {
    const double lo = std::max(static_cast<double>(j), b.y), hi = std::min(j + 1.0, t.y);
    double umax = std::max(xr(lo), xr(hi));
    if (r.y >= lo && r.y <= hi)
      umax = std::max(umax, r.x);
    double umin = std::min(xl(lo), xl(hi));
    if (l.y >= lo && l.y <= hi)
      umin = std::min(umin, l.x);
    if (!visit(j, static_cast<int>(std::floor(umin)), static_cast<int>(std::floor(umax))))
      return false;
  }
  return true;
}
}  // namespace

void GridCollisionChecker::rasterize(const std::array<Point2, 4>& p, std::vector<Span>& spans)
{
  forEachSpan(p, [&](int j, int x0, int x1) {
    spans.push_back({ j, x0, x1 });
    return true;
  });
}

bool GridCollisionChecker::polygonFree(const std::array<Point2, 4>& c) const
{
  return forEachSpan(c, [this](int j, int x0, int x1) { return rowFree(j, x0, x1); });
}

bool GridCollisionChecker::exactLocal(double lx, double ly, double lth) const
{
  for (const auto& box : exact_pieces_)
  {
    auto c = AssemblyFootprint::corners(box, lx, ly, lth);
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
