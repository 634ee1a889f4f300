/// The NMPC's parameter tables against cfg/Nmpc.cfg (the generated NmpcConfig's defaults) and
/// config/nmpc.yaml (issue 18): no drift between the struct defaults and the .cfg, every .cfg key and
/// every YAML key is a table entry, every YAML value passes its entry's check.
#include <gtest/gtest.h>
#include <trolley_nmpc/NmpcConfig.h>

#include "trolley_common/param_drift.h"
#include "trolley_common/reconfigure_table.h"
#include "trolley_nmpc/nmpc_param_table.h"

using namespace trolley_nmpc;

TEST(ParamDrift, CfgDefaultsAreTheStructDefaults)
{
  const auto cfg = trolley::configDefaults<NmpcConfig>();
  ASSERT_GT(cfg.size(), 30u);
  EXPECT_EQ(trolley::cfgDrift(cfg, { trolley::tableDefaults(nmpcParamTable()) }), "");
}

TEST(ParamDrift, EveryYamlKeyIsATableEntryWithAValidValue)
{
  const auto yaml = trolley::yamlValues(TROLLEY_CONFIG_DIR "/nmpc.yaml");
  ASSERT_GT(yaml.size(), 50u);
  EXPECT_EQ(trolley::yamlDrift(yaml, nmpcParamTable(), nodeSettingsTable()), "");
}

TEST(ParamDrift, DriftIsDetected)
{
  // The check itself: a .cfg default that differs, and a key in no table, are reported.
  const std::vector<std::pair<std::string, trolley::ParamValue>> cfg = { { "w_turn", 20.0 }, { "nope", 1 } };
  EXPECT_EQ(trolley::cfgDrift(cfg, { trolley::tableDefaults(nmpcParamTable()) }),
            "w_turn: struct default 0.0, .cfg default 20.0\nnope: in the .cfg but in no table\n");
  EXPECT_EQ(trolley::yamlDrift({ { "w_trun", 20.0 }, { "horizon", 1 } }, nmpcParamTable()),
            "w_trun: in the YAML but in no table\nhorizon: must be in [2, 200], got 1 (an integer)\n");
}

TEST(ParamDrift, ReconfigureAppliesThroughTheTableAndReportsARefusedKey)
{
  NmpcParams p;
  NmpcConfig c = NmpcConfig::__getDefault__();
  c.w_turn = 20.0;
  c.v_max_leader = -1.0;  // out of the table's bounds (the .cfg range would clamp it; this checks the table)
  const auto r = trolley::applyReconfigure(nmpcParamTable(), c, p, [](const NmpcParams& q) { q.validate(); });
  EXPECT_EQ(r.applied, std::vector<std::string>{ "w_turn" });
  ASSERT_EQ(r.rejected.size(), 1u);
  EXPECT_EQ(r.rejected[0].key, "v_max_leader");
  EXPECT_DOUBLE_EQ(c.v_max_leader, 0.6);
  EXPECT_DOUBLE_EQ(p.w_turn, 20.0);
  EXPECT_DOUBLE_EQ(p.v_max_leader, 0.6);
}
