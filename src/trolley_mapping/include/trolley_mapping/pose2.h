#ifndef TROLLEY_MAPPING_POSE2_H
#define TROLLEY_MAPPING_POSE2_H

/// @file pose2.h
/// Planar rigid transforms (SE(2)) and 2D point sets, the mapper's basic types (Eigen only).

#include <cmath>
#include <vector>

#include <Eigen/Core>

#include "trolley_common/assembly.h"  // trolley::wrapAngle

namespace trolley_mapping
{

/// A 2D point set [m] (a scan in its own frame, or points in the map frame).
using Points2 = std::vector<Eigen::Vector2d>;

/// A planar pose: position [m] and heading [rad], i.e. the transform frame -> parent.
struct Pose2
{
  double x{ 0.0 };
  double y{ 0.0 };
  double yaw{ 0.0 };

  /// this * b: b expressed in this frame's parent.
  Pose2 operator*(const Pose2& b) const
  {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return { x + c * b.x - s * b.y, y + s * b.x + c * b.y, trolley::wrapAngle(yaw + b.yaw) };
  }
  /// The inverse transform.
  Pose2 inverse() const
  {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return { -c * x - s * y, s * x - c * y, trolley::wrapAngle(-yaw) };
  }
  /// A point of this frame in the parent frame [m].
  Eigen::Vector2d apply(const Eigen::Vector2d& p) const
  {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return { x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y() };
  }
  Eigen::Vector2d translation() const { return { x, y }; }
  bool finite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(yaw); }
};

/// a^-1 * b: the pose of b in a's frame.
inline Pose2 between(const Pose2& a, const Pose2& b)
{
  return a.inverse() * b;
}

/// Distance between the positions [m].
inline double distance(const Pose2& a, const Pose2& b)
{
  return std::hypot(a.x - b.x, a.y - b.y);
}

/// Linear interpolation of position and shortest-way interpolation of heading, s in [0, 1].
inline Pose2 interpolate(const Pose2& a, const Pose2& b, double s)
{
  return { a.x + s * (b.x - a.x), a.y + s * (b.y - a.y),
           trolley::wrapAngle(a.yaw + s * trolley::wrapAngle(b.yaw - a.yaw)) };
}

/// Every point of `pts` transformed by `pose`.
inline Points2 transformPoints(const Pose2& pose, const Points2& pts)
{
  Points2 out;
  out.reserve(pts.size());
  for (const Eigen::Vector2d& p : pts)
    out.push_back(pose.apply(p));
  return out;
}

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_POSE2_H
