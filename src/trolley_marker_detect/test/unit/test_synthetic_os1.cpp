/// Unit tests of the synthetic OS1-128 frame generator.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "trolley_marker_detect/synthetic_os1.h"

namespace tmd = trolley_marker_detect;

namespace
{
float readFloat(const tmd::SyntheticFrame& f, std::size_t i, uint32_t offset)
{
  float v;
  std::memcpy(&v, f.data.data() + i * f.point_step + offset, 4);
  return v;
}
}  // namespace

TEST(SyntheticOs1, OrganisedFrameHasOs1Size)
{
  const auto sc = tmd::makeScenario(tmd::ScenarioOptions(), 1u);
  std::mt19937 rng(2u);
  const auto f = tmd::renderOs1(sc.scene, tmd::Os1Config(), rng);
  EXPECT_EQ(f.width, 1024u);
  EXPECT_EQ(f.height, 128u);
  EXPECT_EQ(f.data.size(), 131072u * 32u);
  const auto v = f.view();
  EXPECT_EQ(v.size(), 131072u);
  tmd::CloudFields fields;
  const trolley::ScanCheck check = tmd::checkCloudView(v, trolley::CloudCoverageParams(), fields);
  EXPECT_TRUE(check.ok()) << check.message;
  EXPECT_TRUE(fields.ring.present);
  EXPECT_EQ(fields.intensity.offset, 16u);
}

TEST(SyntheticOs1, DeterministicForFixedSeeds)
{
  const auto a = tmd::makeScenario(tmd::ScenarioOptions(), 7u);
  const auto b = tmd::makeScenario(tmd::ScenarioOptions(), 7u);
  std::mt19937 ra(3u), rb(3u);
  EXPECT_EQ(tmd::renderOs1(a.scene, tmd::Os1Config(), ra).data, tmd::renderOs1(b.scene, tmd::Os1Config(), rb).data);
}

TEST(SyntheticOs1, RangeNoiseHasConfiguredStd)
{
  // One wall at x = 5 m in base_link, seen by rays near the horizon.
  tmd::Scene scene;
  scene.floor = false;
  scene.plates.push_back({ 5.0, -20.0, 5.0, 20.0, 0.0, 3.0, 40.0f });
  tmd::Os1Config cfg;
  std::mt19937 rng(11u);
  const auto f = tmd::renderOs1(scene, cfg, rng);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < f.data.size() / f.point_step; ++i)
  {
    const float x = readFloat(f, i, 0), y = readFloat(f, i, 4), z = readFloat(f, i, 8);
    if (!std::isfinite(x))
      continue;
    const double range = std::sqrt(x * x + y * y + z * z);
    const double truth = range * (5.0 - cfg.lidar_x) / x;  // along the same ray to the plane
    const double e = range - truth;
    sum += e;
    sum2 += e * e;
    ++n;
  }
  ASSERT_GT(n, 10000);
  const double mean = sum / n, std = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(std, 0.025, 0.002);
}

TEST(SyntheticOs1, UnorganisedDropsMisses)
{
  tmd::Scene scene;  // floor only: the upper half of the beams see nothing
  tmd::Os1Config cfg;
  cfg.organised = false;
  std::mt19937 rng(5u);
  const auto f = tmd::renderOs1(scene, cfg, rng);
  EXPECT_EQ(f.height, 1u);
  EXPECT_GT(f.width, 0u);
  EXPECT_LT(f.width, 131072u / 2 + 1024u);
  for (std::size_t i = 0; i < f.width; ++i)
    ASSERT_TRUE(std::isfinite(readFloat(f, i, 0)));
}

TEST(SyntheticOs1, MarkerReturnsAreBright)
{
  tmd::ScenarioOptions o;
  o.people = 0;
  o.decoys = 0;
  const auto sc = tmd::makeScenario(o, 3u);
  ASSERT_TRUE(sc.has_marker);
  std::mt19937 rng(4u);
  const auto f = tmd::renderOs1(sc.scene, tmd::Os1Config(), rng);
  int bright = 0;
  for (std::size_t i = 0; i < f.data.size() / f.point_step; ++i)
    if (readFloat(f, i, 16) > 150.0f)
      ++bright;
  // 2 m away: about 8 columns x 45 rings.
  EXPECT_GT(bright, 150);
  EXPECT_LT(bright, 1000);
}
