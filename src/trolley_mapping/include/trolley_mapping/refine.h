#ifndef TROLLEY_MAPPING_REFINE_H
#define TROLLEY_MAPPING_REFINE_H

/// @file refine.h
/// The mapper's use of the shared distance-field scan matcher (trolley_localization/scan_matcher.h):
/// a submap's points rasterized into an occupancy grid, its signed distance field, and conversions
/// between this package's point and pose types and the matcher's (no ROS).

#include <memory>
#include <utility>
#include <vector>

#include "trolley_localization/distance_field.h"
#include "trolley_localization/scan_matcher.h"
#include "trolley_mapping/log_odds_grid.h"
#include "trolley_mapping/pose2.h"

namespace trolley_mapping
{

namespace loc = trolley::localization;

inline loc::Pose2 toLoc(const Pose2& p)
{
  return { p.x, p.y, p.yaw };
}
inline Pose2 fromLoc(const loc::Pose2& p)
{
  return { p.x, p.y, p.yaw };
}

/// The points as a matcher scan (all valid).
loc::Scan2D toScan2D(const Points2& points);

/// An occupancy grid (100 where a point falls, 0 elsewhere) covering the points plus `margin` [m].
trolley::Grid rasterize(const Points2& points, double resolution, double margin);

/// A submap ready for the matcher: the distance field of its points.
struct Submap
{
  std::unique_ptr<loc::DistanceField> field;  ///< null when the submap has no points
  bool empty() const { return !field; }
};

/// A scan for a submap: the sensor's position and the returns, both in the submap's frame [m].
using SubmapScan = std::pair<Eigen::Vector2d, Points2>;

/// The distance field of an occupancy grid of the scans (log odds with symmetric hit / miss
/// probabilities 0.6 / 0.4, beams clearing what they cross): a wall's cells are where its returns
/// are on balance, so its surface lies where the returns are on average. (A raster of the returns
/// themselves puts it at the front of their range noise, and every key scan matched to it creeps
/// away from the walls.) Resolution [m], field clamped at max_distance [m].
Submap makeOccupancySubmap(const std::vector<SubmapScan>& scans, double resolution, double max_distance);

/// Builds the distance field of `points` (resolution [m], field clamped at max_distance [m]).
Submap makeSubmap(const Points2& points, double resolution, double max_distance);

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_REFINE_H
