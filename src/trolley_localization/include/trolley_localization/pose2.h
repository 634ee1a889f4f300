#ifndef TROLLEY_LOCALIZATION_POSE2_H
#define TROLLEY_LOCALIZATION_POSE2_H

/// @file pose2.h
/// A planar rigid transform (x, y, yaw) and its algebra (no ROS).

#include <cmath>

#include "trolley_common/assembly.h"  // trolley::wrapAngle

namespace trolley
{
namespace localization
{

/// Pose of a frame B in a frame A: p_A = R(yaw) p_B + (x, y). Units [m], [m], [rad].
struct Pose2
{
  double x{ 0.0 };
  double y{ 0.0 };
  double yaw{ 0.0 };

  bool finite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(yaw); }
};

/// a * b: the pose of C in A from B in A (a) and C in B (b).
inline Pose2 compose(const Pose2& a, const Pose2& b)
{
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return { a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, wrapAngle(a.yaw + b.yaw) };
}

/// a^-1: the pose of A in B from the pose of B in A.
inline Pose2 inverse(const Pose2& a)
{
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return { -c * a.x - s * a.y, s * a.x - c * a.y, wrapAngle(-a.yaw) };
}

/// a^-1 * b: b expressed in the frame of a.
inline Pose2 between(const Pose2& a, const Pose2& b)
{
  return compose(inverse(a), b);
}

/// Transforms a point (px, py) of frame B into frame A with the pose of B in A.
inline void transformPoint(const Pose2& a, double px, double py, double& ox, double& oy)
{
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  ox = a.x + c * px - s * py;
  oy = a.y + s * px + c * py;
}

}  // namespace localization
}  // namespace trolley

#endif  // TROLLEY_LOCALIZATION_POSE2_H
