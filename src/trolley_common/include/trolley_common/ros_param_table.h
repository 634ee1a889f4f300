#ifndef TROLLEY_COMMON_ROS_PARAM_TABLE_H
#define TROLLEY_COMMON_ROS_PARAM_TABLE_H

/// @file ros_param_table.h
/// The ROS side of the parameter tables (param_table.h): read a struct from rosparams, apply a
/// dynamic_reconfigure update with a WARN per refused key. Only nodelets include this header.
/// @code
///   // onInit():
///   try { params_ = trolley::loadParams(pnh, paramsTable()); params_.validate(); }
///   catch (const std::exception& e) { NODELET_FATAL("pkg: invalid configuration: %s", e.what()); throw; }
///   // dynamic_reconfigure callback:
///   Params p = core_.params();
///   if (!trolley::reconfigure(paramsTable(), config, p, validateParams, "trolley_pkg").applied.empty())
///     core_.setParams(p);
/// @endcode

#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <functional>
#include <string>
#include <vector>

#include "trolley_common/param_table.h"
#include "trolley_common/reconfigure_table.h"

namespace trolley
{

/// An XmlRpc value (what the parameter server returns) as a ParamValue; a list must hold numbers
/// only. Throws ParamError(name, ...) for a mapping or a list of something else.
inline ParamValue toParamValue(const XmlRpc::XmlRpcValue& value, const std::string& name)
{
  XmlRpc::XmlRpcValue& v = const_cast<XmlRpc::XmlRpcValue&>(value);  // xmlrpcpp's casts are not const
  switch (v.getType())
  {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(v);
    case XmlRpc::XmlRpcValue::TypeInt:
      return static_cast<int>(v);
    case XmlRpc::XmlRpcValue::TypeDouble:
      return static_cast<double>(v);
    case XmlRpc::XmlRpcValue::TypeString:
      return static_cast<std::string>(v);
    case XmlRpc::XmlRpcValue::TypeArray:
    {
      std::vector<double> out;
      for (int i = 0; i < v.size(); ++i)
      {
        if (v[i].getType() == XmlRpc::XmlRpcValue::TypeInt)
          out.push_back(static_cast<int>(v[i]));
        else if (v[i].getType() == XmlRpc::XmlRpcValue::TypeDouble)
          out.push_back(static_cast<double>(v[i]));
        else
          throw ParamError(name, "expected a list of numbers, element [" + std::to_string(i) + "] is not a number");
      }
      return out;
    }
    case XmlRpc::XmlRpcValue::TypeStruct:
      throw ParamError(name, "expected a value, got a mapping");
    default:
      throw ParamError(name, "expected a value, got an unsupported XmlRpc type");
  }
}

/// How a key under `nh` is named in errors: "parameter 'rate' (/ekf/rate)" (the key as in the YAML
/// file, and the full name it was read from, as `rosparam get` takes it).
inline std::string paramName(const ros::NodeHandle& nh, const std::string& key)
{
  return "parameter '" + key + "' (" + nh.resolveName(key) + ")";
}

/// Sets every entry of `table` that is set under `nh` (a key not set keeps the value in `s`, i.e.
/// the struct default; a required() entry that is not set is an error). Throws ParamError naming
/// the key ("parameter 'rate' (/ekf/rate): must be > 0, got 0 (an integer)") on the first bad value.
/// Returns how many keys were set.
template <class S>
int loadParams(const ros::NodeHandle& nh, const ParamTable<S>& table, S& s)
{
  int found = 0;
  for (const auto& e : table.entries())
  {
    XmlRpc::XmlRpcValue v;
    if (!nh.getParam(e.name, v))
    {
      if (e.required)
        throw ParamError(paramName(nh, e.name), "is required but not set");
      continue;
    }
    const std::string name = paramName(nh, e.name);
    table.set(s, e, toParamValue(v, name), name);
    ++found;
  }
  return found;
}

/// As above, starting from the struct's defaults.
template <class S>
S loadParams(const ros::NodeHandle& nh, const ParamTable<S>& table)
{
  S s;
  loadParams(nh, table, s);
  return s;
}

/// applyReconfigure() (reconfigure_table.h) plus one WARN per refused key, naming the key, the
/// reason and the value kept: "trolley_nmpc: reconfigure of 'v_max_leader' rejected (must be > 0,
/// got number -1); kept 0.6".
template <class Config, class S>
ReconfigureResult reconfigure(const ParamTable<S>& table, Config& config, S& s,
                              const typename NonDeduced<std::function<void(const S&)>>::type& validate,
                              const std::string& who)
{
  ReconfigureResult r = applyReconfigure(table, config, s, validate);
  for (const auto& j : r.rejected)
    ROS_WARN("%s: reconfigure of '%s' rejected (%s); kept %s", who.c_str(), j.key.c_str(), j.reason.c_str(),
             yamlValue(j.kept).c_str());
  return r;
}

}  // namespace trolley

#endif  // TROLLEY_COMMON_ROS_PARAM_TABLE_H
