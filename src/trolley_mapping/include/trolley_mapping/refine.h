#ifndef TROLLEY_MAPPING_REFINE_H
#define TROLLEY_MAPPING_REFINE_H

/// @file refine.h
/// The mapper's use of the shared distance-field scan matcher (trolley_localization/scan_matcher.h):
/// a submap's points rasterized into an occupancy grid, its signed distance field, and conversions
/// between this package's point and pose types and the matcher's (no ROS).

#include <memory>

#include "trolley_localization/distance_field.h"
#include "trolley_localization/scan_matcher.h"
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

/// The points of a scan (robot frame, beams from `sensor`) in the map frame at `pose`, each moved
/// `shift` [m] further along its beam. Why: the distance field puts a wall's surface on the
/// free-side boundary of its occupied cell (right for a map whose walls lie on cell boundaries), so
/// a submap rasterized from the points themselves has its surfaces on average half a cell in front
/// of them, and each key scan matched to it would creep half a cell toward the robot. Moved half a
/// cell along the beam, a point's cell has its near boundary on average at the point (exactly so for
/// a wall facing the sensor).
Points2 surfacePoints(const Pose2& pose, const Points2& points, const Eigen::Vector2d& sensor, double shift);

/// A submap ready for the matcher: the distance field of its points.
struct Submap
{
  std::unique_ptr<loc::DistanceField> field;  ///< null when the submap has no points
  bool empty() const { return !field; }
};

/// Builds the distance field of `points` (resolution [m], field clamped at max_distance [m]).
Submap makeSubmap(const Points2& points, double resolution, double max_distance);

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_REFINE_H
