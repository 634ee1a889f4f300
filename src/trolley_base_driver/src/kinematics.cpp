#include "trolley_base_driver/kinematics.h"

#include <algorithm>
#include <cmath>

namespace trolley
{
namespace base_driver
{

double SpeedLimiter::limit(double target, double previous, double dt) const
{
  double t = std::clamp(target, -max_v_, max_v_);
  if (!(dt > 0.0))
    return previous;
  // Speeding up = moving away from zero in the same direction; anything else slows down.
  const bool speeding_up = (previous >= 0.0 && t > previous) || (previous <= 0.0 && t < previous);
  const double max_step = (speeding_up ? max_a_ : max_d_) * dt;
  return previous + std::clamp(t - previous, -max_step, max_step);
}

void Odometry::reset(double x, double y, double yaw)
{
  x_ = x;
  y_ = y;
  yaw_ = yaw;
  v_ = 0.0;
  omega_ = 0.0;
  distance_ = 0.0;
}

void Odometry::update(double d_left, double d_right, double dt)
{
  if (!std::isfinite(d_left) || !std::isfinite(d_right))
    return;
  const double r = kin_.wheelRadius(), b = kin_.wheelSeparation();
  const double ds = 0.5 * r * (d_right + d_left);
  const double dth = r * (d_right - d_left) / b;
  if (std::fabs(dth) < 1e-9)
  {
    // Runge-Kutta 2: heading at the middle of the step
    const double mid = yaw_ + 0.5 * dth;
    x_ += ds * std::cos(mid);
    y_ += ds * std::sin(mid);
  }
  else
  {
    // exact arc of radius ds/dth
    const double rad = ds / dth;
    const double yaw_new = yaw_ + dth;
    x_ += rad * (std::sin(yaw_new) - std::sin(yaw_));
    y_ += -rad * (std::cos(yaw_new) - std::cos(yaw_));
  }
  yaw_ = std::remainder(yaw_ + dth, 2.0 * M_PI);
  distance_ += std::fabs(ds);
  if (dt > 0.0)
  {
    v_ = ds / dt;
    omega_ = dth / dt;
  }
}

}  // namespace base_driver
}  // namespace trolley
