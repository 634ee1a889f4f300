#ifndef TROLLEY_LOCALIZATION_MOTION_MODEL_H
#define TROLLEY_LOCALIZATION_MOTION_MODEL_H

/// @file motion_model.h
/// The odometry motion model of a differential-drive robot, sampled (Thrun, Burgard, Fox,
/// Probabilistic Robotics, table 5.6 "sample_motion_model_odometry"; no ROS).
///
/// The odometry step from u0 to u1 is split into rot1 = atan2(dy, dx) - yaw0, trans = |(dx, dy)|,
/// rot2 = yaw1 - yaw0 - rot1; each is perturbed by zero-mean Gaussian noise of variance
///   var(rot1)  = alpha1 rot1^2 + alpha2 trans^2
///   var(trans) = alpha3 trans^2 + alpha4 (rot1^2 + rot2^2)
///   var(rot2)  = alpha1 rot2^2 + alpha2 trans^2
/// (as AMCL's "diff-corrected" model), and applied to the particle. A step shorter than 1 cm
/// turns in place (rot1 = 0) so that the heading of a tiny step is not noise.

#include <random>

#include "trolley_localization/pose2.h"

namespace trolley
{
namespace localization
{

struct MotionModelParams
{
  double alpha1{ 0.05 };  ///< rotation noise from rotation [rad^2/rad^2]
  double alpha2{ 0.01 };  ///< rotation noise from translation [rad^2/m^2]
  double alpha3{ 0.05 };  ///< translation noise from translation [m^2/m^2]
  double alpha4{ 0.01 };  ///< translation noise from rotation [m^2/rad^2]

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
};

/// The (rot1, trans, rot2) decomposition of an odometry step u0 -> u1 [rad, m, rad].
struct OdometryStep
{
  double rot1{ 0.0 };
  double trans{ 0.0 };
  double rot2{ 0.0 };
};

OdometryStep decompose(const Pose2& u0, const Pose2& u1);

/// One sample of x1 given x0 and the odometry step (in the particle's frame).
Pose2 sampleMotion(const Pose2& x0, const OdometryStep& step, const MotionModelParams& p, std::mt19937_64& rng);

}  // namespace localization
}  // namespace trolley

#endif  // TROLLEY_LOCALIZATION_MOTION_MODEL_H
