#include "trolley_mapping/odometry_buffer.h"

#include <algorithm>
#include <cmath>

namespace trolley_mapping
{

OdometrySample OdometryBuffer::add(double t, const Pose2& pose)
{
  if (!std::isfinite(t) || !pose.finite())
    return OdometrySample::kNotFinite;
  if (times_.empty())
  {
    times_.push_back(t);
    poses_.push_back(pose);
    last_raw_ = pose;
    return OdometrySample::kOk;
  }
  if (t == times_.back())
    return OdometrySample::kDuplicate;
  if (t < times_.back())
    return OdometrySample::kBackwards;
  const double dt = t - times_.back();
  const Pose2 d = between(last_raw_, pose);
  last_raw_ = pose;
  OdometrySample r = OdometrySample::kOk;
  Pose2 inc = d;
  if (std::hypot(d.x, d.y) > max_speed_ * dt + 0.05 || std::fabs(d.yaw) > max_yaw_rate_ * dt + 0.05)
  {
    ++jumps_;
    inc = Pose2();
    r = OdometrySample::kJump;
  }
  travelled_ += std::hypot(inc.x, inc.y);
  yaw_sum_ += inc.yaw;
  turned_ = std::max(turned_, std::fabs(yaw_sum_));
  times_.push_back(t);
  poses_.push_back(poses_.back() * inc);
  return r;
}

bool OdometryBuffer::at(double t, Pose2& pose) const
{
  if (times_.empty() || !(t >= times_.front() && t <= times_.back()))
    return false;
  const auto it = std::lower_bound(times_.begin(), times_.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - times_.begin());
  if (i == 0 || times_[i] == t)
  {
    pose = poses_[i];
    return true;
  }
  const double s = (t - times_[i - 1]) / (times_[i] - times_[i - 1]);
  pose = interpolate(poses_[i - 1], poses_[i], s);
  return true;
}

}  // namespace trolley_mapping
