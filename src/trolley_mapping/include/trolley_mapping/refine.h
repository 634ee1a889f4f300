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

inline loc::Pose2 toLoc(const Pose2& p) { return { p.x, p.y, p.yaw }; }
inline Pose2 fromLoc(const loc::Pose2& p) { return { p.x, p.y, p.yaw }; }

/// The points as a matcher scan (all valid).
loc::Scan2D toScan2D(const Points2& points);

/// An occupancy grid (100 where a point falls, 0 elsewhere) covering the points plus `margin` [m].
trolley::Grid rasterize(const Points2& points, double resolution, double margin);

/// Unit surface normals of a scan's points (robot frame), facing the sensor: the smallest principal
/// axis of the points within `radius` [m]; a point with fewer than 3 neighbours or no dominant
/// direction (a person's legs, a corner) gets its beam direction reversed.
Points2 surfaceNormals(const Points2& points, const Eigen::Vector2d& sensor, double radius);

/// The points of a scan in the map frame at `pose`, each moved `shift` [m] into its wall (against
/// its normal). Why: the distance field puts a wall's surface on the free-side boundary of its
/// occupied cell (right for a map whose walls lie on cell boundaries), so a submap rasterized from
/// the points themselves has its surfaces on average half a cell in front of them, and each key
/// scan matched to it would creep toward the robot. Moved half a cell into the wall, a point's cell
/// has its near boundary on average at the point. `fill` more points follow each, `shift` apart
/// deeper into the wall: a wall rasterized one cell thick has a second surface behind it that
/// pulls the returns lying behind the cell centre (range noise) backwards; filled, the wall has
/// only its front surface within reach of the returns.
Points2 surfacePoints(const Pose2& pose, const Points2& points, const Points2& normals, double shift, int fill = 0);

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
