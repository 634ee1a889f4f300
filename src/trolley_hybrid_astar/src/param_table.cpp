#include "trolley_hybrid_astar/param_table.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <variant>

#include "trolley_common/validation.h"

namespace trolley_hybrid_astar
{

namespace
{
using trolley::Bounds;
constexpr double kDeg = M_PI / 180.0;

/// The name of `key` in errors when the caller gives none.
std::string nameOf(const std::string& key, const std::string& name)
{
  return name.empty() ? "parameter '" + key + "'" : name;
}

/// steer_samples: odd (the middle sample is straight ahead).
std::string odd(const trolley::ParamValue& v)
{
  return std::holds_alternative<int>(v) && std::get<int>(v) % 2 == 0 ? "must be odd" : "";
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

const trolley::ParamTable<PlannerParams>& plannerParamsTable()
{
  using P = PlannerParams;
  const Bounds pos = Bounds::positive(), nonneg = Bounds::nonNegative();
  static const auto t =
      trolley::ParamTable<P>()
          .add("xy_resolution", &P::xy_resolution, "m", "search cell edge", pos)
          .add("heading_bins", &P::heading_bins, "-", "heading bins over 360 deg", Bounds::between(4, 360))
          .addScaled("max_steer_deg", &P::max_steer, kDeg, "deg", "|phiL|, |phiF| limit of the virtual vehicle",
                     Bounds{ 0.0, 80.0, true, true })
          .add("steer_samples", &P::steer_samples, "-", "steer values per robot, uniform in [-max, max]",
               Bounds::between(3, 11), odd)
          .add("allow_reverse", &P::allow_reverse, "reverse primitives + Reeds-Shepp instead of Dubins")
          .add("steer_penalty", &P::steer_penalty, "-", "cost factor per unit normalised steer", nonneg)
          .add("steer_change_penalty", &P::steer_change_penalty, "-", "cost factor per unit normalised steer change",
               nonneg)
          .add("crab_penalty", &P::crab_penalty, "-", "cost factor per unit |beta| / max_steer", nonneg)
          .add("reverse_penalty", &P::reverse_penalty, "-", "cost multiplier of reverse arcs", Bounds::atLeast(1.0))
          .add("heuristic_weight", &P::heuristic_weight, "-", "weight of the heuristic (1: plain A*)",
               Bounds::between(1.0, 5.0))
          .add("analytic_max_length", &P::analytic_max_length, "m", "longest analytic shot tried", nonneg)
          .add("collision_step", &P::collision_step, "m", "max footprint motion between collision checks", pos)
          .add("waypoint_spacing", &P::waypoint_spacing, "m", "spacing of the output waypoints", pos)
          .add("smooth", &P::smooth, "shortcut the path with curvature-feasible curves")
          .add("smoothing_radius_factor", &P::smoothing_radius_factor, "-",
               "preferred turning radius of shortcuts / minimum", Bounds::atLeast(1.0))
          .add("smoothing_max_length", &P::smoothing_max_length, "m", "longest shortcut tried", nonneg)
          .add("curvature_blend", &P::curvature_blend, "m", "window of the curvature blending (0: off)", nonneg)
          .add("max_expansions", &P::max_expansions, "-", "node expansions before TIMEOUT", Bounds::atLeast(1))
          .add("time_budget", &P::time_budget, "s", "planning time budget per request", pos)
          .add("occupied_threshold", &P::occupied_threshold, "-", "cells >= this (0..100) are obstacles",
               Bounds::between(1, 100))
          .add("unknown_is_occupied", &P::unknown_is_occupied, "-1 cells are obstacles");
  return t;
}

const trolley::ParamTable<ServerParams>& serverParamsTable()
{
  using S = ServerParams;
  const Bounds pos = Bounds::positive();
  static const auto t =
      trolley::ParamTable<S>()
          .add("position_tolerance", &S::position_tolerance, "m", "default goal tolerance of the reference point", pos)
          .add("stop_speed", &S::stop_speed, "m/s", "both |v| below this = stopped", pos)
          .add("state_timeout", &S::state_timeout, "s", "/trolley/state older than this is stale", pos)
          .add("link_patience", &S::link_patience, "s",
               "state stale or invalid (robots' link down) this long -> abort NO_STATE; 0: never",
               Bounds::nonNegative())
          .add("monitor_rate", &S::monitor_rate, "Hz", "progress feedback and blocked-path checks", pos)
          .add("frame_id", &S::frame_id, "planning frame of goals, /map and the path", trolley::nonEmpty());
  return t;
}

const trolley::ParamTable<PlannerConfig>& plannerConfigTable()
{
  static const auto t = trolley::ParamTable<PlannerConfig>()
                            .include("", &PlannerConfig::planner, plannerParamsTable())
                            .include("", &PlannerConfig::server, serverParamsTable());
  return t;
}

void PlannerParams::validate() const
{
  plannerParamsTable().check(*this, "parameter ");
}

void ServerParams::validate() const
{
  serverParamsTable().check(*this, "parameter ");
}

void PlannerConfig::validate() const
{
  planner.validate();
  server.validate();
}

std::vector<std::string> plannerParamKeys()
{
  std::vector<std::string> keys;
  for (const auto& e : plannerConfigTable().entries())
    keys.push_back(e.name);
  return keys;
}

void setPlannerParam(PlannerConfig& config, const std::string& key, const ParamValue& value, const std::string& name)
{
  const std::string full = nameOf(key, name);
  const auto* e = plannerConfigTable().find(key);
  if (!e)
    throw trolley::ParamError(full, "is not a planner parameter (a typo?)");
  trolley::ParamValue v;
  switch (value.type)
  {
    case ParamValue::Type::INT:
      v = static_cast<int>(value.number);
      break;
    case ParamValue::Type::DOUBLE:
      v = value.number;
      break;
    case ParamValue::Type::BOOL:
      v = value.boolean;
      break;
    case ParamValue::Type::STRING:
      v = value.text;
      break;
    case ParamValue::Type::OTHER:
    {
      static const char* const kWanted[] = { "true or false", "an integer", "a number", "a string",
                                             "a list of numbers" };
      throw trolley::ParamError(full, std::string("must be ") + kWanted[static_cast<int>(e->type)] + ", got " +
                                          value.describe());
    }
  }
  plannerConfigTable().set(config, *e, v, full);
}

}  // namespace trolley_hybrid_astar
