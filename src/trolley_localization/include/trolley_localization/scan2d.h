#ifndef TROLLEY_LOCALIZATION_SCAN2D_H
#define TROLLEY_LOCALIZATION_SCAN2D_H

/// @file scan2d.h
/// A 2D scan for matching against a 2D map, built from a 3D LiDAR cloud (height band + ring subset)
/// or from LaserScan-like ranges, then decimated (no ROS, no PCL).
///
/// Frames: the cloud is in the sensor frame; `ScanFilterParams::mount` is the sensor's pose in the
/// robot's base frame (level sensor: a planar pose plus a height). The scan's points are in the
/// base frame, so a matcher estimates the base pose directly. The height band applies to the
/// base-frame z (z_sensor + mount_z): points on the floor and above the walls are dropped.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "trolley_localization/pose2.h"

namespace trolley
{
namespace localization
{

/// One planar point [m].
struct Point2
{
  float x{ 0.0f };
  float y{ 0.0f };
};

/// A 2D scan: points in the base frame and a validity flag per point. The builders below output
/// valid points only; a caller that fills a scan itself may mark points invalid (a beam without
/// a return keeping its slot), and every consumer (decimate, the matcher, MCL) skips them.
struct Scan2D
{
  std::vector<Point2> points;  ///< base frame [m]
  std::vector<uint8_t> valid;  ///< 1: a usable return, 0: none (same size as points)

  std::size_t size() const { return points.size(); }
  /// Number of valid points [-].
  std::size_t validCount() const;
  void clear()
  {
    points.clear();
    valid.clear();
  }
  void push(float x, float y, bool ok = true)
  {
    points.push_back({ x, y });
    valid.push_back(ok ? 1 : 0);
  }
};

/// A read-only strided view of a cloud's x, y, z (FLOAT32) and ring (UINT16) arrays: point i's x
/// is at `reinterpret_cast<const uint8_t*>(x) + i * stride` (so the view can point into a
/// PointCloud2 buffer with stride = point_step, or into separate arrays with stride = 4).
struct CloudView
{
  std::size_t size{ 0 };                        ///< points [-]
  const float* x{ nullptr };                    ///< [m], sensor frame
  const float* y{ nullptr };                    ///< [m]
  const float* z{ nullptr };                    ///< [m]
  std::size_t stride{ sizeof(float) };          ///< bytes between consecutive x (also y, z) [bytes]
  const uint16_t* ring{ nullptr };              ///< ring per point (0 = top beam); nullptr: no ring field
  std::size_t ring_stride{ sizeof(uint16_t) };  ///< bytes between consecutive rings [bytes]

  float xAt(std::size_t i) const { return at(x, stride, i); }
  float yAt(std::size_t i) const { return at(y, stride, i); }
  float zAt(std::size_t i) const { return at(z, stride, i); }
  uint16_t ringAt(std::size_t i) const;

private:
  static float at(const float* base, std::size_t stride, std::size_t i);
};

/// How a cloud or a range scan becomes a 2D scan.
struct ScanFilterParams
{
  Pose2 mount;               ///< sensor pose in the base frame [m, m, rad]
  double mount_z{ 0.0 };     ///< sensor height above the base frame's origin [m]
  double z_min{ 0.3 };       ///< height band in the base frame, lower bound [m]
  double z_max{ 1.8 };       ///< upper bound [m]
  std::vector<int> rings;    ///< rings kept (empty: all); ignored without a ring field
  double range_min{ 0.5 };   ///< closer returns are dropped (the robot's own body, the stack's handle) [m]
  double range_max{ 40.0 };  ///< farther returns are dropped [m]
  double voxel{ 0.05 };      ///< decimation: one point per voxel x voxel cell (0: none) [m]
  int max_points{ 2000 };    ///< after decimation, keep at most this many, evenly subsampled (0: no limit) [-]

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
};

/// Why a scan could not be built.
enum class ScanBuildStatus
{
  kOk,
  kEmptyInput,  ///< no points / ranges at all
  kNoReturns    ///< nothing left after the height band, rings and range limits
};

/// Result of a scan conversion: the status and counts at each stage.
struct ScanBuildResult
{
  ScanBuildStatus status{ ScanBuildStatus::kOk };
  std::size_t input{ 0 };     ///< points or beams read [-]
  std::size_t selected{ 0 };  ///< after the band, rings, range limits and finiteness [-]
  std::size_t output{ 0 };    ///< after decimation [-]
  bool ok() const { return status == ScanBuildStatus::kOk; }
};

/// Builds a 2D scan from a 3D cloud: keeps finite points of the selected rings whose base-frame
/// height is in [z_min, z_max] and whose planar range from the sensor is in [range_min,
/// range_max], projects them on the plane, transforms them into the base frame, decimates.
ScanBuildResult scanFromCloud(const CloudView& cloud, const ScanFilterParams& p, Scan2D& out);

/// Builds a 2D scan from LaserScan-like beams (range i at angle_min + i * angle_increment in the
/// sensor frame [m, rad]); beams that are not finite or are outside [max(range_min, scan_range_min),
/// min(range_max, scan_range_max)] are dropped; the rest is transformed into the base frame and
/// decimated. The height band and rings do not apply (a LaserScan is planar).
ScanBuildResult scanFromRanges(const std::vector<float>& ranges, double angle_min, double angle_increment,
                               double scan_range_min, double scan_range_max, const ScanFilterParams& p, Scan2D& out);

/// Decimates `scan` in place: keeps the first valid point of each voxel x voxel cell (voxel > 0),
/// then at most max_points points evenly spaced in the scan's order (max_points > 0). Invalid
/// points are removed.
void decimate(Scan2D& scan, double voxel, int max_points);

}  // namespace localization
}  // namespace trolley

#endif  // TROLLEY_LOCALIZATION_SCAN2D_H
