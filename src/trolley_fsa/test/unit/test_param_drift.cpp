/// The behavior selector's parameter tables against cfg/Fsa.cfg (the generated FsaConfig's defaults)
/// and config/fsa.yaml (issue 18): the three agree on every key and default.
#include <gtest/gtest.h>
#include <trolley_fsa/FsaConfig.h>

#include <cmath>
#include <variant>

#include "trolley_common/param_drift.h"
#include "trolley_common/reconfigure_table.h"
#include "trolley_fsa/behavior_selector.h"

using namespace trolley_fsa;

TEST(ParamDrift, CfgDefaultsAreTheStructDefaults)
{
  const auto cfg = trolley::configDefaults<FsaConfig>();
  ASSERT_GT(cfg.size(), 30u);
  EXPECT_EQ(trolley::cfgDrift(cfg, { trolley::tableDefaults(selectorParamTable()) }), "");
  // Every selector parameter is live-tunable: the .cfg has them all.
  EXPECT_EQ(cfg.size(), selectorParamTable().entries().size());
}

TEST(ParamDrift, EveryYamlKeyIsATableEntryWithAValidValue)
{
  const auto yaml = trolley::yamlValues(TROLLEY_CONFIG_DIR "/fsa.yaml");
  ASSERT_GT(yaml.size(), 30u);
  EXPECT_EQ(trolley::yamlDrift(yaml, selectorParamTable(), nodeSettingsTable()), "");
  EXPECT_EQ(yaml.size(), selectorParamTable().entries().size() + nodeSettingsTable().entries().size());
}

TEST(ParamDrift, YamlValuesAreTheStructDefaults)
{
  auto defaults = trolley::tableDefaults(selectorParamTable());
  for (const auto& kv : trolley::tableDefaults(nodeSettingsTable()))
    defaults.insert(kv);
  auto number = [](const trolley::ParamValue& v, double& out) {
    if (const double* d = std::get_if<double>(&v))
      out = *d;
    else if (const int* i = std::get_if<int>(&v))
      out = *i;
    else
      return false;
    return true;
  };
  for (const auto& [key, value] : trolley::yamlValues(TROLLEY_CONFIG_DIR "/fsa.yaml"))
  {
    const auto it = defaults.find(key);
    ASSERT_NE(it, defaults.end()) << key;
    double a = 0.0, b = 0.0;
    if (number(value, a) && number(it->second, b))
      EXPECT_NEAR(a, b, 1e-12 * std::max(1.0, std::fabs(b))) << key;
    else
      EXPECT_TRUE(value == it->second) << key;
  }
}

TEST(ParamDrift, DefaultsPassTheirChecks)
{
  EXPECT_NO_THROW(SelectorParams().validate());
  EXPECT_NO_THROW(nodeSettingsTable().check(NodeSettings()));
}
