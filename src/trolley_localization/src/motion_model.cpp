#include "trolley_localization/motion_model.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace trolley
{
namespace localization
{

void MotionModelParams::validate() const
{
  const double a[] = { alpha1, alpha2, alpha3, alpha4 };
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(a[i]) || a[i] < 0.0)
      throw std::invalid_argument("motion model parameter 'alpha" + std::to_string(i + 1) + "' must be >= 0, got " +
                                  std::to_string(a[i]));
}

OdometryStep decompose(const Pose2& u0, const Pose2& u1)
{
  OdometryStep s;
  const double dx = u1.x - u0.x, dy = u1.y - u0.y;
  s.trans = std::hypot(dx, dy);
  s.rot1 = s.trans < 0.01 ? 0.0 : wrapAngle(std::atan2(dy, dx) - u0.yaw);
  s.rot2 = wrapAngle(u1.yaw - u0.yaw - s.rot1);
  return s;
}

Pose2 sampleMotion(const Pose2& x0, const OdometryStep& st, const MotionModelParams& p, std::mt19937_64& rng)
{
  std::normal_distribution<double> n01(0.0, 1.0);
  // a backwards step: the noise of rot1 is that of the turn relative to driving backwards
  const double r1 = std::min(std::fabs(wrapAngle(st.rot1)), std::fabs(wrapAngle(st.rot1 - M_PI)));
  const double r2 = std::min(std::fabs(wrapAngle(st.rot2)), std::fabs(wrapAngle(st.rot2 - M_PI)));
  const double t2 = st.trans * st.trans;
  const double rot1 = st.rot1 - std::sqrt(p.alpha1 * r1 * r1 + p.alpha2 * t2) * n01(rng);
  const double trans = st.trans - std::sqrt(p.alpha3 * t2 + p.alpha4 * (r1 * r1 + r2 * r2)) * n01(rng);
  const double rot2 = st.rot2 - std::sqrt(p.alpha1 * r2 * r2 + p.alpha2 * t2) * n01(rng);
  const double h = x0.yaw + rot1;
  return { x0.x + trans * std::cos(h), x0.y + trans * std::sin(h), wrapAngle(h + rot2) };
}

}  // namespace localization
}  // namespace trolley
