#ifndef TROLLEY_MARKER_DETECT_CLOUD_VIEW_H
#define TROLLEY_MARKER_DETECT_CLOUD_VIEW_H

/// @file cloud_view.h
/// A non-owning view of a PointCloud2-layout buffer (sensor_msgs/PointCloud2 or pcl::PCLPointCloud2),
/// so the detector reads the raw points without copying or converting a 131k-point frame.
/// The layout and coverage checks are trolley_common's (cloud_layout.h), shared with every other
/// cloud consumer. Plain C++: no ROS and no PCL include.

#include <cstdint>
#include <string>
#include <vector>

#include "trolley_common/cloud_layout.h"

namespace trolley_marker_detect
{

/// Non-owning view of the points: the cloud's header and its data (`data` must outlive the view).
struct CloudView
{
  const uint8_t* data{ nullptr };
  trolley::CloudLayout layout;  ///< width 1024 x height 128 for an organised OS1-128 frame

  /// width * height [-]
  std::size_t size() const { return static_cast<std::size_t>(layout.points()); }
};

/// Where a field lies inside a point.
struct FieldRef
{
  uint32_t offset{ 0 };   ///< [bytes]
  uint8_t datatype{ 0 };  ///< trolley::PointFieldType
  bool present{ false };
};

/// The fields the detector reads, resolved by checkCloudView().
struct CloudFields
{
  FieldRef x, y, z;    ///< FLOAT32
  FieldRef intensity;  ///< "intensity", else "reflectivity", else "signal"; any numeric type
  FieldRef ring;       ///< optional, any type (used when UINT8 or UINT16)
};

/// Packs a cloud's header and data into a view (no check: see checkCloudView()).
CloudView makeCloudView(const uint8_t* data, std::size_t data_size, uint32_t width, uint32_t height,
                        uint32_t point_step, uint32_t row_step, bool is_bigendian,
                        const std::vector<trolley::CloudField>& fields);

/// trolley::checkScan() with the marker detector's fields (x, y, z FLOAT32; intensity, or
/// reflectivity or signal, of a numeric type; ring optional): the layout must be readable and
/// the frame must hold enough valid returns (`coverage`). On success `fields` is filled in.
trolley::ScanCheck checkCloudView(const CloudView& view, const trolley::CloudCoverageParams& coverage,
                                  CloudFields& fields);

}  // namespace trolley_marker_detect

#endif  // TROLLEY_MARKER_DETECT_CLOUD_VIEW_H
