#ifndef TROLLEY_COMMON_ASSEMBLY_H
#define TROLLEY_COMMON_ASSEMBLY_H

/// @file assembly.h
/// Geometry of the two-robot trolley assembly, shared by every package (no ROS).
/// The values come from config/assembly.yaml, loaded under /trolley/assembly/ (see
/// trolley_common/assembly_reader.h for the strict reading of a parameter tree and
/// trolley_common/ros_conversions.h for the ROS loader, trolley::loadAssembly()).

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "trolley_common/angles.h"  // wrapAngle(), here since every package got it from this header
#include "trolley_common/validation.h"

namespace trolley
{

/// A rectangle in a body frame: x in [x_min, x_max], y in [y_min, y_max] [m].
struct Box
{
  double x_min{ 0.0 };
  double x_max{ 0.0 };
  double y_min{ 0.0 };
  double y_max{ 0.0 };
};

/// The assembly's dimensions. Defaults match config/assembly.yaml.
struct AssemblyParams
{
  int trolley_count{ 3 };                 ///< number of nested trolleys N [-]
  std::vector<double> stack_length_table{ ///< kappa(N) for N = 1.. [m]
                                          1.2063, 1.3996, 1.5929, 1.7862, 1.9795, 2.1728,
                                          2.3661, 2.5594, 2.7527, 2.9460, 3.1393, 3.3326
  };
  double trolley_width{ 0.56 };     ///< [m]
  double trolley_height{ 1.00 };    ///< [m]
  double nesting_pitch{ 0.1933 };   ///< [m]
  double stack_overhang{ 0.10 };    ///< stack extent beyond each rotation centre [m]
  double robot_length{ 0.60 };      ///< chassis length, centred on base_link [m]
  double robot_width{ 0.50 };       ///< [m]
  double wheel_radius{ 0.085 };     ///< [m]
  double wheel_separation{ 0.42 };  ///< [m]
  double marker_radius{ 0.05 };     ///< [m]
  double marker_z_min{ 1.10 };      ///< [m]
  double marker_z_max{ 1.50 };      ///< [m]
  double leader_lidar_x{ 0.20 };    ///< [m] in leader/base_link
  double leader_lidar_z{ 1.30 };    ///< [m]
  double follower_lidar_x{ 0.20 };  ///< [m] in follower/base_link
  double follower_lidar_z{ 1.30 };  ///< [m]
  double bearing_limit{ 0.7854 };   ///< passive joint limit [rad]
  double safety_margin{ 0.10 };     ///< planning footprint margin [m]

  /// l = kappa(N): nominal distance between the rotation centres [m].
  double stackLength() const { return stack_length_table.at(static_cast<std::size_t>(trolley_count - 1)); }

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const
  {
    const auto positive = [](double v, const char* name) {
      requirePositive(v, std::string("assembly parameter '") + name + "'");
    };
    if (trolley_count < 1 || static_cast<std::size_t>(trolley_count) > stack_length_table.size())
      throw std::invalid_argument("assembly parameter 'trolley_count' = " + std::to_string(trolley_count) +
                                  " is outside stack_length_table (1.." + std::to_string(stack_length_table.size()) +
                                  ")");
    for (double l : stack_length_table)
      positive(l, "stack_length_table");
    positive(trolley_width, "trolley.width");
    positive(trolley_height, "trolley.height");
    positive(robot_length, "robot.length");
    positive(robot_width, "robot.width");
    positive(wheel_radius, "robot.wheel_radius");
    positive(wheel_separation, "robot.wheel_separation");
    positive(nesting_pitch, "trolley.nesting_pitch");
    positive(marker_radius, "marker.radius");
    positive(bearing_limit, "bearing_limit");
    if (!(bearing_limit <= 0.5 * M_PI))
      throw std::invalid_argument("assembly parameter 'bearing_limit' must be <= pi/2 [rad], got " +
                                  std::to_string(bearing_limit));
    const auto finite = [](double v, const char* name) {
      requireFinite(v, std::string("assembly parameter '") + name + "'");
    };
    finite(marker_z_min, "marker.z_min");
    finite(marker_z_max, "marker.z_max");
    finite(leader_lidar_x, "lidar.leader.x");
    finite(follower_lidar_x, "lidar.follower.x");
    positive(leader_lidar_z, "lidar.leader.z");
    positive(follower_lidar_z, "lidar.follower.z");
    if (!(marker_z_max > marker_z_min))
      throw std::invalid_argument("assembly parameter 'marker.z_max' must exceed 'marker.z_min'");
    requireNonNegative(safety_margin, "assembly parameter 'safety_margin'");
    requireNonNegative(stack_overhang, "assembly parameter 'stack_overhang'");
  }

  /// Stack body in the assembly frame (origin at the midpoint, x toward the leader) [m].
  Box stackBox() const
  {
    const double h = 0.5 * stackLength() + stack_overhang;
    return { -h, h, -0.5 * trolley_width, 0.5 * trolley_width };
  }

  /// One robot's chassis in its own base_link frame [m].
  Box robotBox() const { return { -0.5 * robot_length, 0.5 * robot_length, -0.5 * robot_width, 0.5 * robot_width }; }
};

}  // namespace trolley

#endif  // TROLLEY_COMMON_ASSEMBLY_H
