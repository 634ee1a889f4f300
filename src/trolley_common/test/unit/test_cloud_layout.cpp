// gtest of cloud_layout.h: every malformation of a PointCloud2 layout is rejected with a message
// naming it (among them the huge width with a short buffer that crashed the leader, and widths
// whose 32-bit products wrap), valid returns are counted, and the coverage decision.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "trolley_common/cloud_layout.h"

namespace
{
using trolley::CloudLayout;
using trolley::CloudLayoutError;

/// The simulator's layout: x y z intensity FLOAT32, ring UINT16 (point_step 18), unorganised.
CloudLayout simLayout(uint32_t width)
{
  CloudLayout l;
  l.width = width;
  l.height = 1;
  l.point_step = 18;
  l.row_step = width * 18;
  l.data_size = static_cast<std::size_t>(width) * 18;
  l.fields = { { "x", 0, trolley::kFloat32, 1 },
               { "y", 4, trolley::kFloat32, 1 },
               { "z", 8, trolley::kFloat32, 1 },
               { "intensity", 12, trolley::kFloat32, 1 },
               { "ring", 16, trolley::kUint16, 1 } };
  return l;
}

trolley::CloudLayoutCheck check(const CloudLayout& l)
{
  return trolley::checkCloudLayout(l, trolley::xyzFieldSpecs());
}

/// Expects `l` to be rejected with `error` and a message containing `text`.
void expectRejected(const CloudLayout& l, CloudLayoutError error, const std::string& text)
{
  const trolley::CloudLayoutCheck c = check(l);
  EXPECT_FALSE(c.ok());
  EXPECT_EQ(c.error, error) << trolley::toString(c.error) << ": " << c.message;
  EXPECT_NE(c.message.find(text), std::string::npos) << c.message;
  EXPECT_TRUE(c.field_index.empty());
}

TEST(CloudLayout, WellFormedCloudsPass)
{
  const trolley::CloudLayoutCheck c = check(simLayout(16384));
  ASSERT_TRUE(c.ok()) << c.message;
  EXPECT_EQ(c.field_index, (std::vector<int>{ 0, 1, 2 }));
  // Organised, with padding at the end of each row and more data than needed.
  CloudLayout o = simLayout(1024);
  o.height = 128;
  o.point_step = 32;
  o.row_step = 1024 * 32 + 8;
  o.data_size = static_cast<std::size_t>(o.row_step) * 128;
  EXPECT_TRUE(check(o).ok()) << check(o).message;
  o.data_size = static_cast<std::size_t>(o.row_step) * 127 + 1024 * 32;  // the last row's padding may be absent
  EXPECT_TRUE(check(o).ok()) << check(o).message;
  // Empty (a LiDAR without returns) is well formed; its coverage is judged separately.
  CloudLayout e = simLayout(0);
  EXPECT_TRUE(check(e).ok());
  e.height = 0;
  e.width = 5;
  EXPECT_TRUE(check(e).ok());
}

TEST(CloudLayout, HugeWidthWithAShortBufferIsRejected)
{
  // The cloud that crashed the leader: width x point_step far beyond the data, row_step
  // consistent with the data (so data.size() >= row_step * height held).
  CloudLayout l = simLayout(10);
  l.width = 100000000;
  expectRejected(l, CloudLayoutError::kRowStepTooSmall, "row_step 180 < width 100000000 x point_step 18");
  // The same with row_step consistent with the width: the data is too short.
  l.row_step = 100000000u * 18u;
  expectRejected(l, CloudLayoutError::kDataTooShort, "data has 180 bytes");
  // One byte short of the last point.
  CloudLayout s = simLayout(100);
  s.data_size -= 1;
  expectRejected(s, CloudLayoutError::kDataTooShort, "needs 1800");
  // Organised: height x row_step beyond the data.
  CloudLayout o = simLayout(1024);
  o.height = 128;
  expectRejected(o, CloudLayoutError::kDataTooShort, "x height 128");
}

TEST(CloudLayout, WidthsWhose32BitProductsWrapAreRejected)
{
  // width * point_step = 2^32 + 16 wraps to 16 in 32 bits: a producer (or a check) computing in
  // 32 bits sees a consistent 16-byte row.
  CloudLayout l = simLayout(1);
  l.point_step = 16;
  l.fields.pop_back();  // ring
  l.width = (1u << 28) + 1u;
  l.row_step = l.width * l.point_step;  // wraps to 16
  ASSERT_EQ(l.row_step, 16u);
  l.data_size = 16;
  expectRejected(l, CloudLayoutError::kRowStepTooSmall, "row_step 16");
  // width * height beyond 32 bits (PCL sizes its points with that 32-bit product: 0 here).
  CloudLayout w = simLayout(1);
  w.width = 65536;
  w.height = 65536;
  expectRejected(w, CloudLayoutError::kSizeOverflow, "overflows 32 bits");
  w.width = std::numeric_limits<uint32_t>::max();
  w.height = std::numeric_limits<uint32_t>::max();
  w.row_step = std::numeric_limits<uint32_t>::max();
  w.point_step = std::numeric_limits<uint32_t>::max();
  expectRejected(w, CloudLayoutError::kSizeOverflow, "overflows 32 bits");
  // The largest 32-bit point count with the largest steps: 64-bit sums do not wrap either.
  CloudLayout m = simLayout(1);
  m.height = std::numeric_limits<uint32_t>::max();
  m.point_step = std::numeric_limits<uint32_t>::max();
  m.row_step = std::numeric_limits<uint32_t>::max();
  m.data_size = 1u << 20;
  expectRejected(m, CloudLayoutError::kDataTooShort, "data has 1048576 bytes");
}

TEST(CloudLayout, FieldsOutsidePointStepAreRejected)
{
  CloudLayout l = simLayout(10);
  l.fields[4].offset = 17;  // ring: 2 bytes from 17 > 18
  expectRejected(l, CloudLayoutError::kFieldOutside, "field 'ring' (offset 17, 2 bytes) lies outside point_step 18");
  l = simLayout(10);
  l.fields[0].offset = std::numeric_limits<uint32_t>::max() - 1u;  // offset + 4 wraps in 32 bits
  expectRejected(l, CloudLayoutError::kFieldOutside, "field 'x'");
  l = simLayout(10);
  l.fields[3].count = 2;  // intensity x 2 reaches 20
  expectRejected(l, CloudLayoutError::kFieldOutside, "field 'intensity'");
  l = simLayout(10);
  l.fields[3].count = std::numeric_limits<uint32_t>::max();  // count * size wraps in 32 bits
  expectRejected(l, CloudLayoutError::kFieldOutside, "field 'intensity'");
  l = simLayout(10);
  l.fields[4].count = 0;  // read as 1 (as PCL does): fits
  EXPECT_TRUE(check(l).ok());
  l.point_step = 0;  // every field outside
  l.row_step = 0;
  expectRejected(l, CloudLayoutError::kFieldOutside, "point_step 0");
}

TEST(CloudLayout, MissingDuplicateAndMistypedFieldsAreRejected)
{
  CloudLayout l = simLayout(10);
  l.fields.erase(l.fields.begin() + 1);  // no y
  expectRejected(l, CloudLayoutError::kMissingField, "no field 'y'");
  l = simLayout(10);
  l.fields[2].datatype = trolley::kFloat64;
  l.fields[2].offset = 4;  // (inside point_step)
  expectRejected(l, CloudLayoutError::kWrongDatatype, "field 'z' is FLOAT64, needs FLOAT32");
  l = simLayout(10);
  l.fields[1].name = "x";  // two x fields, no y
  expectRejected(l, CloudLayoutError::kDuplicateField, "field 'x' is declared twice");
  l = simLayout(10);
  l.fields[4].datatype = 0;
  expectRejected(l, CloudLayoutError::kUnknownDatatype, "field 'ring' has an unknown datatype 0");
  l.fields[4].datatype = 9;
  expectRejected(l, CloudLayoutError::kUnknownDatatype, "datatype 9");
}

TEST(CloudLayout, ByteOrderMustBeTheHosts)
{
  CloudLayout l = simLayout(10);
  l.is_bigendian = !trolley::hostIsBigEndian();
  expectRejected(l, CloudLayoutError::kByteOrder, "endian");
}

TEST(CloudLayout, AlternativeAndOptionalFields)
{
  // Intensity under any of three names and of any datatype; ring optional but UINT16 or UINT8.
  const std::vector<trolley::FieldSpec> specs = { { { "intensity", "reflectivity", "signal" }, {}, true },
                                                  { { "ring" }, { trolley::kUint16, trolley::kUint8 }, false } };
  CloudLayout l = simLayout(10);
  l.fields[3].name = "signal";
  l.fields.push_back({ "reflectivity", 16, trolley::kUint16, 1 });
  l.fields.erase(l.fields.begin() + 4);  // no ring
  trolley::CloudLayoutCheck c = trolley::checkCloudLayout(l, specs);
  ASSERT_TRUE(c.ok()) << c.message;
  EXPECT_EQ(l.fields[static_cast<std::size_t>(c.field_index[0])].name, "reflectivity");  // preferred over signal
  EXPECT_EQ(c.field_index[1], -1);
  l.fields[3].name = "other";
  l.fields[4].name = "other2";
  c = trolley::checkCloudLayout(l, specs);
  EXPECT_EQ(c.error, CloudLayoutError::kMissingField);
  EXPECT_NE(c.message.find("no field 'intensity', 'reflectivity' or 'signal'"), std::string::npos) << c.message;
  l = simLayout(10);
  l.fields[4].datatype = trolley::kFloat32;
  l.point_step = l.row_step = 20;
  l.data_size = 200;
  c = trolley::checkCloudLayout(l, specs);
  EXPECT_EQ(c.error, CloudLayoutError::kWrongDatatype);
  EXPECT_NE(c.message.find("needs UINT16 or UINT8"), std::string::npos) << c.message;
}

/// A buffer in the simulator's layout with the given xyz per point.
std::vector<uint8_t> buffer(const CloudLayout& l, const std::vector<std::array<float, 3>>& xyz)
{
  std::vector<uint8_t> data(l.data_size, 0);
  for (std::size_t i = 0; i < xyz.size(); ++i)
  {
    const std::size_t row = i / l.width, col = i % l.width;
    std::memcpy(&data[row * l.row_step + col * l.point_step], xyz[i].data(), 12);
  }
  return data;
}

TEST(CloudLayout, CountsFiniteReturnsBeyondTheMinimumRange)
{
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  CloudLayout l = simLayout(4);
  l.height = 2;
  l.row_step = 4 * 18 + 6;  // padded rows
  l.data_size = 2 * l.row_step;
  ASSERT_TRUE(check(l).ok());
  const auto data = buffer(l, { { { 3.0f, 0.0f, 0.0f } },       // valid
                                { { 0.0f, 0.0f, 0.0f } },       // Ouster's "no return"
                                { { nan, 1.0f, 1.0f } },        // NaN
                                { { 0.05f, 0.05f, 0.0f } },     // 7 cm: a covered window
                                { { inf, 0.0f, 0.0f } },        // infinite
                                { { 0.0f, -20.0f, 1.0f } },     // valid
                                { { 0.0f, 0.0f, 0.1f } },       // exactly min_range: valid
                                { { 1e20f, 1e20f, 0.0f } } });  // r^2 overflows to infinity
  EXPECT_EQ(trolley::countReturns(data.data(), l, 0, 4, 8, 0.1), 3u);
  EXPECT_EQ(trolley::countReturns(data.data(), l, 0, 4, 8, 0.0), 5u);
  EXPECT_EQ(trolley::countReturns(nullptr, l, 0, 4, 8, 0.1), 0u);
  EXPECT_EQ(trolley::countReturns(nullptr, simLayout(0), 0, 4, 8, 0.1), 0u);
}

TEST(CloudCoverage, TooFewReturnsAreInsufficient)
{
  const trolley::CloudCoverageParams p;  // 1000 points, 20 %
  // A LiDAR that lost its returns: an empty cloud.
  trolley::CloudCoverage c = trolley::assessCoverage(0, 0, p);
  EXPECT_FALSE(c.sufficient());
  EXPECT_EQ(c.required, 1000u);
  EXPECT_EQ(c.describe(), "LiDAR returned 0 of 0 points (at least 1000 valid returns needed)");
  // Unorganised 16-ring scan: the absolute floor decides.
  EXPECT_TRUE(trolley::assessCoverage(1000, 1000, p).sufficient());
  EXPECT_FALSE(trolley::assessCoverage(999, 999, p).sufficient());
  // Organised OS1-128 (131072 points, missing returns as zeros): 20 % of it.
  c = trolley::assessCoverage(26000, 131072, p);
  EXPECT_EQ(c.required, 26215u);
  EXPECT_FALSE(c.sufficient());
  EXPECT_TRUE(trolley::assessCoverage(26215, 131072, p).sufficient());
  // Both 0: the check is off.
  trolley::CloudCoverageParams off;
  off.min_valid_points = 0;
  off.min_valid_fraction = 0.0;
  EXPECT_TRUE(trolley::assessCoverage(0, 0, off).sufficient());
}

TEST(CloudCoverage, ValidateNamesTheParameter)
{
  auto message = [](const trolley::CloudCoverageParams& p) {
    try
    {
      p.validate();
    }
    catch (const std::invalid_argument& e)
    {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message(trolley::CloudCoverageParams()), "");
  trolley::CloudCoverageParams p;
  p.min_valid_points = -1;
  EXPECT_NE(message(p).find("min_valid_points"), std::string::npos);
  p = trolley::CloudCoverageParams();
  p.min_valid_fraction = std::nan("");
  EXPECT_NE(message(p).find("min_valid_fraction"), std::string::npos);
  p.min_valid_fraction = 1.5;
  EXPECT_NE(message(p).find("min_valid_fraction"), std::string::npos);
  p = trolley::CloudCoverageParams();
  p.min_return_range = -0.1;
  EXPECT_NE(message(p).find("min_return_range"), std::string::npos);
  p.min_return_range = std::nan("");
  EXPECT_NE(message(p).find("min_return_range"), std::string::npos);
}
/// A message with the members of sensor_msgs/PointCloud2 (no ROS here).
struct FakeField
{
  std::string name;
  uint32_t offset;
  uint8_t datatype;
  uint32_t count;
};
struct FakeCloud
{
  uint32_t width{ 0 }, height{ 0 }, point_step{ 0 }, row_step{ 0 };
  uint8_t is_bigendian{ 0 };
  std::vector<FakeField> fields;
  std::vector<uint8_t> data;
};

TEST(CheckScan, LayoutThenCoverage)
{
  FakeCloud msg;
  msg.width = 1500;
  msg.height = 1;
  msg.point_step = 16;
  msg.row_step = 1500 * 16;
  msg.fields = { { "x", 0, trolley::kFloat32, 1 },
                 { "y", 4, trolley::kFloat32, 1 },
                 { "z", 8, trolley::kFloat32, 1 },
                 { "intensity", 12, trolley::kFloat32, 1 } };
  const CloudLayout l = trolley::layoutOf(msg);
  EXPECT_EQ(l.data_size, 0u);
  EXPECT_EQ(l.fields.size(), 4u);
  EXPECT_EQ(l.fields[3].name, "intensity");
  const trolley::CloudCoverageParams p;  // 1000 valid returns
  // Malformed: the header promises 1500 points, the data holds none.
  trolley::ScanCheck c = trolley::checkScan(msg.data.data(), l, p);
  EXPECT_EQ(c.status, trolley::ScanStatus::kMalformed);
  EXPECT_NE(c.message.find("malformed cloud: "), std::string::npos) << c.message;
  // Well formed, 1500 points, 999 of them at range 2 m, the rest "no return".
  std::vector<std::array<float, 3>> xyz(1500, { { 0.0f, 0.0f, 0.0f } });
  for (std::size_t i = 0; i < 999; ++i)
    xyz[i] = { { 2.0f, 0.0f, 0.0f } };
  msg.data.assign(1500 * 16, 0);
  for (std::size_t i = 0; i < xyz.size(); ++i)
    std::memcpy(&msg.data[i * 16], xyz[i].data(), 12);
  c = trolley::checkScan(msg.data.data(), trolley::layoutOf(msg), p);
  EXPECT_EQ(c.status, trolley::ScanStatus::kTooFewReturns);
  EXPECT_EQ(c.message, "LiDAR returned 999 of 1500 points (at least 1000 valid returns needed)");
  std::memcpy(&msg.data[999 * 16], xyz[0].data(), 12);
  c = trolley::checkScan(msg.data.data(), trolley::layoutOf(msg), p);
  EXPECT_TRUE(c.ok()) << c.message;
  EXPECT_EQ(c.coverage.returns, 1000u);
  // An extra required field the cloud lacks; a null buffer.
  c = trolley::checkScan(msg.data.data(), trolley::layoutOf(msg), p, { { { "ring" }, {}, true } });
  EXPECT_EQ(c.status, trolley::ScanStatus::kMalformed);
  EXPECT_NE(c.message.find("no field 'ring'"), std::string::npos) << c.message;
  c = trolley::checkScan(nullptr, trolley::layoutOf(msg), p);
  EXPECT_EQ(c.status, trolley::ScanStatus::kMalformed);
  // The empty cloud of a LiDAR that lost its returns.
  msg.width = 0;
  msg.row_step = 0;
  msg.data.clear();
  c = trolley::checkScan(msg.data.data(), trolley::layoutOf(msg), p);
  EXPECT_EQ(c.status, trolley::ScanStatus::kTooFewReturns);
  EXPECT_EQ(c.message, "LiDAR returned 0 of 0 points (at least 1000 valid returns needed)");
}
}  // namespace
