#ifndef TROLLEY_MAPPING_COLUMN_SCAN_H
#define TROLLEY_MAPPING_COLUMN_SCAN_H

/// @file column_scan.h
/// A 2D scan from a multi-ring LiDAR cloud with the returns of each column merged (no ROS): the
/// mapping's adapter around trolley_localization/scan2d.h's scanFromCloud.
///
/// Why: a spinning LiDAR's rings see a vertical wall at the same azimuth and the same planar
/// distance, each with its own range noise (OS1: 2.5 cm). scanFromCloud keeps the first return of
/// each voxel, so every 2D point carries the full noise: the map's walls are smeared 1-2 cells deep
/// and each key scan's fit is noisier. Here the returns of one column (one azimuth bin) whose
/// planar ranges lie within `gap` of each other (one surface) become one point at their mean:
/// n rings on a wall divide the noise by sqrt(n) (16 rings: 2-9 rings in the 0.3-1.8 m band
/// within 10 m; 128 rings: 8x as many). A person in front of the wall stays a separate point
/// (a range gap), and a column of one return is unchanged.

#include "trolley_localization/scan2d.h"
#include "trolley_mapping/pose2.h"

namespace trolley_mapping
{

struct ColumnMergeParams
{
  bool enabled{ true };  ///< false: scanFromCloud's points as they are
  int columns{ 1024 };   ///< azimuth bins per revolution (the LiDAR's columns; OS1: 512, 1024 or 2048) [-]
  double gap{ 0.10 };    ///< returns of a bin farther apart in range than this are separate surfaces [m]

  /// Throws std::invalid_argument naming the first bad parameter (scan/columns, scan/merge_gap).
  void validate() const;
};

/// Merges base-frame points column by column: bins by azimuth around `sensor` (the LiDAR's
/// position in the base frame [m]) relative to `sensor_yaw` [rad] (bin centres on the columns),
/// sorts each bin by range, splits it where consecutive ranges differ by more than `gap`, and
/// returns each group's mean point. Non-finite points are dropped.
Points2 mergeColumns(const Points2& points, const Eigen::Vector2d& sensor, double sensor_yaw,
                     const ColumnMergeParams& p);

/// scanFromCloud (height band, rings, range limits, no decimation), mergeColumns, then
/// trolley_localization's decimate with the filter's voxel and max_points. `out` gets the points
/// in the base frame. The result's counts are scanFromCloud's, `output` after merging and decimation.
trolley::localization::ScanBuildResult mergedScanFromCloud(const trolley::localization::CloudView& cloud,
                                                           const trolley::localization::ScanFilterParams& filter,
                                                           const ColumnMergeParams& merge, Points2& out);

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_COLUMN_SCAN_H
