#ifndef TROLLEY_HYBRID_ASTAR_ROS_PLANNER_H
#define TROLLEY_HYBRID_ASTAR_ROS_PLANNER_H

/// @file ros_planner.h
/// Conversions of PlannerNodelet (private to the nodelet library): the parameter table read from
/// the private namespace, plan codes to action result codes, paths and goals to and from messages.

#include <cstdint>
#include <string>
#include <vector>

#include <nav_msgs/Path.h>
#include <ros/ros.h>

#include "trolley_hybrid_astar/param_table.h"
#include "trolley_hybrid_astar/planner_core.h"
#include "trolley_hybrid_astar/transport_goal.h"
#include "trolley_msgs/TransportAction.h"

namespace trolley_hybrid_astar
{

using Result = trolley_msgs::TransportResult;

/// Reads every key of the parameter table from the private namespace (param_table.h): a wrong type
/// or an out-of-range value throws std::invalid_argument naming the key. Keys under replanning/
/// belong to replanParamTable() (replan.h) and are not reported as unknown.
PlannerConfig loadConfig(const ros::NodeHandle& pnh);
uint8_t toResultCode(PlanCode c);
nav_msgs::Path toPathMsg(const std::vector<Pose2>& path, const std::string& frame, const ros::Time& stamp);
/// A goal of the action as the core's ROS-free request.
GoalRequest toRequest(const trolley_msgs::TransportGoal& g);

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_ROS_PLANNER_H
