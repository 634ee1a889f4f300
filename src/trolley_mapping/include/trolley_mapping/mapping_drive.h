#ifndef TROLLEY_MAPPING_MAPPING_DRIVE_H
#define TROLLEY_MAPPING_MAPPING_DRIVE_H

/// @file mapping_drive.h
/// A simulated mapping drive (no ROS): one robot without trolleys driven along a route of
/// waypoints through a trolley_sim world with people walking, its OS1 ray-cast by trolley_sim's
/// LidarCaster and its wheel odometry drifting (scale errors and Ornstein-Uhlenbeck slip, as the
/// simulator's). The `mapping:` part of config/scenarios/mapping_*.yaml; the `scenario:` part
/// (map, people, seed) is a plain trolley_sim scenario.
///
/// Driving: pure pursuit toward the point lookahead metres ahead on the route, v = speed scaled
/// down with the heading error (turning on the spot beyond 60 deg), and a stop while a person is
/// within stop_distance in front of the robot (the driver waits).

#include <functional>
#include <string>
#include <vector>

#include "trolley_mapping/pose2.h"
#include "trolley_sim/lidar.h"

namespace trolley_mapping
{

struct DriveParams
{
  std::string robot{ "leader" };
  std::vector<Eigen::Vector2d> route;   ///< waypoints [m], driven in order
  double speed{ 0.6 };                  ///< [m/s]
  double yaw_rate_max{ 0.8 };           ///< [rad/s]
  double lookahead{ 0.6 };              ///< [m]
  double stop_distance{ 0.9 };          ///< [m]
  double odom_scale_error{ 0.01 };      ///< odometry's distance is (1 + this) x the true one [-]
  double odom_yaw_scale_error{ 0.02 };  ///< odometry's rotation is (1 + this) x the true one [-]
  double slip_sigma{ 0.02 };            ///< OU slip of the distance, std-dev [-]
  double yaw_slip_sigma{ 0.03 };        ///< OU slip of the rotation [-]
  double slip_time_constant{ 0.5 };     ///< [s]
  double odom_rate{ 50.0 };             ///< [Hz]
  double lidar_x{ 0.20 };               ///< LiDAR in the base frame [m]
  double lidar_z{ 1.30 };               ///< [m]
  double max_duration{ 900.0 };         ///< the drive is cut here [s]
  trolley_sim::LidarParams lidar;

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
};

/// Reads the `mapping:` mapping of a scenario file. Throws std::runtime_error naming the file and key.
DriveParams loadDriveParams(const std::string& path);

/// What the drive produces, through callbacks (the tool writes them to a bag).
struct DriveSink
{
  /// A LiDAR revolution at time t [s], points in the sensor frame.
  std::function<void(double t, const std::vector<trolley_sim::LidarPoint>& points)> cloud;
  /// Odometry pose and twist at time t [s].
  std::function<void(double t, const Pose2& odom, double v, double w)> odometry;
  /// True pose at time t [s] (map frame).
  std::function<void(double t, const Pose2& truth)> truth;
};

struct DriveSummary
{
  double duration{ 0.0 };  ///< [s]
  double distance{ 0.0 };  ///< driven [m]
  long scans{ 0 };
  bool completed{ false };  ///< the route's end was reached
  Pose2 odom_end_error;     ///< odometry vs truth at the end (map frame)
};

/// Runs the drive of scenario file `scenario_path` (maps from `maps_dir`).
DriveSummary runDrive(const std::string& scenario_path, const std::string& maps_dir, const DriveParams& p,
                      const DriveSink& sink);

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_MAPPING_DRIVE_H
