#ifndef TROLLEY_MAPPING_MAPPING_PARAMS_H
#define TROLLEY_MAPPING_MAPPING_PARAMS_H

/// @file mapping_params.h
/// The mapper's parameter table (config/mapping.yaml) and the scan input's parameters (no ROS).

#include "trolley_common/param_table.h"
#include "trolley_localization/scan2d.h"
#include "trolley_mapping/column_scan.h"
#include "trolley_mapping/mapper.h"

namespace trolley_mapping
{

/// How the LiDAR becomes a 2D scan (trolley_localization/scan2d.h) and where it sits on the robot.
struct ScanInputParams
{
  double lidar_x{ 0.20 };     ///< LiDAR in the base frame when the input has no tf for it [m]
  double lidar_y{ 0.0 };      ///< [m]
  double lidar_z{ 1.30 };     ///< [m]
  double lidar_yaw{ 0.0 };    ///< [rad]
  double z_min{ 0.30 };       ///< height band in the base frame [m]
  double z_max{ 1.80 };       ///< [m]
  double range_min{ 0.50 };   ///< [m]
  double range_max{ 30.0 };   ///< [m]
  double voxel{ 0.025 };      ///< decimation of the 2D scan [m]
  int max_points{ 4000 };     ///< [-]
  bool column_merge{ true };  ///< merge each column's returns of one surface (column_scan.h)
  int columns{ 1024 };        ///< the LiDAR's columns per revolution (azimuth bins of the merge) [-]
  double merge_gap{ 0.10 };   ///< returns of a column farther apart in range are separate surfaces [m]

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

/// Everything config/mapping.yaml sets: the mapper's parameters and the scan input's ("scan/...").
struct MappingConfig
{
  MapperParams mapper;
  ScanInputParams scan;
};

/// The one parameter table of config/mapping.yaml (trolley_common/param_table.h): every key with its
/// unit, doc and bounds, read by build_map from the YAML file (yaml_params.h) and by the nodelet from
/// its private namespace (trolley::loadParams); a bad value fails naming the key. The struct
/// initialisers are the defaults (test_param_drift: config/mapping.yaml agrees with them).
const trolley::ParamTable<MappingConfig>& mappingParamTable();

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_MAPPING_PARAMS_H
