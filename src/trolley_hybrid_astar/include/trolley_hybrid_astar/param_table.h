#ifndef TROLLEY_HYBRID_ASTAR_PARAM_TABLE_H
#define TROLLEY_HYBRID_ASTAR_PARAM_TABLE_H

/// @file param_table.h
/// The planner nodelet's parameters as trolley::ParamTable tables (no ROS; trolley_common/
/// param_table.h): every key of config/planner.yaml, its type, unit, bounds and doc, its unit
/// conversion (max_steer_deg: degrees -> radians, once, here) and the member it sets. The same
/// tables check PlannerParams::validate() / ServerParams::validate(). The nodelet only converts
/// each parameter-server value into a ParamValue; a wrong type (`xy_resolution: abc`), NaN or a
/// value out of range is a trolley::ParamError in the project-wide wording, "parameter
/// 'xy_resolution' (/planner/xy_resolution): must be a number, got 'abc' (a string)". Nothing falls
/// back to a default silently.

#include <string>
#include <vector>

#include "trolley_common/param_table.h"
#include "trolley_hybrid_astar/planner_params.h"

namespace trolley_hybrid_astar
{

/// A value as read from the parameter server.
struct ParamValue
{
  enum class Type
  {
    INT,
    DOUBLE,
    BOOL,
    STRING,
    OTHER  ///< list, struct, ...: `text` names the type
  };
  Type type{ Type::OTHER };
  double number{ 0.0 };   ///< INT and DOUBLE
  bool boolean{ false };  ///< BOOL
  std::string text;       ///< STRING: the value; OTHER: the type's name

  static ParamValue ofInt(int v);
  static ParamValue ofDouble(double v);
  static ParamValue ofBool(bool v);
  static ParamValue ofString(const std::string& v);
  static ParamValue other(const std::string& type_name);
  /// "double 0.25", "string 'abc'", ... for messages.
  std::string describe() const;
};

/// Everything the planner nodelet reads from its private namespace.
struct PlannerConfig
{
  PlannerParams planner;
  ServerParams server;
  /// Both validate(): throws trolley::ParamError naming the first bad key.
  void validate() const;
};

/// The search's parameters (the "planner" part of config/planner.yaml).
const trolley::ParamTable<PlannerParams>& plannerParamsTable();
/// The action server's parameters.
const trolley::ParamTable<ServerParams>& serverParamsTable();
/// Both, as the nodelet reads them (the keys of config/planner.yaml, in the file's order).
const trolley::ParamTable<PlannerConfig>& plannerConfigTable();

/// The keys of the table (config/planner.yaml), in the file's order.
std::vector<std::string> plannerParamKeys();

/// Sets `key` of `config` from `value` through plannerConfigTable(). Throws trolley::ParamError
/// (std::invalid_argument) naming the key -- as `name` when given (the nodelet passes
/// trolley::paramName(pnh, key), "parameter 'key' (/ns/key)"), else "parameter 'key'" -- when it
/// is not in the table, the type does not fit (a double key takes an int or a double, an int key
/// only an int, a bool key only a bool, a string key only a string), a number is not finite or out
/// of the key's bounds. Cross-key checks are validate()'s.
void setPlannerParam(PlannerConfig& config, const std::string& key, const ParamValue& value,
                     const std::string& name = "");

}  // namespace trolley_hybrid_astar

#endif  // TROLLEY_HYBRID_ASTAR_PARAM_TABLE_H
