#ifndef TROLLEY_HYBRID_ASTAR_TEST_MAPS_H
#define TROLLEY_HYBRID_ASTAR_TEST_MAPS_H

/// Synthetic occupancy grids for the unit tests.

#include <cmath>

#include "trolley_common/grid.h"

namespace test_maps
{

/// width_m x height_m free grid with a one-cell wall around the border.
inline trolley::Grid walled(double width_m, double height_m, double res = 0.05)
{
  trolley::Grid g;
  g.resolution = res;
  g.width = static_cast<int>(std::lround(width_m / res));
  g.height = static_cast<int>(std::lround(height_m / res));
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, 0);
  for (int x = 0; x < g.width; ++x)
  {
    g.data[x] = 100;
    g.data[static_cast<std::size_t>(g.height - 1) * g.width + x] = 100;
  }
  for (int y = 0; y < g.height; ++y)
  {
    g.data[static_cast<std::size_t>(y) * g.width] = 100;
    g.data[static_cast<std::size_t>(y) * g.width + g.width - 1] = 100;
  }
  return g;
}

/// Fills the map-frame rectangle [x0, x1] x [y0, y1] with `value` (origin 0, no yaw).
inline void fill(trolley::Grid& g, double x0, double y0, double x1, double y1, int8_t value = 100)
{
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
    {
      const double cx = (x + 0.5) * g.resolution, cy = (y + 0.5) * g.resolution;
      if (cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1)
        g.data[static_cast<std::size_t>(y) * g.width + x] = value;
    }
}

/// 21 x 9 m hall with two staggered walls that force a serpentine (S) path from the left
/// part to the right part.
inline trolley::Grid serpentine()
{
  trolley::Grid g = walled(21.0, 9.0);
  fill(g, 7.0, 0.0, 7.3, 5.5);    // wall from the bottom, gap at the top (3.5 m)
  fill(g, 14.0, 3.5, 14.3, 9.0);  // wall from the top, gap at the bottom (3.5 m)
  return g;
}

/// 14 x 10 m hall whose east half is solid but for a dead-end corridor 1.4 m wide (y 4.3 .. 5.7,
/// x 7 .. 14, closed by the east wall): too narrow for the assembly to turn in (minimum turning
/// radius 1.4 m with 5 trolleys and 35 deg), so an assembly facing into it can only back out, and
/// a goal facing out of it can only be reached by backing in.
inline trolley::Grid deadEnd()
{
  trolley::Grid g = walled(14.0, 10.0);
  fill(g, 7.0, 0.0, 14.0, 4.3);
  fill(g, 7.0, 5.7, 14.0, 10.0);
  return g;
}

/// 24 x 6 m: a corridor 1.5 m wide (y 2.0 .. 3.5) with a bay 3 m wide and 2.5 m deep on its north
/// side (x 10.5 .. 13.5): the assembly turns around only with a three-point turn using the bay.
inline trolley::Grid turnAround()
{
  trolley::Grid g = walled(24.0, 6.0);
  fill(g, 0.0, 0.0, 24.0, 2.0);
  fill(g, 0.0, 3.5, 10.5, 6.0);
  fill(g, 13.5, 3.5, 24.0, 6.0);
  return g;
}

}  // namespace test_maps

#endif  // TROLLEY_HYBRID_ASTAR_TEST_MAPS_H
