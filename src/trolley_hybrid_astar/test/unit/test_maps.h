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

}  // namespace test_maps

#endif  // TROLLEY_HYBRID_ASTAR_TEST_MAPS_H
