// Unit tests of the planner nodelet's parameter table: the keys are config/planner.yaml's, the
// shipped file loads, and every bad value (wrong type, NaN, out of range, unknown key) is an error
// naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>
#include <yaml-cpp/yaml.h>

#include "test_planning.h"
#include "trolley_hybrid_astar/param_table.h"

using namespace trolley_hybrid_astar;
using test_planning::contains;

namespace
{
/// Throws what setPlannerParam + validate throw for `key: value`, or returns "".
std::string error(const std::string& key, const ParamValue& value)
{
  PlannerConfig c;
  try
  {
    setPlannerParam(c, key, value);
    c.validate();
  }
  catch (const std::invalid_argument& e)
  {
    return e.what();
  }
  return "";
}

ParamValue fromYaml(const YAML::Node& n)
{
  const std::string s = n.Scalar();
  if (s == "true" || s == "false")
    return ParamValue::ofBool(s == "true");
  int i;
  if (YAML::convert<int>::decode(n, i) && s.find_first_of(".eE") == std::string::npos)
    return ParamValue::ofInt(i);
  double d;
  if (YAML::convert<double>::decode(n, d))
    return ParamValue::ofDouble(d);
  return ParamValue::ofString(s);
}
}  // namespace

TEST(ParamTable, KeysAreThoseOfPlannerYamlAndItLoads)
{
  const YAML::Node yaml = YAML::LoadFile(TROLLEY_PLANNER_YAML);
  std::set<std::string> file_keys;
  PlannerConfig config;
  for (const auto& kv : yaml)
  {
    const std::string key = kv.first.as<std::string>();
    if (key == "replanning")
      continue;  // its own table (replan.h), checked in test_replan
    file_keys.insert(key);
    EXPECT_NO_THROW(setPlannerParam(config, key, fromYaml(kv.second))) << key;
  }
  const std::vector<std::string> keys = plannerParamKeys();
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()), file_keys);
  EXPECT_EQ(keys.size(), file_keys.size()) << "a key twice in the table";
  EXPECT_NO_THROW(config.validate());
  EXPECT_NEAR(config.planner.max_steer, 35.0 * M_PI / 180.0, 1e-12);  // degrees converted once
  EXPECT_EQ(config.server.frame_id, "map");
}

TEST(ParamTable, BadValuesNameTheKey)
{
  const struct
  {
    const char* key;
    ParamValue value;
    const char* part;
  } cases[] = {
    { "xy_resolution", ParamValue::ofString("abc"),
      "parameter 'xy_resolution': must be a number, got 'abc' (a string)" },
    { "xy_resolution", ParamValue::ofDouble(NAN), "parameter 'xy_resolution': must be a finite number, got nan" },
    { "xy_resolution", ParamValue::ofDouble(0.0), "parameter 'xy_resolution': must be > 0, got 0 (a double)" },
    { "xy_resolution", ParamValue::ofBool(true), "parameter 'xy_resolution': must be a number, got true (a boolean)" },
    { "xy_resolution", ParamValue::other("a list"), "parameter 'xy_resolution': must be a number, got a list" },
    { "time_budget", ParamValue::ofDouble(-1.0), "parameter 'time_budget': must be > 0, got -1" },
    { "time_budget", ParamValue::ofDouble(NAN), "parameter 'time_budget': must be a finite number" },
    { "max_steer_deg", ParamValue::ofDouble(NAN), "parameter 'max_steer_deg': must be a finite number" },
    { "max_steer_deg", ParamValue::ofDouble(95.0), "parameter 'max_steer_deg': must be in (0, 80), got 95 (a double)" },
    { "heading_bins", ParamValue::ofDouble(24.5), "parameter 'heading_bins': must be an integer, got 24.5 (a double)" },
    { "heading_bins", ParamValue::ofInt(2), "parameter 'heading_bins': must be in [4, 360], got 2 (an integer)" },
    { "steer_samples", ParamValue::ofString("3"), "parameter 'steer_samples': must be an integer" },
    { "steer_samples", ParamValue::ofInt(4), "parameter 'steer_samples': must be odd" },
    { "smooth", ParamValue::ofInt(1), "parameter 'smooth': must be true or false, got 1 (an integer)" },
    { "occupied_threshold", ParamValue::ofInt(101), "parameter 'occupied_threshold': must be in [1, 100]" },
    { "heuristic_weight", ParamValue::ofDouble(0.5), "parameter 'heuristic_weight': must be in [1, 5]" },
    { "reverse_penalty", ParamValue::ofDouble(0.5), "parameter 'reverse_penalty': must be >= 1" },
    { "position_tolerance", ParamValue::ofDouble(NAN), "parameter 'position_tolerance': must be a finite number" },
    { "stop_speed", ParamValue::ofDouble(0.0), "parameter 'stop_speed': must be > 0" },
    { "state_timeout", ParamValue::ofString(".nan"), "parameter 'state_timeout': must be a number" },
    { "monitor_rate", ParamValue::ofDouble(-5.0), "parameter 'monitor_rate': must be > 0" },
    { "frame_id", ParamValue::ofInt(3), "parameter 'frame_id': must be a string, got 3 (an integer)" },
    { "frame_id", ParamValue::ofString(""), "parameter 'frame_id': must not be empty" },
    { "xy_resolutoin", ParamValue::ofDouble(0.25), "parameter 'xy_resolutoin': is not a planner parameter" },
  };
  for (const auto& c : cases)
  {
    const std::string e = error(c.key, c.value);
    EXPECT_TRUE(contains(e, c.part)) << c.key << " = " << c.value.describe() << ": '" << e << "'";
  }
  // Numbers: an int is a fine double; good values pass.
  EXPECT_EQ(error("time_budget", ParamValue::ofInt(2)), "");
  EXPECT_EQ(error("max_steer_deg", ParamValue::ofInt(30)), "");
  EXPECT_EQ(error("smooth", ParamValue::ofBool(false)), "");
  PlannerConfig c;
  setPlannerParam(c, "time_budget", ParamValue::ofInt(2));
  EXPECT_DOUBLE_EQ(c.planner.time_budget, 2.0);
  // A rejected value leaves the config unchanged.
  EXPECT_THROW(setPlannerParam(c, "time_budget", ParamValue::ofDouble(-1.0)), trolley::ParamError);
  EXPECT_DOUBLE_EQ(c.planner.time_budget, 2.0);
}

TEST(ParamTable, FullNameAndStructChecksUseTheTable)
{
  // The nodelet passes trolley::paramName(pnh, key): the project-wide "parameter 'key' (/ns/key): ...".
  PlannerConfig c;
  try
  {
    setPlannerParam(c, "xy_resolution", ParamValue::ofDouble(-1.0),
                    "parameter 'xy_resolution' (/planner/xy_resolution)");
    FAIL();
  }
  catch (const trolley::ParamError& e)
  {
    EXPECT_EQ(std::string(e.what()),
              "parameter 'xy_resolution' (/planner/xy_resolution): must be > 0, got -1 (a double)");
  }
  // PlannerParams::validate() is the table's check, in the YAML unit (degrees).
  PlannerParams p;
  p.max_steer = 85.0 * M_PI / 180.0;
  try
  {
    p.validate();
    FAIL();
  }
  catch (const trolley::ParamError& e)
  {
    EXPECT_TRUE(contains(e.what(), "parameter 'max_steer_deg': must be in (0, 80), got 85")) << e.what();
  }
  // Every key is documented with its unit in the template.
  const std::string yaml = plannerConfigTable().yamlTemplate();
  for (const std::string& key : plannerParamKeys())
    EXPECT_TRUE(contains(yaml, key + ": ")) << key;
  EXPECT_TRUE(contains(yaml, "max_steer_deg: 39.99")) << "degrees (0.6981 rad)";
}
