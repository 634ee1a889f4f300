#ifndef TROLLEY_MAPPING_ODOMETRY_BUFFER_H
#define TROLLEY_MAPPING_ODOMETRY_BUFFER_H

/// @file odometry_buffer.h
/// Wheel odometry of a recording, checked and interpolated at the scans' times (no ROS).
/// Samples must come in time order (equal times are dropped as duplicates). A sample implying a
/// speed above max_speed or a yaw rate above max_yaw_rate is a jump (a driver reset, a wrapped
/// counter): its increment is not believed, and the odometry continues from the previous pose
/// (the scan matcher then finds the motion alone), counted in jumps().

#include <string>
#include <vector>

#include "trolley_mapping/pose2.h"

namespace trolley_mapping
{

enum class OdometrySample
{
  kOk,
  kDuplicate,  ///< same time as the previous sample: dropped
  kBackwards,  ///< earlier than the previous sample: refused (the caller reports it)
  kJump,       ///< implausible increment: re-anchored, counted
  kNotFinite   ///< NaN or infinite pose or time: dropped
};

class OdometryBuffer
{
public:
  /// @param max_speed [m/s] @param max_yaw_rate [rad/s] beyond: a jump
  OdometryBuffer(double max_speed = 3.0, double max_yaw_rate = 6.0) : max_speed_(max_speed), max_yaw_rate_(max_yaw_rate)
  {
  }

  OdometrySample add(double t, const Pose2& pose);

  /// The (jump-free) odometry pose at t, linearly interpolated; false outside the samples' span.
  bool at(double t, Pose2& pose) const;

  std::size_t size() const { return times_.size(); }
  bool empty() const { return times_.empty(); }
  double begin() const { return times_.front(); }
  double end() const { return times_.back(); }
  int jumps() const { return jumps_; }
  /// Path length of the odometry [m].
  double travelled() const { return travelled_; }
  /// Largest rotation from the first pose [rad] (a robot that only turns still maps).
  double turned() const { return turned_; }

private:
  double max_speed_, max_yaw_rate_;
  std::vector<double> times_;
  std::vector<Pose2> poses_;  ///< jump-free
  Pose2 last_raw_;
  int jumps_{ 0 };
  double travelled_{ 0.0 };
  double turned_{ 0.0 };
  double yaw_sum_{ 0.0 };
};

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_ODOMETRY_BUFFER_H
