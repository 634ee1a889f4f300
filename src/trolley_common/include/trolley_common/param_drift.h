#ifndef TROLLEY_COMMON_PARAM_DRIFT_H
#define TROLLEY_COMMON_PARAM_DRIFT_H

/// @file param_drift.h
/// For the per-package drift gtests (test_param_drift): the struct defaults (the tables), the
/// `.cfg` defaults and `config/*.yaml` must agree. No ROS; needs yaml-cpp (a test dependency).
/// @code
///   // every key of config/ekf.yaml is an entry of one of the node's tables, with a valid value:
///   for (const auto& [key, value] : trolley::yamlValues(CONFIG_DIR "/ekf.yaml"))
///     EXPECT_TRUE(trolley::acceptedByOne(key, value, tables...)) << key;
///   // every .cfg key is a table entry whose struct default equals the .cfg default:
///   EXPECT_EQ(trolley::cfgDrift(NmpcConfig-defaults, {defaultsOf(table)...}), "");
/// @endcode

#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <functional>
#include <limits>
#include <type_traits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "trolley_common/param_table.h"

namespace trolley
{

/// A scalar of a YAML file as rosparam (YAML 1.1) would type it: true/false, an integer, a
/// double (with a '.', an exponent, .nan/.inf), else a string. Lists of numbers -> vector<double>.
inline ParamValue yamlToParamValue(const YAML::Node& n)
{
  if (n.IsSequence())
  {
    std::vector<double> out;
    for (const auto& e : n)
      out.push_back(e.as<double>());
    return out;
  }
  const std::string s = n.Scalar();
  if (n.Tag() != "!")  // unquoted
  {
    if (s == "true" || s == "True" || s == "false" || s == "False")
      return s[0] == 't' || s[0] == 'T';
    char* end = nullptr;
    const long i = std::strtol(s.c_str(), &end, 10);
    if (!s.empty() && *end == '\0')
      return static_cast<int>(i);
    if (s == ".nan" || s == ".NaN" || s == ".NAN")
      return std::numeric_limits<double>::quiet_NaN();
    if (s == ".inf" || s == "+.inf" || s == ".Inf")
      return std::numeric_limits<double>::infinity();
    if (s == "-.inf" || s == "-.Inf")
      return -std::numeric_limits<double>::infinity();
    const double d = std::strtod(s.c_str(), &end);
    if (!s.empty() && *end == '\0')
      return d;
  }
  return s;
}

/// Every leaf of a YAML file (nested mappings joined with '/'), in file order, with its value.
/// `under`: only the mapping at that key ("" = the whole file).
inline std::vector<std::pair<std::string, ParamValue>> yamlValues(const std::string& file,
                                                                  const std::string& under = "")
{
  std::vector<std::pair<std::string, ParamValue>> out;
  YAML::Node root = YAML::LoadFile(file);
  if (!under.empty())
    root = root[under];
  const std::function<void(const YAML::Node&, const std::string&)> walk = [&](const YAML::Node& n,
                                                                              const std::string& prefix) {
    for (const auto& kv : n)
    {
      const std::string key = prefix + kv.first.as<std::string>();
      if (kv.second.IsMap())
        walk(kv.second, key + "/");
      else
        out.emplace_back(key, yamlToParamValue(kv.second));
    }
  };
  if (root && root.IsMap())
    walk(root, "");
  return out;
}

/// A table's defaults by key (the struct's member initialisers, through the table).
template <class S>
std::map<std::string, ParamValue> tableDefaults(const ParamTable<S>& t, const S& defaults = S{})
{
  std::map<std::string, ParamValue> out;
  for (const auto& e : t.entries())
    out[e.name] = e.get(defaults);
  return out;
}

/// "" when every `.cfg` key (with its default, configDefaults<Config>()) is in one of the tables'
/// defaults with the same type and value; else one line per drift:
/// "w_turn: struct default 0, .cfg default 20", "foo: in the .cfg but in no table".
inline std::string cfgDrift(const std::vector<std::pair<std::string, ParamValue>>& cfg,
                            const std::vector<std::map<std::string, ParamValue>>& tables)
{
  std::string out;
  for (const auto& [key, cfg_value] : cfg)
  {
    const ParamValue* def = nullptr;
    for (const auto& t : tables)
      if (t.count(key))
        def = &t.at(key);
    if (!def)
    {
      out += key + ": in the .cfg but in no table\n";
      continue;
    }
    ParamValue want = cfg_value;
    if (std::holds_alternative<int>(cfg_value) && std::holds_alternative<double>(*def))
      want = static_cast<double>(std::get<int>(cfg_value));
    if (want.index() != def->index())
      out += key + ": struct type " + describeValue(*def) + ", .cfg type " + describeValue(cfg_value) + "\n";
    else if (!(want == *def))
      out += key + ": struct default " + yamlValue(*def) + ", .cfg default " + yamlValue(cfg_value) + "\n";
  }
  return out;
}

/// "" when every key of `yaml` (yamlValues()) is an entry of one of `tables` and its value passes that
/// entry's check; else one line per problem: "foo: in the YAML but in no table",
/// "/rate: must be > 0, got 0 (an integer)".
template <class... S>
std::string yamlDrift(const std::vector<std::pair<std::string, ParamValue>>& yaml, const ParamTable<S>&... tables)
{
  std::string out;
  for (const auto& [key, value] : yaml)
  {
    bool found = false;
    const auto tryOne = [&, &key = key, &value = value](const auto& table) {
      using T = typename std::decay_t<decltype(table)>::Struct;
      if (found || !table.find(key))
        return;
      found = true;
      try
      {
        T s{};
        table.set(s, key, value);
      }
      catch (const ParamError& e)
      {
        out += std::string(e.what()) + "\n";
      }
    };
    (tryOne(tables), ...);
    if (!found)
      out += key + ": in the YAML but in no table\n";
  }
  return out;
}

}  // namespace trolley

#endif  // TROLLEY_COMMON_PARAM_DRIFT_H
