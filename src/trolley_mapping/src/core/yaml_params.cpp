#include "trolley_mapping/yaml_params.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace trolley_mapping
{
namespace
{
YAML::Node lookup(const YAML::Node& root, const std::string& key)
{
  YAML::Node n;
  n.reset(root);  // (operator= would assign through the node: yaml-cpp's aliasing)
  std::stringstream ss(key);
  std::string part;
  while (std::getline(ss, part, '/'))
  {
    if (!n.IsMap())
      return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node child = n[part];
    if (!child)
      return YAML::Node(YAML::NodeType::Undefined);
    n.reset(child);
  }
  return n;
}
}  // namespace

int loadMappingYaml(const std::string& path, MapperParams& p, ScanInputParams& in)
{
  YAML::Node root;
  try
  {
    root = YAML::LoadFile(path);
  }
  catch (const std::exception& e)
  {
    throw std::runtime_error(path + ": " + e.what());
  }
  if (root.IsMap() && root["mapping"])
    root.reset(root["mapping"]);
  int n = 0;
  const auto fail = [&](const std::string& key, const char* type) {
    throw std::runtime_error(path + ": key '" + key + "' must be " + type);
  };
  visitMappingParams(p, in, [&](const std::string& key, auto& field) {
    const YAML::Node v = lookup(root, key);
    if (!v)
      return;
    using T = std::decay_t<decltype(field)>;
    try
    {
      field = v.as<T>();
    }
    catch (const std::exception&)
    {
      fail(key, std::is_same<T, bool>::value ? "true or false" : (std::is_same<T, int>::value ? "an integer" : "a number"));
    }
    if constexpr (std::is_same<T, double>::value)
      if (!std::isfinite(field))
        fail(key, "finite");
    ++n;
  });
  return n;
}

}  // namespace trolley_mapping
