#ifndef TROLLEY_MAPPING_EVALUATION_H
#define TROLLEY_MAPPING_EVALUATION_H

/// @file evaluation.h
/// A built map against the true one, and a trajectory against the truth (no ROS): what
/// scripts/map-from-sim and the mapping tests report.
///
/// - Occupied cells with a tolerance: a built occupied cell is correct when a true occupied cell
///   lies within `tolerance` [m] (centre to centre); a true *surface* cell (occupied, next to a
///   free cell: what a LiDAR can see) is found when a built occupied cell lies within `tolerance`.
///   Only true surface cells next to a cell the built map knows as free count (the walls the robot
///   saw). precision = correct / built, recall = found / seen, IoU = matched / (built + seen - matched)
///   with matched = (correct + found) / 2.
/// - Wall error: the signed distance of the map's wall points (key-scan returns at the optimized
///   poses) to the true wall surface (trolley_localization's distance field); points farther than
///   `outlier_distance` are people or furniture the true map lacks, counted apart.

#include <vector>

#include "trolley_common/grid.h"
#include "trolley_mapping/pose2.h"

namespace trolley_mapping
{

struct MapComparison
{
  long built_occupied{ 0 };
  long built_correct{ 0 };
  long true_seen{ 0 };
  long true_found{ 0 };
  double precision{ 0.0 };
  double recall{ 0.0 };
  double iou{ 0.0 };
};

/// Compares occupied cells (>= 65) of two grids of any resolutions and origins (no rotation).
MapComparison compareMaps(const trolley::Grid& built, const trolley::Grid& truth, double tolerance);

struct WallError
{
  long points{ 0 };
  long outliers{ 0 };
  double rms{ 0.0 };   ///< [m], of the inliers
  double mean{ 0.0 };  ///< [m] (signed: > 0 in front of the wall)
  double p95{ 0.0 };   ///< [m], of |d|
};

/// Distances of map-frame points to the true walls.
WallError wallError(const Points2& points, const trolley::Grid& truth, double outlier_distance);

struct TrajectoryError
{
  int poses{ 0 };
  double rms{ 0.0 };      ///< position [m]
  double max{ 0.0 };      ///< [m]
  double yaw_rms{ 0.0 };  ///< [rad]
};

/// Pose by pose (same sizes).
TrajectoryError trajectoryError(const std::vector<Pose2>& estimate, const std::vector<Pose2>& truth);

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_EVALUATION_H
