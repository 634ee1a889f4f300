#ifndef TROLLEY_HYBRID_ASTAR_ANGLES_H
#define TROLLEY_HYBRID_ASTAR_ANGLES_H

/// @file angles.h
/// The planner's name for the workspace's one angle wrapping (no ROS). OMPL's SO2StateSpace, the
/// heading of every state the planner builds, requires yaw in [-pi, pi): satisfiesBounds() is
/// `-pi <= yaw < pi` and enforceBounds() maps pi to -pi. A heading of exactly pi (what
/// tf2::getYaw returns for a goal facing -x) is outside that space. Every heading and heading
/// difference in this package goes through normalizeYaw() = trolley::wrapAngle (trolley_common/angles.h).

#include "trolley_common/angles.h"

namespace trolley_hybrid_astar
{

/// `a` [rad] wrapped to [-pi, pi), the range of OMPL's SO2StateSpace, computed as its
/// enforceBounds() does (same value, bit for bit): pi itself maps to -pi. Non-finite input gives NaN.
inline double normalizeYaw(double a)
{
  return trolley::wrapAngle(a);
}

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_ANGLES_H
