#ifndef TROLLEY_COMMON_ROS_CONVERSIONS_H
#define TROLLEY_COMMON_ROS_CONVERSIONS_H

/// @file ros_conversions.h
/// The ROS side of trolley_common: strict parameter trees (paramReader()), load AssemblyParams from
/// /trolley/assembly and convert grids.
/// Only nodelets include this header; core libraries use assembly.h and grid.h.

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Pose2D.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Quaternion.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/ros.h>
#include <tf2/utils.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>

#include <cmath>
#include <string>
#include <vector>

#include "trolley_common/assembly.h"
#include "trolley_common/assembly_reader.h"
#include "trolley_common/params.h"
#include "trolley_common/grid.h"

namespace trolley
{

/// The parameter tree under a namespace (e.g. a nodelet's private node handle, or
/// "/trolley/assembly"), for strict reading with ParamReader (params.h). An unset namespace gives an
/// empty reader (every key missing).
inline ParamReader paramReader(const std::string& ns)
{
  XmlRpc::XmlRpcValue root;
  if (!ros::param::get(ns, root))
    root = XmlRpc::XmlRpcValue();
  return ParamReader(root, ns);
}

/// As above, for the node handle's namespace (pnh: the nodelet's private parameters).
inline ParamReader paramReader(const ros::NodeHandle& nh)
{
  return paramReader(nh.getNamespace());
}

/// Reads the assembly from `ns` (default /trolley/assembly) strictly (readAssembly(),
/// assembly_reader.h): missing keys keep their defaults (one warning when the whole assembly is
/// missing), keys that are set must be valid. Unknown keys (typos such as `wheel_raduis`) are warned
/// about by name. Throws std::invalid_argument (ParamError) whose message starts with the full key,
/// e.g. "/trolley/assembly/robot/wheel_radius: expected a number, got string 'abc'".
inline AssemblyParams loadAssembly(const std::string& ns = "/trolley/assembly")
{
  const ParamReader r = paramReader(ns);
  if (!r.has("trolley_count"))
    ROS_WARN("trolley_common: %s/trolley_count not set (is config/assembly.yaml loaded?); using defaults", ns.c_str());
  AssemblyParams p = readAssembly(r);
  for (const std::string& key : r.unreadKeys())
    ROS_WARN("trolley_common: %s is not an assembly parameter (a typo?); it is ignored", r.fullName(key).c_str());
  return p;
}

// ---- poses, quaternions and paths: the one place every nodelet builds them --------------------------

/// A planar rotation by `yaw` [rad] about z as a quaternion message.
inline geometry_msgs::Quaternion yawToQuaternion(double yaw)
{
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, yaw);
  return tf2::toMsg(q);
}

/// The yaw [rad] of a quaternion message, wrapped to [-pi, pi) (wrapAngle). NaN when the
/// quaternion is not finite or (nearly) zero, so the caller can reject it.
inline double quaternionToYaw(const geometry_msgs::Quaternion& q)
{
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!(norm > 1e-9) || !std::isfinite(norm))
    return std::nan("");
  return wrapAngle(tf2::getYaw(q));
}

/// A planar pose (x, y [m], yaw [rad]) as a geometry_msgs/Pose (z = 0).
inline geometry_msgs::Pose toPoseMsg(double x, double y, double yaw)
{
  geometry_msgs::Pose p;
  p.position.x = x;
  p.position.y = y;
  p.orientation = yawToQuaternion(yaw);
  return p;
}

/// A geometry_msgs/Pose2D.
inline geometry_msgs::Pose2D toPose2DMsg(double x, double y, double theta)
{
  geometry_msgs::Pose2D p;
  p.x = x;
  p.y = y;
  p.theta = theta;
  return p;
}

/// A nav_msgs/Path of planar poses: `n` poses, pose k = (x(k), y(k), yaw(k)), every pose with the
/// path's header. E.g. toPathMsg(header, plan.size(), [&](std::size_t k) { return toPoseMsg(...); }).
template <class PoseAt>
nav_msgs::Path toPathMsg(const std_msgs::Header& header, std::size_t n, PoseAt pose_at)
{
  nav_msgs::Path path;
  path.header = header;
  path.poses.reserve(n);
  for (std::size_t k = 0; k < n; ++k)
  {
    geometry_msgs::PoseStamped ps;
    ps.header = header;
    ps.pose = pose_at(k);
    path.poses.push_back(ps);
  }
  return path;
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
  msg.info.origin.orientation = yawToQuaternion(g.origin_yaw);
  msg.data = g.data;
  return msg;
}

}  // namespace trolley

#endif  // TROLLEY_COMMON_ROS_CONVERSIONS_H
