#include "trolley_mapping/yaml_params.h"

#include <stdexcept>

#include "trolley_common/param_drift.h"

namespace trolley_mapping
{

int loadMappingYaml(const std::string& path, MapperParams& p, ScanInputParams& in)
{
  std::vector<std::pair<std::string, trolley::ParamValue>> values;
  try
  {
    const YAML::Node root = YAML::LoadFile(path);
    values = trolley::yamlValues(path, root.IsMap() && root["mapping"] ? "mapping" : "");
  }
  catch (const YAML::Exception& e)
  {
    throw std::runtime_error(path + ": " + e.what());
  }
  MappingConfig cfg{ p, in };
  const auto& table = mappingParamTable();
  for (const auto& [key, value] : values)
  {
    if (!table.find(key))
      throw std::runtime_error(path + ": key '" + key +
                               "' is not a mapping parameter (config/mapping.yaml lists them)");
    try
    {
      table.set(cfg, key, value, "'" + key + "'");
    }
    catch (const std::exception& e)
    {
      throw std::runtime_error(path + ": key " + e.what());
    }
  }
  p = cfg.mapper;
  in = cfg.scan;
  return static_cast<int>(values.size());
}

}  // namespace trolley_mapping
