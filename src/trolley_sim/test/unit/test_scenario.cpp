// Scenario files: parsing, error messages naming the field, the repository's scenarios.
#include <gtest/gtest.h>

#include "trolley_sim/scenario.h"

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
  EXPECT_NE(message("scenario: {map: m, start: {}, goal: {}, faults: [{type: boom}]}").find("boom"),
            std::string::npos);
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
  } expected[] = { { "tracking.yaml", 3 }, { "narrow_space.yaml", 5 }, { "populated_hall.yaml", 8 },
                   { "airport.yaml", 5 } };
  for (const auto& e : expected)
  {
    const Scenario s = loadScenario(dir + "/" + e.file);
    EXPECT_EQ(s.trolley_count, e.n) << e.file;
  }
  EXPECT_GE(loadScenario(dir + "/narrow_space.yaml").people.size(), 1u);
  EXPECT_GE(loadScenario(dir + "/populated_hall.yaml").people.size(), 1u);
}
