#include "trolley_nmpc/reference_path.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "trolley_common/angles.h"

namespace trolley_nmpc
{
namespace
{
/// Squared distance from p to segment [a, b] and the segment parameter of the closest point.
double segmentDistance2(double px, double py, const PathSample& a, const PathSample& b, double& t)
{
  const double ex = b.x - a.x, ey = b.y - a.y;
  const double len2 = ex * ex + ey * ey;
  t = len2 > 0.0 ? std::clamp(((px - a.x) * ex + (py - a.y) * ey) / len2, 0.0, 1.0) : 0.0;
  const double dx = a.x + t * ex - px, dy = a.y + t * ey - py;
  return dx * dx + dy * dy;
}
}  // namespace

ReferencePath::ReferencePath(const std::vector<Pose2>& waypoints, double spacing)
{
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    throw std::invalid_argument("ReferencePath: spacing must be > 0");
  for (const Pose2& w : waypoints)
  {
    if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.theta))
      throw std::invalid_argument("ReferencePath: waypoint " + std::to_string(waypoints_.size()) + " is not finite");
    if (!waypoints_.empty() && std::hypot(w.x - waypoints_.back().x, w.y - waypoints_.back().y) < 1e-6)
      continue;
    waypoints_.push_back(w);
  }
  if (waypoints_.empty())
    return;
  if (waypoints_.size() == 1)
  {
    samples_.push_back({ waypoints_[0].x, waypoints_[0].y, waypoints_[0].theta, 0.0, 0.0, 1 });
    return;
  }
  // Cubic Hermite per segment; tangent at each waypoint = its heading (times travel direction),
  // scaled by the chord length.
  samples_.push_back({ waypoints_[0].x, waypoints_[0].y, waypoints_[0].theta, 0.0, 0.0, 1 });
  std::vector<std::pair<std::size_t, double>> cusp_samples;  // (sample index, waypoint heading)
  for (std::size_t i = 0; i + 1 < waypoints_.size(); ++i)
  {
    const Pose2& a = waypoints_[i];
    const Pose2& b = waypoints_[i + 1];
    const double cx = b.x - a.x, cy = b.y - a.y;
    const double h = std::hypot(cx, cy);
    const int dir = (cx * std::cos(a.theta) + cy * std::sin(a.theta)) >= 0.0 ? 1 : -1;
    if (i > 0 && dir != samples_.back().direction)
    {
      cusps_.push_back(samples_.back().s);
      cusp_samples.emplace_back(samples_.size() - 1, a.theta);
    }
    samples_.back().direction = dir;
    const double m0x = dir * h * std::cos(a.theta), m0y = dir * h * std::sin(a.theta);
    const double m1x = dir * h * std::cos(b.theta), m1y = dir * h * std::sin(b.theta);
    const int n = std::max(1, static_cast<int>(std::ceil(h / spacing)));
    for (int j = 1; j <= n; ++j)
    {
      const double t = static_cast<double>(j) / n;
      const double t2 = t * t, t3 = t2 * t;
      const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
      PathSample p;
      p.x = h00 * a.x + h10 * m0x + h01 * b.x + h11 * m1x;
      p.y = h00 * a.y + h10 * m0y + h01 * b.y + h11 * m1y;
      const PathSample& q = samples_.back();
      p.s = q.s + std::hypot(p.x - q.x, p.y - q.y);
      p.direction = dir;
      samples_.push_back(p);
    }
  }
  // Headings from the dense tangent (flipped for reverse travel), curvature from heading change.
  const std::size_t n = samples_.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    const PathSample& a = samples_[i == 0 ? 0 : i - 1];
    const PathSample& b = samples_[i + 1 < n ? i + 1 : n - 1];
    double th = std::atan2(b.y - a.y, b.x - a.x);
    if (samples_[i].direction < 0)
      th = trolley::wrapAngle(th + M_PI);
    samples_[i].theta = th;
  }
  samples_.front().theta = waypoints_.front().theta;
  samples_.back().theta = waypoints_.back().theta;
  // At a cusp the neighbours lie on both sides of the turning point: keep the waypoint's heading.
  for (const auto& c : cusp_samples)
    samples_[c.first].theta = c.second;
  for (std::size_t i = 0; i < n; ++i)
  {
    const PathSample& a = samples_[i == 0 ? 0 : i - 1];
    const PathSample& b = samples_[i + 1 < n ? i + 1 : n - 1];
    const double ds = b.s - a.s;
    samples_[i].kappa = ds > 1e-9 ? samples_[i].direction * trolley::wrapAngle(b.theta - a.theta) / ds : 0.0;
  }
}

std::size_t ReferencePath::indexAt(double s) const
{
  auto it = std::upper_bound(samples_.begin(), samples_.end(), s,
                             [](double v, const PathSample& p) { return v < p.s; });
  if (it == samples_.begin())
    return 0;
  return static_cast<std::size_t>(it - samples_.begin()) - 1;
}

PathSample ReferencePath::sample(double s) const
{
  if (samples_.empty())
    return {};
  if (s <= 0.0 || samples_.size() == 1)
    return samples_.front();
  if (s >= length())
    return samples_.back();
  const std::size_t i = std::min(indexAt(s), samples_.size() - 2);
  const PathSample& a = samples_[i];
  const PathSample& b = samples_[i + 1];
  const double t = b.s > a.s ? (s - a.s) / (b.s - a.s) : 0.0;
  PathSample p = a;
  p.x = a.x + t * (b.x - a.x);
  p.y = a.y + t * (b.y - a.y);
  p.theta = trolley::wrapAngle(a.theta + t * trolley::wrapAngle(b.theta - a.theta));
  p.kappa = a.kappa + t * (b.kappa - a.kappa);
  p.s = s;
  return p;
}

double ReferencePath::project(double x, double y, double s_min, double s_max) const
{
  if (samples_.size() < 2)
    return 0.0;
  const std::size_t i0 = indexAt(std::max(0.0, s_min));
  const std::size_t i1 = std::min(samples_.size() - 1, indexAt(std::min(length(), s_max)) + 1);
  double best = std::numeric_limits<double>::infinity(), best_s = samples_[i0].s;
  for (std::size_t i = i0; i < i1; ++i)
  {
    double t = 0.0;
    const double d2 = segmentDistance2(x, y, samples_[i], samples_[i + 1], t);
    if (d2 < best)
    {
      best = d2;
      best_s = samples_[i].s + t * (samples_[i + 1].s - samples_[i].s);
    }
  }
  return std::clamp(best_s, std::max(0.0, s_min), std::max(std::max(0.0, s_min), std::min(length(), s_max)));
}

double ReferencePath::distance(double x, double y) const
{
  if (samples_.empty())
    return std::numeric_limits<double>::infinity();
  if (samples_.size() == 1)
    return std::hypot(x - samples_[0].x, y - samples_[0].y);
  const PathSample p = sample(project(x, y));
  return std::hypot(x - p.x, y - p.y);
}

double ReferencePath::nextStop(double s) const
{
  for (double c : cusps_)
    if (c > s + 1e-6)
      return c;
  return length();
}

double ReferencePath::previousStop(double s) const
{
  double out = 0.0;
  for (double c : cusps_)
    if (c <= s + 1e-9)
      out = c;
  return out;
}

int ReferencePath::directionAt(double s) const
{
  if (samples_.empty())
    return 1;
  if (s >= length())
    return samples_.back().direction;
  // The sample that starts the dense segment containing s (a cusp sample carries the direction of
  // the motion leaving it).
  return samples_[std::min(indexAt(std::max(0.0, s) + 1e-9), samples_.size() - 1)].direction;
}

std::vector<Pose2> trackingPath(Pose2 start, double kappa, double sweep, int count)
{
  if (count < 2 || !(kappa > 0.0) || !(sweep > 0.0))
    throw std::invalid_argument("trackingPath: need count >= 2, kappa > 0 and sweep > 0");
  const double radius = 1.0 / kappa;
  const double arc = radius * sweep;  // length of one arc [m]
  // End pose of the first arc (left turn), exact.
  const double th1 = start.theta + sweep;
  const Pose2 mid{ start.x + radius * (std::sin(th1) - std::sin(start.theta)),
                   start.y - radius * (std::cos(th1) - std::cos(start.theta)), th1 };
  std::vector<Pose2> out;
  out.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i)
  {
    const double s = 2.0 * arc * i / (count - 1);
    if (s <= arc)
    {
      const double th = start.theta + kappa * s;
      out.push_back({ start.x + radius * (std::sin(th) - std::sin(start.theta)),
                      start.y - radius * (std::cos(th) - std::cos(start.theta)), th });
    }
    else
    {
      const double th = mid.theta - kappa * (s - arc);
      out.push_back({ mid.x - radius * (std::sin(th) - std::sin(mid.theta)),
                      mid.y + radius * (std::cos(th) - std::cos(mid.theta)), th });
    }
  }
  return out;
}

}  // namespace trolley_nmpc
