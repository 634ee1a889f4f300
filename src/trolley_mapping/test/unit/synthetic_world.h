// Test helper: a world of line segments and discs, 2D ray casting, a drifting odometry.
#ifndef TROLLEY_MAPPING_TEST_SYNTHETIC_WORLD_H
#define TROLLEY_MAPPING_TEST_SYNTHETIC_WORLD_H

#include <cmath>
#include <random>
#include <vector>

#include "trolley_common/grid.h"
#include "trolley_mapping/pose2.h"

namespace trolley_mapping
{
namespace test
{

struct Segment
{
  Eigen::Vector2d a, b;
};

struct SyntheticWorld
{
  std::vector<Segment> walls;
  std::vector<Eigen::Vector3d> discs;  ///< x, y, radius (people)

  void box(double x0, double y0, double x1, double y1)
  {
    walls.push_back({ { x0, y0 }, { x1, y0 } });
    walls.push_back({ { x1, y0 }, { x1, y1 } });
    walls.push_back({ { x1, y1 }, { x0, y1 } });
    walls.push_back({ { x0, y1 }, { x0, y0 } });
  }

  /// Range along a ray from o in direction d (unit), or -1.
  double cast(const Eigen::Vector2d& o, const Eigen::Vector2d& d, double max_range) const
  {
    double best = max_range;
    bool hit = false;
    for (const Segment& s : walls)
    {
      const Eigen::Vector2d e = s.b - s.a;
      const double den = d.x() * e.y() - d.y() * e.x();
      if (std::fabs(den) < 1e-12)
        continue;
      const Eigen::Vector2d w = s.a - o;
      const double t = (w.x() * e.y() - w.y() * e.x()) / den;
      const double u = (w.x() * d.y() - w.y() * d.x()) / den;
      if (t > 1e-6 && t < best && u >= 0.0 && u <= 1.0)
      {
        best = t;
        hit = true;
      }
    }
    for (const Eigen::Vector3d& c : discs)
    {
      const Eigen::Vector2d oc = o - c.head<2>();
      const double b = oc.dot(d), q = oc.squaredNorm() - c.z() * c.z(), disc = b * b - q;
      if (disc < 0.0)
        continue;
      const double t = -b - std::sqrt(disc);
      if (t > 1e-6 && t < best)
      {
        best = t;
        hit = true;
      }
    }
    return hit ? best : -1.0;
  }

  /// A scan from `pose` in its frame: `beams` over 360 deg, range noise sigma [m].
  Points2 scan(const Pose2& pose, int beams, double sigma, std::mt19937& rng, double max_range = 30.0) const
  {
    std::normal_distribution<double> noise(0.0, sigma);
    Points2 out;
    for (int i = 0; i < beams; ++i)
    {
      const double a = -M_PI + 2.0 * M_PI * i / beams;
      const Eigen::Vector2d d(std::cos(pose.yaw + a), std::sin(pose.yaw + a));
      const double r = cast(pose.translation(), d, max_range);
      if (r > 0.0)
      {
        const double rn = r + (sigma > 0.0 ? noise(rng) : 0.0);
        out.emplace_back(rn * std::cos(a), rn * std::sin(a));
      }
    }
    return out;
  }
};

/// A room with furniture (asymmetric, so matches are unique).
inline SyntheticWorld officeWorld()
{
  SyntheticWorld w;
  w.box(0.0, 0.0, 20.0, 12.0);
  w.box(4.0, 3.0, 5.0, 4.5);
  w.box(9.0, 7.0, 11.5, 8.0);
  w.box(15.0, 2.0, 15.6, 2.6);
  w.box(15.0, 9.0, 17.0, 9.4);
  w.walls.push_back({ { 7.0, 12.0 }, { 7.0, 10.0 } });
  w.walls.push_back({ { 13.0, 0.0 }, { 13.0, 1.5 } });
  return w;
}

/// A rectangular loop route (counter-clockwise) sampled every `step` metres, yaw along the route.
inline std::vector<Pose2> loopRoute(double x0, double y0, double x1, double y1, double step, int laps = 1)
{
  std::vector<Pose2> out;
  const Eigen::Vector2d c[5] = { { x0, y0 }, { x1, y0 }, { x1, y1 }, { x0, y1 }, { x0, y0 } };
  for (int lap = 0; lap < laps; ++lap)
    for (int k = 0; k < 4; ++k)
    {
      const Eigen::Vector2d d = c[k + 1] - c[k];
      const int n = static_cast<int>(std::ceil(d.norm() / step));
      const double yaw = std::atan2(d.y(), d.x());
      for (int i = 0; i < n; ++i)
      {
        const Eigen::Vector2d p = c[k] + d * (static_cast<double>(i) / n);
        out.push_back({ p.x(), p.y(), yaw });
      }
    }
  out.push_back({ x0, y0, 0.0 });
  return out;
}

/// Odometry that drifts: each increment scaled by (1 + scale_error) in translation and rotated by
/// yaw_bias per metre, plus white noise.
inline std::vector<Pose2> driftingOdometry(const std::vector<Pose2>& truth, double scale_error, double yaw_bias_per_m,
                                           double noise, std::mt19937& rng)
{
  std::normal_distribution<double> n(0.0, noise);
  std::vector<Pose2> out{ truth.front() };
  for (std::size_t i = 1; i < truth.size(); ++i)
  {
    Pose2 d = between(truth[i - 1], truth[i]);
    const double dist = std::hypot(d.x, d.y);
    d.x *= 1.0 + scale_error;
    d.y *= 1.0 + scale_error;
    d.yaw += yaw_bias_per_m * dist + n(rng);
    out.push_back(out.back() * d);
  }
  return out;
}

/// Value of the grid cell at world (x, y): 100 occupied, 0 free, -1 unknown; -2 outside the grid.
inline int cellValue(const trolley::Grid& g, double x, double y)
{
  int cx, cy;
  if (!g.worldToCell(x, y, cx, cy))
    return -2;
  return g.at(cx, cy);
}

}  // namespace test
}  // namespace trolley_mapping

#endif
