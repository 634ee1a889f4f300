#ifndef TROLLEY_HYBRID_ASTAR_COLLISION_CHECKER_H
#define TROLLEY_HYBRID_ASTAR_COLLISION_CHECKER_H

/// @file collision_checker.h
/// Fast footprint collision check of the assembly on an occupancy grid (no ROS).
///
/// A pose is tested in stages: (1) the Euclidean distance transform at the reference point
/// proves it free (nearest obstacle beyond the circumscribed radius) or occupied (obstacle
/// inside the inscribed disk); (2) the footprint pre-rasterised per heading bin, inflated to
/// cover every heading of the bin and every position in the cell, proves it free; (3) otherwise
/// the exact rotated rectangles are rasterised and tested. Each rasterised row is one O(1)
/// prefix-sum lookup. A footprint cell outside the grid counts as a collision.

#include <cstdint>
#include <string>
#include <vector>

#include "trolley_common/grid.h"
#include "trolley_hybrid_astar/footprint.h"

namespace trolley_hybrid_astar
{

/// Where a footprint collides: the first blocking cell of the first colliding part.
struct CollisionInfo
{
  bool collides{ false };
  bool outside_map{ false };  ///< the part leaves the grid (cell is the first outside cell)
  std::string part;           ///< "stack", "leader", "follower"
  int cell_x{ -1 };           ///< grid cell indices
  int cell_y{ -1 };
};

class GridCollisionChecker
{
public:
  /// @param grid occupancy grid (copied into an obstacle mask)
  /// @param footprint assembly footprint (with safety margin)
  /// @param occupied_threshold values >= this are obstacles [0..100]
  /// @param unknown_is_occupied -1 cells are obstacles
  /// @param heading_bins number of pre-rotated footprints over 2 pi
  GridCollisionChecker(const trolley::Grid& grid, const AssemblyFootprint& footprint, int occupied_threshold,
                       bool unknown_is_occupied, int heading_bins);

  /// True when the footprint at map pose (x, y, theta) touches no obstacle and stays in the grid.
  bool isFree(double x, double y, double theta) const;
  /// Exact test only (stage 3), for tests and diagnostics.
  bool isFreeExact(double x, double y, double theta) const;
  /// The first colliding part and cell at the pose (collides false when free).
  CollisionInfo firstCollision(double x, double y, double theta) const;

  /// True when the map point lies inside the grid.
  bool insideMap(double x, double y) const;
  /// Distance from the map point's cell centre to the nearest obstacle cell centre [m]
  /// (0 outside the grid or on an obstacle).
  double obstacleDistance(double x, double y) const;
  /// Distance transform of grid cell (cx, cy) [m] (0 outside the grid).
  double cellDistance(int cx, int cy) const
  {
    if (cx < 0 || cy < 0 || cx >= width_ || cy >= height_)
      return 0.0;
    return dist_[static_cast<std::size_t>(cy) * width_ + cx];
  }
  /// True when the grid cell is an obstacle (or outside).
  bool cellOccupied(int cx, int cy) const;

  const AssemblyFootprint& footprint() const { return footprint_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double resolution() const { return res_; }
  /// Map frame -> grid-local frame (origin at cell (0,0)'s corner, axes along the grid) [m, rad].
  void toLocal(double x, double y, double theta, double& lx, double& ly, double& lth) const;
  /// Grid-local frame -> map frame.
  void toMap(double lx, double ly, double lth, double& x, double& y, double& theta) const;

private:
  struct Span
  {
    int dy, x0, x1;
  };
  bool rowFree(int cy, int x0, int x1) const;
  bool polygonFree(const std::array<Point2, 4>& local_cells) const;
  bool exactLocal(double lx, double ly, double lth) const;
  static void rasterize(const std::array<Point2, 4>& poly_cells, std::vector<Span>& spans);

  AssemblyFootprint footprint_;
  int width_{ 0 }, height_{ 0 };
  double res_{ 0.05 };
  double origin_x_{ 0.0 }, origin_y_{ 0.0 }, origin_yaw_{ 0.0 };
  double cos_yaw_{ 1.0 }, sin_yaw_{ 0.0 };
  std::vector<uint8_t> occ_;
  std::vector<int32_t> row_prefix_;  ///< per row: width + 1 cumulative obstacle counts
  std::vector<float> dist_;          ///< distance transform [m]
  int heading_bins_{ 24 };
  std::vector<trolley::Box> exact_pieces_;    ///< union of the parts as (nearly) disjoint boxes
  std::vector<std::vector<Span>> bin_spans_;  ///< conservative footprint per heading bin
  double free_radius_{ 0.0 };                 ///< stage-1 free threshold [m]
  double occupied_radius_{ 0.0 };             ///< stage-1 collision threshold [m]
};

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_COLLISION_CHECKER_H
