#include "trolley_hybrid_astar/param_table.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <variant>

namespace trolley_hybrid_astar
{

namespace
{
using P = PlannerParams;
using S = ServerParams;
/// The member a key sets; its type is the key's type.
using Target = std::variant<double P::*, int P::*, bool P::*, double S::*, std::string S::*>;

struct Row
{
  const char* key;  ///< YAML key under the nodelet's private namespace
  Target target;
  double scale;     ///< YAML unit -> internal unit (doubles only)
};

constexpr double kDeg = M_PI / 180.0;

// config/planner.yaml, in its order; the defaults are the structs' member initialisers.
const Row kRows[] = {
  { "xy_resolution", &P::xy_resolution, 1.0 },
  { "heading_bins", &P::heading_bins, 1.0 },
  { "max_steer_deg", &P::max_steer, kDeg },  // [deg] in YAML, [rad] in PlannerParams
  { "steer_samples", &P::steer_samples, 1.0 },
  { "allow_reverse", &P::allow_reverse, 1.0 },
  { "steer_penalty", &P::steer_penalty, 1.0 },
  { "steer_change_penalty", &P::steer_change_penalty, 1.0 },
  { "crab_penalty", &P::crab_penalty, 1.0 },
  { "reverse_penalty", &P::reverse_penalty, 1.0 },
  { "heuristic_weight", &P::heuristic_weight, 1.0 },
  { "analytic_max_length", &P::analytic_max_length, 1.0 },
  { "collision_step", &P::collision_step, 1.0 },
  { "waypoint_spacing", &P::waypoint_spacing, 1.0 },
  { "smooth", &P::smooth, 1.0 },
  { "smoothing_radius_factor", &P::smoothing_radius_factor, 1.0 },
  { "smoothing_max_length", &P::smoothing_max_length, 1.0 },
  { "curvature_blend", &P::curvature_blend, 1.0 },
  { "max_expansions", &P::max_expansions, 1.0 },
  { "time_budget", &P::time_budget, 1.0 },
  { "occupied_threshold", &P::occupied_threshold, 1.0 },
  { "unknown_is_occupied", &P::unknown_is_occupied, 1.0 },
  { "position_tolerance", &S::position_tolerance, 1.0 },
  { "stop_speed", &S::stop_speed, 1.0 },
  { "state_timeout", &S::state_timeout, 1.0 },
  { "monitor_rate", &S::monitor_rate, 1.0 },
  { "frame_id", &S::frame_id, 1.0 },
};

[[noreturn]] void wrongType(const Row& row, const char* expected, const ParamValue& v)
{
  throw std::invalid_argument(std::string("planner parameter '") + row.key + "' must be " + expected + ", got " +
                              v.describe());
}

double toDouble(const Row& row, const ParamValue& v)
{
  if (v.type != ParamValue::Type::INT && v.type != ParamValue::Type::DOUBLE)
    wrongType(row, "a number", v);
  return v.number * row.scale;
}

int toInt(const Row& row, const ParamValue& v)
{
  if (v.type != ParamValue::Type::INT)
    wrongType(row, "an integer", v);
  return static_cast<int>(v.number);
}

bool toBool(const Row& row, const ParamValue& v)
{
  if (v.type != ParamValue::Type::BOOL)
    wrongType(row, "true or false", v);
  return v.boolean;
}

std::string toText(const Row& row, const ParamValue& v)
{
  if (v.type != ParamValue::Type::STRING)
    wrongType(row, "a string", v);
  return v.text;
}
}  // namespace

ParamValue ParamValue::ofInt(int v)
{
  ParamValue p;
  p.type = Type::INT;
  p.number = v;
  return p;
}

ParamValue ParamValue::ofDouble(double v)
{
  ParamValue p;
  p.type = Type::DOUBLE;
  p.number = v;
  return p;
}

ParamValue ParamValue::ofBool(bool v)
{
  ParamValue p;
  p.type = Type::BOOL;
  p.boolean = v;
  return p;
}

ParamValue ParamValue::ofString(const std::string& v)
{
  ParamValue p;
  p.type = Type::STRING;
  p.text = v;
  return p;
}

ParamValue ParamValue::other(const std::string& type_name)
{
  ParamValue p;
  p.text = type_name;
  return p;
}

std::string ParamValue::describe() const
{
  char buf[64];
  switch (type)
  {
    case Type::INT:
      std::snprintf(buf, sizeof(buf), "int %.0f", number);
      return buf;
    case Type::DOUBLE:
      std::snprintf(buf, sizeof(buf), "double %g", number);
      return buf;
    case Type::BOOL:
      return boolean ? "bool true" : "bool false";
    case Type::STRING:
      return "string '" + text + "'";
    case Type::OTHER:
      break;
  }
  return text.empty() ? "a value of another type" : text;
}

void PlannerConfig::validate() const
{
  planner.validate();
  server.validate();
}

std::vector<std::string> plannerParamKeys()
{
  std::vector<std::string> keys;
  for (const Row& row : kRows)
    keys.emplace_back(row.key);
  return keys;
}

void setPlannerParam(PlannerConfig& config, const std::string& key, const ParamValue& value)
{
  for (const Row& row : kRows)
  {
    if (key != row.key)
      continue;
    if (auto m = std::get_if<double P::*>(&row.target))
      config.planner.*(*m) = toDouble(row, value);
    else if (auto m = std::get_if<int P::*>(&row.target))
      config.planner.*(*m) = toInt(row, value);
    else if (auto m = std::get_if<bool P::*>(&row.target))
      config.planner.*(*m) = toBool(row, value);
    else if (auto m = std::get_if<double S::*>(&row.target))
      config.server.*(*m) = toDouble(row, value);
    else if (auto m = std::get_if<std::string S::*>(&row.target))
      config.server.*(*m) = toText(row, value);
    return;
  }
  throw std::invalid_argument("unknown planner parameter '" + key + "'");
}

}  // namespace trolley_hybrid_astar
