#ifndef TROLLEY_SIM_NODELET_SIM_CONVERSIONS_H
#define TROLLEY_SIM_NODELET_SIM_CONVERSIONS_H

/// @file sim_conversions.h
/// The simulator nodelet's conversions between the core's types and ROS messages (no state,
/// no publishing): what sim_nodelet.cpp publishes is built here.

#include <string>
#include <vector>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/Pose2D.h>
#include <geometry_msgs/Quaternion.h>
#include <nav_msgs/Odometry.h>
#include <ros/time.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2/LinearMath/Transform.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/ObstacleArray.h>
#include <trolley_msgs/SimEvent.h>
#include <visualization_msgs/MarkerArray.h>

#include "trolley_sim/pacing.h"
#include "trolley_sim/simulator.h"

namespace trolley_sim
{

geometry_msgs::Quaternion yawToMsg(double yaw);
tf2::Transform toTf(const Pose2& p);
geometry_msgs::Pose2D toPose2D(const Pose2& p);

trolley_msgs::SimEvent toMsg(const Event& e, const ros::Time& stamp);
/// The robot's wheel odometry in `<robot>/odom` (the driver's constant small covariances).
nav_msgs::Odometry toOdometry(const RobotState& s, const std::string& robot, const ros::Time& stamp);
sensor_msgs::JointState toWheelState(const RobotState& s, const std::string& robot, const ros::Time& stamp);
/// Ground truth of the assembly (reference point = midpoint of the rotation centres).
trolley_msgs::AssemblyState toTruth(const RobotState& leader, const RobotState& follower, const StackState& stack,
                                    const ros::Time& stamp);
/// The people still in the scene as CLASS_PERSON obstacles of `radius` [m].
trolley_msgs::ObstacleArray toObstacles(const std::vector<Person>& people, double radius, const ros::Time& stamp);
/// People, stack, robots and the leader's marker for rviz, each living `lifetime` [s].
visualization_msgs::MarkerArray toMarkers(const Simulator& sim, const ros::Time& stamp, double lifetime);
/// A localization estimate with the configured covariance (position_sigma, yaw_sigma; floor 1 mm / 1 mrad).
geometry_msgs::PoseWithCovarianceStamped toLocalization(const PendingLocalization& p, const LocalizationParams& lp,
                                                        const ros::Time& stamp);
/// LiDAR points as x y z intensity (float32) ring (uint16) in `frame`.
void toCloud(const std::vector<LidarPoint>& pts, const std::string& frame, const ros::Time& stamp,
             sensor_msgs::PointCloud2& cloud);

}  // namespace trolley_sim

#endif  // TROLLEY_SIM_NODELET_SIM_CONVERSIONS_H
