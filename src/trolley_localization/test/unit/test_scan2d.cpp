#include <gtest/gtest.h>

#include <cmath>

#include "trolley_localization/scan2d.h"

using namespace trolley::localization;

TEST(Scan2D, CloudHeightBandRingsAndRange)
{
  // four points: a wall return, a floor return, a too-close one, a NaN; rings 0..3
  std::vector<float> x = { 5.0f, 3.0f, 0.2f, NAN }, y = { 0.0f, 0.0f, 0.0f, 0.0f }, z = { 0.0f, -1.25f, 0.0f, 0.0f };
  std::vector<uint16_t> ring = { 0, 1, 2, 3 };
  CloudView v;
  v.size = 4;
  v.x = x.data();
  v.y = y.data();
  v.z = z.data();
  v.ring = ring.data();
  ScanFilterParams p;
  p.mount = { 0.1, 0.0, M_PI / 2 };
  p.mount_z = 1.3;
  p.z_min = 0.3;
  p.z_max = 1.8;
  p.range_min = 0.5;
  p.voxel = 0.0;
  Scan2D s;
  ScanBuildResult r = scanFromCloud(v, p, s);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(s.size(), 1u);
  EXPECT_NEAR(s.points[0].x, 0.1, 1e-6);  // rotated by the mount yaw
  EXPECT_NEAR(s.points[0].y, 5.0, 1e-6);
  EXPECT_EQ(r.input, 4u);
  p.rings = { 1, 2 };
  r = scanFromCloud(v, p, s);
  EXPECT_EQ(r.status, ScanBuildStatus::kNoReturns);
  EXPECT_EQ(scanFromCloud(CloudView(), p, s).status, ScanBuildStatus::kEmptyInput);
}

TEST(Scan2D, StridedViewIntoAnInterleavedBuffer)
{
  struct P
  {
    float x, y, z, i;
    uint16_t ring;
    uint16_t pad;
  };
  std::vector<P> pts;
  for (int k = 0; k < 100; ++k)
    pts.push_back({ 2.0f + 0.1f * k, 1.0f, 0.0f, 7.0f, static_cast<uint16_t>(k % 4), 0 });
  CloudView v;
  v.size = pts.size();
  v.x = &pts[0].x;
  v.y = &pts[0].y;
  v.z = &pts[0].z;
  v.stride = sizeof(P);
  v.ring = &pts[0].ring;
  v.ring_stride = sizeof(P);
  ScanFilterParams p;
  p.mount_z = 1.0;
  p.voxel = 0.0;
  p.rings = { 2 };
  Scan2D s;
  ASSERT_TRUE(scanFromCloud(v, p, s).ok());
  ASSERT_EQ(s.size(), 25u);
  EXPECT_NEAR(s.points[0].x, 2.2, 1e-5);
}

TEST(Scan2D, RangesAndDecimation)
{
  std::vector<float> ranges(360, 3.0f);
  ranges[10] = NAN;
  ranges[11] = 100.0f;
  ranges[12] = 0.01f;
  ScanFilterParams p;
  p.voxel = 0.0;
  Scan2D s;
  ScanBuildResult r = scanFromRanges(ranges, -M_PI, 2 * M_PI / 360, 0.05, 30.0, p, s);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(s.size(), 357u);
  EXPECT_NEAR(std::hypot(s.points[0].x, s.points[0].y), 3.0, 1e-5);
  // a 0.5 m voxel on a 3 m circle keeps roughly circumference / voxel points
  p.voxel = 0.5;
  scanFromRanges(ranges, -M_PI, 2 * M_PI / 360, 0.05, 30.0, p, s);
  EXPECT_GT(s.size(), 30u);
  EXPECT_LT(s.size(), 60u);
  p.voxel = 0.0;
  p.max_points = 100;
  scanFromRanges(ranges, -M_PI, 2 * M_PI / 360, 0.05, 30.0, p, s);
  EXPECT_EQ(s.size(), 100u);
  EXPECT_EQ(s.validCount(), 100u);
  // invalid points are removed by decimate
  Scan2D m;
  m.push(1, 1, true);
  m.push(2, 2, false);
  decimate(m, 0.0, 0);
  EXPECT_EQ(m.size(), 1u);
}

TEST(Scan2D, ValidateNamesTheKey)
{
  ScanFilterParams p;
  p.z_max = p.z_min;
  try
  {
    p.validate();
    FAIL();
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("z_max"), std::string::npos);
  }
  p = ScanFilterParams();
  p.voxel = -1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}
