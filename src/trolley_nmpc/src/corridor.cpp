#include "trolley_nmpc/corridor.h"

#include <cmath>

namespace trolley_nmpc
{

double freeDistance(const trolley::Grid& grid, double x, double y, double dir, double max_range)
{
  if (grid.empty() || !(grid.resolution > 0.0))
    return 0.0;
  const double step = 0.5 * grid.resolution;
  const double c = std::cos(dir), s = std::sin(dir);
  for (double d = 0.0; d <= max_range; d += step)
  {
    int cx = 0, cy = 0;
    if (!grid.worldToCell(x + d * c, y + d * s, cx, cy) || grid.occupied(cx, cy))
      return d;
  }
  return max_range;
}

void corridorHalfPlanes(const trolley::Grid& grid, double x_ref, double y_ref, double theta, double clearance,
                        double max_range, HalfPlane out[2], bool bound_at_range)
{
  const double nx = -std::sin(theta), ny = std::cos(theta);  // left normal
  const double d_left = freeDistance(grid, x_ref, y_ref, theta + M_PI_2, max_range);
  const double d_right = freeDistance(grid, x_ref, y_ref, theta - M_PI_2, max_range);
  const double n_ref = nx * x_ref + ny * y_ref;
  double up = d_left - clearance, down = d_right - clearance;  // allowed offsets left / right
  if (d_left + d_right < 2.0 * clearance)
  {
    const double mid = 0.5 * (d_left - d_right);
    up = mid;
    down = -mid;
  }
  // No obstacle within max_range on a side: that half-plane is unbounded (no barrier term in Ipopt).
  out[0] = { nx, ny, d_left >= max_range && !bound_at_range ? kUnbounded : n_ref + up };
  out[1] = { -nx, -ny, d_right >= max_range && !bound_at_range ? kUnbounded : -n_ref + down };
}

}  // namespace trolley_nmpc
