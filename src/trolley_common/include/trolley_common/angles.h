#ifndef TROLLEY_COMMON_ANGLES_H
#define TROLLEY_COMMON_ANGLES_H

/// @file angles.h
/// The one angle wrapping of the workspace (no ROS). Every heading, bearing and heading difference
/// goes through wrapAngle(), which wraps to [-pi, pi): the range of OMPL's SO2StateSpace (its
/// satisfiesBounds() is `-pi <= yaw < pi`, its enforceBounds() maps pi to -pi), computed as
/// enforceBounds() does, so a heading handed to the planner's state space is already inside it.
/// (libangles' angles::normalize_angle wraps to (-pi, pi], which is why it is not used.)

#include <cmath>

namespace trolley
{

/// `a` [rad] wrapped to [-pi, pi), bit for bit as OMPL's SO2StateSpace::enforceBounds(): a value
/// already in range is returned unchanged, pi maps to -pi, 3 pi to -pi. Non-finite input gives NaN.
inline double wrapAngle(double a)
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

}  // namespace trolley

#endif  // TROLLEY_COMMON_ANGLES_H
