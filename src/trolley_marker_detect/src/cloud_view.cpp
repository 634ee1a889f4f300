#include "trolley_marker_detect/cloud_view.h"

namespace trolley_marker_detect
{

CloudView makeCloudView(const uint8_t* data, std::size_t data_size, uint32_t width, uint32_t height,
                        uint32_t point_step, uint32_t row_step, bool is_bigendian,
                        const std::vector<trolley::CloudField>& fields)
{
  CloudView v;
  v.data = data;
  v.layout.width = width;
  v.layout.height = height;
  v.layout.point_step = point_step;
  v.layout.row_step = row_step;
  v.layout.data_size = data_size;
  v.layout.is_bigendian = is_bigendian;
  v.layout.fields = fields;
  return v;
}

trolley::ScanCheck checkCloudView(const CloudView& view, const trolley::CloudCoverageParams& coverage,
                                  CloudFields& fields)
{
  // After x, y, z (field_index 0..2).
  static const std::vector<trolley::FieldSpec> kExtra = { { { "intensity", "reflectivity", "signal" }, {}, true },
                                                          { { "ring" }, {}, false } };
  trolley::ScanCheck r = trolley::checkScan(view.data, view.layout, coverage, kExtra);
  fields = CloudFields();
  if (r.layout.ok())
  {
    FieldRef* refs[] = { &fields.x, &fields.y, &fields.z, &fields.intensity, &fields.ring };
    for (std::size_t i = 0; i < 5; ++i)
    {
      const int idx = r.layout.field_index[i];
      if (idx < 0)
        continue;
      const trolley::CloudField& f = view.layout.fields[static_cast<std::size_t>(idx)];
      refs[i]->offset = f.offset;
      refs[i]->datatype = f.datatype;
      refs[i]->present = true;
    }
  }
  return r;
}

}  // namespace trolley_marker_detect
