#ifndef TROLLEY_LOCALIZATION_TEST_DRIVE_H
#define TROLLEY_LOCALIZATION_TEST_DRIVE_H

/// Test fixtures shared by the global-localization tests: a hall with a periodic pillar grid and a
/// robot driving through a map while the Localizer runs on its simulated scans.

#include <cmath>
#include <cstdint>
#include <random>

#include "synthetic.h"
#include "trolley_localization/localizer.h"

namespace trolley
{
namespace localization
{
namespace test
{

/// A w x h [m] hall (0.1 m cells) with 0.4 m pillars every 6 m: a large, repetitive map.
inline Grid pillarHall(double w, double h)
{
  Grid g = room(w, h, 0.1);
  for (double x = 6.0; x < w - 1.0; x += 6.0)
    for (double y = 6.0; y < h - 1.0; y += 6.0)
      box(g, x - 0.2, y - 0.2, x + 0.2, y + 0.2);
  return g;
}

/// A robot driving at 0.4 m/s and turning at turn_rate [rad/s] (odometry 1 % long), 360-beam
/// scans (20 m, 2.5 cm noise) at 10 Hz, each processed by the localizer.
struct Drive
{
  Drive(const Grid& grid, Localizer& localizer, const Pose2& start, double turn_rate, std::uint64_t seed)
    : g(grid)
    , loc(localizer)
    , truth(start)
    , w(turn_rate)
    , rng(seed)
  {
  }
  const Grid& g;
  Localizer& loc;
  Pose2 truth;
  double w;
  std::mt19937_64 rng;
  Pose2 odom;
  double t{ 0.0 };
  LocalizerOutput out;

  void step()
  {
    const double v = 0.4, dt = 0.1;
    truth = compose(truth, { v * dt, 0.0, w * dt });
    odom = compose(odom, { 1.01 * v * dt, 0.0, w * dt });
    t += dt;
    out = loc.process(t, odom, simulateScan(g, truth, 360, 20.0, 0.025, rng));
  }
  double error() const { return std::hypot(out.pose.x - truth.x, out.pose.y - truth.y); }
  bool good() const { return out.has_pose && out.state == LocalizerState::kTracking && error() < 0.05; }
};

}  // namespace test
}  // namespace localization
}  // namespace trolley

#endif  // TROLLEY_LOCALIZATION_TEST_DRIVE_H
