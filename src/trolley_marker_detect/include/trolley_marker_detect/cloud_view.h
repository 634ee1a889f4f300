#ifndef TROLLEY_MARKER_DETECT_CLOUD_VIEW_H
#define TROLLEY_MARKER_DETECT_CLOUD_VIEW_H

/// @file cloud_view.h
/// A non-owning view of a PointCloud2-layout buffer (sensor_msgs/PointCloud2 or pcl::PCLPointCloud2),
/// so the detector reads the raw points without copying or converting a 131k-point frame.
/// Plain C++: no ROS and no PCL include.

#include <cstdint>
#include <string>
#include <vector>

namespace trolley_marker_detect
{

/// PointField datatypes (identical numbering in sensor_msgs/PointField and pcl::PCLPointField).
enum PointDatatype : uint8_t
{
  kInt8 = 1,
  kUint8 = 2,
  kInt16 = 3,
  kUint16 = 4,
  kInt32 = 5,
  kUint32 = 6,
  kFloat32 = 7,
  kFloat64 = 8
};

/// One field as described by a PointCloud2 header.
struct FieldDesc
{
  std::string name;
  uint32_t offset{ 0 };     ///< [bytes] from the start of a point
  uint8_t datatype{ 0 };    ///< PointDatatype
  uint32_t count{ 1 };
};

/// Where a field lies inside a point (offset < 0: absent).
struct FieldRef
{
  int offset{ -1 };
  uint8_t datatype{ 0 };
  bool present() const { return offset >= 0; }
};

/// Non-owning view of the points; `data` must outlive the view.
struct CloudView
{
  const uint8_t* data{ nullptr };
  uint32_t width{ 0 };       ///< points per row (1024 columns for an organised OS1-128 frame)
  uint32_t height{ 0 };      ///< rows (128 rings organised, 1 unorganised)
  uint32_t point_step{ 0 };  ///< [bytes]
  uint32_t row_step{ 0 };    ///< [bytes]
  std::size_t data_size{ 0 };///< [bytes] available behind `data`
  bool is_bigendian{ false };
  FieldRef x, y, z, intensity, ring;

  std::size_t size() const { return static_cast<std::size_t>(width) * height; }
};

/// Builds a view from a PointCloud2 header. Fields are matched by name: x, y, z, intensity
/// (falls back to "reflectivity" or "signal"), ring (optional). Never throws: a malformed layout
/// is reported by checkCloudView().
CloudView makeCloudView(const uint8_t* data, std::size_t data_size, uint32_t width, uint32_t height,
                        uint32_t point_step, uint32_t row_step, bool is_bigendian,
                        const std::vector<FieldDesc>& fields);

/// Returns an empty string when the view can be read safely (x, y, z FLOAT32, intensity of a
/// numeric type, every field inside point_step, row_step and data_size consistent), otherwise a
/// message naming the problem.
std::string checkCloudView(const CloudView& view);

}  // namespace trolley_marker_detect

#endif  // TROLLEY_MARKER_DETECT_CLOUD_VIEW_H
