#ifndef TROLLEY_HYBRID_ASTAR_TRANSPORT_GOAL_H
#define TROLLEY_HYBRID_ASTAR_TRANSPORT_GOAL_H

/// @file transport_goal.h
/// Validation of a new transport goal before the action server accepts it (no ROS). An invalid
/// goal (wrong frame, NaN, zero quaternion, bad tolerance, no map, outside the map, footprint in
/// an obstacle) is rejected with its code and leaves the running transport alone; only a goal that
/// passes preempts it. Nothing here depends on the start: a valid goal that cannot be reached from
/// where the assembly stands is accepted and then aborted by the planning (NO_STATE, NO_PATH, ...).

#include <string>

#include "trolley_hybrid_astar/planner_core.h"
#include "trolley_hybrid_astar/planner_params.h"

namespace trolley_hybrid_astar
{

/// A transport goal as the action delivers it: a ROS-free copy of trolley_msgs/TransportGoal.
struct GoalRequest
{
  std::string frame_id;  ///< goal.header.frame_id ("" = the planning frame; a leading '/' is ignored)
  double x{ 0.0 };       ///< goal.pose.position.x [m]
  double y{ 0.0 };       ///< goal.pose.position.y [m]
  double qx{ 0.0 };      ///< goal.pose.orientation (any non-zero norm) [-]
  double qy{ 0.0 };
  double qz{ 0.0 };
  double qw{ 1.0 };
  double position_tolerance{ 0.0 };  ///< [m]; 0 = ServerParams::position_tolerance
};

/// Verdict on a GoalRequest. `code` SUCCEEDED: accept it; otherwise reject it with `code`
/// (INVALID_INPUT, NO_MAP, GOAL_OUTSIDE_MAP, GOAL_IN_COLLISION) and `message`.
struct GoalVerdict
{
  PlanCode code{ PlanCode::INVALID_INPUT };
  std::string message;      ///< why it is rejected (empty when accepted)
  Pose2 goal;               ///< the goal of the reference point, heading in [-pi, pi) (map frame)
  double tolerance{ 0.0 };  ///< position tolerance to use [m]
  bool accepted() const { return code == PlanCode::SUCCEEDED; }
};

/// Yaw [rad] in [-pi, pi) of the quaternion (x, y, z, w) of any non-zero norm: the rotation about
/// z, as tf2::getYaw gives it for a planar pose, normalised with normalizeYaw.
double yawOfQuaternion(double x, double y, double z, double w);

/// Validates `request` in this order: frame (`server.frame_id`), finite position and quaternion of
/// non-zero norm, tolerance finite and >= 0 (all INVALID_INPUT), then core.checkGoal() on the
/// current map (NO_MAP, INVALID_INPUT, GOAL_OUTSIDE_MAP, GOAL_IN_COLLISION). Does no search.
GoalVerdict validateGoal(const PlannerCore& core, const GoalRequest& request, const ServerParams& server);

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_TRANSPORT_GOAL_H
