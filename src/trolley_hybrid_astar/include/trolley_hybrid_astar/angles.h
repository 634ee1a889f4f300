#ifndef TROLLEY_HYBRID_ASTAR_ANGLES_H
#define TROLLEY_HYBRID_ASTAR_ANGLES_H

/// @file angles.h
/// The one angle normalisation of the planner (no ROS). OMPL's SO2StateSpace, the heading of
/// every state the planner builds, requires yaw in [-pi, pi): satisfiesBounds() is
/// `-pi <= yaw < pi` and enforceBounds() maps pi to -pi. A heading of exactly pi (what
/// tf2::getYaw returns for a goal facing -x) is outside that space; trolley::wrapAngle's
/// (-pi, pi] convention produced it and made every west-facing start or goal "invalid". Every
/// heading and heading difference in this package goes through normalizeYaw().

#include <cmath>

namespace trolley_hybrid_astar
{

/// `a` [rad] wrapped to [-pi, pi), the range of OMPL's SO2StateSpace, computed as its
/// enforceBounds() does (same value, bit for bit): pi itself maps to -pi. Non-finite input gives NaN.
inline double normalizeYaw(double a)
{
  if (a >= -M_PI && a < M_PI)
    return a;
  a = std::fmod(a, 2.0 * M_PI);  // exact, in (-2 pi, 2 pi); NaN for +-inf and NaN
  if (a < -M_PI)
    a += 2.0 * M_PI;  // exact (Sterbenz): (0, pi)
  else if (a >= M_PI)
    a -= 2.0 * M_PI;  // exact: [-pi, 0)
  return a;
}

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_ANGLES_H
