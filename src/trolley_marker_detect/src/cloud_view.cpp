#include "trolley_marker_detect/cloud_view.h"

namespace trolley_marker_detect
{
namespace
{
std::size_t datatypeSize(uint8_t datatype)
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

FieldRef toRef(const FieldDesc& f)
{
  FieldRef r;
  r.offset = static_cast<int>(f.offset);
  r.datatype = f.datatype;
  return r;
}
}  // namespace

CloudView makeCloudView(const uint8_t* data, std::size_t data_size, uint32_t width, uint32_t height,
                        uint32_t point_step, uint32_t row_step, bool is_bigendian,
                        const std::vector<FieldDesc>& fields)
{
  CloudView v;
  v.data = data;
  v.data_size = data_size;
  v.width = width;
  v.height = height;
  v.point_step = point_step;
  v.row_step = row_step;
  v.is_bigendian = is_bigendian;
  FieldRef reflectivity, signal;
  for (const FieldDesc& f : fields)
  {
    if (f.name == "x")
      v.x = toRef(f);
    else if (f.name == "y")
      v.y = toRef(f);
    else if (f.name == "z")
      v.z = toRef(f);
    else if (f.name == "intensity")
      v.intensity = toRef(f);
    else if (f.name == "reflectivity")
      reflectivity = toRef(f);
    else if (f.name == "signal")
      signal = toRef(f);
    else if (f.name == "ring")
      v.ring = toRef(f);
  }
  if (!v.intensity.present())
    v.intensity = reflectivity.present() ? reflectivity : signal;
  return v;
}

std::string checkCloudView(const CloudView& v)
{
  if (v.is_bigendian)
    return "big-endian clouds are not supported";
  if (!v.x.present() || !v.y.present() || !v.z.present())
    return "cloud has no x, y, z fields";
  if (v.x.datatype != kFloat32 || v.y.datatype != kFloat32 || v.z.datatype != kFloat32)
    return "x, y, z must be FLOAT32";
  if (!v.intensity.present())
    return "cloud has no intensity (or reflectivity/signal) field";
  if (datatypeSize(v.intensity.datatype) == 0)
    return "intensity has an unknown datatype " + std::to_string(v.intensity.datatype);
  for (const FieldRef* f : { &v.x, &v.y, &v.z, &v.intensity, &v.ring })
    if (f->present() && (datatypeSize(f->datatype) == 0 ||
                         static_cast<std::size_t>(f->offset) + datatypeSize(f->datatype) > v.point_step))
      return "a field lies outside point_step " + std::to_string(v.point_step);
  if (v.size() == 0)
    return "";  // empty but well formed
  if (v.data == nullptr)
    return "cloud data is null";
  if (static_cast<std::size_t>(v.row_step) < static_cast<std::size_t>(v.width) * v.point_step)
    return "row_step " + std::to_string(v.row_step) + " < width * point_step";
  const std::size_t needed = static_cast<std::size_t>(v.row_step) * (v.height - 1) +
                             static_cast<std::size_t>(v.width) * v.point_step;
  if (v.data_size < needed)
    return "cloud data has " + std::to_string(v.data_size) + " bytes, layout needs " + std::to_string(needed);
  return "";
}

}  // namespace trolley_marker_detect
