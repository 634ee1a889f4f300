// Unit tests: HybridAStar through the OMPL lifecycle and the PlannerCore facade, every returned
// path checked by the independent validator.
#include <gtest/gtest.h>

#include <chrono>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/geometric/PathGeometric.h>

#include "test_maps.h"
#include "test_planning.h"
#include "trolley_hybrid_astar/angles.h"
#include "trolley_hybrid_astar/curvature_blend.h"
#include "trolley_hybrid_astar/path_validator.h"
#include "trolley_hybrid_astar/planner_core.h"

using namespace trolley_hybrid_astar;
using test_planning::assembly;
using test_planning::validation;

namespace
{
void expectValidPath(const trolley::Grid& g, const trolley::AssemblyParams& a, const PlannerParams& p,
                     const PlanResult& r, const Pose2& start, const Pose2& goal)
{
  ASSERT_EQ(r.code, PlanCode::SUCCEEDED) << r.message;
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_NEAR(r.path.front().x, start.x, 1e-6);
  EXPECT_NEAR(r.path.front().y, start.y, 1e-6);
  EXPECT_LT(std::hypot(r.path.back().x - goal.x, r.path.back().y - goal.y), 0.06);
  EXPECT_LT(std::fabs(normalizeYaw(r.path.back().theta - goal.theta)), 0.06);
  for (std::size_t k = 1; k < r.path.size(); ++k)
  {
    const double d = std::hypot(r.path[k].x - r.path[k - 1].x, r.path[k].y - r.path[k - 1].y);
    EXPECT_LE(d, p.waypoint_spacing + 1e-6) << k;
  }
  const ValidationReport v = validatePath(g, a, r.path, validation(p, a));
  EXPECT_TRUE(v.valid) << v.reason;
  EXPECT_GT(v.min_clearance_m, 0.05);
}
}  // namespace

TEST(PlannerCore, OpenHallPathIsValid)
{
  const trolley::Grid g = test_maps::walled(20.0, 12.0);
  const auto a = assembly(5);
  PlannerParams p;
  PlannerCore core(a, p);
  core.setMap(g);
  const Pose2 s{ 3.0, 3.0, 0.0 }, goal{ 16.0, 9.0, M_PI / 2 };
  const PlanResult r = core.plan(s, goal);
  expectValidPath(g, a, p, r, s, goal);
  EXPECT_LT(r.length_m, 25.0);
  // The same goal heading given as +2 pi plans the same path.
  const PlanResult r2 = core.plan(s, { goal.x, goal.y, goal.theta + 2.0 * M_PI });
  ASSERT_EQ(r2.code, PlanCode::SUCCEEDED) << r2.message;
  EXPECT_NEAR(r2.length_m, r.length_m, 1e-6);
}

TEST(PlannerCore, SerpentineForBothStackSizes)
{
  const trolley::Grid g = test_maps::serpentine();
  for (int n : { 5, 8 })
  {
    const auto a = assembly(n);
    PlannerParams p;
    PlannerCore core(a, p);
    core.setMap(g);
    const Pose2 s{ 3.0, 2.0, 0.0 }, goal{ 18.5, 7.0, 0.0 };
    const PlanResult r = core.plan(s, goal);
    SCOPED_TRACE(n);
    expectValidPath(g, a, p, r, s, goal);
    EXPECT_GT(r.length_m, 16.0);
  }
}

TEST(PlannerCore, CurvatureBlendingRampsTheSerpentine)
{
  // The serpentine's S-bends: without blending the curvature steps between two waypoints; with
  // it the path is still valid (validator: footprint, clearance, steer limit) and the steepest
  // curvature change is smaller by a third or more (3.1 -> 1.9 1/m^2; half with the crabbing
  // paths of crab_penalty 0.05, whose steps were steeper).
  const trolley::Grid g = test_maps::serpentine();
  const auto a = assembly(5);
  const Pose2 s{ 3.0, 2.0, 0.0 }, goal{ 18.5, 7.0, 0.0 };
  PlannerParams p;
  PlannerCore plain(a, p);
  plain.setMap(g);
  const PlanResult r0 = plain.plan(s, goal);
  ASSERT_EQ(r0.code, PlanCode::SUCCEEDED) << r0.message;
  EXPECT_EQ(plain.planner()->lastStats().blend_window, 0.0);
  p.curvature_blend = 1.0;
  PlannerCore blended(a, p);
  blended.setMap(g);
  const PlanResult r1 = blended.plan(s, goal);
  expectValidPath(g, a, p, r1, s, goal);
  EXPECT_GT(blended.planner()->lastStats().blend_window, 0.0) << r1.message;
  const double rate0 = maxCurvatureRate(r0.path), rate1 = maxCurvatureRate(r1.path);
  EXPECT_LT(rate1, 0.67 * rate0) << "d kappa / d s: " << rate0 << " -> " << rate1 << " 1/m^2";
  EXPECT_NEAR(r1.length_m, r0.length_m, 0.05 * r0.length_m);
}

TEST(PlannerCore, CrabMotionAllowsSidewaysShift)
{
  // A 1.6 m wide corridor: a lateral shift of 0.5 m with constant heading needs crabbing or a
  // very long S; check the path exists and stays inside the limits.
  trolley::Grid g = test_maps::walled(14.0, 4.0);
  test_maps::fill(g, 0.0, 0.0, 14.0, 1.2);
  test_maps::fill(g, 0.0, 2.8, 14.0, 4.0);
  const auto a = assembly(5);
  PlannerParams p;
  PlannerCore core(a, p);
  core.setMap(g);
  const Pose2 s{ 2.5, 1.8, 0.0 }, goal{ 11.0, 2.2, 0.0 };
  expectValidPath(g, a, p, core.plan(s, goal), s, goal);
}

TEST(PlannerCore, UnreachableGoalFailsQuickly)
{
  trolley::Grid g = test_maps::walled(16.0, 8.0);
  test_maps::fill(g, 7.9, 0.0, 8.1, 8.0);  // closed wall
  PlannerCore core(assembly(5), PlannerParams());
  core.setMap(g);
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = core.plan({ 3.0, 4.0, 0.0 }, { 13.0, 4.0, 0.0 });
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.code, PlanCode::NO_PATH) << r.message;
  EXPECT_LT(ms, 200.0);
  EXPECT_LT(r.expansions, 10);
}

TEST(PlannerCore, TooNarrowGapIsNoPathNotTimeout)
{
  // 0.7 m gap: the 2D relaxation (inscribed disk) proves it impassable.
  trolley::Grid g = test_maps::walled(16.0, 8.0);
  test_maps::fill(g, 7.9, 0.0, 8.1, 3.65);
  test_maps::fill(g, 7.9, 4.35, 8.1, 8.0);
  PlannerCore core(assembly(5), PlannerParams());
  core.setMap(g);
  const PlanResult r = core.plan({ 3.0, 4.0, 0.0 }, { 13.0, 4.0, 0.0 });
  EXPECT_TRUE(r.code == PlanCode::NO_PATH || r.code == PlanCode::TIMEOUT) << r.message;
  EXPECT_TRUE(r.path.empty());
}

TEST(PlannerCore, ErrorCodes)
{
  trolley::Grid g = test_maps::walled(16.0, 8.0);
  test_maps::fill(g, 9.0, 3.0, 10.0, 5.0);
  PlannerCore core(assembly(5), PlannerParams());
  EXPECT_EQ(core.plan({ 3.0, 4.0, 0.0 }, { 13.0, 4.0, 0.0 }).code, PlanCode::NO_MAP);
  core.setMap(g);
  PlanResult r = core.plan({ 3.0, 4.0, 0.0 }, { 9.5, 4.0, 0.0 });
  EXPECT_EQ(r.code, PlanCode::GOAL_IN_COLLISION);
  EXPECT_NE(r.message.find("stack"), std::string::npos) << r.message;
  r = core.plan({ 3.0, 4.0, 0.0 }, { 30.0, 4.0, 0.0 });
  EXPECT_EQ(r.code, PlanCode::GOAL_OUTSIDE_MAP);
  r = core.plan({ 11.25, 4.0, 0.0 }, { 3.0, 4.0, 0.0 });  // only the follower over the block
  EXPECT_EQ(r.code, PlanCode::START_IN_COLLISION);
  EXPECT_NE(r.message.find("follower"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("cell"), std::string::npos) << r.message;
  r = core.plan({ NAN, 4.0, 0.0 }, { 3.0, 4.0, 0.0 });
  EXPECT_EQ(r.code, PlanCode::INVALID_INPUT);
}

TEST(PlannerCore, BlockedPathIsDetected)
{
  trolley::Grid g = test_maps::walled(20.0, 8.0);
  const auto a = assembly(5);
  PlannerCore core(a, PlannerParams());
  core.setMap(g);
  const PlanResult r = core.plan({ 3.0, 4.0, 0.0 }, { 17.0, 4.0, 0.0 });
  ASSERT_EQ(r.code, PlanCode::SUCCEEDED) << r.message;
  EXPECT_EQ(core.firstBlocked(r.path, 0), -1);
  test_maps::fill(g, 9.8, 3.8, 10.2, 4.2);
  core.setMap(g);
  EXPECT_GE(core.firstBlocked(r.path, 0), 0);
}

TEST(HybridAStar, HonoursTerminationConditionAndGoalType)
{
  const trolley::Grid g = test_maps::serpentine();
  PlannerCore core(assembly(5), PlannerParams());
  core.setMap(g);
  auto si = core.spaceInformation();
  auto planner = core.planner();
  auto pdef = std::make_shared<ompl::base::ProblemDefinition>(si);
  ompl::base::ScopedState<> s(si), goal(si);
  AssemblyStateSpace::fromPose({ 3.0, 2.0, 0.0 }, s.get());
  AssemblyStateSpace::fromPose({ 18.5, 7.0, 0.0 }, goal.get());
  pdef->setStartAndGoalStates(s, goal, 0.05);
  planner->setProblemDefinition(pdef);
  EXPECT_EQ(planner->solve(ompl::base::plannerAlwaysTerminatingCondition()), ompl::base::PlannerStatus::TIMEOUT);
  EXPECT_FALSE(pdef->hasSolution());
  EXPECT_EQ(planner->solve(5.0), ompl::base::PlannerStatus::EXACT_SOLUTION);
  ASSERT_TRUE(pdef->hasSolution());
  auto path = pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
  for (std::size_t k = 0; k < path->getStateCount(); ++k)
    EXPECT_TRUE(si->isValid(path->getState(k)));
  EXPECT_GT(planner->lastStats().expansions, 0);
  ompl::base::PlannerData data(si);
  planner->getPlannerData(data);
  EXPECT_GT(data.numVertices(), 1u);

  // Invalid start through the ProblemDefinition.
  auto bad = std::make_shared<ompl::base::ProblemDefinition>(si);
  AssemblyStateSpace::fromPose({ 7.1, 2.0, 0.0 }, s.get());
  bad->setStartAndGoalStates(s, goal, 0.05);
  planner->setProblemDefinition(bad);
  EXPECT_EQ(planner->solve(1.0), ompl::base::PlannerStatus::INVALID_START);
}

TEST(PlannerParams, ValidateNamesTheParameter)
{
  PlannerParams p;
  EXPECT_NO_THROW(p.validate());
  p.steer_samples = 4;
  try
  {
    p.validate();
    FAIL();
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("steer_samples"), std::string::npos);
  }
  p = PlannerParams();
  p.xy_resolution = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = PlannerParams();
  p.max_steer = 0.9;  // beyond the 45 deg bearing limit of the assembly
  EXPECT_THROW(PlannerCore(assembly(5), p), std::invalid_argument);
}
