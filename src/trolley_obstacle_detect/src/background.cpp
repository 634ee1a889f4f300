#include "trolley_obstacle_detect/background.h"

#include <cmath>
#include <stdexcept>

namespace trolley_obstacle_detect
{

void StaticBackground::build(const trolley::Grid& grid, double tolerance, int occupied_threshold,
                             bool unknown_is_background)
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

  // Disk of cell offsets within the tolerance (cell centres), then dilate every blocked cell.
  const int r = static_cast<int>(std::ceil(std::max(0.0, tolerance) / grid.resolution));
  std::vector<std::pair<int, int>> disk;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if ((dx * dx + dy * dy) * grid.resolution * grid.resolution <= (tolerance + 0.5 * grid.resolution) *
                                                                        (tolerance + 0.5 * grid.resolution))
        disk.emplace_back(dx, dy);
  mask_.assign(grid.data.size(), 0);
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
      mask_[static_cast<std::size_t>(cy) * width_ + cx] = 1;
      if (!boundary)
        continue;
      for (const auto& [dx, dy] : disk)
      {
        const int nx = cx + dx, ny = cy + dy;
        if (nx >= 0 && ny >= 0 && nx < width_ && ny < height_)
          mask_[static_cast<std::size_t>(ny) * width_ + nx] = 1;
      }
    }
}

double StaticBackground::coverage() const
{
  if (mask_.empty())
    return 0.0;
  std::size_t n = 0;
  for (std::uint8_t m : mask_)
    n += m;
  return static_cast<double>(n) / mask_.size();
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

}  // namespace trolley_obstacle_detect
