#ifndef TROLLEY_LOCALIZATION_DISTANCE_FIELD_H
#define TROLLEY_LOCALIZATION_DISTANCE_FIELD_H

/// @file distance_field.h
/// The signed Euclidean distance from every point of a 2D occupancy map to the nearest wall
/// surface, computed once per map and read with bilinear interpolation and its gradient (no ROS).
///
/// Method: the exact squared Euclidean distance transform of Felzenszwalb and Huttenlocher
/// ("Distance Transforms of Sampled Functions", Theory of Computing 8, 2012: the lower envelope
/// of parabolas, one pass over columns, one over rows, O(cells)) from every free cell to the
/// nearest occupied cell centre, truncated where the clamp below makes farther distances equal;
/// for the occupied cells (walls: few), the nearest free cell centre by a search along the row
/// over the column distances to free cells. A LiDAR beam
/// ends on the *surface* of an occupied cell, half a cell in front of its centre, so the field
/// stored at a cell centre is
///   free cell:      d =  (D_occupied - 0.5) * resolution   (>= 0.5 resolution)
///   occupied cell:  d = -(D_free     - 0.5) * resolution   (<= -0.5 resolution)
/// with D in cells; interpolated between centres, d crosses 0 on the cell boundary, so a matcher
/// on this field has no half-cell bias, and a point inside a thick wall is pushed out. Values
/// are clamped to [-max_distance, max_distance]. Cells that are unknown (-1) count as free
/// (nothing to hit). Outside the grid the field is max_distance with zero gradient.

#include <vector>

#include "trolley_common/grid.h"

namespace trolley
{
namespace localization
{

struct DistanceFieldParams
{
  double max_distance{ 1.0 };    ///< clamp of |d| [m]; beyond it a point has no gradient
  int occupied_threshold{ 65 };  ///< a cell value >= this is a wall [0..100]

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
};

/// Exact squared Euclidean distance transform (Felzenszwalb-Huttenlocher) of a width x height
/// row-major grid: out[i] = squared distance [cells^2] from cell i's centre to the nearest cell
/// with site[i] != 0, or a value >= 1e20 when there is no site. With max_cells >= 0 the
/// transform is truncated: exact where the distance is at most max_cells, >= 1e20 beyond. A
/// field clamped at a few cells (the mapper's submaps: 0.5 m at 2.5 cm) then costs two row-major
/// sweeps per column and one envelope per row that has a site within max_cells, instead of an
/// envelope per column and per row. Exposed for tests.
std::vector<double> squaredDistanceTransform(const std::vector<uint8_t>& site, int width, int height,
                                             int max_cells = -1);

class DistanceField
{
public:
  DistanceField() = default;
  /// Builds the field of `grid`; throws std::invalid_argument when the grid is empty or
  /// inconsistent (data size != width * height, resolution <= 0) or the parameters are bad.
  DistanceField(const Grid& grid, const DistanceFieldParams& params);

  bool empty() const { return field_.empty(); }
  const Grid& grid() const { return grid_; }
  const DistanceFieldParams& params() const { return params_; }
  double maxDistance() const { return params_.max_distance; }

  /// Signed distance stored at cell (cx, cy) [m]; max_distance outside the grid.
  float cell(int cx, int cy) const
  {
    return grid_.inside(cx, cy) ? field_[static_cast<std::size_t>(cy) * grid_.width + cx]
                                : static_cast<float>(params_.max_distance);
  }
  /// True when the cell holds a wall (value >= occupied_threshold).
  bool occupiedCell(int cx, int cy) const { return cell(cx, cy) < 0.0f; }

  /// Interpolated signed distance at a map-frame point [m].
  double signedDistance(double x, double y) const;
  /// Interpolated signed distance [m] and its gradient in the map frame (gx, gy) [-].
  double signedDistance(double x, double y, double& gx, double& gy) const;
  /// |signed distance| of the cell containing (x, y) (no interpolation: for the particle filter) [m].
  double nearestDistance(double x, double y) const;

private:
  /// Map point -> continuous grid coordinates in cells, measured from cell (0,0)'s centre.
  void toGrid(double x, double y, double& u, double& v) const;

  Grid grid_;
  DistanceFieldParams params_;
  std::vector<float> field_;
  double inv_res_{ 1.0 };
  double cos_{ 1.0 }, sin_{ 0.0 };  ///< of the grid's origin_yaw
};

}  // namespace localization
}  // namespace trolley

#endif  // TROLLEY_LOCALIZATION_DISTANCE_FIELD_H
