// Reference path, the paper's tracking path and the workspace corridor.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "trolley_nmpc/corridor.h"
#include "trolley_nmpc/reference_path.h"

using trolley_nmpc::Pose2;
using trolley_nmpc::ReferencePath;

namespace
{
constexpr double kPathTolerance = 1e-3;  // [m]
}

TEST(TrackingPath, MatchesThePaperNumbers)
{
  const std::vector<Pose2> wp = trolley_nmpc::trackingPath();
  ASSERT_EQ(wp.size(), 30u);
  EXPECT_NEAR(wp.front().x, 0.0, 1e-12);
  EXPECT_NEAR(wp.front().y, 0.0, 1e-12);
  EXPECT_NEAR(wp.front().theta, 0.41 * M_PI / 180.0, 1e-12);
  // Goal centre (4.5, 4.2) of the paper, within 1 cm; final heading back to the start heading.
  EXPECT_NEAR(wp.back().x, 4.5, 0.01);
  EXPECT_NEAR(wp.back().y, 4.2, 0.01);
  EXPECT_NEAR(wp.back().theta, wp.front().theta, 1e-9);
  // Total length 2 * 85.24 deg / 0.44 1/m = 6.76 m; waypoints equally spaced in arc length.
  const ReferencePath path(wp);
  EXPECT_NEAR(path.length(), 6.762, 0.005);
  // Middle waypoints lie on the arcs: curvature +0.44 in the first half, -0.44 in the second.
  EXPECT_NEAR(path.sample(1.5).kappa, 0.44, 0.01);
  EXPECT_NEAR(path.sample(5.0).kappa, -0.44, 0.01);
}

TEST(ReferencePath, DensifiedPathPassesThroughWaypointsAndProjects)
{
  const std::vector<Pose2> wp = trolley_nmpc::trackingPath();
  const ReferencePath path(wp);
  for (const Pose2& w : wp)
    EXPECT_LT(path.distance(w.x, w.y), kPathTolerance);
  // A point 10 cm to the left of the path at s = 2 projects back to s = 2 at distance 0.1.
  const trolley_nmpc::PathSample q = path.sample(2.0);
  const double px = q.x - 0.1 * std::sin(q.theta), py = q.y + 0.1 * std::cos(q.theta);
  EXPECT_NEAR(path.project(px, py), 2.0, 0.01);
  EXPECT_NEAR(path.distance(px, py), 0.1, kPathTolerance);
  // Windowed projection stays in its window.
  EXPECT_LE(path.project(px, py, 0.0, 1.0), 1.0 + 1e-9);
  EXPECT_DOUBLE_EQ(path.nextStop(0.0), path.length());
}

TEST(ReferencePath, RejectsNonFiniteAndHandlesDegenerateInput)
{
  EXPECT_THROW(ReferencePath({ { 0, 0, 0 }, { std::numeric_limits<double>::quiet_NaN(), 0, 0 } }),
               std::invalid_argument);
  const ReferencePath empty(std::vector<Pose2>{});
  EXPECT_TRUE(empty.empty());
  const ReferencePath single({ { 1.0, 2.0, 0.5 }, { 1.0, 2.0, 0.5 } });  // duplicate dropped
  ASSERT_FALSE(single.empty());
  EXPECT_DOUBLE_EQ(single.length(), 0.0);
  EXPECT_NEAR(single.distance(1.0, 3.0), 1.0, 1e-12);
  EXPECT_NEAR(single.sample(5.0).x, 1.0, 1e-12);
}

TEST(ReferencePath, DetectsCuspOfAReversingPath)
{
  // Forward along +x to x = 1, then backward (heading still +x) to x = 0.5.
  std::vector<Pose2> wp;
  for (int i = 0; i <= 4; ++i)
    wp.push_back({ 0.25 * i, 0.0, 0.0 });
  wp.push_back({ 0.75, 0.0, 0.0 });
  wp.push_back({ 0.5, 0.0, 0.0 });
  const ReferencePath path(wp);
  EXPECT_NEAR(path.nextStop(0.0), 1.0, 1e-6);
  EXPECT_NEAR(path.nextStop(1.1), path.length(), 1e-9);
  EXPECT_EQ(path.sample(1.3).direction, -1);
  EXPECT_NEAR(path.sample(1.3).theta, 0.0, 1e-6);
}

TEST(Corridor, HalfPlanesFollowTheFreeSpace)
{
  // 10 m x 4 m map, 5 cm cells, walls (occupied rows) at y < 0.5 and y >= 3.5.
  trolley::Grid g;
  g.width = 200;
  g.height = 80;
  g.resolution = 0.05;
  g.data.assign(static_cast<std::size_t>(g.width * g.height), 0);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx)
      if (cy < 10 || cy >= 70)
        g.data[static_cast<std::size_t>(cy * g.width + cx)] = 100;
  EXPECT_NEAR(trolley_nmpc::freeDistance(g, 5.0, 2.0, M_PI_2, 3.0), 1.5, 0.03);
  EXPECT_NEAR(trolley_nmpc::freeDistance(g, 5.0, 2.0, -M_PI_2, 3.0), 1.5, 0.03);
  EXPECT_DOUBLE_EQ(trolley_nmpc::freeDistance(g, 5.0, 0.2, 0.0, 3.0), 0.0);  // inside the wall
  trolley_nmpc::HalfPlane hp[2];
  trolley_nmpc::corridorHalfPlanes(g, 5.0, 2.0, 0.0, 0.4, 3.0, hp);
  // Left: y <= 2 + 1.5 - 0.4; right: -y <= -2 + 1.5 - 0.4.
  EXPECT_NEAR(hp[0].ax, 0.0, 1e-12);
  EXPECT_NEAR(hp[0].ay, 1.0, 1e-12);
  EXPECT_NEAR(hp[0].b, 3.1, 0.03);
  EXPECT_NEAR(hp[1].ay, -1.0, 1e-12);
  EXPECT_NEAR(hp[1].b, -0.9, 0.03);
  // Gap narrower than twice the clearance: both planes meet in the middle of the gap.
  trolley_nmpc::corridorHalfPlanes(g, 5.0, 1.0, 0.0, 2.0, 3.0, hp);
  EXPECT_NEAR(hp[0].b, -hp[1].b, 1e-9);
  EXPECT_NEAR(hp[0].b, 2.0, 0.03);
}
