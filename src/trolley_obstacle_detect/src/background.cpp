#include "trolley_obstacle_detect/background.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace trolley_obstacle_detect
{

void StaticBackground::build(const trolley::Grid& grid, double tolerance, int occupied_threshold,
                             bool unknown_is_background, double max_tolerance)
{
  if (grid.empty() || static_cast<std::size_t>(grid.width) * grid.height != grid.data.size())
    throw std::invalid_argument("static map is empty or its data size does not match width x height");
  if (!std::isfinite(grid.resolution) || grid.resolution <= 0.0)
    throw std::invalid_argument("static map resolution must be > 0");
  width_ = grid.width;
  height_ = grid.height;
  origin_x_ = grid.origin_x;
  origin_y_ = grid.origin_y;
  inv_res_ = 1.0 / grid.resolution;
  cos_ = std::cos(grid.origin_yaw);
  sin_ = std::sin(grid.origin_yaw);
  rotated_ = grid.origin_yaw != 0.0;
  outside_is_background_ = unknown_is_background;
  tolerance_ = std::max(0.0, tolerance);
  max_tolerance_ = std::max(tolerance_, std::isfinite(max_tolerance) ? max_tolerance : 0.0);
  half_cell_ = 0.5 * grid.resolution;

  // Disk of cell offsets within the largest tolerance (cell centres), with their distances; every
  // blocked cell with a free neighbour stamps it (minimum distance).
  const double reach = max_tolerance_ + half_cell_;
  const int r = static_cast<int>(std::ceil(max_tolerance_ / grid.resolution));
  struct Offset
  {
    int dx, dy;
    float d;
  };
  std::vector<Offset> disk;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
    {
      const double d = std::hypot(dx, dy) * grid.resolution;
      if (d <= reach)
        disk.push_back({ dx, dy, static_cast<float>(d) });
    }
  dist_.assign(grid.data.size(), std::numeric_limits<float>::infinity());
  for (int cy = 0; cy < height_; ++cy)
    for (int cx = 0; cx < width_; ++cx)
    {
      const int8_t v = grid.at(cx, cy);
      const bool blocked = v < 0 ? unknown_is_background : v >= occupied_threshold;
      if (!blocked)
        continue;
      // Interior cells of a large block need no dilation of their own: only cells with a free neighbour.
      bool boundary = cx == 0 || cy == 0 || cx == width_ - 1 || cy == height_ - 1;
      for (int k = 0; !boundary && k < 4; ++k)
      {
        const int nx = cx + (k == 0 ? 1 : k == 1 ? -1 : 0), ny = cy + (k == 2 ? 1 : k == 3 ? -1 : 0);
        const int8_t nv = grid.at(nx, ny);
        boundary = !(nv < 0 ? unknown_is_background : nv >= occupied_threshold);
      }
      dist_[static_cast<std::size_t>(cy) * width_ + cx] = 0.0f;
      if (!boundary)
        continue;
      for (const Offset& o : disk)
      {
        const int nx = cx + o.dx, ny = cy + o.dy;
        if (nx >= 0 && ny >= 0 && nx < width_ && ny < height_)
        {
          float& d = dist_[static_cast<std::size_t>(ny) * width_ + nx];
          d = std::min(d, o.d);
        }
      }
    }
}

double StaticBackground::coverage() const
{
  if (dist_.empty())
    return 0.0;
  std::size_t n = 0;
  for (float d : dist_)
    n += d <= tolerance_ + half_cell_ ? 1 : 0;
  return static_cast<double>(n) / dist_.size();
}

void AssemblyFootprint::set(const trolley::AssemblyParams& assembly, double margin)
{
  auto grow = [margin](trolley::Box b) {
    b.x_min -= margin;
    b.x_max += margin;
    b.y_min -= margin;
    b.y_max += margin;
    return b;
  };
  robot_ = grow(assembly.robotBox());
  stack_ = grow(assembly.stackBox());
  boxes_[0].box = robot_;
  boxes_[1].box = robot_;
  boxes_[2].box = stack_;
}

void AssemblyFootprint::setPose(const Pose2& leader, const Pose2& follower)
{
  auto place = [](Posed& p, double x, double y, double th) {
    p.x = x;
    p.y = y;
    p.c = std::cos(th);
    p.s = std::sin(th);
  };
  place(boxes_[0], leader.x, leader.y, leader.theta);
  place(boxes_[1], follower.x, follower.y, follower.theta);
  // The stack: centred on the midpoint, x toward the leader. Its length follows the configured
  // l = kappa(N); the current distance may differ by e_p, covered by the margin.
  place(boxes_[2], 0.5 * (leader.x + follower.x), 0.5 * (leader.y + follower.y),
        std::atan2(leader.y - follower.y, leader.x - follower.x));
}

double AssemblyFootprint::distance(double x, double y) const
{
  double d = std::numeric_limits<double>::infinity();
  for (const Posed& b : boxes_)
  {
    const double dx = x - b.x, dy = y - b.y;
    const double lx = b.c * dx + b.s * dy, ly = -b.s * dx + b.c * dy;
    const double ex = std::max({ 0.0, b.box.x_min - lx, lx - b.box.x_max });
    const double ey = std::max({ 0.0, b.box.y_min - ly, ly - b.box.y_max });
    d = std::min(d, std::hypot(ex, ey));
  }
  return d;
}

}  // namespace trolley_obstacle_detect
