#ifndef TROLLEY_OBSTACLE_DETECT_SYNTHETIC_CLOUD_H
#define TROLLEY_OBSTACLE_DETECT_SYNTHETIC_CLOUD_H

/// @file synthetic_cloud.h
/// Synthetic scans as PCL clouds (tests and benchmark only).

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include "trolley_obstacle_detect/synthetic_scene.h"

namespace trolley_obstacle_detect
{
namespace synthetic
{

/// Organised cloud (width = columns, height = rings) from a scan.
inline pcl::PointCloud<pcl::PointXYZI> toCloud(const std::vector<ScanPoint>& scan, const LidarModel& m)
{
  pcl::PointCloud<pcl::PointXYZI> c;
  c.width = static_cast<std::uint32_t>(m.columns);
  c.height = static_cast<std::uint32_t>(m.rings);
  c.is_dense = false;
  c.points.resize(scan.size());
  for (std::size_t i = 0; i < scan.size(); ++i)
  {
    c.points[i].x = scan[i].x;
    c.points[i].y = scan[i].y;
    c.points[i].z = scan[i].z;
    c.points[i].intensity = scan[i].intensity;
  }
  return c;
}

/// map_T_lidar of a sensor mounted at (mount_x, 0, mount_z) in a robot's base_link at `pose`.
inline Eigen::Isometry3d lidarPose(const Pose2& pose, double mount_x, double mount_z)
{
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() << pose.x + mount_x * std::cos(pose.theta), pose.y + mount_x * std::sin(pose.theta), mount_z;
  T.linear() = Eigen::AngleAxisd(pose.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

}  // namespace synthetic
}  // namespace trolley_obstacle_detect

#endif  // TROLLEY_OBSTACLE_DETECT_SYNTHETIC_CLOUD_H
