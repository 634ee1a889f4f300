#ifndef TROLLEY_OBSTACLE_DETECT_BACKGROUND_H
#define TROLLEY_OBSTACLE_DETECT_BACKGROUND_H

/// @file background.h
/// What a LiDAR point may be explained by besides a dynamic obstacle: the static map (map-based
/// background subtraction with a tolerance) and the assembly itself (both robots and the stack,
/// posed from /trolley/state). Plain C++ (no PCL, no ROS).

#include <cstdint>
#include <vector>

#include "trolley_common/assembly.h"
#include "trolley_common/grid.h"

namespace trolley_obstacle_detect
{

/// Occupied map cells dilated by a tolerance: a point within `tolerance` of an occupied cell is
/// background. Built once per map; keeps the distance to the nearest occupied cell up to
/// `max_tolerance`, so that the tolerance may grow per point (with its range).
class StaticBackground
{
public:
  /// @param occupied_threshold  cells >= this are occupied (map_server: 65) [-]
  /// @param tolerance           dilation radius of explained(x, y) [m]
  /// @param unknown_is_background  unknown cells (-1) and points outside the map count as background
  /// @param max_tolerance       largest tolerance explained(x, y, tolerance) honours (>= tolerance) [m]
  void build(const trolley::Grid& grid, double tolerance, int occupied_threshold = 65,
             bool unknown_is_background = true, double max_tolerance = 0.0);

  bool ready() const { return !dist_.empty(); }

  /// True if (x, y) [m, map frame] is explained by the map (within the build tolerance).
  bool explained(double x, double y) const { return explained(x, y, tolerance_); }

  /// True if (x, y) lies within `tolerance` [m] (capped at the build's max_tolerance) of an occupied cell.
  bool explained(double x, double y, double tolerance) const
  {
    double dx = x - origin_x_, dy = y - origin_y_;
    if (rotated_)
    {
      const double rx = cos_ * dx + sin_ * dy, ry = -sin_ * dx + cos_ * dy;
      dx = rx;
      dy = ry;
    }
    const double fx = dx * inv_res_, fy = dy * inv_res_;
    if (!(fx >= 0.0 && fy >= 0.0 && fx < width_ && fy < height_))  // also false for NaN
      return outside_is_background_;
    // Cell-centre distance; a cell counts when its centre is within tolerance + half a cell.
    return dist_[static_cast<std::size_t>(static_cast<int>(fy)) * width_ + static_cast<int>(fx)] <=
           std::min(tolerance, max_tolerance_) + half_cell_;
  }

  /// Fraction of cells marked as background (for diagnostics) [-].
  double coverage() const;

private:
  std::vector<float> dist_;  ///< centre distance to the nearest occupied cell [m], capped (beyond: +inf)
  double tolerance_{ 0.0 }, max_tolerance_{ 0.0 }, half_cell_{ 0.0 };
  int width_{ 0 }, height_{ 0 };
  double origin_x_{ 0.0 }, origin_y_{ 0.0 }, inv_res_{ 1.0 };
  double cos_{ 1.0 }, sin_{ 0.0 };
  bool rotated_{ false };
  bool outside_is_background_{ true };
};

/// Planar pose [m, m, rad].
struct Pose2
{
  double x{ 0.0 }, y{ 0.0 }, theta{ 0.0 };
};

/// The assembly's footprint (leader chassis, follower chassis, stack body), each box grown by a
/// margin, posed in the map frame. Boxes from trolley::AssemblyParams.
class AssemblyFootprint
{
public:
  void set(const trolley::AssemblyParams& assembly, double margin);
  /// Poses of the rotation centres; the stack lies between them (reference heading leader - follower).
  void setPose(const Pose2& leader, const Pose2& follower);

  /// True if (x, y) [m, map frame] lies on the assembly.
  bool contains(double x, double y) const
  {
    for (const Posed& b : boxes_)
    {
      const double dx = x - b.x, dy = y - b.y;
      const double lx = b.c * dx + b.s * dy, ly = -b.s * dx + b.c * dy;
      if (lx >= b.box.x_min && lx <= b.box.x_max && ly >= b.box.y_min && ly <= b.box.y_max)
        return true;
    }
    return false;
  }
  /// Distance [m] from (x, y) to the nearest box (0 on the assembly).
  double distance(double x, double y) const;

private:
  struct Posed
  {
    trolley::Box box;
    double x{ 0.0 }, y{ 0.0 }, c{ 1.0 }, s{ 0.0 };
  };
  trolley::Box robot_, stack_;
  Posed boxes_[3];
};

}  // namespace trolley_obstacle_detect

#endif  // TROLLEY_OBSTACLE_DETECT_BACKGROUND_H
