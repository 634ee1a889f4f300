#ifndef TROLLEY_MAPPING_MAPPING_PARAMS_H
#define TROLLEY_MAPPING_MAPPING_PARAMS_H

/// @file mapping_params.h
/// The one parameter table of the mapper (config/mapping.yaml): every key bound to its field, read
/// by build_map from the YAML file and by the nodelet from its private namespace (no ROS here).

#include "trolley_localization/scan2d.h"
#include "trolley_mapping/column_scan.h"
#include "trolley_mapping/mapper.h"

namespace trolley_mapping
{

/// How the LiDAR becomes a 2D scan (trolley_localization/scan2d.h) and where it sits on the robot.
struct ScanInputParams
{
  double lidar_x{ 0.20 };    ///< LiDAR in the base frame when the input has no tf for it [m]
  double lidar_y{ 0.0 };     ///< [m]
  double lidar_z{ 1.30 };    ///< [m]
  double lidar_yaw{ 0.0 };   ///< [rad]
  double z_min{ 0.30 };      ///< height band in the base frame [m]
  double z_max{ 1.80 };      ///< [m]
  double range_min{ 0.50 };  ///< [m]
  double range_max{ 30.0 };  ///< [m]
  double voxel{ 0.025 };     ///< decimation of the 2D scan [m]
  int max_points{ 4000 };    ///< [-]
  bool column_merge{ true }; ///< merge each column's returns of one surface (column_scan.h)
  int columns{ 1024 };       ///< the LiDAR's columns per revolution (azimuth bins of the merge) [-]
  double merge_gap{ 0.10 };  ///< returns of a column farther apart in range are separate surfaces [m]

  ColumnMergeParams merge() const { return { column_merge, columns, merge_gap }; }

  /// The scan2d filter for a mount (x, y, yaw, z) [m, m, rad, m].
  trolley::localization::ScanFilterParams filter(double x, double y, double yaw, double z) const
  {
    trolley::localization::ScanFilterParams f;
    f.mount = { x, y, yaw };
    f.mount_z = z;
    f.z_min = z_min;
    f.z_max = z_max;
    f.range_min = range_min;
    f.range_max = range_max;
    f.voxel = voxel;
    f.max_points = max_points;
    return f;
  }
};

/// Calls visit(key, field) for every parameter (double, int or bool), keys as in config/mapping.yaml.
template <typename Visitor>
void visitMappingParams(MapperParams& p, ScanInputParams& in, Visitor&& visit)
{
  visit("resolution", p.resolution);
  visit("initial_pose/x", p.initial_pose.x);
  visit("initial_pose/y", p.initial_pose.y);
  visit("initial_pose/yaw", p.initial_pose.yaw);
  visit("key_distance", p.key_distance);
  visit("key_angle", p.key_angle);
  visit("scan_voxel", p.scan_voxel);
  visit("min_scan_points", p.min_scan_points);
  visit("match_voxel", p.match_voxel);
  visit("match_max_range", p.match_max_range);
  visit("match_resolution", p.match_resolution);
  visit("match_sigma", p.match_sigma);
  visit("submap_scans", p.submap_scans);
  visit("submap_rebuild_every", p.submap_rebuild_every);
  visit("field_max_distance", p.field_max_distance);
  visit("point_sigma", p.point_sigma);
  visit("front_min_inliers", p.front_min_inliers);
  visit("front_linear_window", p.front_linear_window);
  visit("front_angular_window", p.front_angular_window);
  visit("front_min_score", p.front_min_score);
  visit("match_sigma_xy", p.match_sigma_xy);
  visit("match_sigma_yaw", p.match_sigma_yaw);
  visit("odom_sigma_xy_per_m", p.odom_sigma_xy_per_m);
  visit("odom_sigma_yaw_per_rad", p.odom_sigma_yaw_per_rad);
  visit("odom_sigma_yaw_per_m", p.odom_sigma_yaw_per_m);
  visit("loop/every", p.loop_every);
  visit("loop/cooldown", p.loop_cooldown);
  visit("loop/min_gap", p.loop_min_gap);
  visit("loop/min_travel", p.loop_min_travel);
  visit("loop/search_radius", p.loop_search_radius);
  visit("loop/submap_half", p.loop_submap_half);
  visit("loop/linear_window", p.loop_linear_window);
  visit("loop/angular_window", p.loop_angular_window);
  visit("loop/depth", p.loop_depth);
  visit("loop/min_score", p.loop_min_score);
  visit("loop/max_ambiguity", p.loop_max_ambiguity);
  visit("loop/exclusion_radius", p.loop_exclusion_radius);
  visit("loop/min_inliers", p.loop_min_inliers);
  visit("loop/max_sigma_xy", p.loop_max_sigma_xy);
  visit("loop/max_sigma_yaw", p.loop_max_sigma_yaw);
  visit("loop/sigma_xy", p.loop_sigma_xy);
  visit("loop/sigma_yaw", p.loop_sigma_yaw);
  visit("matcher/loss_scale", p.matcher.loss_scale);
  visit("matcher/max_iterations", p.matcher.max_iterations);
  visit("matcher/inlier_distance", p.matcher.inlier_distance);
  visit("matcher/min_points", p.matcher.min_points);
  visit("graph/max_iterations", p.graph.max_iterations);
  visit("graph/loop_loss_scale", p.graph.loop_loss_scale);
  visit("graph/robust_loop_edges", p.graph.robust_loop_edges);
  visit("grid/hit_probability", p.grid.hit_probability);
  visit("grid/miss_probability", p.grid.miss_probability);
  visit("grid/min_log_odds", p.grid.min_log_odds);
  visit("grid/max_log_odds", p.grid.max_log_odds);
  visit("grid/occupied_probability", p.grid.occupied_probability);
  visit("grid/free_probability", p.grid.free_probability);
  visit("grid/max_range", p.grid.max_range);
  visit("scan/lidar_x", in.lidar_x);
  visit("scan/lidar_y", in.lidar_y);
  visit("scan/lidar_z", in.lidar_z);
  visit("scan/lidar_yaw", in.lidar_yaw);
  visit("scan/z_min", in.z_min);
  visit("scan/z_max", in.z_max);
  visit("scan/range_min", in.range_min);
  visit("scan/range_max", in.range_max);
  visit("scan/voxel", in.voxel);
  visit("scan/max_points", in.max_points);
  visit("scan/column_merge", in.column_merge);
  visit("scan/columns", in.columns);
  visit("scan/merge_gap", in.merge_gap);
}

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_MAPPING_PARAMS_H
