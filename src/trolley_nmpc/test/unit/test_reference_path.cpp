// Reference path, the paper's tracking path and the workspace corridor.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "trolley_common/angles.h"
#include "trolley_nmpc/closed_loop.h"
#include "trolley_nmpc/corridor.h"
#include "trolley_nmpc/reference_path.h"

using trolley_nmpc::Pose2;
using trolley_nmpc::ReferencePath;

namespace
{
constexpr double kPathTolerance = 1e-3;  // [m]

/// What the planner emits for a three-point-turn-like manoeuvre (trolley_hybrid_astar with
/// allow_reverse): waypoints every 0.25 m of the reference point on constant-curvature arcs, the
/// cusp a waypoint of its own. Forward `fwd` m on curvature +kappa, then reverse `rev` m on -kappa.
std::vector<Pose2> cuspPath(double fwd, double rev, double kappa, Pose2* cusp)
{
  std::vector<Pose2> out{ { 0.0, 0.0, 0.0 } };
  auto run = [&](double length, double k, double dir) {
    const int n = static_cast<int>(std::ceil(length / 0.25 - 1e-9));
    const Pose2 a = out.back();
    for (int i = 1; i <= n; ++i)
    {
      const double ds = dir * length * i / n;  // signed arc length from a
      const double th = a.theta + k * ds;
      Pose2 p;
      if (std::abs(k) < 1e-9)
        p = { a.x + ds * std::cos(a.theta), a.y + ds * std::sin(a.theta), a.theta };
      else
        p = { a.x + (std::sin(th) - std::sin(a.theta)) / k, a.y - (std::cos(th) - std::cos(a.theta)) / k, th };
      out.push_back(p);
    }
  };
  run(fwd, kappa, 1.0);
  *cusp = out.back();
  run(rev, -kappa, -1.0);
  return out;
}
}  // namespace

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

TEST(ReferencePath, DirectionSegmentsAroundTheCusp)
{
  Pose2 cusp;
  const ReferencePath path(cuspPath(2.0, 2.0, 0.4, &cusp));
  ASSERT_EQ(path.cusps().size(), 1u);
  const double c = path.cusps().front();
  EXPECT_NEAR(c, 2.0, 0.02);
  EXPECT_EQ(path.directionAt(0.5 * c), 1);
  EXPECT_EQ(path.directionAt(c), -1);  // at the cusp: the segment after it
  EXPECT_EQ(path.directionAt(0.5 * (c + path.length())), -1);
  EXPECT_DOUBLE_EQ(path.previousStop(0.5 * c), 0.0);
  EXPECT_DOUBLE_EQ(path.previousStop(c + 0.1), c);
  EXPECT_DOUBLE_EQ(path.nextStop(0.5 * c), c);
  EXPECT_DOUBLE_EQ(path.nextStop(c), path.length());
  // The heading at the cusp is the waypoint's (its neighbours lie on both sides of the turning point).
  EXPECT_NEAR(trolley::wrapAngle(path.sample(c).theta - cusp.theta), 0.0, 1e-9);
  // Reverse travel keeps the heading (leader ahead): the dense heading next to the cusp is continuous.
  EXPECT_NEAR(trolley::wrapAngle(path.sample(c + 0.05).theta - cusp.theta), 0.0, 0.05);
}

TEST(CuspClosedLoop, StopsAtTheCuspThenReversesToTheGoal)
{
  // The NMPC drives a path with a cusp (perfect unicycles): both robots come to rest at the cusp,
  // then the assembly backs along the reverse segment with negative speeds to the goal; the
  // bearings stay within the passive joint limit throughout.
  trolley_nmpc::ClosedLoopConfig cfg;
  Pose2 cusp;
  cfg.path = cuspPath(2.5, 2.5, 0.35, &cusp);
  cfg.params.max_reverse_speed = 0.3;  // config/nmpc.yaml
  cfg.params.max_cpu_time = 2.0;       // deterministic: never cut by wall time in the test
  cfg.max_time = 40.0;
  std::vector<trolley_nmpc::State> states;
  cfg.disturb = [&](double, trolley_nmpc::State& x, trolley_nmpc::BehaviorRequest&) { states.push_back(x); };
  const trolley_nmpc::ClosedLoopResult r = trolley_nmpc::runClosedLoop(
      cfg, trolley_nmpc::assemblyAt(cfg.path.front(), cfg.assembly.stackLength()));
  ASSERT_TRUE(r.reached) << "final distance " << r.final_goal_distance;
  EXPECT_EQ(r.bound_violations, 0) << r.first_violation;
  EXPECT_LT(r.final_goal_distance, 0.06);
  ASSERT_EQ(states.size(), r.commands.size());
  // First cycle with a reverse command of either robot; before it, a cycle at rest at the cusp.
  std::size_t first_reverse = r.commands.size();
  for (std::size_t k = 0; k < r.commands.size() && first_reverse == r.commands.size(); ++k)
    if (r.commands[k][0] < -0.02 || r.commands[k][2] < -0.02)
      first_reverse = k;
  ASSERT_LT(first_reverse, r.commands.size()) << "never reversed";
  bool rested_at_cusp = false;
  for (std::size_t k = 0; k < first_reverse; ++k)
  {
    const auto& x = states[k];
    const double d = std::hypot(0.5 * (x[0] + x[3]) - cusp.x, 0.5 * (x[1] + x[4]) - cusp.y);
    if (d < 0.12 && std::abs(r.commands[k][0]) < 0.02 && std::abs(r.commands[k][2]) < 0.02)
      rested_at_cusp = true;
  }
  EXPECT_TRUE(rested_at_cusp) << "both robots stop at the cusp before reversing";
  // Forward before the cusp, reverse after: no robot drives forward once reversing has begun
  // (beyond the settling at the goal).
  for (std::size_t k = first_reverse; k + 5 < r.commands.size(); ++k)
    EXPECT_LT(std::max(r.commands[k][0], r.commands[k][2]), 0.05) << k;
  const double limit = cfg.assembly.bearing_limit;
  double worst = 0.0;
  for (const auto& x : states)
  {
    const double stack = std::atan2(x[1] - x[4], x[0] - x[3]);
    worst = std::max({ worst, std::abs(trolley::wrapAngle(x[2] - stack)), std::abs(trolley::wrapAngle(x[5] - stack)) });
  }
  EXPECT_LE(worst, limit) << "largest bearing " << worst * 180.0 / M_PI << " deg";
  double max_error = 0.0;
  for (double e : r.tracking_error)
    max_error = std::max(max_error, e);
  EXPECT_LT(max_error, 0.10);
}

TEST(CuspClosedLoop, ForwardOnlyControllerRefusesAReversingPath)
{
  trolley_nmpc::NmpcParams p;
  p.max_reverse_speed = 0.0;
  trolley_nmpc::NmpcController c(p, trolley::AssemblyParams());
  Pose2 cusp;
  EXPECT_THROW(c.setPath(cuspPath(2.0, 2.0, 0.4, &cusp)), std::invalid_argument);
  EXPECT_FALSE(c.hasPath());
}
