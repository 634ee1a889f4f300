/// The obstacle detector's parameter tables against cfg/Detector.cfg (the generated DetectorConfig's
/// defaults) and config/obstacles.yaml (issue 18).
#include <gtest/gtest.h>
#include <trolley_obstacle_detect/DetectorConfig.h>

#include "trolley_common/param_drift.h"
#include "trolley_common/reconfigure_table.h"
#include "trolley_obstacle_detect/detector.h"

using namespace trolley_obstacle_detect;

TEST(ParamDrift, CfgDefaultsAreTheStructDefaults)
{
  const auto cfg = trolley::configDefaults<DetectorConfig>();
  ASSERT_GT(cfg.size(), 15u);
  EXPECT_EQ(trolley::cfgDrift(
                cfg, { trolley::tableDefaults(detectorParamTable()), trolley::tableDefaults(nodeSettingsTable()) }),
            "");
}

TEST(ParamDrift, EveryYamlKeyIsATableEntryWithAValidValue)
{
  const auto yaml = trolley::yamlValues(TROLLEY_CONFIG_DIR "/obstacles.yaml");
  ASSERT_GT(yaml.size(), 30u);
  std::vector<std::pair<std::string, trolley::ParamValue>> top, tracker;
  for (const auto& kv : yaml)
    (kv.first.rfind("tracker/", 0) == 0 ? tracker : top).push_back(kv);
  EXPECT_EQ(trolley::yamlDrift(top, detectorParamTable(), nodeSettingsTable()), "");
  EXPECT_EQ(
      trolley::yamlDrift(trolley::yamlValues(TROLLEY_CONFIG_DIR "/obstacles.yaml", "tracker"), trackerParamTable()),
      "");
  EXPECT_EQ(tracker.size(), trackerParamTable().entries().size());
}

TEST(ParamDrift, DefaultsPassTheirChecks)
{
  EXPECT_NO_THROW(DetectorParams().validate());
  EXPECT_NO_THROW(TrackerParams().validate());
  EXPECT_NO_THROW(nodeSettingsTable().check(NodeSettings()));
}
