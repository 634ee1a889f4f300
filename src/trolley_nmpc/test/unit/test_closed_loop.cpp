// Closed loop on the paper's tracking path with a perfect-unicycle plant (issue items 3, 4, 7).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "trolley_nmpc/closed_loop.h"

using namespace trolley_nmpc;

namespace
{
// Targets of the issue (paper: 2.77 +- 1.68 cm, max 5.66 cm, 12.2 s).
constexpr double kMeanTrackingError = 0.020;  // [m]
constexpr double kMaxTrackingError = 0.050;   // [m]
constexpr double kMaxStretch = 0.010;         // |e_p| [m]
constexpr double kPaperTimeToGoal = 12.2;     // [s]
constexpr double kGoalRestTolerance = 0.06;   // final distance of the reference point to the goal [m]

ClosedLoopConfig trackingConfig()
{
  ClosedLoopConfig cfg;
  cfg.path = trackingPath();
  cfg.params.max_cpu_time = 2.0;  // deterministic: never cut by wall time in the test
  return cfg;
}

double mean(const std::vector<double>& v)
{
  return std::accumulate(v.begin(), v.end(), 0.0) / std::max<std::size_t>(1, v.size());
}
}  // namespace

TEST(ClosedLoop, TracksThePaperPathWithinTargets)
{
  const ClosedLoopConfig cfg = trackingConfig();
  const ClosedLoopResult r = runClosedLoop(cfg, assemblyAt(cfg.path.front(), cfg.assembly.stackLength()));
  ASSERT_TRUE(r.reached) << "final distance " << r.final_goal_distance;
  EXPECT_LT(r.final_goal_distance, kGoalRestTolerance);
  EXPECT_EQ(r.bound_violations, 0) << r.first_violation;
  EXPECT_EQ(r.failures, 0);
  EXPECT_GT(r.time_to_goal, 0.0);
  EXPECT_LE(r.time_to_goal, kPaperTimeToGoal);
  EXPECT_LE(mean(r.tracking_error), kMeanTrackingError);
  EXPECT_LE(*std::max_element(r.tracking_error.begin(), r.tracking_error.end()), kMaxTrackingError);
  for (double e : r.e_p)
    ASSERT_LE(std::abs(e), kMaxStretch);
  // The assembly really moved: at rest at the goal with zero commands.
  EXPECT_TRUE(std::all_of(r.commands.back().begin(), r.commands.back().end(), [](double v) { return v == 0.0; }));
  // Solve-time budget (issue: median <= 1.5 ms): warm-started solves end after one interior-point
  // iteration (acceptable_iter 1, warm_start_mu_init 3e-4); more than 2 only for the rare cold start.
  ASSERT_FALSE(r.iterations.empty());
  std::vector<int> iters(r.iterations.begin(), r.iterations.end());
  std::nth_element(iters.begin(), iters.begin() + iters.size() / 2, iters.end());
  EXPECT_LE(iters[iters.size() / 2], 1);
  const auto slow = std::count_if(r.iterations.begin(), r.iterations.end(), [](int it) { return it > 2; });
  EXPECT_LE(static_cast<double>(slow), 0.02 * r.iterations.size()) << slow << " of " << r.iterations.size();
}

TEST(ClosedLoop, RealTimeIterationsAlsoMeetTheTargets)
{
  ClosedLoopConfig cfg = trackingConfig();
  cfg.params.real_time_iterations = 1;  // one interior-point iteration per warm-started cycle
  const ClosedLoopResult r = runClosedLoop(cfg, assemblyAt(cfg.path.front(), cfg.assembly.stackLength()));
  ASSERT_TRUE(r.reached);
  EXPECT_EQ(r.bound_violations, 0) << r.first_violation;
  EXPECT_EQ(r.failures, 0);
  EXPECT_LE(r.time_to_goal, kPaperTimeToGoal);
  EXPECT_LE(mean(r.tracking_error), kMeanTrackingError);
  EXPECT_LE(*std::max_element(r.tracking_error.begin(), r.tracking_error.end()), kMaxTrackingError);
  for (double e : r.e_p)
    ASSERT_LE(std::abs(e), kMaxStretch);
}

TEST(ClosedLoop, RealTimeRecoveryReplacesThePreviousPlan)
{
  // A strict acceptance (1e-7) rejects most one-iteration iterates: without recovery those cycles
  // fail and apply the previous plan; with it the same cycle iterates on and none fails.
  ClosedLoopConfig cfg = trackingConfig();
  cfg.params.real_time_iterations = 1;
  cfg.params.real_time_max_violation = 1e-7;
  cfg.max_time = 8.0;
  const State start = assemblyAt(cfg.path.front(), cfg.assembly.stackLength());
  const ClosedLoopResult off = runClosedLoop(cfg, start);
  EXPECT_GT(off.failures, 10);
  cfg.params.real_time_recovery = true;
  const ClosedLoopResult on = runClosedLoop(cfg, start);
  EXPECT_EQ(on.failures, 0);
  EXPECT_EQ(on.bound_violations, 0) << on.first_violation;
  // Recovered cycles take more than one iteration.
  EXPECT_GT(*std::max_element(on.iterations.begin(), on.iterations.end()), 1);
  ASSERT_FALSE(on.tracking_error.empty());
  EXPECT_LE(mean(on.tracking_error), kMeanTrackingError);
}

TEST(ClosedLoop, SpeedScaleAndHoldFromTheBehavior)
{
  ClosedLoopConfig cfg = trackingConfig();
  // Limited navigation (scale 0.5) from 2 s, a hold (deceleration) from 4 s to 6 s, then navigation.
  cfg.disturb = [](double t, State&, BehaviorRequest& b) {
    if (t >= 2.0)
      b.speed_scale = 0.5;
    b.hold = t >= 4.0 && t < 6.0;
    if (t >= 6.0)
      b.speed_scale = 1.0;
  };
  cfg.max_time = 40.0;
  const ClosedLoopResult r = runClosedLoop(cfg, assemblyAt(cfg.path.front(), cfg.assembly.stackLength()));
  ASSERT_TRUE(r.reached);
  EXPECT_EQ(r.bound_violations, 0) << r.first_violation;
  const double tc = cfg.params.control_period;
  const std::size_t i_scaled = static_cast<std::size_t>(3.5 / tc);
  std::size_t i_hold = 0;
  while (i_hold < r.outputs.size() && !r.outputs[i_hold].stopping)
    ++i_hold;
  ASSERT_NEAR(i_hold * tc, 4.0, 2.0 * tc);
  // Scaled speed limit reached by 3.5 s (ramp-down within the acceleration bounds).
  EXPECT_LE(std::abs(r.commands[i_scaled][0]), 0.5 * cfg.params.v_max_leader + 1e-6);
  EXPECT_LE(std::abs(r.commands[i_scaled][2]), 0.5 * cfg.params.v_max_follower + 1e-6);
  // During the hold: coordinated stop, equal speed ratios, at rest before 6 s.
  const Input base = r.commands[i_hold - 1];
  bool at_rest = false;
  for (std::size_t i = i_hold; i < static_cast<std::size_t>(6.0 / tc - 0.5); ++i)
  {
    const Input& u = r.commands[i];
    EXPECT_TRUE(r.outputs[i].stopping);
    const double ratio = std::abs(base[0]) > 1e-9 ? u[0] / base[0] : 0.0;
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(u[j], ratio * base[j], 1e-9) << "input " << j << " at cycle " << i;
    at_rest = at_rest || std::all_of(u.begin(), u.end(), [](double v) { return v == 0.0; });
  }
  EXPECT_TRUE(at_rest);
  for (double e : r.e_p)
    ASSERT_LE(std::abs(e), kMaxStretch);
}

TEST(ClosedLoop, CorridorIsBuiltOnAFreeMapAndTrackingHolds)
{
  ClosedLoopConfig cfg = trackingConfig();
  // A free map with walls 0.5 m outside the path's bounding box: the corridor rows exist, and tracking holds.
  trolley::Grid g;
  g.width = 200;
  g.height = 200;
  g.resolution = 0.05;
  g.origin_x = -3.0;
  g.origin_y = -3.0;
  g.data.assign(static_cast<std::size_t>(g.width * g.height), 0);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx)
    {
      double x = 0.0, y = 0.0;
      g.cellToWorld(cx, cy, x, y);
      if (x < -1.8 || x > 6.3 || y < -1.0 || y > 5.8)
        g.data[static_cast<std::size_t>(cy * g.width + cx)] = 100;
    }
  NmpcController controller(cfg.params, cfg.assembly);
  controller.setPath(cfg.path);
  controller.setMap(g);
  const State x0 = assemblyAt(cfg.path.front(), cfg.assembly.stackLength());
  const NmpcProblem p = controller.buildProblem(x0, 1.0);
  ASSERT_TRUE(p.workspace);
  // Every half-plane holds at the stage references with the clearance to spare (free map, 10 m wide).
  for (int k = 1; k <= p.horizon; ++k)
  {
    const StageReference& ref = p.refs[k - 1];
    const double pts[3][2] = { { ref.xL, ref.yL },
                               { ref.xF, ref.yF },
                               { 0.5 * (ref.xL + ref.xF), 0.5 * (ref.yL + ref.yF) } };
    for (int j = 0; j < 6; ++j)
    {
      const HalfPlane& h = p.halfplanes[k - 1][j];
      EXPECT_LT(h.ax * pts[j / 2][0] + h.ay * pts[j / 2][1], h.b);
    }
  }
  // First 5 s (the first arc): solved every cycle, tracking as without a map.
  State x = x0;
  double max_err = 0.0;
  for (int steps = 0; steps < 150; ++steps)
  {
    const CycleOutput out = controller.step(x, BehaviorRequest{});
    ASSERT_TRUE(out.solved) << out.message;
    max_err = std::max(max_err, out.tracking_error);
    x = integrateUnicycles(x, out.command, cfg.params.control_period);
  }
  EXPECT_GT(controller.path().project(0.5 * (x[0] + x[3]), 0.5 * (x[1] + x[4])), 2.0);
  EXPECT_LE(max_err, kMaxTrackingError);
}

TEST(ClosedLoop, CorridorKeepsTheRobotsClearOfAnObstacleBesideThePath)
{
  ClosedLoopConfig cfg = trackingConfig();
  // Straight path along y = 0.2 from x = 0 to 5 m; a wall occupies y in [0.5, 1.5] for x in [2, 3].
  std::vector<Pose2> wp;
  for (int i = 0; i <= 20; ++i)
    wp.push_back({ 0.25 * i, 0.2, 0.0 });
  trolley::Grid g;
  g.width = 160;
  g.height = 80;
  g.resolution = 0.05;
  g.origin_x = -2.0;
  g.origin_y = -2.0;
  g.data.assign(static_cast<std::size_t>(g.width * g.height), 0);
  for (int cy = 0; cy < g.height; ++cy)
    for (int cx = 0; cx < g.width; ++cx)
    {
      double x = 0.0, y = 0.0;
      g.cellToWorld(cx, cy, x, y);
      if (x >= 2.0 && x <= 3.0 && y >= 0.5 && y <= 1.5)
        g.data[static_cast<std::size_t>(cy * g.width + cx)] = 100;
    }
  NmpcController controller(cfg.params, cfg.assembly);
  controller.setPath(wp);
  controller.setMap(g);
  // Allowed lateral position of a robot near the wall: 0.5 - clearance (chassis circumradius + margin).
  const double clearance = std::hypot(0.5 * cfg.assembly.robot_length, 0.5 * cfg.assembly.robot_width) +
                           cfg.params.clearance_margin;
  const double y_allowed = 0.5 - clearance;
  constexpr double kSlackTolerance = 0.02;  // [m]
  State x = assemblyAt(wp.front(), cfg.assembly.stackLength());
  double max_y_near_wall = -1.0;
  bool reached = false;
  for (int steps = 0; steps < 600 && !reached; ++steps)
  {
    const CycleOutput out = controller.step(x, BehaviorRequest{});
    ASSERT_FALSE(std::isnan(out.command[0]));
    reached = out.at_goal && out.command == Input{};
    x = integrateUnicycles(x, out.command, cfg.params.control_period);
    for (int robot = 0; robot < 2; ++robot)
    {
      const double px = x[3 * robot], py = x[3 * robot + 1];
      if (px > 2.1 && px < 2.9)
        max_y_near_wall = std::max(max_y_near_wall, py);
    }
  }
  EXPECT_TRUE(reached);
  ASSERT_GT(max_y_near_wall, -1.0) << "no robot passed the wall";
  EXPECT_LE(max_y_near_wall, y_allowed + kSlackTolerance);
  EXPECT_LT(max_y_near_wall, 0.15);  // it did leave the path (y = 0.2) to keep clear
}
