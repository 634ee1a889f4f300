#include "trolley_mapping/correlative_matcher.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace trolley_mapping
{

LikelihoodGrid::LikelihoodGrid(double resolution, double origin_x, double origin_y, int width, int height)
  : resolution_(resolution)
  , origin_x_(origin_x)
  , origin_y_(origin_y)
  , width_(width)
  , height_(height)
{
  if (!(resolution > 0.0) || width < 0 || height < 0 || static_cast<double>(width) * height > 2.0e8)
    throw std::invalid_argument("likelihood grid: resolution must be > 0 and size at most 2e8 cells, got " +
                                std::to_string(width) + " x " + std::to_string(height));
  cells_.assign(static_cast<std::size_t>(width) * height, 0.0f);
}

LikelihoodGrid LikelihoodGrid::fromPoints(const Points2& points, double resolution, double sigma, double margin)
{
  if (points.empty())
    return LikelihoodGrid(resolution, 0.0, 0.0, 0, 0);
  Eigen::Vector2d lo = points.front(), hi = points.front();
  for (const Eigen::Vector2d& p : points)
  {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double x0 = std::floor((lo.x() - margin) / resolution) * resolution;
  const double y0 = std::floor((lo.y() - margin) / resolution) * resolution;
  const int w = static_cast<int>(std::ceil((hi.x() + margin - x0) / resolution)) + 1;
  const int h = static_cast<int>(std::ceil((hi.y() + margin - y0) / resolution)) + 1;
  LikelihoodGrid g(resolution, x0, y0, w, h);
  // Points -> occupied cells (each cell once), then a precomputed kernel around each.
  std::vector<uint8_t> hit(static_cast<std::size_t>(w) * h, 0);
  std::vector<Eigen::Vector2i> cells;
  for (const Eigen::Vector2d& p : points)
  {
    const int cx = static_cast<int>(std::floor((p.x() - x0) / resolution));
    const int cy = static_cast<int>(std::floor((p.y() - y0) / resolution));
    uint8_t& m = hit[static_cast<std::size_t>(cy) * w + cx];
    if (!m)
      cells.emplace_back(cx, cy);
    m = 1;
  }
  const int r = std::max(1, static_cast<int>(std::ceil(3.0 * sigma / resolution)));
  const double k = -0.5 * resolution * resolution / (sigma * sigma);
  std::vector<float> kernel(static_cast<std::size_t>(2 * r + 1) * (2 * r + 1));
  for (int j = -r; j <= r; ++j)
    for (int i = -r; i <= r; ++i)
      kernel[static_cast<std::size_t>(j + r) * (2 * r + 1) + (i + r)] = static_cast<float>(
          std::exp(k * (i * i + j * j)));
  for (const Eigen::Vector2i& c : cells)
    for (int j = std::max(0, c.y() - r); j <= std::min(h - 1, c.y() + r); ++j)
      for (int i = std::max(0, c.x() - r); i <= std::min(w - 1, c.x() + r); ++i)
      {
        float& v = g.cell(i, j);
        v = std::max(v, kernel[static_cast<std::size_t>(j - c.y() + r) * (2 * r + 1) + (i - c.x() + r)]);
      }
  return g;
}

double LikelihoodGrid::score(const Points2& points) const
{
  if (points.empty())
    return 0.0;
  double s = 0.0;
  for (const Eigen::Vector2d& p : points)
    s += at(static_cast<int>(std::floor((p.x() - origin_x_) / resolution_)),
            static_cast<int>(std::floor((p.y() - origin_y_) / resolution_)));
  return s / static_cast<double>(points.size());
}

CorrelativeMatcher::CorrelativeMatcher(LikelihoodGrid grid, int depth)
  : grid_(std::move(grid))
  , depth_(std::max(1, depth))
{
  if (depth_ > 12)
    throw std::invalid_argument("correlative matcher: depth must be in 1..12, got " + std::to_string(depth));
  pad_ = (1 << (depth_ - 1)) - 1;
  level_width_ = grid_.width() + pad_;
  level_height_ = grid_.height() + pad_;
  levels_.resize(static_cast<std::size_t>(depth_));
  for (int h = 1; h < depth_; ++h)
  {
    const int s = 1 << (h - 1);
    std::vector<float>& out = levels_[static_cast<std::size_t>(h)];
    out.assign(static_cast<std::size_t>(level_width_) * level_height_, 0.0f);
    for (int cy = -pad_; cy < grid_.height(); ++cy)
      for (int cx = -pad_; cx < grid_.width(); ++cx)
        out[static_cast<std::size_t>(cy + pad_) * level_width_ + (cx + pad_)] = std::max(
            std::max(levelAt(h - 1, cx, cy), levelAt(h - 1, cx + s, cy)),
            std::max(levelAt(h - 1, cx, cy + s), levelAt(h - 1, cx + s, cy + s)));
  }
}

float CorrelativeMatcher::levelAt(int level, int cx, int cy) const
{
  if (level == 0)
    return grid_.at(cx, cy);
  const int ix = cx + pad_, iy = cy + pad_;
  if (ix < 0 || iy < 0 || ix >= level_width_ || iy >= level_height_)
    return 0.0f;
  return levels_[static_cast<std::size_t>(level)][static_cast<std::size_t>(iy) * level_width_ + ix];
}

float CorrelativeMatcher::bound(const std::vector<Eigen::Vector2i>& cells, int level, int dx, int dy) const
{
  float s = 0.0f;
  for (const Eigen::Vector2i& c : cells)
    s += levelAt(level, c.x() + dx, c.y() + dy);
  return cells.empty() ? 0.0f : s / static_cast<float>(cells.size());
}

bool CorrelativeMatcher::excluded(const Candidate& c, const Exclusion& ex) const
{
  if (!ex.active || c.angle < ex.angle_lo || c.angle > ex.angle_hi)
    return false;
  const int size = (1 << c.level) - 1;  // the block [dx, dx + size] lies inside the excluded box
  return c.dx >= ex.dx_lo && c.dx + size <= ex.dx_hi && c.dy >= ex.dy_lo && c.dy + size <= ex.dy_hi;
}

CorrelativeMatcher::Candidate CorrelativeMatcher::search(const std::vector<std::vector<Eigen::Vector2i>>& rotated,
                                                         int window, const Exclusion& ex, float min_score,
                                                         long& leaves) const
{
  Candidate best{ -1, 0, 0, 0, min_score };
  const auto byBound = [](const Candidate& a, const Candidate& b) { return a.bound > b.bound; };
  std::function<void(const Candidate&)> expand = [&](const Candidate& c) {
    if (c.bound <= best.bound)
      return;
    if (c.level == 0)
    {
      best = c;  // excluded leaves never get here
      return;
    }
    const int s = 1 << (c.level - 1);
    Candidate children[4];
    int n = 0;
    for (int ox = 0; ox <= s; ox += s)
      for (int oy = 0; oy <= s; oy += s)
      {
        Candidate child{ c.angle, c.dx + ox, c.dy + oy, c.level - 1, 0.0f };
        if (child.dx > window || child.dy > window || excluded(child, ex))
          continue;
        child.bound = bound(rotated[static_cast<std::size_t>(c.angle)], child.level, child.dx, child.dy);
        leaves += child.level == 0 ? 1 : 0;
        children[n++] = child;
      }
    for (int i = 1; i < n; ++i)  // insertion sort by bound, descending (n <= 4)
      for (int j = i; j > 0 && children[j].bound > children[j - 1].bound; --j)
        std::swap(children[j], children[j - 1]);
    for (int i = 0; i < n; ++i)
      expand(children[i]);
  };
  const int top = depth_ - 1, size = 1 << top;
  std::vector<Candidate> roots;
  for (int a = 0; a < static_cast<int>(rotated.size()); ++a)
    for (int dx = -window; dx <= window; dx += size)
      for (int dy = -window; dy <= window; dy += size)
      {
        Candidate c{ a, dx, dy, top, 0.0f };
        if (excluded(c, ex))
          continue;
        c.bound = bound(rotated[static_cast<std::size_t>(a)], top, dx, dy);
        leaves += top == 0 ? 1 : 0;
        roots.push_back(c);
      }
  std::sort(roots.begin(), roots.end(), byBound);
  for (const Candidate& c : roots)
  {
    if (c.bound <= best.bound)
      break;
    expand(c);
  }
  return best;
}

CorrelativeResult CorrelativeMatcher::match(const Points2& scan, const Pose2& initial,
                                            const CorrelativeSearch& search_params) const
{
  CorrelativeResult r;
  if (scan.empty() || grid_.empty() || !initial.finite())
    return r;
  const double res = grid_.resolution();
  double step = search_params.angular_step;
  if (!(step > 0.0))
  {
    double r_max = 0.0;
    for (const Eigen::Vector2d& p : scan)
      r_max = std::max(r_max, p.norm());
    r_max = std::max(r_max, 2.0 * res);
    step = std::acos(std::max(-1.0, 1.0 - res * res / (2.0 * r_max * r_max)));
  }
  const int k = std::max(0, static_cast<int>(std::ceil(std::max(0.0, search_params.angular_window) / step)));
  const int window = std::max(0, static_cast<int>(std::ceil(std::max(0.0, search_params.linear_window) / res)));
  std::vector<std::vector<Eigen::Vector2i>> rotated(static_cast<std::size_t>(2 * k + 1));
  for (int a = 0; a <= 2 * k; ++a)
  {
    const double yaw = initial.yaw + (a - k) * step, c = std::cos(yaw), s = std::sin(yaw);
    std::vector<Eigen::Vector2i>& cells = rotated[static_cast<std::size_t>(a)];
    cells.reserve(scan.size());
    for (const Eigen::Vector2d& p : scan)
      cells.emplace_back(static_cast<int>(std::floor((initial.x + c * p.x() - s * p.y() - grid_.originX()) / res)),
                         static_cast<int>(std::floor((initial.y + s * p.x() + c * p.y() - grid_.originY()) / res)));
  }
  r.candidates = static_cast<long>(2 * k + 1) * (2 * window + 1) * (2 * window + 1);
  const Candidate best = search(rotated, window, Exclusion(), 0.0f, r.leaves);
  if (best.angle < 0)
    return r;
  r.found = true;
  r.score = best.bound;
  r.pose = { initial.x + best.dx * res, initial.y + best.dy * res,
             trolley::wrapAngle(initial.yaw + (best.angle - k) * step) };
  if (search_params.find_second)
  {
    Exclusion ex;
    ex.active = true;
    const int ea = static_cast<int>(std::floor(search_params.exclusion_angle / step));
    const int er = static_cast<int>(std::floor(search_params.exclusion_radius / res));
    ex.angle_lo = best.angle - ea;
    ex.angle_hi = best.angle + ea;
    ex.dx_lo = best.dx - er;
    ex.dx_hi = best.dx + er;
    ex.dy_lo = best.dy - er;
    ex.dy_hi = best.dy + er;
    long more = 0;
    // Leaves inside the exclusion are pruned by the block test at level 0 (size 0).
    const Candidate second = search(rotated, window, ex, 0.0f, more);
    r.leaves += more;
    r.second_score = second.angle < 0 ? 0.0 : second.bound;
  }
  return r;
}

Points2 overlappingPoints(const Points2& scan, const Pose2& pose, const Points2& submap, double max_distance)
{
  Points2 out;
  if (!(max_distance > 0.0) || submap.empty())
    return out;
  // The submap's points hashed by cells of max_distance: a point's neighbours are in its 3 x 3 cells.
  const auto key = [&](long long cx, long long cy) { return ((cx + (1LL << 30)) << 31) ^ (cy + (1LL << 30)); };
  std::unordered_map<long long, std::vector<Eigen::Vector2d>> cells;
  for (const Eigen::Vector2d& q : submap)
    cells[key(static_cast<long long>(std::floor(q.x() / max_distance)),
              static_cast<long long>(std::floor(q.y() / max_distance)))]
        .push_back(q);
  const double d2 = max_distance * max_distance;
  for (const Eigen::Vector2d& p : scan)
  {
    const Eigen::Vector2d w = pose.apply(p);
    const long long cx = static_cast<long long>(std::floor(w.x() / max_distance));
    const long long cy = static_cast<long long>(std::floor(w.y() / max_distance));
    bool near = false;
    for (long long dx = -1; dx <= 1 && !near; ++dx)
      for (long long dy = -1; dy <= 1 && !near; ++dy)
      {
        const auto it = cells.find(key(cx + dx, cy + dy));
        if (it == cells.end())
          continue;
        for (const Eigen::Vector2d& q : it->second)
          if ((q - w).squaredNorm() <= d2)
          {
            near = true;
            break;
          }
      }
    if (near)
      out.push_back(p);
  }
  return out;
}

}  // namespace trolley_mapping
