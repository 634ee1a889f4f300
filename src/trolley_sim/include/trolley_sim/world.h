#ifndef TROLLEY_SIM_WORLD_H
#define TROLLEY_SIM_WORLD_H

/// @file world.h
/// The static world: the occupancy grid extruded to walls of a given height, with the
/// geometric queries the simulator needs (no ROS).

#include <cstdint>
#include <functional>
#include <vector>

#include "trolley_common/grid.h"

namespace trolley_sim
{

/// A 2D point / vector [m].
struct Vec2
{
  double x{ 0.0 };
  double y{ 0.0 };
};

/// An oriented rectangle in the map frame: centre, heading and half extents [m, rad].
struct OrientedBox
{
  Vec2 centre;
  double yaw{ 0.0 };
  double half_length{ 0.0 };  ///< along the heading
  double half_width{ 0.0 };   ///< across the heading
};

/// Distance from point p to the box (0 inside) and the unit vector from the box's closest
/// point to p (undefined direction when inside: points from the centre).
double distanceToBox(const OrientedBox& b, const Vec2& p, Vec2* away = nullptr);

/// True when two oriented boxes overlap (separating axis test).
bool boxesOverlap(const OrientedBox& a, const OrientedBox& b);

/// The map as walls. Cells are walls when occupied (>= threshold) or unknown (when configured);
/// everything outside the grid is a wall.
class World
{
public:
  World() = default;
  /// @param grid the static map; @param wall_height [m]
  World(const trolley::Grid& grid, double wall_height, int occupied_threshold = 65, bool unknown_is_obstacle = true);

  const trolley::Grid& grid() const { return grid_; }
  double wallHeight() const { return wall_height_; }
  bool empty() const { return grid_.empty(); }

  /// Wall test of a cell (outside the grid = wall).
  bool wall(int cx, int cy) const
  {
    if (!grid_.inside(cx, cy))
      return true;
    return walls_[static_cast<std::size_t>(cy) * grid_.width + cx] != 0;
  }
  /// Wall test of the cell containing a map-frame point.
  bool wallAt(double x, double y) const;

  /// True when the box covers a wall cell; *where receives the centre of one such cell.
  bool boxHitsWall(const OrientedBox& b, Vec2* where = nullptr) const;
  /// True when the disc covers a wall cell; *where receives the centre of one such cell.
  bool discHitsWall(const Vec2& c, double radius, Vec2* where = nullptr) const;

  /// Distance from p to the nearest wall cell's centre (approximate Euclidean distance field,
  /// capped at the field's range) and the unit vector pointing away from that wall [m].
  /// Returns a large value (the cap) where no wall is within range.
  double wallDistance(const Vec2& p, Vec2* away = nullptr) const;

  /// Builds the distance field used by wallDistance() out to max_range [m] (done on demand).
  void buildDistanceField(double max_range);

private:
  /// First wall cell within r of c (cells as boxes) for which `hits` is true; writes its centre.
  bool firstWallCell(const Vec2& c, double r, const std::function<bool(const OrientedBox&)>& hits, Vec2* where) const;

  trolley::Grid grid_;
  double wall_height_{ 2.0 };
  std::vector<uint8_t> walls_;
  std::vector<int32_t> nearest_;  ///< per cell: index of the nearest wall cell, or -1
  double field_range_{ 0.0 };
};

}  // namespace trolley_sim

#endif  // TROLLEY_SIM_WORLD_H
