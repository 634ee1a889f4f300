#ifndef TROLLEY_COMMON_ROS_CONVERSIONS_H
#define TROLLEY_COMMON_ROS_CONVERSIONS_H

/// @file ros_conversions.h
/// The ROS side of trolley_common: load AssemblyParams from /trolley/assembly and convert grids.
/// Only nodelets include this header; core libraries use assembly.h and grid.h.

#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <tf2/utils.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <string>

#include "trolley_common/assembly.h"
#include "trolley_common/grid.h"

namespace trolley
{

/// Reads the assembly from `ns` (default /trolley/assembly), keeping defaults for missing keys,
/// and validates it. Throws std::invalid_argument naming the bad parameter.
inline AssemblyParams loadAssembly(const std::string& ns = "/trolley/assembly")
{
  ros::NodeHandle nh(ns);
  AssemblyParams p;
  nh.param("trolley_count", p.trolley_count, p.trolley_count);
  nh.param("stack_length_table", p.stack_length_table, p.stack_length_table);
  nh.param("trolley/width", p.trolley_width, p.trolley_width);
  nh.param("trolley/height", p.trolley_height, p.trolley_height);
  nh.param("trolley/nesting_pitch", p.nesting_pitch, p.nesting_pitch);
  nh.param("stack_overhang", p.stack_overhang, p.stack_overhang);
  nh.param("robot/length", p.robot_length, p.robot_length);
  nh.param("robot/width", p.robot_width, p.robot_width);
  nh.param("robot/wheel_radius", p.wheel_radius, p.wheel_radius);
  nh.param("robot/wheel_separation", p.wheel_separation, p.wheel_separation);
  nh.param("marker/radius", p.marker_radius, p.marker_radius);
  nh.param("marker/z_min", p.marker_z_min, p.marker_z_min);
  nh.param("marker/z_max", p.marker_z_max, p.marker_z_max);
  nh.param("lidar/leader/x", p.leader_lidar_x, p.leader_lidar_x);
  nh.param("lidar/leader/z", p.leader_lidar_z, p.leader_lidar_z);
  nh.param("lidar/follower/x", p.follower_lidar_x, p.follower_lidar_x);
  nh.param("lidar/follower/z", p.follower_lidar_z, p.follower_lidar_z);
  nh.param("bearing_limit", p.bearing_limit, p.bearing_limit);
  nh.param("safety_margin", p.safety_margin, p.safety_margin);
  if (!nh.hasParam("trolley_count"))
    ROS_WARN("trolley_common: %s/trolley_count not set (is config/assembly.yaml loaded?); using defaults",
             ns.c_str());
  p.validate();
  return p;
}

/// nav_msgs/OccupancyGrid -> Grid (copies the data).
inline Grid fromMsg(const nav_msgs::OccupancyGrid& msg)
{
  Grid g;
  g.width = static_cast<int>(msg.info.width);
  g.height = static_cast<int>(msg.info.height);
  g.resolution = msg.info.resolution;
  g.origin_x = msg.info.origin.position.x;
  g.origin_y = msg.info.origin.position.y;
  g.origin_yaw = tf2::getYaw(msg.info.origin.orientation);
  g.data = msg.data;
  return g;
}

/// Grid -> nav_msgs/OccupancyGrid (header left to the caller).
inline nav_msgs::OccupancyGrid toMsg(const Grid& g)
{
  nav_msgs::OccupancyGrid msg;
  msg.info.width = static_cast<uint32_t>(g.width);
  msg.info.height = static_cast<uint32_t>(g.height);
  msg.info.resolution = static_cast<float>(g.resolution);
  msg.info.origin.position.x = g.origin_x;
  msg.info.origin.position.y = g.origin_y;
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, g.origin_yaw);
  msg.info.origin.orientation = tf2::toMsg(q);
  msg.data = g.data;
  return msg;
}

}  // namespace trolley

#endif  // TROLLEY_COMMON_ROS_CONVERSIONS_H
