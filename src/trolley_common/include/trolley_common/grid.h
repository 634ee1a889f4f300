#ifndef TROLLEY_COMMON_GRID_H
#define TROLLEY_COMMON_GRID_H

/// @file grid.h
/// A 2D occupancy grid with nav_msgs/OccupancyGrid semantics, without ROS: row-major cells,
/// row 0 at the origin (bottom of the map), values -1 unknown, 0 free .. 100 occupied.

#include <cmath>
#include <cstdint>
#include <vector>

namespace trolley
{

struct Grid
{
  int width{ 0 };             ///< cells along x
  int height{ 0 };            ///< cells along y
  double resolution{ 0.05 };  ///< cell edge [m]
  double origin_x{ 0.0 };     ///< map-frame position of cell (0, 0)'s lower-left corner [m]
  double origin_y{ 0.0 };     ///< [m]
  double origin_yaw{ 0.0 };   ///< rotation of the grid in the map frame [rad] (map_server: usually 0)
  std::vector<int8_t> data;   ///< width * height values

  bool empty() const { return width <= 0 || height <= 0 || data.empty(); }
  bool inside(int cx, int cy) const { return cx >= 0 && cy >= 0 && cx < width && cy < height; }
  int8_t at(int cx, int cy) const { return data[static_cast<std::size_t>(cy) * width + cx]; }

  /// Map-frame point -> cell indices (floor). Returns false when outside the grid.
  bool worldToCell(double x, double y, int& cx, int& cy) const
  {
    double dx = x - origin_x, dy = y - origin_y;
    if (origin_yaw != 0.0)
    {
      const double c = std::cos(origin_yaw), s = std::sin(origin_yaw);
      const double rx = c * dx + s * dy, ry = -s * dx + c * dy;
      dx = rx;
      dy = ry;
    }
    cx = static_cast<int>(std::floor(dx / resolution));
    cy = static_cast<int>(std::floor(dy / resolution));
    return inside(cx, cy);
  }

  /// Centre of a cell in the map frame [m].
  void cellToWorld(int cx, int cy, double& x, double& y) const
  {
    const double lx = (cx + 0.5) * resolution, ly = (cy + 0.5) * resolution;
    const double c = std::cos(origin_yaw), s = std::sin(origin_yaw);
    x = origin_x + c * lx - s * ly;
    y = origin_y + s * lx + c * ly;
  }

  /// Occupied (>= threshold) or unknown cells count as blocked when unknown_is_occupied.
  bool occupied(int cx, int cy, int threshold = 65, bool unknown_is_occupied = true) const
  {
    if (!inside(cx, cy))
      return true;
    const int8_t v = at(cx, cy);
    return v < 0 ? unknown_is_occupied : v >= threshold;
  }
};

}  // namespace trolley

#endif  // TROLLEY_COMMON_GRID_H
