// Column merging of a multi-ring cloud (column_scan.h): the range noise of a wall's rings averages
// out, a person in front of the wall stays a separate point, single returns are unchanged.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "trolley_mapping/column_scan.h"

using namespace trolley_mapping;
namespace loc = trolley::localization;

namespace
{
struct CloudPoint
{
  float x, y, z;
  uint16_t ring;
};

/// A wall at x = 5 m seen by `rings` rings over 1024 columns (+-40 deg), range noise sigma; a
/// person (a return 1 m in front of the wall) on the middle column's lowest ring when `person`.
std::vector<CloudPoint> wallCloud(int rings, double sigma, bool person, unsigned seed = 1)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<CloudPoint> out;
  const int columns = 1024;
  for (int c = -113; c <= 113; ++c)
  {
    const double a = 2.0 * M_PI * c / columns;
    for (int k = 0; k < rings; ++k)
    {
      const double e = -0.15 + 0.3 * k / std::max(1, rings - 1);  // elevations within the band
      double d = 5.0 / std::cos(a);                               // planar distance to the wall
      if (person && c == 0 && k == 0)
        d = 4.0;
      const double r = d / std::cos(e) + noise(rng);
      out.push_back({ static_cast<float>(r * std::cos(e) * std::cos(a)),
                      static_cast<float>(r * std::cos(e) * std::sin(a)), static_cast<float>(r * std::sin(e)),
                      static_cast<uint16_t>(k) });
    }
  }
  return out;
}

loc::CloudView view(const std::vector<CloudPoint>& pts)
{
  loc::CloudView v;
  v.size = pts.size();
  v.x = &pts[0].x;
  v.y = &pts[0].y;
  v.z = &pts[0].z;
  v.stride = sizeof(CloudPoint);
  v.ring = &pts[0].ring;
  v.ring_stride = sizeof(CloudPoint);
  return v;
}

loc::ScanFilterParams filter()
{
  loc::ScanFilterParams f;
  f.mount = { 0.2, 0.0, 0.0 };
  f.mount_z = 1.3;
  f.z_min = -10.0;
  f.z_max = 10.0;
  f.voxel = 0.0;
  f.max_points = 0;
  return f;
}

/// RMS of the points' distance to the wall x = 5.2 (base frame), returns farther than 0.3 m excluded.
double wallRms(const Points2& pts, int& n)
{
  double s2 = 0.0;
  n = 0;
  for (const Eigen::Vector2d& p : pts)
    if (std::fabs(p.x() - 5.2) < 0.3)
    {
      s2 += (p.x() - 5.2) * (p.x() - 5.2);
      ++n;
    }
  return n > 0 ? std::sqrt(s2 / n) : 0.0;
}
}  // namespace

TEST(ColumnScan, EightRingsOnAWallDivideTheNoiseByAboutThree)
{
  const auto cloud = wallCloud(8, 0.025, false);
  ColumnMergeParams merge;
  Points2 merged, raw;
  ASSERT_TRUE(mergedScanFromCloud(view(cloud), filter(), merge, merged).ok());
  merge.enabled = false;
  ASSERT_TRUE(mergedScanFromCloud(view(cloud), filter(), merge, raw).ok());
  int nm = 0, nr = 0;
  const double rm = wallRms(merged, nm), rr = wallRms(raw, nr);
  EXPECT_EQ(nm, 227);  // one point per column
  EXPECT_EQ(nr, 227 * 8);
  EXPECT_NEAR(rr, 0.025, 0.003);
  EXPECT_LT(rm, 0.5 * rr);  // sqrt(8) = 2.8 expected (the planar distance is r cos(e): a bit less)
  EXPECT_GT(rm, 0.2 * rr);
}

TEST(ColumnScan, APersonInFrontOfTheWallStaysASeparatePoint)
{
  const auto cloud = wallCloud(8, 0.01, true);
  Points2 merged;
  ASSERT_TRUE(mergedScanFromCloud(view(cloud), filter(), ColumnMergeParams(), merged).ok());
  ASSERT_EQ(merged.size(), 228u);
  int person = 0;
  for (const Eigen::Vector2d& p : merged)
    if (std::fabs(p.x() - 4.2) < 0.05 && std::fabs(p.y()) < 0.01)
      ++person;
  EXPECT_EQ(person, 1);
}

TEST(ColumnScan, SingleReturnsAreUnchanged)
{
  Points2 pts = { { 3.0, 0.0 }, { 0.0, 2.0 }, { -4.0, -0.1 }, { std::nan(""), 1.0 } };
  const Points2 out = mergeColumns(pts, Eigen::Vector2d::Zero(), 0.0, ColumnMergeParams());
  ASSERT_EQ(out.size(), 3u);
  for (const Eigen::Vector2d& q : out)
  {
    bool found = false;
    for (std::size_t i = 0; i < 3; ++i)
      found = found || (q - pts[i]).norm() < 1e-12;
    EXPECT_TRUE(found);
  }
}

TEST(ColumnScan, BadParametersNameTheKey)
{
  ColumnMergeParams p;
  p.columns = 4;
  try
  {
    p.validate();
    FAIL();
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("scan/columns"), std::string::npos) << e.what();
  }
  p = ColumnMergeParams();
  p.gap = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}
