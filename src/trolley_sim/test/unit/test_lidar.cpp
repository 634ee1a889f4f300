// LiDAR ray caster: walls at known distances, the marker's intensity, occlusion, 128 rings.
#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.h"

using namespace trolley_sim;

namespace
{
LidarParams idealLidar(int rings)
{
  LidarParams p;
  p.rings = rings;
  p.range_sigma = 0.0;
  p.intensity_sigma = 0.0;
  p.ground_returns = false;
  return p;
}

/// Returns of one ring within +-half_width [rad] of azimuth az [rad] (sensor frame).
std::vector<LidarPoint> around(const std::vector<LidarPoint>& pts, int ring, double az, double half_width)
{
  std::vector<LidarPoint> out;
  for (const LidarPoint& p : pts)
    if (p.ring == ring && std::fabs(trolley::wrapAngle(std::atan2(p.y, p.x) - az)) <= half_width)
      out.push_back(p);
  return out;
}
}  // namespace

TEST(Lidar, HorizontalRayHitsTheWallAtTheKnownDistance)
{
  // 10 x 10 m room, walls one cell (0.05 m) thick: inner faces at x = 0.05 and x = 9.95.
  World world(test::room(10, 10), 2.0);
  LidarCaster caster(idealLidar(17));  // ring 8 is horizontal
  ASSERT_NEAR(caster.elevation(8), 0.0, 1e-12);
  std::mt19937_64 rng(1);
  std::vector<LidarPoint> pts;
  caster.scan(world, { 5.0, 5.0, 1.3, 0.0 }, {}, rng, pts);
  const auto ahead = around(pts, 8, 0.0, 1e-6);
  ASSERT_EQ(ahead.size(), 1u);
  EXPECT_NEAR(ahead[0].x, 4.95, 1e-6);
  EXPECT_NEAR(ahead[0].z, 0.0, 1e-6);
  EXPECT_EQ(ahead[0].material, Material::Wall);
  // Behind, rotated sensor: yaw pi/2 makes column 0 look along +y, so its wall is at 4.95 too,
  // and azimuth -pi/2 (sensor frame) looks along +x... from x = 3 the wall is 6.95 away.
  caster.scan(world, { 3.0, 5.0, 1.3, M_PI / 2 }, {}, rng, pts);
  const auto right = around(pts, 8, -M_PI / 2, 1e-6);
  ASSERT_EQ(right.size(), 1u);
  EXPECT_NEAR(-right[0].y, 6.95, 1e-6);
  // A rising ring passes over a 2 m wall once z exceeds it: ring 0 (+22.5 deg) at 4.95 m is at
  // 1.3 + 4.95 tan(22.5 deg) = 3.35 m, so no return; with 5 m walls it hits.
  EXPECT_TRUE(around(pts, 0, 0.0, 0.01).empty());
  World tall(test::room(10, 10), 5.0);
  caster.scan(tall, { 5.0, 5.0, 1.3, 0.0 }, {}, rng, pts);
  const auto up = around(pts, 0, 0.0, 1e-6);
  ASSERT_EQ(up.size(), 1u);
  EXPECT_NEAR(up[0].x, 4.95, 1e-6);
  EXPECT_NEAR(up[0].z, 4.95 * std::tan(caster.elevation(0)), 1e-5);  // sensor frame
}

TEST(Lidar, FallingRingsHitTheFloor)
{
  LidarParams lp = idealLidar(16);
  lp.ground_returns = true;
  LidarCaster caster(lp);
  World world(test::room(20, 20), 2.0);
  std::mt19937_64 rng(1);
  std::vector<LidarPoint> pts;
  caster.scan(world, { 10.0, 10.0, 1.3, 0.0 }, {}, rng, pts);
  const int bottom = 15;
  const auto floor = around(pts, bottom, 0.0, 1e-6);
  ASSERT_EQ(floor.size(), 1u);
  EXPECT_EQ(floor[0].material, Material::Floor);
  EXPECT_NEAR(floor[0].z, -1.3, 1e-5);
  EXPECT_NEAR(floor[0].x, 1.3 / std::tan(-caster.elevation(bottom)), 1e-5);
}

TEST(Lidar, MarkerReturnsHighIntensityAndIsOccludedByAPerson)
{
  World world(test::room(10, 10), 2.0);
  LidarParams lp = idealLidar(16);
  LidarCaster caster(lp);
  LidarObject marker;
  marker.is_circle = true;
  marker.centre = { 7.0, 5.0 };
  marker.radius = 0.05;
  marker.z_min = 1.1;
  marker.z_max = 1.5;
  marker.material = Material::Marker;
  std::mt19937_64 rng(1);
  std::vector<LidarPoint> pts;
  caster.scan(world, { 5.0, 5.0, 1.3, 0.0 }, { marker }, rng, pts);
  int marker_hits = 0;
  for (const LidarPoint& p : pts)
    if (p.intensity > 1000.0f)
    {
      ++marker_hits;
      EXPECT_EQ(p.material, Material::Marker);
      EXPECT_NEAR(std::hypot(p.x - 2.0, p.y), 0.05, 0.01);  // on the cylinder's surface
      EXPECT_GE(p.z + 1.3, 1.1 - 1e-4);
      EXPECT_LE(p.z + 1.3, 1.5 + 1e-4);
    }
  EXPECT_GE(marker_hits, 4);
  for (const LidarPoint& p : pts)
  {
    if (p.material != Material::Marker)
    {
      EXPECT_LT(p.intensity, 1000.0f);
    }
  }
  // A person standing between hides it.
  LidarObject person;
  person.is_circle = true;
  person.centre = { 6.0, 5.0 };
  person.radius = 0.25;
  person.z_min = 0.0;
  person.z_max = 1.75;
  person.material = Material::Person;
  caster.scan(world, { 5.0, 5.0, 1.3, 0.0 }, { marker, person }, rng, pts);
  for (const LidarPoint& p : pts)
    EXPECT_NE(p.material, Material::Marker);
  const auto front = around(pts, 8, 0.0, 0.002);
  ASSERT_FALSE(front.empty());
  EXPECT_NEAR(front[0].x, 0.75, 1e-3);
}

TEST(Lidar, BoxesAreHitOnTheirSideAndTop)
{
  World world(test::room(10, 10), 2.0);
  LidarCaster caster(idealLidar(16));
  LidarObject box;
  box.is_circle = false;
  box.box = { { 7.0, 5.0 }, 0.0, 1.0, 0.3 };  // x in [6, 8]
  box.z_min = 0.0;
  box.z_max = 1.0;
  box.material = Material::Stack;
  std::mt19937_64 rng(1);
  std::vector<LidarPoint> pts;
  caster.scan(world, { 5.0, 5.0, 1.3, 0.0 }, { box }, rng, pts);
  bool top = false, side = false;
  for (const LidarPoint& p : around(pts, 15, 0.0, 1e-6))  // -22.5 deg
  {
    EXPECT_EQ(p.material, Material::Stack);
    // enters the box's top at z = 1.0: horizontal distance 0.3 / tan(22.5 deg) = 0.724 < 1: so
    // it first meets the side? No: at x = 1 (the side) z = 1.3 - tan(22.5) = 0.886 <= 1 -> side.
    side = std::fabs(p.x - 1.0) < 1e-5;
  }
  for (const LidarPoint& p : around(pts, 13, 0.0, 1e-6))
    top = p.material == Material::Stack;
  EXPECT_TRUE(side);
  EXPECT_TRUE(top);
}

TEST(Lidar, SimulatorFollowerSeesTheLeaderMarkerOverTheStack)
{
  SimParams p = test::idealParams();
  p.lidar.rings = 128;
  trolley::AssemblyParams a;
  a.trolley_count = 8;
  Simulator sim(p, a, test::scenarioAt(10, 10, 0.4), World(test::room(20, 20), 2.0));
  std::vector<LidarPoint> pts;
  ASSERT_TRUE(sim.scan(RobotId::Follower, pts));
  EXPECT_GT(pts.size(), 50000u);
  std::vector<bool> rings(128, false);
  int marker = 0;
  double sx = 0.0, sy = 0.0;
  for (const LidarPoint& q : pts)
  {
    rings[q.ring] = true;
    if (q.intensity > 1000.0f)
    {
      ++marker;
      sx += q.x;
      sy += q.y;
    }
  }
  // Every ring at or below the horizon returns (the floor or the walls); rising rings pass over
  // the 2 m walls of this 20 m room.
  for (int k = 64; k < 128; ++k)
    EXPECT_TRUE(rings[k]) << "ring " << k << " has no return";
  ASSERT_GT(marker, 20);
  // The marker's centre in the follower's LiDAR frame is (l - lidar_x, 0); its visible surface
  // lies about 2/3 of a radius closer.
  EXPECT_NEAR(sx / marker, a.stackLength() - a.follower_lidar_x - 0.6 * a.marker_radius, 0.03);
  EXPECT_NEAR(sy / marker, 0.0, 0.01);
}

TEST(Lidar, RangeAndIntensityNoiseHaveTheConfiguredSpread)
{
  // Horizontal ring of a 17-ring sensor in the middle of a square room: every return's noise-free
  // range is known (distance to the wall face along the column), so the residuals are the noise.
  LidarParams lp = idealLidar(17);
  lp.range_sigma = 0.025;
  lp.intensity_sigma = 0.05;
  LidarCaster caster(lp);
  World world(test::room(10, 10), 2.0);
  std::mt19937_64 rng(7);
  std::vector<LidarPoint> pts;
  double sum = 0.0, sum2 = 0.0, isum = 0.0, isum2 = 0.0, worst = 0.0;
  int n = 0;
  for (int scan = 0; scan < 20; ++scan)
  {
    caster.scan(world, { 5.0, 5.0, 1.3, 0.0 }, {}, rng, pts);
    for (const LidarPoint& p : pts)
    {
      if (p.ring != 8)
        continue;
      const double az = std::atan2(p.y, p.x);
      const double truth = 4.95 / std::max(std::fabs(std::cos(az)), std::fabs(std::sin(az)));
      const double e = std::hypot(p.x, p.y) - truth, ei = p.intensity / lp.intensity_wall - 1.0;
      sum += e;
      sum2 += e * e;
      isum += ei;
      isum2 += ei * ei;
      worst = std::max(worst, std::fabs(e));
      ++n;
    }
  }
  ASSERT_GT(n, 20000);
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.001);
  EXPECT_NEAR(sd, lp.range_sigma, 0.05 * lp.range_sigma);
  EXPECT_LT(worst, 4.0 * lp.range_sigma);  // tails of a normal, no outliers
  EXPECT_GT(worst, 2.5 * lp.range_sigma);  // ... but tails
  const double imean = isum / n;
  EXPECT_NEAR(imean, 0.0, 0.002);
  EXPECT_NEAR(std::sqrt(isum2 / n - imean * imean), lp.intensity_sigma, 0.05 * lp.intensity_sigma);
  // Same seed, same scan.
  std::mt19937_64 a(3), b(3);
  std::vector<LidarPoint> pa, pb;
  caster.scan(world, { 5.0, 5.0, 1.3, 0.0 }, {}, a, pa);
  caster.scan(world, { 5.0, 5.0, 1.3, 0.0 }, {}, b, pb);
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i)
    ASSERT_EQ(pa[i].x, pb[i].x) << i;
}
