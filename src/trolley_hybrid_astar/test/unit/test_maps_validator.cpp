// Regression on the workspace maps: every case of config/bench_cases.yaml is planned and the
// path confirmed by the independent validator (exact footprint, steer limits).
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include "trolley_hybrid_astar/path_validator.h"
#include "trolley_hybrid_astar/planner_core.h"
#include "trolley_map_server/map_loader.h"

using namespace trolley_hybrid_astar;

namespace
{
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
    out.push_back({ c["name"].as<std::string>(), c["map"].as<std::string>(), c["trolleys"].as<int>(),
                    { s.at(0), s.at(1), s.at(2) }, { g.at(0), g.at(1), g.at(2) } });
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
    trolley::AssemblyParams a;
    a.trolley_count = c.trolleys;
    PlannerParams p;
    p.time_budget = 5.0;
    p.curvature_blend = 1.0;  // the blended paths are valid on every map too (off in config/planner.yaml)
    PlannerCore core(a, p);
    core.setMap(grid);
    const PlanResult r = core.plan(c.start, c.goal);
    ASSERT_EQ(r.code, PlanCode::SUCCEEDED) << r.message;
    ValidationOptions o;
    o.max_steer = p.max_steer;
    o.min_clearance = 0.5 * a.safety_margin;
    const ValidationReport v = validatePath(grid, a, r.path, o);
    EXPECT_TRUE(v.valid) << v.reason;
    EXPECT_LE(v.max_steer_rad, p.max_steer + o.steer_tolerance);
    std::printf("%s: %.1f m, %d expansions, %.1f ms, clearance %.3f m, max steer %.1f deg, %s\n", c.name.c_str(),
                r.length_m, r.expansions, r.plan_ms, v.min_clearance_m, v.max_steer_rad * 180.0 / M_PI,
                r.message.c_str());
  }
}
