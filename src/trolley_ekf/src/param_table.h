#ifndef TROLLEY_EKF_PARAM_TABLE_H
#define TROLLEY_EKF_PARAM_TABLE_H

/// @file param_table.h
/// ROS side only (nodelet): one table of parameter keys bound to the fields they fill, read with a
/// type check. `NodeHandle::param()` silently keeps the default when a value has the wrong type
/// (`rate: abc`) and passes NaN on; here a key that is set must have the field's type (a double also
/// takes an integer) and a number must be finite, otherwise load() throws std::invalid_argument
/// naming the key. A key that is not set keeps the field's default.
/// (The same helper is in trolley_nmpc/src/param_table.h; a candidate for trolley_common.)

#include <ros/ros.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace trolley_ekf
{

class ParamTable
{
public:
  using Field = std::variant<double*, int*, bool*, std::string*>;

  ParamTable& add(const std::string& key, double& field) { return push(key, &field); }
  ParamTable& add(const std::string& key, int& field) { return push(key, &field); }
  ParamTable& add(const std::string& key, bool& field) { return push(key, &field); }
  ParamTable& add(const std::string& key, std::string& field) { return push(key, &field); }

  /// Reads every key that is set under `nh`; throws std::invalid_argument naming the first bad one.
  /// Returns how many keys were set.
  int load(const ros::NodeHandle& nh) const
  {
    int found = 0;
    for (const auto& [key, field] : entries_)
    {
      XmlRpc::XmlRpcValue v;
      if (!nh.getParam(key, v))
        continue;
      ++found;
      const std::string name = nh.resolveName(key);
      std::visit([&](auto* f) { assign(name, v, f); }, field);
    }
    return found;
  }

private:
  ParamTable& push(const std::string& key, Field field)
  {
    entries_.emplace_back(key, field);
    return *this;
  }

  static std::string text(XmlRpc::XmlRpcValue& v)
  {
    switch (v.getType())
    {
      case XmlRpc::XmlRpcValue::TypeString:
        return "'" + static_cast<std::string>(v) + "'";
      case XmlRpc::XmlRpcValue::TypeDouble:
        return std::to_string(static_cast<double>(v));
      case XmlRpc::XmlRpcValue::TypeInt:
        return std::to_string(static_cast<int>(v));
      case XmlRpc::XmlRpcValue::TypeBoolean:
        return static_cast<bool>(v) ? "true" : "false";
      default:
        return "a value of XmlRpc type " + std::to_string(static_cast<int>(v.getType()));
    }
  }
  [[noreturn]] static void fail(const std::string& name, const char* expected, XmlRpc::XmlRpcValue& v)
  {
    throw std::invalid_argument("parameter '" + name + "' must be " + expected + ", got " + text(v));
  }
  static void assign(const std::string& name, XmlRpc::XmlRpcValue& v, double* f)
  {
    double d = 0.0;
    if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble)
      d = static_cast<double>(v);
    else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt)
      d = static_cast<int>(v);
    else
      fail(name, "a number", v);
    if (!std::isfinite(d))
      fail(name, "a finite number", v);
    *f = d;
  }
  static void assign(const std::string& name, XmlRpc::XmlRpcValue& v, int* f)
  {
    if (v.getType() != XmlRpc::XmlRpcValue::TypeInt)
      fail(name, "an integer", v);
    *f = static_cast<int>(v);
  }
  static void assign(const std::string& name, XmlRpc::XmlRpcValue& v, bool* f)
  {
    if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
      fail(name, "true or false", v);
    *f = static_cast<bool>(v);
  }
  static void assign(const std::string& name, XmlRpc::XmlRpcValue& v, std::string* f)
  {
    if (v.getType() != XmlRpc::XmlRpcValue::TypeString)
      fail(name, "a string", v);
    *f = static_cast<std::string>(v);
  }

  std::vector<std::pair<std::string, Field>> entries_;
};

}  // namespace trolley_ekf

#endif  // TROLLEY_EKF_PARAM_TABLE_H
