#ifndef TROLLEY_COMMON_ASSEMBLY_READER_H
#define TROLLEY_COMMON_ASSEMBLY_READER_H

/// @file assembly_reader.h
/// Strict reading of the assembly (config/assembly.yaml, under /trolley/assembly) from a parameter
/// tree: every key is type-, finiteness- and range-checked and named in full in the error
/// ("/trolley/assembly/robot/wheel_radius: expected a number, got string 'abc'"), then the
/// cross-checks of AssemblyParams::validate() run. No ROS node handle: gtests build the tree.
/// The ROS loader is trolley::loadAssembly() (ros_conversions.h).

#include <cmath>
#include <string>

#include "trolley_common/assembly.h"
#include "trolley_common/params.h"

namespace trolley
{

/// Every key of config/assembly.yaml with its bounds; missing keys keep the AssemblyParams default.
/// Throws ParamError (a std::invalid_argument) naming the key, or std::invalid_argument from
/// AssemblyParams::validate() (e.g. trolley_count beyond the table, marker z_max <= z_min).
inline AssemblyParams readAssembly(const ParamReader& r)
{
  AssemblyParams p;
  p.trolley_count = r.integer("trolley_count", p.trolley_count, Bounds::atLeast(1));
  p.stack_length_table = r.numbers("stack_length_table", p.stack_length_table, Bounds::positive(), 1);
  if (static_cast<std::size_t>(p.trolley_count) > p.stack_length_table.size())
    throw ParamError(r.fullName("trolley_count"), "is " + std::to_string(p.trolley_count) + " but " +
                                                      r.fullName("stack_length_table") + " has lengths for 1.." +
                                                      std::to_string(p.stack_length_table.size()) + " trolleys");
  p.trolley_width = r.number("trolley/width", p.trolley_width, Bounds::positive());
  p.trolley_height = r.number("trolley/height", p.trolley_height, Bounds::positive());
  p.nesting_pitch = r.number("trolley/nesting_pitch", p.nesting_pitch, Bounds::positive());
  p.stack_overhang = r.number("stack_overhang", p.stack_overhang, Bounds::nonNegative());
  p.robot_length = r.number("robot/length", p.robot_length, Bounds::positive());
  p.robot_width = r.number("robot/width", p.robot_width, Bounds::positive());
  p.wheel_radius = r.number("robot/wheel_radius", p.wheel_radius, Bounds::positive());
  p.wheel_separation = r.number("robot/wheel_separation", p.wheel_separation, Bounds::positive());
  p.marker_radius = r.number("marker/radius", p.marker_radius, Bounds::positive());
  p.marker_z_min = r.number("marker/z_min", p.marker_z_min, Bounds::nonNegative());
  p.marker_z_max = r.number("marker/z_max", p.marker_z_max, Bounds::positive());
  p.leader_lidar_x = r.number("lidar/leader/x", p.leader_lidar_x);
  p.leader_lidar_z = r.number("lidar/leader/z", p.leader_lidar_z, Bounds::positive());
  p.follower_lidar_x = r.number("lidar/follower/x", p.follower_lidar_x);
  p.follower_lidar_z = r.number("lidar/follower/z", p.follower_lidar_z, Bounds::positive());
  Bounds bearing{ 0.0, 0.5 * M_PI, true, false };
  p.bearing_limit = r.number("bearing_limit", p.bearing_limit, bearing);
  p.safety_margin = r.number("safety_margin", p.safety_margin, Bounds::nonNegative());
  if (!(p.marker_z_max > p.marker_z_min))
    throw ParamError(r.fullName("marker/z_max"), "must exceed " + r.fullName("marker/z_min") + " (" +
                                                     std::to_string(p.marker_z_max) +
                                                     " <= " + std::to_string(p.marker_z_min) + ")");
  p.validate();
  return p;
}

}  // namespace trolley

#endif  // TROLLEY_COMMON_ASSEMBLY_READER_H
