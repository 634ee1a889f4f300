/// The EKF's parameter tables against config/ekf.yaml (issue 18): every YAML key is a table entry and
/// its value passes the entry's check; the tables' YAML templates read back. No .cfg here.
#include <gtest/gtest.h>

#include "trolley_common/param_drift.h"
#include "trolley_ekf/async_filter.h"
#include "trolley_ekf/node_settings.h"

using trolley_ekf::ekfParamTable;
using trolley_ekf::nodeSettingsTable;

TEST(ParamDrift, EveryYamlKeyIsATableEntryWithAValidValue)
{
  const auto yaml = trolley::yamlValues(TROLLEY_CONFIG_DIR "/ekf.yaml");
  ASSERT_GT(yaml.size(), 30u);
  EXPECT_EQ(trolley::yamlDrift(yaml, ekfParamTable(), nodeSettingsTable()), "");
}

TEST(ParamDrift, DefaultsPassTheirOwnChecksAndTheTemplateReadsBack)
{
  EXPECT_NO_THROW(trolley_ekf::EkfParams().validate());
  EXPECT_NO_THROW(trolley_ekf::NodeSettings().validate());
  const std::string y = ekfParamTable().yamlTemplate() + nodeSettingsTable().yamlTemplate();
  const YAML::Node n = YAML::Load(y);
  EXPECT_DOUBLE_EQ(n["process_noise"]["linear_per_speed2"].as<double>(), 4e-3);
  EXPECT_EQ(n["map_frame"].as<std::string>(), "map");
  EXPECT_NE(y.find("# output rate of /trolley/state and tf on ROS time [Hz] (> 0)\nrate: 50.0\n"), std::string::npos)
      << y;
}
