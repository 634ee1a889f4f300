/// The localization parameter tables against config/localization.yaml: every YAML key is an entry
/// of one of the tables, its value passes the entry's check and equals the struct default (the YAML
/// says that omitted keys keep the values written there); every entry is in the YAML (set or
/// commented out); the defaults validate and the template reads back.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "node_settings.h"
#include "trolley_common/param_drift.h"
#include "trolley_localization/localizer_params.h"

using trolley::localization::LocalizerParams;
using trolley::localization::localizerParamTable;
using trolley_localization::NodeSettings;
using trolley_localization::nodeSettingsTable;

namespace
{
const char* const kYaml = TROLLEY_CONFIG_DIR "/localization.yaml";

/// "" when every YAML value equals the struct default of its entry; else one line per drift.
std::string defaultDrift(const std::vector<std::pair<std::string, trolley::ParamValue>>& yaml)
{
  const auto core = trolley::tableDefaults(localizerParamTable());
  const auto node = trolley::tableDefaults(nodeSettingsTable());
  std::string out;
  for (const auto& [key, value] : yaml)
  {
    const auto& defs = core.count(key) ? core : node;
    if (!defs.count(key))
      continue;  // reported by yamlDrift
    trolley::ParamValue want = value;
    if (std::holds_alternative<int>(value) && std::holds_alternative<double>(defs.at(key)))
      want = static_cast<double>(std::get<int>(value));
    if (!(want == defs.at(key)))
      out += key + ": struct default " + trolley::yamlValue(defs.at(key)) + ", YAML " + trolley::yamlValue(value) +
             "\n";
  }
  return out;
}
}  // namespace

TEST(ParamDrift, EveryYamlKeyIsATableEntryWithAValidValue)
{
  const auto yaml = trolley::yamlValues(kYaml);
  ASSERT_GT(yaml.size(), 80u);
  EXPECT_EQ(trolley::yamlDrift(yaml, localizerParamTable(), nodeSettingsTable()), "");
}

TEST(ParamDrift, YamlValuesAreTheStructDefaults)
{
  EXPECT_EQ(defaultDrift(trolley::yamlValues(kYaml)), "");
  // the check itself
  EXPECT_EQ(defaultDrift({ { "filter/max_particles", 17 }, { "input", std::string("cloud") } }),
            "filter/max_particles: struct default " + trolley::yamlValue(LocalizerParams().filter.max_particles) +
                ", YAML 17\n");
}

TEST(ParamDrift, EveryEntryIsDocumentedInTheYaml)
{
  std::ifstream f(kYaml);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  const auto documented = [&](const std::string& key) {
    const std::string leaf = key.substr(key.rfind('/') + 1);
    return text.find(" " + leaf + ":") != std::string::npos || text.find("\n" + leaf + ":") != std::string::npos ||
           text.find("# " + leaf + ":") != std::string::npos;
  };
  for (const auto& e : localizerParamTable().entries())
    EXPECT_TRUE(documented(e.name)) << e.name;
  for (const auto& e : nodeSettingsTable().entries())
    EXPECT_TRUE(documented(e.name)) << e.name;
}

TEST(ParamDrift, DefaultsValidateAndTheTemplateReadsBack)
{
  EXPECT_NO_THROW(LocalizerParams().validate());
  NodeSettings s;
  EXPECT_NO_THROW(s.validate());
  LocalizerParams p;
  s.toCore(p);
  EXPECT_EQ(p.matcher.loss, trolley::localization::ScanMatcherParams().loss);  // matcher_loss's default is the core's
  const YAML::Node n = YAML::Load(localizerParamTable().yamlTemplate() + nodeSettingsTable().yamlTemplate());
  EXPECT_EQ(n["filter"]["max_particles"].as<int>(), p.filter.max_particles);
  EXPECT_DOUBLE_EQ(n["motion"]["alpha1"].as<double>(), p.filter.motion.alpha1);
  EXPECT_EQ(n["input"].as<std::string>(), "cloud");
}

TEST(ParamDrift, BadValuesNameTheKey)
{
  LocalizerParams p;
  try
  {
    localizerParamTable().set(p, "filter/kld_err", trolley::ParamValue(std::string("abc")));
    FAIL();
  }
  catch (const trolley::ParamError& e)
  {
    EXPECT_NE(std::string(e.what()).find("filter/kld_err"), std::string::npos);
  }
  EXPECT_THROW(localizerParamTable().set(p, "sensor/sigma_hit", trolley::ParamValue(0.0)), trolley::ParamError);
  EXPECT_THROW(localizerParamTable().set(p, "filter/min_particles", trolley::ParamValue(1.5)), trolley::ParamError);
  NodeSettings s;
  EXPECT_THROW(nodeSettingsTable().set(s, "matcher/loss", trolley::ParamValue(std::string("l2"))), trolley::ParamError);
  EXPECT_THROW(nodeSettingsTable().set(s, "input", trolley::ParamValue(std::string("nan"))), trolley::ParamError);
  s.scan_rings = { 1.5 };
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s.scan_rings = { 56.0, 60.0 };
  s.toCore(p);
  EXPECT_EQ(p.scan.rings, (std::vector<int>{ 56, 60 }));
}
