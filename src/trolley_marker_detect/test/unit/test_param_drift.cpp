/// The marker detector's parameter tables against cfg/MarkerDetect.cfg (the generated
/// MarkerDetectConfig's defaults) and config/marker.yaml (issue 18).
#include <gtest/gtest.h>
#include <trolley_marker_detect/MarkerDetectConfig.h>

#include "trolley_common/param_drift.h"
#include "trolley_common/reconfigure_table.h"
#include "trolley_marker_detect/marker_detector.h"

using namespace trolley_marker_detect;

TEST(ParamDrift, CfgDefaultsAreTheStructDefaults)
{
  const auto cfg = trolley::configDefaults<MarkerDetectConfig>();
  ASSERT_GT(cfg.size(), 10u);
  EXPECT_EQ(trolley::cfgDrift(cfg, { trolley::tableDefaults(markerParamTable()) }), "");
}

TEST(ParamDrift, EveryYamlKeyIsATableEntryWithAValidValue)
{
  const auto yaml = trolley::yamlValues(TROLLEY_CONFIG_DIR "/marker.yaml");
  ASSERT_GT(yaml.size(), 30u);
  EXPECT_EQ(trolley::yamlDrift(yaml, markerParamTable(), markerGeometryTable(), nodeSettingsTable()), "");
}

TEST(ParamDrift, DefaultsPassTheirChecks)
{
  EXPECT_NO_THROW(MarkerDetectorParams().validate());
  EXPECT_NO_THROW(nodeSettingsTable().check(NodeSettings()));
}
