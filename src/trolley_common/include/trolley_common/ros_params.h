#ifndef TROLLEY_COMMON_ROS_PARAMS_H
#define TROLLEY_COMMON_ROS_PARAMS_H

/// @file ros_params.h
/// Typed reads of single ROS parameters, for the few that are no struct member (a namespace read
/// once, a value computed from others). They go through the same check as the parameter tables
/// (checkParamValue(), param_table.h): a value of the wrong type (`wheel_radius: abc`, a list,
/// `true` for a number) or a non-finite number (`.nan`, `.inf`) throws ParamError naming the
/// key ("parameter 'rate' (/ekf/rate): ..."). A params struct uses a ParamTable (ros_param_table.h: loadParams()) instead.
/// Only nodelets include this header.

#include <ros/ros.h>

#include <string>

#include "trolley_common/ros_param_table.h"

namespace trolley
{
namespace detail
{
template <class T>
bool readOne(const ros::NodeHandle& nh, const std::string& key, T& value, ParamType type, const Bounds& bounds)
{
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(key, v))
    return false;
  const std::string name = paramName(nh, key);
  ParamSpec spec;
  spec.type = type;
  spec.bounds = bounds;
  value = std::get<T>(checkParamValue(spec, toParamValue(v, name), name));
  return true;
}
}  // namespace detail

/// Reads `key` into `value` when it is set (else `value` is kept): a finite number (an integer is
/// accepted) inside `bounds`. Throws ParamError naming the resolved key otherwise.
/// @return true when the parameter was set
inline bool readParam(const ros::NodeHandle& nh, const std::string& key, double& value,
                      const Bounds& bounds = Bounds::any())
{
  return detail::readOne(nh, key, value, ParamType::kDouble, bounds);
}

/// As above for an integer (a double such as 2.5 or 2.0 is rejected).
inline bool readParam(const ros::NodeHandle& nh, const std::string& key, int& value,
                      const Bounds& bounds = Bounds::any())
{
  return detail::readOne(nh, key, value, ParamType::kInt, bounds);
}

/// As above for a boolean (true/false; 0 and 1 are rejected).
inline bool readParam(const ros::NodeHandle& nh, const std::string& key, bool& value)
{
  return detail::readOne(nh, key, value, ParamType::kBool, Bounds::any());
}

/// As above for a string.
inline bool readParam(const ros::NodeHandle& nh, const std::string& key, std::string& value)
{
  return detail::readOne(nh, key, value, ParamType::kString, Bounds::any());
}

}  // namespace trolley

#endif  // TROLLEY_COMMON_ROS_PARAMS_H
