// Scenario files: parsing, error messages naming the field, the repository's scenarios.
#include <gtest/gtest.h>

#include <cmath>

#include "trolley_map_server/map_loader.h"
#include "trolley_sim/scenario.h"
#include "trolley_sim/sim_params.h"
#include "trolley_sim/world.h"

using namespace trolley_sim;

TEST(Scenario, ParsesAllFields)
{
  const Scenario s = parseScenario(R"(
scenario:
  name: t
  map: tracking_area.yaml
  trolley_count: 5
  seed: 42
  start: {x: 1, y: 2, yaw: 0.5}
  goal: {x: 3, y: 4, yaw: -0.5}
  speed_limits: {leader_v_max: 0.5, follower_v_max: 0.58}
  people:
    - {count: 2, speed: 1.1, route: [[0, 0], [5, 0]], spacing: 1.5}
  faults:
    - {type: localization_jump, robot: follower, time: 3, duration: 2, dx: 0.5}
)");
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.trolley_count, 5);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_DOUBLE_EQ(s.start.yaw, 0.5);
  EXPECT_DOUBLE_EQ(s.goal.x, 3.0);
  EXPECT_DOUBLE_EQ(s.limits.follower_v_max, 0.58);
  ASSERT_EQ(s.people.size(), 1u);
  EXPECT_EQ(s.people[0].route.size(), 2u);
  ASSERT_EQ(s.faults.size(), 1u);
  EXPECT_EQ(s.faults[0].robot, "follower");
  EXPECT_DOUBLE_EQ(s.faults[0].dx, 0.5);
}

TEST(Scenario, ErrorsNameTheField)
{
  auto message = [](const std::string& text) -> std::string {
    try
    {
      parseScenario(text, "x.yaml");
    }
    catch (const ScenarioError& e)
    {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(message("scenario: {map: m.yaml, goal: {x: 0}}").find("'start'"), std::string::npos);
  EXPECT_NE(message("scenario: {start: {x: 0}, goal: {x: 0}}").find("'map'"), std::string::npos);
  EXPECT_NE(message("scenario: {map: m, start: {x: a}, goal: {x: 0}}").find("'x'"), std::string::npos);
  EXPECT_NE(message("scenario: {map: m, start: {}, goal: {}, people: [{count: 1, route: [[0, 0]]}]}").find("route"),
            std::string::npos);
  EXPECT_NE(message("scenario: {map: m, start: {}, goal: {}, faults: [{type: boom}]}").find("boom"), std::string::npos);
  EXPECT_NE(message("nothing: 1").find("x.yaml"), std::string::npos);
  EXPECT_THROW(loadScenario("/nonexistent/file.yaml"), ScenarioError);
}

TEST(Scenario, RepositoryScenariosLoad)
{
  const std::string dir = TROLLEY_SIM_SCENARIO_DIR;
  const struct
  {
    const char* file;
    int n;
  } expected[] = {
    { "tracking.yaml", 3 }, { "narrow_space.yaml", 5 }, { "populated_hall.yaml", 8 }, { "airport.yaml", 5 }
  };
  for (const auto& e : expected)
  {
    const Scenario s = loadScenario(dir + "/" + e.file);
    EXPECT_EQ(s.trolley_count, e.n) << e.file;
  }
  EXPECT_GE(loadScenario(dir + "/narrow_space.yaml").people.size(), 1u);
  EXPECT_GE(loadScenario(dir + "/populated_hall.yaml").people.size(), 1u);
}

// The repository's scenarios against their maps: people's routes keep clear of the walls, the
// start and goal are free, and in the narrow space every pedestrian crosses the assembly's way.
TEST(Scenario, RoutesLieInFreeSpaceOfTheirMaps)
{
  const std::string dir = TROLLEY_SIM_SCENARIO_DIR;
  const double radius = trolley_sim::PeopleParams().radius;
  for (const char* file :
       { "tracking.yaml", "narrow_space.yaml", "populated_hall.yaml", "airport.yaml", "populated_hall_crowd.yaml",
         "blocked_aisle.yaml", "blocked_aisle_removed.yaml", "blocked_narrow.yaml", "dead_end.yaml" })
  {
    const Scenario s = loadScenario(dir + "/" + file);
    const trolley::Grid grid = trolley::loadMap(std::string(TROLLEY_SIM_MAPS_DIR) + "/" + s.map);
    const World world(grid, 2.0);
    EXPECT_FALSE(world.discHitsWall({ s.start.x, s.start.y }, 0.3)) << file << ": start";
    EXPECT_FALSE(world.discHitsWall({ s.goal.x, s.goal.y }, 0.3)) << file << ": goal";
    for (std::size_t g = 0; g < s.people.size(); ++g)
    {
      const auto& r = s.people[g].route;
      for (std::size_t i = 0; i < r.size(); ++i)
      {
        const Vec2 a = r[i], b = r[(i + 1) % r.size()];
        for (int k = 0; k <= 50; ++k)
        {
          const Vec2 p{ a.x + (b.x - a.x) * k / 50.0, a.y + (b.y - a.y) * k / 50.0 };
          ASSERT_FALSE(world.discHitsWall(p, radius))
              << file << ": people[" << g << "] route passes a wall at (" << p.x << ", " << p.y << ")";
        }
      }
    }
  }
  const Scenario narrow = loadScenario(dir + "/narrow_space.yaml");
  ASSERT_GE(narrow.people.size(), 3u);
  for (const PersonGroup& g : narrow.people)
  {
    bool crosses = false;
    for (std::size_t i = 0; i < g.route.size(); ++i)
    {
      const Vec2 a = g.route[i], b = g.route[(i + 1) % g.route.size()];
      if ((a.y - narrow.start.y) * (b.y - narrow.start.y) < 0.0)
      {
        const double x = a.x + (b.x - a.x) * (narrow.start.y - a.y) / (b.y - a.y);
        crosses |= x > narrow.start.x && x < narrow.goal.x;
      }
    }
    EXPECT_TRUE(crosses);
  }
}

// Issue 19's scenarios: 20 people in the crowd; the carts stand on the assembly's straight way (start ->
// goal at constant y) or fill narrow_space's first gap, on free ground at their centre, placed after the start and (removed variant)
// taken away 20 s later; the dead end's start faces the closed end with no room to turn.
TEST(Scenario, Issue19ScenariosAreWhatTheySay)
{
  const std::string dir = TROLLEY_SIM_SCENARIO_DIR;
  int people = 0;
  for (const PersonGroup& g : loadScenario(dir + "/populated_hall_crowd.yaml").people)
    people += g.count;
  EXPECT_EQ(people, 20);
  for (const char* file : { "blocked_aisle.yaml", "blocked_aisle_removed.yaml", "blocked_narrow.yaml" })
  {
    const Scenario s = loadScenario(dir + "/" + file);
    ASSERT_EQ(s.objects.size(), 1u) << file;
    const SceneObject& o = s.objects[0];
    const World world(trolley::loadMap(std::string(TROLLEY_SIM_MAPS_DIR) + "/" + s.map), 2.0);
    EXPECT_FALSE(world.wallAt(o.pose.x, o.pose.y)) << file;
    if (s.map == "narrow_space.yaml")
    {
      // fills the gap: the obstacle just below it, the north wall just above it
      EXPECT_TRUE(world.wallAt(o.pose.x, o.pose.y - 0.5 * o.width - 0.1)) << file;
      EXPECT_TRUE(world.wallAt(o.pose.x, o.pose.y + 0.5 * o.width + 0.1)) << file;
    }
    else
    {
      EXPECT_DOUBLE_EQ(s.start.y, s.goal.y) << file;
      EXPECT_LE(std::fabs(o.pose.y - s.start.y), 0.5 * o.width) << file << ": the cart is not on the way";
    }
    EXPECT_GT(o.pose.x, s.start.x) << file;
    EXPECT_LT(o.pose.x, s.goal.x) << file;
    EXPECT_GT(o.appear_time, 2.0) << file << ": placed once the transport has started";
  }
  EXPECT_LT(loadScenario(dir + "/blocked_aisle.yaml").objects[0].remove_time, 0.0);
  const SceneObject removed = loadScenario(dir + "/blocked_aisle_removed.yaml").objects[0];
  EXPECT_NEAR(removed.remove_time - removed.appear_time, 20.0, 1e-9);
  const Scenario d = loadScenario(dir + "/dead_end.yaml");
  const World world(trolley::loadMap(std::string(TROLLEY_SIM_MAPS_DIR) + "/" + d.map), 2.0);
  EXPECT_TRUE(world.wallAt(d.start.x + 2.0, d.start.y)) << "a wall 2 m ahead of the start";
  EXPECT_TRUE(world.wallAt(d.start.x, d.start.y + 1.05)) << "corridor narrower than 2.1 m";
  EXPECT_TRUE(world.wallAt(d.start.x, d.start.y - 1.05));
  EXPECT_LT(d.goal.x, d.start.x - 5.0) << "the goal lies behind";
}
