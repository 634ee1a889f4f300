#include "trolley_mapping/mapping_params.h"

namespace trolley_mapping
{
namespace
{
using B = trolley::Bounds;
const B kUnit = B::between(0.0, 1.0);
const B kPositive = B::positive();
B open(double lo, double hi)
{
  return { lo, hi, true, true };
}

const trolley::ParamTable<Pose2>& poseTable()
{
  static const auto t = trolley::ParamTable<Pose2>()
                            .add("x", &Pose2::x, "m", "first key scan's position in the map frame", B::any())
                            .add("y", &Pose2::y, "m", "", B::any())
                            .add("yaw", &Pose2::yaw, "rad", "first key scan's heading in the map frame", B::any());
  return t;
}

const trolley::ParamTable<loc::ScanMatcherParams>& matcherTable()
{
  using P = loc::ScanMatcherParams;
  static const auto t =
      trolley::ParamTable<P>()
          .add("loss_scale", &P::loss_scale, "m", "Cauchy scale of the shared distance-field matcher", kPositive)
          .add("max_iterations", &P::max_iterations, "-", "matcher linearisations", B::atLeast(1))
          .add("inlier_distance", &P::inlier_distance, "m", "a point this close to a wall is an inlier", kPositive)
          .add("min_points", &P::min_points, "-", "fewer matched points: the match fails", B::atLeast(1));
  return t;
}

const trolley::ParamTable<PoseGraphParams>& graphTable()
{
  using P = PoseGraphParams;
  static const auto t = trolley::ParamTable<P>()
                            .add("max_iterations", &P::max_iterations, "-",
                                 "Levenberg-Marquardt iterations per optimization", B::atLeast(1))
                            .add("loop_loss_scale", &P::loop_loss_scale, "-",
                                 "Huber scale of loop edges (whitened residual)", kPositive)
                            .add("robust_loop_edges", &P::robust_loop_edges,
                                 "false: loop edges are plain least squares");
  return t;
}

const trolley::ParamTable<LogOddsParams>& gridTable()
{
  using P = LogOddsParams;
  static const auto t =
      trolley::ParamTable<P>()
          .add("hit_probability", &P::hit_probability, "-", "p(occupied | a return in the cell)", open(0.5, 1.0))
          .add("miss_probability", &P::miss_probability, "-", "p(occupied | a beam crossed the cell)", open(0.0, 0.5))
          .add("min_log_odds", &P::min_log_odds, "-", "log-odds clamp, lower", B{ -1e9, 0.0, false, true })
          .add("max_log_odds", &P::max_log_odds, "-", "log-odds clamp, upper", kPositive)
          .add("occupied_probability", &P::occupied_probability, "-",
               "rendered occupied above (map_server's occupied_thresh)", open(0.5, 1.0))
          .add("free_probability", &P::free_probability, "-", "rendered free below (map_server's free_thresh)",
               open(0.0, 0.5))
          .add("max_range", &P::max_range, "m", "returns beyond are not hits; their beams clear up to here", kPositive);
  return t;
}

const trolley::ParamTable<MapperParams>& mapperTable()
{
  using P = MapperParams;
  static const auto t =
      trolley::ParamTable<P>()
          .add("resolution", &P::resolution, "m", "output map cell", B::between(0.02, 0.2))
          .include("initial_pose/", &P::initial_pose, poseTable())
          .add("key_distance", &P::key_distance, "m", "a new key scan once odometry moved this far", kPositive)
          .add("key_angle", &P::key_angle, "rad", "... or turned this much", kPositive)
          .add("scan_voxel", &P::scan_voxel, "m", "key scans thinned to one point per voxel", kPositive)
          .add("min_scan_points", &P::min_scan_points, "-", "fewer points: the scan is empty", kPositive)
          .add("match_voxel", &P::match_voxel, "m", "the points matched are thinned to this voxel", kPositive)
          .add("match_max_range", &P::match_max_range, "m", "farther points are not matched", kPositive)
          .add("match_resolution", &P::match_resolution, "m", "submap occupancy grid cell", kPositive)
          .add("match_sigma", &P::match_sigma, "m", "likelihood width of a submap point in the window search",
               kPositive)
          .add("submap_scans", &P::submap_scans, "-", "key scans in the front end's submap", B::atLeast(1))
          .add("submap_rebuild_every", &P::submap_rebuild_every, "-", "submap rebuilt every this many key scans",
               B::atLeast(1))
          .add("field_max_distance", &P::field_max_distance, "m", "submap distance fields clamped here", kPositive)
          .add("point_sigma", &P::point_sigma, "m", "a point's std-dev to its wall (weighs the odometry prior)",
               kPositive)
          .add("front_min_inliers", &P::front_min_inliers, "-", "share of inliers for a good front-end match", kUnit)
          .add("front_linear_window", &P::front_linear_window, "m", "front-end window search, half width", kPositive)
          .add("front_angular_window", &P::front_angular_window, "rad", "front-end window search, half width",
               kPositive)
          .add("front_min_score", &P::front_min_score, "-", "window search result accepted at or above", kUnit)
          .add("match_sigma_xy", &P::match_sigma_xy, "m", "floor added to a match edge's std-dev", kPositive)
          .add("match_sigma_yaw", &P::match_sigma_yaw, "rad", "floor added to a match edge's std-dev", kPositive)
          .add("odom_sigma_xy_per_m", &P::odom_sigma_xy_per_m, "m/m", "odometry edge std-dev per metre driven",
               kPositive)
          .add("odom_sigma_yaw_per_rad", &P::odom_sigma_yaw_per_rad, "rad/rad",
               "odometry edge std-dev per radian turned", kPositive)
          .add("odom_sigma_yaw_per_m", &P::odom_sigma_yaw_per_m, "rad/m", "odometry edge yaw std-dev per metre",
               kPositive)
          .add("loop/every", &P::loop_every, "-", "try a loop closure every this many key scans", B::atLeast(1))
          .add("loop/cooldown", &P::loop_cooldown, "-", "none for this many key scans after an accepted one",
               B::nonNegative())
          .add("loop/min_gap", &P::loop_min_gap, "-", "the candidate is at least this many key scans older",
               B::atLeast(1))
          .add("loop/min_travel", &P::loop_min_travel, "m", "... and this much driving back", B::nonNegative())
          .add("loop/search_radius", &P::loop_search_radius, "m", "candidates within this distance", kPositive)
          .add("loop/submap_half", &P::loop_submap_half, "-", "candidate submap: key scans within this many",
               B::atLeast(1))
          .add("loop/linear_window", &P::loop_linear_window, "m", "search window, half width", kPositive)
          .add("loop/angular_window", &P::loop_angular_window, "rad", "search window, half width", kPositive)
          .add("loop/depth", &P::loop_depth, "-", "branch-and-bound levels", B::between(1, 10))
          .add("loop/min_score", &P::loop_min_score, "-", "accepted at or above (mean likelihood)", kUnit)
          .add("loop/max_ambiguity", &P::loop_max_ambiguity, "-", "best score elsewhere at most this share", kUnit)
          .add("loop/exclusion_radius", &P::loop_exclusion_radius, "m", "'elsewhere': this far from the best",
               kPositive)
          .add("loop/min_inliers", &P::loop_min_inliers, "-", "refined match: share of points that fit", kUnit)
          .add("loop/max_sigma_xy", &P::loop_max_sigma_xy, "m", "refined match: position std-dev at most", kPositive)
          .add("loop/max_sigma_yaw", &P::loop_max_sigma_yaw, "rad", "refined match: heading std-dev at most", kPositive)
          .add("loop/sigma_xy", &P::loop_sigma_xy, "m", "floor added to a loop edge's std-dev", kPositive)
          .add("loop/sigma_yaw", &P::loop_sigma_yaw, "rad", "floor added to a loop edge's std-dev", kPositive)
          .add("loop/near_radius", &P::loop_near_radius, "m",
               "intermediate closures: candidates within this distance (0: none)", B::nonNegative())
          .add("loop/near_min_travel", &P::loop_near_min_travel, "m", "... driven at least this long ago", kPositive)
          .add("loop/near_every", &P::loop_near_every, "-", "intermediate closure tried every this many key scans",
               B::atLeast(1))
          .add("loop/near_submap_half", &P::loop_near_submap_half, "-",
               "intermediate candidate's submap: key scans within this many", B::atLeast(1))
          .add("loop/near_drift_per_m", &P::loop_near_drift_per_m, "m/m",
               "relative position std-dev per metre driven (window: 3 sigma)", kPositive)
          .add("loop/near_drift_yaw_per_m", &P::loop_near_drift_yaw_per_m, "rad/m",
               "relative heading std-dev per metre driven", kPositive)
          .add("loop/near_min_window", &P::loop_near_min_window, "m", "intermediate window, half width at least",
               kPositive)
          .add("loop/near_min_angular_window", &P::loop_near_min_angular_window, "rad",
               "intermediate window, half angle at least", kPositive)
          .add("loop/near_min_overlap", &P::loop_near_min_overlap, "-",
               "share of the key scan's points near the candidate's submap, at least", kUnit)
          .include("matcher/", &P::matcher, matcherTable())
          .include("graph/", &P::graph, graphTable())
          .include("grid/", &P::grid, gridTable());
  return t;
}

const trolley::ParamTable<ScanInputParams>& scanTable()
{
  using P = ScanInputParams;
  static const auto t =
      trolley::ParamTable<P>()
          .add("lidar_x", &P::lidar_x, "m", "LiDAR in base_link when the input has no tf for it", B::any())
          .add("lidar_y", &P::lidar_y, "m", "", B::any())
          .add("lidar_z", &P::lidar_z, "m", "", B::any())
          .add("lidar_yaw", &P::lidar_yaw, "rad", "", B::any())
          .add("z_min", &P::z_min, "m", "height band in base_link, lower (no floor returns)", B::any())
          .add("z_max", &P::z_max, "m", "height band in base_link, upper (no ceiling returns)", B::any())
          .add("range_min", &P::range_min, "m", "closer returns are dropped", B::nonNegative())
          .add("range_max", &P::range_max, "m", "farther returns are dropped", kPositive)
          .add("voxel", &P::voxel, "m", "2D scan decimation", B::nonNegative())
          .add("max_points", &P::max_points, "-", "at most this many points per scan (0: no limit)", B::nonNegative())
          .add("column_merge", &P::column_merge, "merge each column's returns of one surface into their mean")
          .add("columns", &P::columns, "-", "the LiDAR's columns per revolution", B::between(8, 65536))
          .add("merge_gap", &P::merge_gap, "m", "returns of a column farther apart in range are separate surfaces",
               kPositive);
  return t;
}
}  // namespace

const trolley::ParamTable<MappingConfig>& mappingParamTable()
{
  static const auto t = trolley::ParamTable<MappingConfig>()
                            .include("", &MappingConfig::mapper, mapperTable())
                            .include("scan/", &MappingConfig::scan, scanTable());
  return t;
}

}  // namespace trolley_mapping
