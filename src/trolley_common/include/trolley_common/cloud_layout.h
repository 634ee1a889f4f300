#ifndef TROLLEY_COMMON_CLOUD_LAYOUT_H
#define TROLLEY_COMMON_CLOUD_LAYOUT_H

/// @file cloud_layout.h
/// Checks of a LiDAR cloud before anything reads it, shared by every cloud consumer (no ROS, no PCL:
/// the adapters copy the header of a sensor_msgs/PointCloud2 or pcl::PCLPointCloud2 into CloudLayout).
///
/// 1. Layout. Point (row, col) starts at byte row * row_step + col * point_step, and a field of
///    it at + offset. Reading every point of a width x height cloud is safe when
///    - the data is in the host's byte order,
///    - every field has a known datatype and lies inside point_step
///      (offset + count * size <= point_step; a count of 0 is read as 1, as PCL does),
///    - the fields the consumer reads are present once each with an accepted datatype,
///    - row_step >= width * point_step, and the last point ends inside the data:
///      row_step * (height - 1) + width * point_step <= data size,
///    - width * height fits in 32 bits (PCL sizes its point vector with that product),
///    all computed in 64 bits with overflow checks: a huge width with a short buffer, or widths
///    whose products wrap, are rejected, never read.
/// 2. Coverage. A well-formed scan with (almost) no returns is a blind LiDAR, not a clear scene:
///    assessCoverage() compares the valid returns (finite, at least min_return_range from the
///    sensor) with max(min_valid_points, min_valid_fraction * width * height).
/// A consumer calls checkScan(msg.data.data(), layoutOf(msg), params[, its extra fields]) and uses
/// the cloud only when it is ok(); otherwise it drops the scan, logs the message and reports it.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "trolley_common/validation.h"

namespace trolley
{

/// PointField datatypes (the same numbers in sensor_msgs/PointField and pcl::PCLPointField).
enum PointFieldType : uint8_t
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

/// Size of one element of `datatype` [bytes]; 0 for an unknown datatype.
inline std::size_t pointFieldSize(uint8_t datatype)
{
  switch (datatype)
  {
    case kInt8:
    case kUint8:
      return 1;
    case kInt16:
    case kUint16:
      return 2;
    case kInt32:
    case kUint32:
    case kFloat32:
      return 4;
    case kFloat64:
      return 8;
    default:
      return 0;
  }
}

/// Name of a datatype as in sensor_msgs/PointField ("FLOAT32"), or "datatype <n>" when unknown.
inline std::string pointFieldTypeName(uint8_t datatype)
{
  static const char* const kNames[] = { "INT8", "UINT8", "INT16", "UINT16", "INT32", "UINT32", "FLOAT32", "FLOAT64" };
  if (datatype >= kInt8 && datatype <= kFloat64)
    return kNames[datatype - 1];
  return "datatype " + std::to_string(datatype);
}

/// One field as declared by the cloud's header.
struct CloudField
{
  std::string name;
  uint32_t offset{ 0 };   ///< from the start of a point [bytes]
  uint8_t datatype{ 0 };  ///< PointFieldType
  uint32_t count{ 1 };    ///< elements [-]
};

/// The header of a PointCloud2-layout cloud.
struct CloudLayout
{
  uint32_t width{ 0 };         ///< points per row [-]
  uint32_t height{ 0 };        ///< rows (rings of an organised cloud; 1 unorganised) [-]
  uint32_t point_step{ 0 };    ///< [bytes]
  uint32_t row_step{ 0 };      ///< [bytes]
  std::size_t data_size{ 0 };  ///< bytes of data actually present [bytes]
  bool is_bigendian{ false };
  std::vector<CloudField> fields;

  /// width * height, without overflow [-].
  uint64_t points() const { return static_cast<uint64_t>(width) * height; }
};

/// A field a consumer reads.
struct FieldSpec
{
  std::vector<std::string> names;  ///< accepted names, in order of preference (the first present one is used)
  std::vector<uint8_t> datatypes;  ///< accepted datatypes; empty: any known datatype
  bool required{ true };           ///< false: may be absent
};

/// What is wrong with a layout.
enum class CloudLayoutError
{
  kNone,
  kByteOrder,        ///< is_bigendian differs from the host
  kUnknownDatatype,  ///< a field's datatype is not 1..8
  kFieldOutside,     ///< a field reaches beyond point_step
  kMissingField,     ///< a required field is absent
  kDuplicateField,   ///< a field that is read is declared twice
  kWrongDatatype,    ///< a field that is read has a datatype the consumer does not accept
  kRowStepTooSmall,  ///< row_step < width * point_step
  kDataTooShort,     ///< the last point ends beyond the data
  kSizeOverflow      ///< the layout's sizes overflow 64 bits, or width * height 32 bits
};

/// Short name of an error ("data too short").
inline const char* toString(CloudLayoutError e)
{
  switch (e)
  {
    case CloudLayoutError::kNone:
      return "ok";
    case CloudLayoutError::kByteOrder:
      return "byte order";
    case CloudLayoutError::kUnknownDatatype:
      return "unknown datatype";
    case CloudLayoutError::kFieldOutside:
      return "field outside point_step";
    case CloudLayoutError::kMissingField:
      return "missing field";
    case CloudLayoutError::kDuplicateField:
      return "duplicate field";
    case CloudLayoutError::kWrongDatatype:
      return "wrong datatype";
    case CloudLayoutError::kRowStepTooSmall:
      return "row_step too small";
    case CloudLayoutError::kDataTooShort:
      return "data too short";
    case CloudLayoutError::kSizeOverflow:
      return "size overflow";
  }
  return "?";
}

/// The outcome of checkCloudLayout().
struct CloudLayoutCheck
{
  CloudLayoutError error{ CloudLayoutError::kNone };
  std::string message;           ///< what is wrong, naming the field or sizes; empty when ok
  std::vector<int> field_index;  ///< per FieldSpec: index into CloudLayout::fields, -1 when absent

  bool ok() const { return error == CloudLayoutError::kNone; }
};

/// True when this machine stores multi-byte values big-endian.
inline bool hostIsBigEndian()
{
  const uint16_t one = 1;
  uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

namespace detail
{
/// a * b, false on overflow of 64 bits.
inline bool mulU64(uint64_t a, uint64_t b, uint64_t& out)
{
  if (a != 0 && b > std::numeric_limits<uint64_t>::max() / a)
    return false;
  out = a * b;
  return true;
}
/// a + b, false on overflow of 64 bits.
inline bool addU64(uint64_t a, uint64_t b, uint64_t& out)
{
  if (b > std::numeric_limits<uint64_t>::max() - a)
    return false;
  out = a + b;
  return true;
}
inline std::string namesOf(const FieldSpec& spec)
{
  std::string s;
  for (std::size_t i = 0; i < spec.names.size(); ++i)
    s += (i == 0 ? "'" : (i + 1 == spec.names.size() ? " or '" : ", '")) + spec.names[i] + "'";
  return s;
}
}  // namespace detail

/// Checks that every point of `layout` can be read and that the fields in `specs` are there
/// (see the file comment). Never throws; the message names the first problem found.
inline CloudLayoutCheck checkCloudLayout(const CloudLayout& layout, const std::vector<FieldSpec>& specs)
{
  CloudLayoutCheck r;
  auto fail = [&r](CloudLayoutError e, std::string msg) {
    r.error = e;
    r.message = std::move(msg);
    r.field_index.clear();
    return r;
  };
  if (layout.is_bigendian != hostIsBigEndian())
    return fail(CloudLayoutError::kByteOrder, std::string(layout.is_bigendian ? "big" : "little") +
                                                  "-endian cloud on a " + (hostIsBigEndian() ? "big" : "little") +
                                                  "-endian host is not supported");
  for (const CloudField& f : layout.fields)
  {
    const std::size_t size = pointFieldSize(f.datatype);
    if (size == 0)
      return fail(CloudLayoutError::kUnknownDatatype,
                  "field '" + f.name + "' has an unknown datatype " + std::to_string(f.datatype));
    const uint64_t end = static_cast<uint64_t>(f.offset) + static_cast<uint64_t>(f.count == 0 ? 1 : f.count) * size;
    if (end > layout.point_step)
      return fail(CloudLayoutError::kFieldOutside,
                  "field '" + f.name + "' (offset " + std::to_string(f.offset) + ", " + std::to_string(end - f.offset) +
                      " bytes) lies outside point_step " + std::to_string(layout.point_step));
  }
  r.field_index.assign(specs.size(), -1);
  for (std::size_t s = 0; s < specs.size(); ++s)
  {
    const FieldSpec& spec = specs[s];
    for (const std::string& name : spec.names)
    {
      for (std::size_t i = 0; i < layout.fields.size(); ++i)
      {
        if (layout.fields[i].name != name)
          continue;
        if (r.field_index[s] >= 0)
          return fail(CloudLayoutError::kDuplicateField, "field '" + name + "' is declared twice");
        r.field_index[s] = static_cast<int>(i);
      }
      if (r.field_index[s] >= 0)
        break;
    }
    if (r.field_index[s] < 0)
    {
      if (spec.required)
        return fail(CloudLayoutError::kMissingField, "no field " + detail::namesOf(spec));
      continue;
    }
    const CloudField& f = layout.fields[static_cast<std::size_t>(r.field_index[s])];
    if (!spec.datatypes.empty())
    {
      bool accepted = false;
      std::string wanted;
      for (uint8_t t : spec.datatypes)
      {
        accepted = accepted || t == f.datatype;
        wanted += (wanted.empty() ? "" : " or ") + pointFieldTypeName(t);
      }
      if (!accepted)
        return fail(CloudLayoutError::kWrongDatatype,
                    "field '" + f.name + "' is " + pointFieldTypeName(f.datatype) + ", needs " + wanted);
    }
  }
  const uint64_t points = layout.points();
  if (points == 0)
    return r;  // empty but well formed (coverage decides whether that is acceptable)
  if (points > std::numeric_limits<uint32_t>::max())
    return fail(CloudLayoutError::kSizeOverflow, "width " + std::to_string(layout.width) + " x height " +
                                                     std::to_string(layout.height) + " overflows 32 bits");
  const uint64_t row_bytes = static_cast<uint64_t>(layout.width) * layout.point_step;  // < 2^64
  if (layout.row_step < row_bytes)
    return fail(CloudLayoutError::kRowStepTooSmall, "row_step " + std::to_string(layout.row_step) + " < width " +
                                                        std::to_string(layout.width) + " x point_step " +
                                                        std::to_string(layout.point_step));
  uint64_t needed = 0;
  if (!detail::mulU64(layout.row_step, layout.height - 1u, needed) || !detail::addU64(needed, row_bytes, needed) ||
      needed > std::numeric_limits<std::size_t>::max())
    return fail(CloudLayoutError::kSizeOverflow, "row_step " + std::to_string(layout.row_step) + " x height " +
                                                     std::to_string(layout.height) + " overflows");
  if (layout.data_size < needed)
    return fail(CloudLayoutError::kDataTooShort,
                "data has " + std::to_string(layout.data_size) + " bytes, width " + std::to_string(layout.width) +
                    " x height " + std::to_string(layout.height) + " x point_step " +
                    std::to_string(layout.point_step) + " needs " + std::to_string(needed));
  return r;
}

/// The x, y, z fields as FLOAT32: what every consumer of a LiDAR cloud reads.
inline std::vector<FieldSpec> xyzFieldSpecs()
{
  return { { { "x" }, { kFloat32 }, true }, { { "y" }, { kFloat32 }, true }, { { "z" }, { kFloat32 }, true } };
}

/// Counts the valid returns of a cloud: points whose x, y, z (FLOAT32 at the given offsets) are
/// finite and at least `min_range` [m] from the sensor. `layout` must have passed checkCloudLayout()
/// with x, y, z FLOAT32, and `data` hold layout.data_size bytes.
inline std::size_t countReturns(const uint8_t* data, const CloudLayout& layout, uint32_t x_offset, uint32_t y_offset,
                                uint32_t z_offset, double min_range)
{
  if (data == nullptr)
    return 0;
  const float min_r2 = static_cast<float>(min_range * min_range);
  const float max_r2 = std::numeric_limits<float>::max();
  std::size_t n = 0;
  for (uint32_t row = 0; row < layout.height; ++row)
  {
    const uint8_t* p = data + static_cast<std::size_t>(row) * layout.row_step;
    for (uint32_t col = 0; col < layout.width; ++col, p += layout.point_step)
    {
      float x, y, z;
      std::memcpy(&x, p + x_offset, 4);
      std::memcpy(&y, p + y_offset, 4);
      std::memcpy(&z, p + z_offset, 4);
      const float r2 = x * x + y * y + z * z;
      n += (r2 >= min_r2 && r2 <= max_r2) ? 1u : 0u;  // NaN fails both, infinity the second
    }
  }
  return n;
}

/// How many valid returns a scan must have to be trusted.
struct CloudCoverageParams
{
  int min_valid_points{ 1000 };      ///< absolute floor of valid returns per scan; 0: none [-]
  double min_valid_fraction{ 0.2 };  ///< ... and at least this share of width * height; 0: none [-]
  double min_return_range{ 0.1 };    ///< closer points are no returns (zeros of missing returns, a covered window) [m]

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const
  {
    requireAtLeast(min_valid_points, 0, "cloud parameter 'min_valid_points'");
    requireInRange(min_valid_fraction, 0.0, 1.0, "cloud parameter 'min_valid_fraction'");
    requireNonNegative(min_return_range, "cloud parameter 'min_return_range'");
  }
};

/// Valid returns of a scan against the number required.
struct CloudCoverage
{
  std::size_t returns{ 0 };   ///< valid returns [-]
  uint64_t points{ 0 };       ///< width * height [-]
  std::size_t required{ 0 };  ///< valid returns needed [-]

  bool sufficient() const { return returns >= required; }
  /// "LiDAR returned 12 of 16384 points (at least 3277 valid returns needed)"
  std::string describe() const
  {
    return "LiDAR returned " + std::to_string(returns) + " of " + std::to_string(points) + " points (at least " +
           std::to_string(required) + " valid returns needed)";
  }
};

/// The coverage decision: `returns` valid returns of a width * height = `points` scan.
inline CloudCoverage assessCoverage(std::size_t returns, uint64_t points, const CloudCoverageParams& p)
{
  CloudCoverage c;
  c.returns = returns;
  c.points = points;
  const double share = std::ceil(p.min_valid_fraction * static_cast<double>(points));
  c.required = std::max(static_cast<std::size_t>(std::max(0, p.min_valid_points)), static_cast<std::size_t>(share));
  return c;
}

/// The layout of a sensor_msgs/PointCloud2 or a pcl::PCLPointCloud2 (any message with their
/// members), without including either.
template <class CloudMsg>
CloudLayout layoutOf(const CloudMsg& msg)
{
  CloudLayout l;
  l.width = msg.width;
  l.height = msg.height;
  l.point_step = msg.point_step;
  l.row_step = msg.row_step;
  l.data_size = msg.data.size();
  l.is_bigendian = msg.is_bigendian != 0;
  l.fields.reserve(msg.fields.size());
  for (const auto& f : msg.fields)
    l.fields.push_back({ f.name, f.offset, f.datatype, f.count });
  return l;
}

/// Why a scan cannot be used.
enum class ScanStatus
{
  kOk,
  kMalformed,     ///< the layout cannot be read (CloudLayoutCheck says why)
  kTooFewReturns  ///< well formed, but a blind LiDAR (CloudCoverage says how blind)
};

/// The outcome of checkScan().
struct ScanCheck
{
  ScanStatus status{ ScanStatus::kOk };
  std::string message;      ///< empty when ok
  CloudLayoutCheck layout;  ///< field_index: x, y, z, then the extra specs
  CloudCoverage coverage;   ///< filled when the layout is ok

  bool ok() const { return status == ScanStatus::kOk; }
};

/// Everything a LiDAR consumer checks before reading a scan: the layout with x, y, z FLOAT32 and
/// the `extra` fields (CloudLayoutCheck::field_index holds x, y, z first), then the coverage.
inline ScanCheck checkScan(const uint8_t* data, const CloudLayout& layout, const CloudCoverageParams& params,
                           const std::vector<FieldSpec>& extra = {})
{
  ScanCheck r;
  std::vector<FieldSpec> specs = xyzFieldSpecs();
  specs.insert(specs.end(), extra.begin(), extra.end());
  r.layout = checkCloudLayout(layout, specs);
  if (r.layout.ok() && data == nullptr && layout.points() > 0)
  {
    r.layout.error = CloudLayoutError::kDataTooShort;
    r.layout.message = "cloud data is null";
    r.layout.field_index.clear();
  }
  if (!r.layout.ok())
  {
    r.status = ScanStatus::kMalformed;
    r.message = "malformed cloud: " + r.layout.message;
    return r;
  }
  const auto offset = [&](int i) { return layout.fields[static_cast<std::size_t>(r.layout.field_index[i])].offset; };
  const std::size_t returns = countReturns(data, layout, offset(0), offset(1), offset(2), params.min_return_range);
  r.coverage = assessCoverage(returns, layout.points(), params);
  if (!r.coverage.sufficient())
  {
    r.status = ScanStatus::kTooFewReturns;
    r.message = r.coverage.describe();
  }
  return r;
}

}  // namespace trolley

#endif  // TROLLEY_COMMON_CLOUD_LAYOUT_H
