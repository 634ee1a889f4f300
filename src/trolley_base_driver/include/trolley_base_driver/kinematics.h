#ifndef TROLLEY_BASE_DRIVER_KINEMATICS_H
#define TROLLEY_BASE_DRIVER_KINEMATICS_H

/// @file kinematics.h
/// Differential-drive kinematics, speed limiting (as diff_drive_controller's SpeedLimiter) and
/// encoder odometry. Std only. Left wheel at +y, right wheel at -y of base_link (REP 103):
///   v = r (wR + wL) / 2,   omega = r (wR - wL) / b   (r wheel radius, b wheel separation).

#include <array>
#include <string>

namespace trolley
{
namespace base_driver
{

/// Wheel angular speeds [rad/s], positive = wheel rolling the robot forward.
struct WheelSpeeds
{
  double left{ 0.0 };
  double right{ 0.0 };
};

/// Unicycle <-> wheels. Model: rigid wheels without slip, rotation centre midway between them.
class DiffDriveKinematics
{
public:
  DiffDriveKinematics(double wheel_radius = 0.085, double wheel_separation = 0.42)
    : r_(wheel_radius)
    , b_(wheel_separation)
  {
  }
  /// (v [m/s], omega [rad/s]) -> wheel speeds [rad/s]: wL = (v - omega b/2)/r, wR = (v + omega b/2)/r.
  WheelSpeeds inverse(double v, double omega) const
  {
    return { (v - 0.5 * omega * b_) / r_, (v + 0.5 * omega * b_) / r_ };
  }
  /// Wheel speeds [rad/s] -> (v [m/s], omega [rad/s]).
  void forward(const WheelSpeeds& w, double& v, double& omega) const
  {
    v = 0.5 * r_ * (w.right + w.left);
    omega = r_ * (w.right - w.left) / b_;
  }
  double wheelRadius() const { return r_; }
  double wheelSeparation() const { return b_; }

private:
  double r_;
  double b_;
};

/// Clamps a signal to [-max_velocity, max_velocity] and its rate to max_acceleration when
/// speeding up and max_deceleration when slowing down [units/s, units/s^2].
class SpeedLimiter
{
public:
  SpeedLimiter(double max_velocity = 1.0, double max_acceleration = 1.0, double max_deceleration = 1.0)
    : max_v_(max_velocity)
    , max_a_(max_acceleration)
    , max_d_(max_deceleration)
  {
  }
  /// Returns the limited value reached from `previous` toward `target` within `dt` [s].
  double limit(double target, double previous, double dt) const;
  double maxVelocity() const { return max_v_; }

private:
  double max_v_;
  double max_a_;
  double max_d_;
};

/// Pose and twist of base_link in the odom frame, integrated from wheel angle increments with the
/// exact arc (second-order Runge-Kutta when omega ~ 0), as diff_drive_controller's Odometry.
class Odometry
{
public:
  explicit Odometry(const DiffDriveKinematics& k = DiffDriveKinematics()) : kin_(k) {}
  void setKinematics(const DiffDriveKinematics& k) { kin_ = k; }
  void reset(double x = 0.0, double y = 0.0, double yaw = 0.0);
  /// Integrates wheel angle increments [rad] over dt [s] (dt <= 0: pose only, twist kept).
  void update(double d_left, double d_right, double dt);
  /// Sets the twist from measured wheel speeds [rad/s] (e.g. velocity actual 0x606C).
  void setTwistFromWheels(const WheelSpeeds& w) { kin_.forward(w, v_, omega_); }
  double x() const { return x_; }
  double y() const { return y_; }
  double yaw() const { return yaw_; }
  double linear() const { return v_; }
  double angular() const { return omega_; }
  /// Total path length driven by the reference point [m] (|ds| summed).
  double distance() const { return distance_; }

private:
  DiffDriveKinematics kin_;
  double x_{ 0.0 };
  double y_{ 0.0 };
  double yaw_{ 0.0 };
  double v_{ 0.0 };
  double omega_{ 0.0 };
  double distance_{ 0.0 };
};

}  // namespace base_driver
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_KINEMATICS_H
