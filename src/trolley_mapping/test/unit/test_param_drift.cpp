/// The mapping parameter table against config/mapping.yaml: every YAML key is a table entry, its
/// value passes the entry's check and equals the struct default (the file documents the defaults);
/// every table entry is in the file; loadMappingYaml names a bad key.
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "trolley_common/param_drift.h"
#include "trolley_mapping/yaml_params.h"

using namespace trolley_mapping;

TEST(ParamDrift, EveryYamlKeyIsATableEntryWithItsDefault)
{
  const auto yaml = trolley::yamlValues(TROLLEY_CONFIG_DIR "/mapping.yaml");
  ASSERT_GT(yaml.size(), 60u);
  EXPECT_EQ(trolley::yamlDrift(yaml, mappingParamTable()), "");
  const auto defaults = trolley::tableDefaults(mappingParamTable());
  std::vector<std::pair<std::string, trolley::ParamValue>> in_yaml(yaml.begin(), yaml.end());
  // cfgDrift: each YAML value equals the struct default of its key (type and value).
  EXPECT_EQ(trolley::cfgDrift(in_yaml, { defaults }), "");
  for (const auto& e : mappingParamTable().entries())
  {
    bool found = false;
    for (const auto& kv : yaml)
      found = found || kv.first == e.name;
    EXPECT_TRUE(found) << e.name << " is not documented in config/mapping.yaml";
  }
  EXPECT_NO_THROW(MappingConfig().mapper.validate());
}

TEST(ParamDrift, ABadKeyOrValueNamesTheKey)
{
  const std::string path = "/tmp/trolley_mapping_test_param_drift.yaml";
  const auto load = [&](const std::string& text) {
    std::ofstream(path) << text;
    MapperParams p;
    ScanInputParams in;
    return loadMappingYaml(path, p, in);
  };
  EXPECT_EQ(load("resolution: 0.1\nloop: {min_score: 0.6}\nscan: {columns: 2048}\n"), 3);
  const auto message = [&](const std::string& text) {
    try
    {
      load(text);
    }
    catch (const std::exception& e)
    {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("resolution: 0.5\n").find("'resolution'"), std::string::npos) << message("resolution: 0.5\n");
  EXPECT_NE(message("loop: {min_score: abc}\n").find("'loop/min_score'"), std::string::npos);
  EXPECT_NE(message("scan: {columns: 2.5}\n").find("'scan/columns'"), std::string::npos);
  EXPECT_NE(message("loop: {min_scroe: 0.5}\n").find("'loop/min_scroe' is not a mapping parameter"), std::string::npos);
  std::remove(path.c_str());
}
