#include "trolley_hybrid_astar/dubins_guard.h"

#include <cmath>

#include "trolley_hybrid_astar/angles.h"

namespace trolley_hybrid_astar
{

namespace
{
bool nearMultipleOf2Pi(double x)
{
  constexpr double kMargin = 1e-5;
  const double r = std::fmod(std::fabs(x), 2.0 * M_PI);
  return r < kMargin || 2.0 * M_PI - r < kMargin;
}

bool dubinsOneWaySafe(const Pose2& a, const Pose2& b, double rho)
{
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double d = std::sqrt(dx * dx + dy * dy) / rho;
  const double th = std::atan2(dy, dx);
  // OMPL reduces these angles to [0, 2 pi) with its own mod2pi; nearMultipleOf2Pi() is
  // 2 pi-periodic, so the planner's one normalisation ([-pi, pi)) gives the same verdicts.
  const double alpha = normalizeYaw(a.theta - th), beta = normalizeYaw(b.theta - th);
  if (nearMultipleOf2Pi(alpha) || nearMultipleOf2Pi(beta))
    return false;
  const double ca = std::cos(alpha), sa = std::sin(alpha), cb = std::cos(beta), sb = std::sin(beta);
  const double cab = ca * cb + sa * sb;
  // Raw first and last segment angles of each word (the quantities OMPL reduces with mod2pi).
  auto bad = [](double t, double q) { return nearMultipleOf2Pi(t) || nearMultipleOf2Pi(q); };
  {  // LSL
    const double th_w = std::atan2(cb - ca, d + sa - sb);
    if (bad(-alpha + th_w, beta - th_w))
      return false;
  }
  {  // RSR
    const double th_w = std::atan2(ca - cb, d - sa + sb);
    if (bad(alpha - th_w, -beta + th_w))
      return false;
  }
  {  // RSL
    const double tmp = d * d - 2.0 + 2.0 * (cab - d * (sa + sb));
    if (tmp >= 0.0)
    {
      const double th_w = std::atan2(ca + cb, d - sa - sb) - std::atan2(2.0, std::sqrt(tmp));
      if (bad(alpha - th_w, beta - th_w))
        return false;
    }
  }
  {  // LSR
    const double tmp = -2.0 + d * d + 2.0 * (cab + d * (sa + sb));
    if (tmp >= 0.0)
    {
      const double th_w = std::atan2(-ca - cb, d + sa + sb) - std::atan2(-2.0, std::sqrt(tmp));
      if (bad(-alpha + th_w, -beta + th_w))
        return false;
    }
  }
  {  // RLR
    const double tmp = 0.125 * (6.0 - d * d + 2.0 * (cab + d * (sa - sb)));
    if (std::fabs(tmp) < 1.0)
    {
      const double p = std::acos(tmp);
      const double t = normalizeYaw(alpha - std::atan2(ca - cb, d - sa + sb) + 0.5 * p);
      if (bad(t, alpha - beta - t + p))
        return false;
    }
  }
  {  // LRL
    const double tmp = 0.125 * (6.0 - d * d + 2.0 * (cab - d * (sa - sb)));
    if (std::fabs(tmp) < 1.0)
    {
      const double p = std::acos(tmp);
      const double t = normalizeYaw(-alpha + std::atan2(-ca + cb, d + sa - sb) + 0.5 * p);
      if (bad(t, beta - alpha - t + p))
        return false;
    }
  }
  return true;
}
}  // namespace

bool dubinsNumericallySafe(const Pose2& a, const Pose2& b, double rho)
{
  for (double v : { a.x, a.y, a.theta, b.x, b.y, b.theta, rho })
    if (!std::isfinite(v))
      return false;
  return rho > 0.0 && dubinsOneWaySafe(a, b, rho) && dubinsOneWaySafe(b, a, rho);
}

}  // namespace trolley_hybrid_astar
