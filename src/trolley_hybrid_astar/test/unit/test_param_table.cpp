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
    { "xy_resolution", ParamValue::ofString("abc"), "'xy_resolution' must be a number, got string 'abc'" },
    { "xy_resolution", ParamValue::ofDouble(NAN), "'xy_resolution' must be > 0" },
    { "xy_resolution", ParamValue::ofBool(true), "'xy_resolution' must be a number, got bool true" },
    { "xy_resolution", ParamValue::other("a list"), "'xy_resolution' must be a number, got a list" },
    { "time_budget", ParamValue::ofDouble(-1.0), "'time_budget' must be > 0" },
    { "time_budget", ParamValue::ofDouble(NAN), "'time_budget'" },
    { "max_steer_deg", ParamValue::ofDouble(NAN), "'max_steer_deg'" },
    { "max_steer_deg", ParamValue::ofDouble(95.0), "'max_steer_deg' must be in (0, 80) deg, got 95" },
    { "heading_bins", ParamValue::ofDouble(24.5), "'heading_bins' must be an integer, got double 24.5" },
    { "heading_bins", ParamValue::ofInt(2), "'heading_bins' must be in [4, 360]" },
    { "steer_samples", ParamValue::ofString("3"), "'steer_samples' must be an integer" },
    { "smooth", ParamValue::ofInt(1), "'smooth' must be true or false, got int 1" },
    { "occupied_threshold", ParamValue::ofInt(101), "'occupied_threshold'" },
    { "heuristic_weight", ParamValue::ofDouble(0.5), "'heuristic_weight'" },
    { "position_tolerance", ParamValue::ofDouble(NAN), "'position_tolerance' must be > 0" },
    { "stop_speed", ParamValue::ofDouble(0.0), "'stop_speed' must be > 0" },
    { "state_timeout", ParamValue::ofString(".nan"), "'state_timeout' must be a number" },
    { "monitor_rate", ParamValue::ofDouble(-5.0), "'monitor_rate' must be > 0" },
    { "frame_id", ParamValue::ofInt(3), "'frame_id' must be a string" },
    { "frame_id", ParamValue::ofString(""), "'frame_id' must not be empty" },
    { "xy_resolutoin", ParamValue::ofDouble(0.25), "unknown planner parameter 'xy_resolutoin'" },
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
}
