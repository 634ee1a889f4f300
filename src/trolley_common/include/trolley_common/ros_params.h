#ifndef TROLLEY_COMMON_ROS_PARAMS_H
#define TROLLEY_COMMON_ROS_PARAMS_H

/// @file ros_params.h
/// Typed reads of ROS parameters that reject what `NodeHandle::param` silently replaces by the
/// default: a value of the wrong type (`wheel_radius: abc`, a list, `true` for a number) or a
/// non-finite number (`.nan`, `.inf`). Only nodelets include this header.

#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace trolley
{
namespace detail
{
/// "string 'abc'", "boolean true", "a list", ... for an error message.
inline std::string describeXmlRpc(XmlRpc::XmlRpcValue& v)
{
  switch (v.getType())
  {
    case XmlRpc::XmlRpcValue::TypeString:
      return "string '" + static_cast<std::string&>(v) + "'";
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return std::string("boolean ") + (static_cast<bool&>(v) ? "true" : "false");
    case XmlRpc::XmlRpcValue::TypeInt:
      return "integer " + std::to_string(static_cast<int&>(v));
    case XmlRpc::XmlRpcValue::TypeDouble:
      return "number " + std::to_string(static_cast<double&>(v));
    case XmlRpc::XmlRpcValue::TypeArray:
      return "a list";
    case XmlRpc::XmlRpcValue::TypeStruct:
      return "a dictionary";
    default:
      return "a value of XmlRpc type " + std::to_string(static_cast<int>(v.getType()));
  }
}

[[noreturn]] inline void badParam(const ros::NodeHandle& nh, const std::string& key, const std::string& wanted,
                                  XmlRpc::XmlRpcValue& v)
{
  throw std::invalid_argument("parameter '" + nh.resolveName(key) + "' must be " + wanted + ", got " +
                              describeXmlRpc(v));
}
}  // namespace detail

/// Reads `key` into `value` when it is set (else `value` is kept). A number must be an integer
/// or a double and finite. Throws std::invalid_argument naming the resolved key otherwise.
/// @return true when the parameter was set
inline bool readParam(const ros::NodeHandle& nh, const std::string& key, double& value)
{
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(key, v))
    return false;
  double d = 0.0;
  if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble)
    d = static_cast<double&>(v);
  else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt)
    d = static_cast<int&>(v);
  else
    detail::badParam(nh, key, "a number", v);
  if (!std::isfinite(d))
    detail::badParam(nh, key, "a finite number", v);
  value = d;
  return true;
}

/// As above for an integer (a double such as 2.5 or 2.0 is rejected).
inline bool readParam(const ros::NodeHandle& nh, const std::string& key, int& value)
{
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(key, v))
    return false;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeInt)
    detail::badParam(nh, key, "an integer", v);
  value = static_cast<int&>(v);
  return true;
}

/// As above for a boolean (true/false; 0 and 1 are rejected).
inline bool readParam(const ros::NodeHandle& nh, const std::string& key, bool& value)
{
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(key, v))
    return false;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
    detail::badParam(nh, key, "true or false", v);
  value = static_cast<bool&>(v);
  return true;
}

/// As above for a string.
inline bool readParam(const ros::NodeHandle& nh, const std::string& key, std::string& value)
{
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(key, v))
    return false;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeString)
    detail::badParam(nh, key, "a string", v);
  value = static_cast<std::string&>(v);
  return true;
}

}  // namespace trolley

#endif  // TROLLEY_COMMON_ROS_PARAMS_H
