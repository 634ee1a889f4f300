// Regression on the workspace maps: every case of config/bench_cases.yaml is planned and the
// path confirmed by the independent validator (exact footprint, steer limits).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <yaml-cpp/yaml.h>

#include "test_planning.h"
#include "trolley_hybrid_astar/angles.h"
#include "trolley_hybrid_astar/path_validator.h"
#include "trolley_hybrid_astar/planner_core.h"
#include "trolley_map_server/map_loader.h"

using namespace trolley_hybrid_astar;

namespace
{
/// config/planner.yaml's steer limit, a generous time budget, the given crab penalty.
PlannerParams deployedParams(double crab_penalty = PlannerParams().crab_penalty)
{
  PlannerParams p;
  p.max_steer = 35.0 * M_PI / 180.0;
  p.time_budget = 5.0;
  p.crab_penalty = crab_penalty;
  return p;
}

struct Case
{
  std::string name, map;
  int trolleys;
  Pose2 start, goal;
};

std::vector<Case> loadCases()
{
  std::vector<Case> out;
  const YAML::Node root = YAML::LoadFile(TROLLEY_BENCH_CASES);
  for (const auto& c : root["cases"])
  {
    const auto s = c["start"].as<std::vector<double>>(), g = c["goal"].as<std::vector<double>>();
    out.push_back({ c["name"].as<std::string>(),
                    c["map"].as<std::string>(),
                    c["trolleys"].as<int>(),
                    { s.at(0), s.at(1), s.at(2) },
                    { g.at(0), g.at(1), g.at(2) } });
  }
  return out;
}
}  // namespace

TEST(MapsValidator, EveryCasePlansAValidPath)
{
  const auto cases = loadCases();
  ASSERT_EQ(cases.size(), 6u);
  for (const auto& c : cases)
  {
    SCOPED_TRACE(c.name);
    const trolley::Grid grid = trolley::loadMap(std::string(TROLLEY_MAPS_DIR) + "/" + c.map + ".yaml");
    const trolley::AssemblyParams a = test_planning::assembly(c.trolleys);
    PlannerParams p;
    p.time_budget = 5.0;
    p.curvature_blend = 1.0;  // the blended paths are valid on every map too (off in config/planner.yaml)
    PlannerCore core(a, p);
    core.setMap(grid);
    const PlanResult r = core.plan(c.start, c.goal);
    ASSERT_EQ(r.code, PlanCode::SUCCEEDED) << r.message;
    const ValidationOptions o = test_planning::validation(p, a);
    const ValidationReport v = validatePath(grid, a, r.path, o);
    EXPECT_TRUE(v.valid) << v.reason;
    EXPECT_LE(v.max_steer_rad, p.max_steer + o.steer_tolerance);
    std::printf("%s: %.1f m, %d expansions, %.1f ms, clearance %.3f m, max steer %.1f deg, %s\n", c.name.c_str(),
                r.length_m, r.expansions, r.plan_ms, v.min_clearance_m, v.max_steer_rad * 180.0 / M_PI,
                r.message.c_str());
  }
}

TEST(MapsValidator, AirportStartPosesGiveSmoothedSparsePaths)
{
  // The airport experiment's start, perturbed as the localisation perturbs it: every plan is the
  // smoothed path at waypoint spacing (a chord that misses the check keeps only its own piece
  // dense), never the search's dense samples throughout (thousands of 4 cm waypoints that the
  // controller crawled along).
  const trolley::Grid grid = trolley::loadMap(std::string(TROLLEY_MAPS_DIR) + "/airport_terminal.yaml");
  const trolley::AssemblyParams a = test_planning::assembly(5);
  // The nominal start and three perturbed ones whose resampled path has chords that miss the
  // check (found by sampling the localisation noise with crab_penalty 0.05, the value of that time;
  // before, each gave the dense fallback): planned with that value and with the default.
  int refined = 0;
  for (double crab_penalty : { 0.05, deployedParams().crab_penalty })
  {
    const PlannerParams p = deployedParams(crab_penalty);
    PlannerCore core(a, p);
    core.setMap(grid);
    const ValidationOptions o = test_planning::validation(p, a);
    for (const Pose2& start :
         { Pose2{ 60.0, 3.5, 0.0 }, Pose2{ 59.973902775513949, 3.4923884995155423, -0.012641659215723897 },
           Pose2{ 59.997749556966063, 3.4853494767699242, 0.011454828296823476 },
           Pose2{ 60.023564449386065, 3.481864309757555, 0.029168184885012979 } })
    {
      SCOPED_TRACE(testing::Message() << "start " << start.x << " " << start.y << " " << start.theta);
      const PlanResult r = core.plan(start, { 110.0, 54.0, 1.5708 });
      ASSERT_EQ(r.code, PlanCode::SUCCEEDED) << r.message;
      EXPECT_TRUE(core.planner()->lastStats().smoothed) << r.message;
      EXPECT_LT(r.path.size(), 1.2 * r.length_m / p.waypoint_spacing + 50) << r.message;
      const ValidationReport v = validatePath(grid, a, r.path, o);
      EXPECT_TRUE(v.valid) << v.reason;
      refined += core.planner()->lastStats().refined_segments;
      std::printf("airport start (%.4f, %.4f, %.4f), crab_penalty %.2f: %s\n", start.x, start.y, start.theta,
                  crab_penalty, r.message.c_str());
    }
  }
  EXPECT_GT(refined, 0) << "the cases no longer exercise the refinement";
}

namespace
{
/// Largest angle between a path's direction of travel and its heading (the crab angle beta) [rad].
double maxCrab(const std::vector<Pose2>& path)
{
  double worst = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k)
  {
    const double travel = std::atan2(path[k].y - path[k - 1].y, path[k].x - path[k - 1].x);
    const double heading = path[k - 1].theta + 0.5 * normalizeYaw(path[k].theta - path[k - 1].theta);
    worst = std::max(worst, std::fabs(normalizeYaw(travel - heading)));
  }
  return worst;
}

/// Crab angles of the narrow-space plans from the experiment's start, perturbed as the localisation
/// perturbs it (2 cm, 1 deg): the first start is the one of an end-to-end run whose path crabbed
/// 32 deg through the S-bend at x = 14 m, where the NMPC ended standing still.
std::vector<double> narrowSpaceCrabs(double crab_penalty, std::size_t validate)
{
  const trolley::Grid grid = trolley::loadMap(std::string(TROLLEY_MAPS_DIR) + "/narrow_space.yaml");
  const trolley::AssemblyParams a = test_planning::assembly(5);
  const PlannerParams p = deployedParams(crab_penalty);
  PlannerCore core(a, p);
  core.setMap(grid);
  std::vector<Pose2> starts{ { 2.5003696599081144, 2.1978169907537444, -0.0008500174024845819 } };
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int i = 0; i < 30; ++i)
    starts.push_back({ 2.5 + 0.02 * noise(rng), 2.2 + 0.02 * noise(rng), 0.0175 * noise(rng) });
  const ValidationOptions o = test_planning::validation(p, a);
  std::vector<double> out;
  for (const Pose2& s : starts)
  {
    const PlanResult r = core.plan(s, { 25.5, 2.2, 0.0 });
    EXPECT_EQ(r.code, PlanCode::SUCCEEDED) << r.message;
    if (r.code != PlanCode::SUCCEEDED)
      continue;
    if (out.size() < validate)  // the exact footprint check takes ~0.5 s a path
    {
      const ValidationReport v = validatePath(grid, a, r.path, o);
      EXPECT_TRUE(v.valid) << v.reason;
    }
    out.push_back(maxCrab(r.path));
  }
  return out;
}
}  // namespace

TEST(MapsValidator, NarrowSpacePlansDoNotCrabThroughTheBends)
{
  const double limit = 10.0 * M_PI / 180.0;
  const std::vector<double> crabs = narrowSpaceCrabs(PlannerParams().crab_penalty, 5);
  ASSERT_EQ(crabs.size(), 31u);
  for (std::size_t i = 0; i < crabs.size(); ++i)
    EXPECT_LT(crabs[i], limit) << "start " << i << " crabs " << crabs[i] * 180.0 / M_PI << " deg";
  // The old penalty (0.05) crabbed on most of these starts: the case still provokes it.
  const std::vector<double> old = narrowSpaceCrabs(0.05, 0);
  EXPECT_GT(old.front(), 25.0 * M_PI / 180.0);
  EXPECT_GT(std::count_if(old.begin(), old.end(), [&](double c) { return c > limit; }), 10);
}
