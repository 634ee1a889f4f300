#ifndef TROLLEY_SIM_TEST_HELPERS_H
#define TROLLEY_SIM_TEST_HELPERS_H

#include "trolley_sim/simulator.h"

namespace trolley_sim
{
namespace test
{

/// A w x h [m] room at 0.05 m with one-cell walls on its border, origin (0, 0).
inline trolley::Grid room(double w, double h, double res = 0.05)
{
  trolley::Grid g;
  g.resolution = res;
  g.width = static_cast<int>(std::lround(w / res));
  g.height = static_cast<int>(std::lround(h / res));
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, 0);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
      if (x == 0 || y == 0 || x == g.width - 1 || y == g.height - 1)
        g.data[static_cast<std::size_t>(y) * g.width + x] = 100;
  return g;
}

/// Marks the cells of [x0, x1] x [y0, y1] [m] occupied.
inline void block(trolley::Grid& g, double x0, double y0, double x1, double y1)
{
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
    {
      const double cx = (x + 0.5) * g.resolution, cy = (y + 0.5) * g.resolution;
      if (cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1)
        g.data[static_cast<std::size_t>(y) * g.width + x] = 100;
    }
}

/// Noise-free, lag-free parameters.
inline SimParams idealParams()
{
  SimParams p;
  p.robot.velocity_lag = 0.0;
  p.robot.max_accel = 1e6;
  p.robot.max_angular_accel = 1e6;
  p.robot.max_wheel_speed = 1e6;
  p.robot.slip_sigma = 0.0;
  p.robot.yaw_slip_sigma = 0.0;
  p.robot.command_timeout = 1e6;
  p.lidar.range_sigma = 0.0;
  p.lidar.intensity_sigma = 0.0;
  p.localization.position_sigma = 0.0;
  p.localization.yaw_sigma = 0.0;
  return p;
}

inline Scenario scenarioAt(double x, double y, double yaw)
{
  Scenario s;
  s.map = "test";
  s.start = { x, y, yaw };
  s.goal = { x, y, yaw };
  return s;
}

}  // namespace test
}  // namespace trolley_sim

#endif  // TROLLEY_SIM_TEST_HELPERS_H
