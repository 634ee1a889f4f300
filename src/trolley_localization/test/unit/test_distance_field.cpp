#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "synthetic.h"
#include "trolley_localization/distance_field.h"

using namespace trolley;
using namespace trolley::localization;

namespace
{
/// Squared distance [cells^2] from cell (x, y) to the nearest site, by brute force (1e20: none).
double bruteSquared(const std::vector<uint8_t>& site, int w, int h, int x, int y)
{
  double best = 1e20;
  for (int yy = 0; yy < h; ++yy)
    for (int xx = 0; xx < w; ++xx)
      if (site[static_cast<std::size_t>(yy) * w + xx])
        best = std::min(best, static_cast<double>((x - xx) * (x - xx) + (y - yy) * (y - yy)));
  return best;
}

/// The field's definition at cell (x, y) by brute force: signed distance from the cell centre to the
/// nearest cell of the other kind, less half a cell [m], clamped at max_distance.
double bruteField(const Grid& g, int x, int y, double max_distance)
{
  const bool occ = g.at(x, y) >= 65;
  double best = 1e9;
  for (int yy = 0; yy < g.height; ++yy)
    for (int xx = 0; xx < g.width; ++xx)
      if ((g.at(xx, yy) >= 65) != occ)
        best = std::min(best, std::hypot(x - xx, y - yy));
  return std::clamp((occ ? -1.0 : 1.0) * (best - 0.5) * g.resolution, -max_distance, max_distance);
}
}  // namespace

TEST(DistanceTransform, MatchesBruteForceOnRandomGrids)
{
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial)
  {
    const int w = 5 + static_cast<int>(rng() % 30), h = 5 + static_cast<int>(rng() % 30);
    std::vector<uint8_t> site(static_cast<std::size_t>(w) * h, 0);
    const double density = (trial % 4 + 1) * 0.02;
    std::bernoulli_distribution b(density);
    for (auto& s : site)
      s = b(rng) ? 1 : 0;
    if (trial == 0)
      std::fill(site.begin(), site.end(), 0);  // no site at all
    const std::vector<double> d = squaredDistanceTransform(site, w, h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
      {
        const double best = bruteSquared(site, w, h, x, y);
        const double got = d[static_cast<std::size_t>(y) * w + x];
        if (best >= 1e20)
          EXPECT_GE(got, 1e20);
        else
          EXPECT_DOUBLE_EQ(got, best) << "trial " << trial << " cell " << x << "," << y;
      }
  }
}

TEST(DistanceTransform, TruncatedIsExactWithinItsRangeAndInfiniteBeyond)
{
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 24; ++trial)
  {
    const int w = 5 + static_cast<int>(rng() % 40), h = 5 + static_cast<int>(rng() % 40);
    const int t = 1 + trial % 6;
    std::vector<uint8_t> site(static_cast<std::size_t>(w) * h, 0);
    std::bernoulli_distribution b((trial % 3 + 1) * 0.01);
    for (auto& s : site)
      s = b(rng) ? 1 : 0;
    const std::vector<double> d = squaredDistanceTransform(site, w, h, t);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
      {
        const double best = bruteSquared(site, w, h, x, y);
        const double got = d[static_cast<std::size_t>(y) * w + x];
        if (best > t * t)
          EXPECT_GE(got, 1e20) << "trial " << trial << " cell " << x << "," << y << " true " << best;
        else
          EXPECT_DOUBLE_EQ(got, best) << "trial " << trial << " cell " << x << "," << y;
      }
  }
}

TEST(DistanceField, ClampedFieldMatchesBruteForceWithThickWalls)
{
  // Truncation (max_distance 3.5 cells) on both sides: free space far from walls and the inside of
  // thick blocks, where the nearest free cell is farther than the clamp.
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 6; ++trial)
  {
    Grid g = test::room(4.0, 3.0, 0.1);
    for (int b = 0; b < 4; ++b)
    {
      const double x0 = 0.3 + 0.1 * static_cast<double>(rng() % 25), y0 = 0.3 + 0.1 * static_cast<double>(rng() % 18);
      const double size = 0.2 + 0.1 * static_cast<double>(rng() % 12);
      test::box(g, x0, y0, std::min(3.9, x0 + size), std::min(2.9, y0 + 0.7 * size));
    }
    DistanceFieldParams p;
    p.max_distance = 0.35;
    const DistanceField f(g, p);
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x)
        EXPECT_NEAR(f.cell(x, y), bruteField(g, x, y, p.max_distance), 1e-6)
            << "trial " << trial << " cell " << x << "," << y;
  }
}

TEST(DistanceField, SignedDistanceIsZeroOnTheWallSurface)
{
  Grid g = test::room(4.0, 3.0, 0.05);  // walls: first/last cell rows and columns
  DistanceField f(g, DistanceFieldParams());
  // The left wall is cell column 0: its free-side surface is at x = 0.05.
  EXPECT_NEAR(f.signedDistance(0.05, 1.5), 0.0, 1e-6);
  EXPECT_NEAR(f.signedDistance(0.30, 1.5), 0.25, 1e-6);
  EXPECT_NEAR(f.signedDistance(0.025, 1.5), -0.025, 1e-6);  // inside the wall: negative
  EXPECT_NEAR(f.nearestDistance(0.30, 1.5), 0.25, 0.03);
  // Clamped far from walls, max_distance outside the grid.
  DistanceFieldParams p;
  p.max_distance = 0.5;
  DistanceField fc(g, p);
  EXPECT_NEAR(fc.signedDistance(2.0, 1.5), 0.5, 1e-6);
  EXPECT_NEAR(fc.signedDistance(-3.0, 1.5), 0.5, 1e-6);
  double gx, gy;
  fc.signedDistance(-3.0, 1.5, gx, gy);
  EXPECT_EQ(gx, 0.0);
  EXPECT_EQ(gy, 0.0);
}

TEST(DistanceField, GradientMatchesFiniteDifferences)
{
  Grid g = test::room(6.0, 5.0, 0.1);
  test::box(g, 2.0, 2.0, 2.6, 3.1);
  g.origin_x = -1.0;
  g.origin_y = 0.5;
  g.origin_yaw = 0.3;
  DistanceFieldParams p;
  p.max_distance = 2.0;
  DistanceField f(g, p);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ux(-0.5, 4.0), uy(1.0, 5.0);
  int checked = 0;
  for (int i = 0; i < 500; ++i)
  {
    const double x = ux(rng), y = uy(rng), h = 1e-5;
    double gx, gy;
    const double d = f.signedDistance(x, y, gx, gy);
    if (std::fabs(d) >= p.max_distance - 1e-6)
      continue;
    const double nx = (f.signedDistance(x + h, y) - f.signedDistance(x - h, y)) / (2 * h);
    const double ny = (f.signedDistance(x, y + h) - f.signedDistance(x, y - h)) / (2 * h);
    // bilinear: the gradient is discontinuous on cell lines, skip points next to them
    if (std::fabs(nx - gx) > 1e-3 || std::fabs(ny - gy) > 1e-3)
    {
      double gx2, gy2;
      f.signedDistance(x + 3 * h, y + 3 * h, gx2, gy2);
      if (std::fabs(gx2 - gx) > 1e-3 || std::fabs(gy2 - gy) > 1e-3)
        continue;
    }
    EXPECT_NEAR(gx, nx, 1e-3);
    EXPECT_NEAR(gy, ny, 1e-3);
    ++checked;
  }
  EXPECT_GT(checked, 200);
}

TEST(DistanceField, SignedFieldMatchesBruteForceSurfaceDistanceAtCellCentres)
{
  Grid g = test::room(3.0, 2.0, 0.1);
  test::box(g, 1.0, 0.8, 1.4, 1.2);
  DistanceFieldParams p;
  p.max_distance = 5.0;
  DistanceField f(g, p);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x)
      EXPECT_NEAR(f.cell(x, y), bruteField(g, x, y, p.max_distance), 1e-5);
}

TEST(DistanceField, RejectsBadMapsAndParameters)
{
  Grid g;
  EXPECT_THROW(DistanceField(g, DistanceFieldParams()), std::invalid_argument);
  g = test::room(1.0, 1.0, 0.1);
  g.data.pop_back();
  EXPECT_THROW(DistanceField(g, DistanceFieldParams()), std::invalid_argument);
  g = test::room(1.0, 1.0, 0.1);
  DistanceFieldParams p;
  p.max_distance = 0.0;
  try
  {
    DistanceField f(g, p);
    FAIL();
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("max_distance"), std::string::npos);
  }
}
