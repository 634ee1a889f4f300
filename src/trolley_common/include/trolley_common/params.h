#ifndef TROLLEY_COMMON_PARAMS_H
#define TROLLEY_COMMON_PARAMS_H

/// @file params.h
/// Strict reading of ROS parameters: the one helper every package may use instead of
/// `pnh.param(key, value, default)`, which silently keeps the default when the value has the wrong
/// type (`wheel_radius: abc`) and lets `.nan` through.
///
/// No ROS node handle here (only xmlrpcpp's value type, which is what the parameter server returns),
/// so gtests build parameter trees by hand and need no master. With a node handle:
/// @code
///   trolley::ParamReader r = trolley::paramReader(pnh);              // ros_conversions.h
///   double rate = r.number("rate", 30.0, trolley::Bounds::positive()); // [Hz]
///   bool lockstep = r.boolean("lockstep", false);
///   std::string frame = r.string("frame_id", "map", /*allow_empty=*/false);
/// @endcode
/// Rules: a missing key gives the fallback (or, with the `require*` variants, an error); a present
/// key must have the right type (an integer is accepted where a number is expected, a number never
/// where an integer is expected unless it is integral), numbers must be finite and inside their
/// Bounds. Every error is a ParamError whose what() starts with the full parameter name, e.g.
/// "/trolley/assembly/robot/wheel_radius: expected a number, got string 'abc'".

#include <xmlrpcpp/XmlRpcValue.h>

#include "trolley_common/validation.h"  // ParamError, Bounds

#include <cmath>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace trolley
{

/// Reads typed values out of a parameter (sub)tree, e.g. the dictionary under /trolley/assembly.
/// Keys are relative, '/'-separated ("robot/wheel_radius"); errors name `ns` + "/" + key.
class ParamReader
{
public:
  /// @param root the tree (a struct, or invalid/empty when nothing is set under `ns`)
  /// @param ns   its full name, used in messages ("/trolley/assembly")
  ParamReader(XmlRpc::XmlRpcValue root, std::string ns) : root_(std::move(root)), ns_(std::move(ns))
  {
    while (ns_.size() > 1 && ns_.back() == '/')
      ns_.pop_back();
  }

  const std::string& ns() const { return ns_; }

  /// The full name of a key ("/trolley/assembly/robot/wheel_radius").
  std::string fullName(const std::string& key) const { return ns_ == "/" ? "/" + key : ns_ + "/" + key; }

  /// True when the key is set (to anything).
  bool has(const std::string& key) const { return find(key) != nullptr; }

  /// A finite number inside `bounds`; `fallback` when missing.
  double number(const std::string& key, double fallback, const Bounds& bounds = Bounds::any()) const
  {
    const XmlRpc::XmlRpcValue* v = find(key);
    return v ? toNumber(*v, fullName(key), bounds) : fallback;
  }
  /// As number(), but a missing key is an error.
  double requireNumber(const std::string& key, const Bounds& bounds = Bounds::any()) const
  {
    return toNumber(require(key), fullName(key), bounds);
  }

  /// An integer inside `bounds` (an integral double such as 3.0 is accepted); `fallback` when missing.
  int integer(const std::string& key, int fallback, const Bounds& bounds = Bounds::any()) const
  {
    const XmlRpc::XmlRpcValue* v = find(key);
    return v ? toInteger(*v, fullName(key), bounds) : fallback;
  }
  int requireInteger(const std::string& key, const Bounds& bounds = Bounds::any()) const
  {
    return toInteger(require(key), fullName(key), bounds);
  }

  /// A boolean (true/false only; 0/1 and strings are errors); `fallback` when missing.
  bool boolean(const std::string& key, bool fallback) const
  {
    const XmlRpc::XmlRpcValue* v = find(key);
    return v ? toBool(*v, fullName(key)) : fallback;
  }
  bool requireBoolean(const std::string& key) const { return toBool(require(key), fullName(key)); }

  /// A string; with allow_empty false an empty string is an error. `fallback` when missing.
  std::string string(const std::string& key, const std::string& fallback, bool allow_empty = true) const
  {
    const XmlRpc::XmlRpcValue* v = find(key);
    return v ? toString(*v, fullName(key), allow_empty) : fallback;
  }
  std::string requireString(const std::string& key, bool allow_empty = false) const
  {
    return toString(require(key), fullName(key), allow_empty);
  }

  /// A list of finite numbers, each inside `bounds`, with at least `min_size` elements.
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback,
                              const Bounds& bounds = Bounds::any(), std::size_t min_size = 0) const
  {
    const XmlRpc::XmlRpcValue* v = find(key);
    if (!v)
      return fallback;
    const std::string name = fullName(key);
    if (v->getType() != XmlRpc::XmlRpcValue::TypeArray)
      throw ParamError(name, "expected a list of numbers, got " + describe(*v));
    std::vector<double> out;
    for (int i = 0; i < v->size(); ++i)
      out.push_back(toNumber((*v)[i], name + "[" + std::to_string(i) + "]", bounds));
    if (out.size() < min_size)
      throw ParamError(name,
                       "expected at least " + std::to_string(min_size) + " numbers, got " + std::to_string(out.size()));
    return out;
  }

  /// Keys set in the tree (leaves, '/'-separated) that no read of this reader asked for: typos such
  /// as `wheel_raduis` that would otherwise leave the default in place without a word.
  std::vector<std::string> unreadKeys() const
  {
    std::vector<std::string> out;
    if (root_.getType() == XmlRpc::XmlRpcValue::TypeStruct)
      collectUnread(root_, "", out);
    return out;
  }

  /// A human-readable description of a value: "string 'abc'", "a list of 3", "nothing".
  static std::string describe(const XmlRpc::XmlRpcValue& v)
  {
    XmlRpc::XmlRpcValue& m = const_cast<XmlRpc::XmlRpcValue&>(v);  // xmlrpcpp's casts are not const
    switch (v.getType())
    {
      case XmlRpc::XmlRpcValue::TypeBoolean:
        return std::string("boolean ") + (static_cast<bool>(m) ? "true" : "false");
      case XmlRpc::XmlRpcValue::TypeInt:
        return "integer " + std::to_string(static_cast<int>(m));
      case XmlRpc::XmlRpcValue::TypeDouble:
      {
        std::ostringstream os;
        os << "number " << static_cast<double>(m);
        return os.str();
      }
      case XmlRpc::XmlRpcValue::TypeString:
        return "string '" + static_cast<std::string>(m) + "'";
      case XmlRpc::XmlRpcValue::TypeArray:
        return "a list of " + std::to_string(v.size());
      case XmlRpc::XmlRpcValue::TypeStruct:
        return "a mapping";
      case XmlRpc::XmlRpcValue::TypeInvalid:
        return "nothing";
      default:
        return "an unsupported value";
    }
  }

  /// The conversions, usable on single values (e.g. from ros::param::get(key, XmlRpcValue)).
  static double toNumber(const XmlRpc::XmlRpcValue& v, const std::string& name, const Bounds& bounds = Bounds::any())
  {
    XmlRpc::XmlRpcValue& m = const_cast<XmlRpc::XmlRpcValue&>(v);
    double d = 0.0;
    if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble)
      d = static_cast<double>(m);
    else if (v.getType() == XmlRpc::XmlRpcValue::TypeInt)
      d = static_cast<int>(m);
    else
      throw ParamError(name, "expected a number, got " + describe(v));
    if (!std::isfinite(d))
      throw ParamError(name, "expected a finite number, got " + describe(v));
    checkBounds(d, name, bounds, v);
    return d;
  }

  static int toInteger(const XmlRpc::XmlRpcValue& v, const std::string& name, const Bounds& bounds = Bounds::any())
  {
    XmlRpc::XmlRpcValue& m = const_cast<XmlRpc::XmlRpcValue&>(v);
    int i = 0;
    if (v.getType() == XmlRpc::XmlRpcValue::TypeInt)
      i = static_cast<int>(m);
    else if (v.getType() == XmlRpc::XmlRpcValue::TypeDouble && std::isfinite(static_cast<double>(m)) &&
             std::floor(static_cast<double>(m)) == static_cast<double>(m) && std::fabs(static_cast<double>(m)) < 2e9)
      i = static_cast<int>(static_cast<double>(m));
    else
      throw ParamError(name, "expected an integer, got " + describe(v));
    checkBounds(i, name, bounds, v);
    return i;
  }

  static bool toBool(const XmlRpc::XmlRpcValue& v, const std::string& name)
  {
    if (v.getType() != XmlRpc::XmlRpcValue::TypeBoolean)
      throw ParamError(name, "expected true or false, got " + describe(v));
    return static_cast<bool>(const_cast<XmlRpc::XmlRpcValue&>(v));
  }

  static std::string toString(const XmlRpc::XmlRpcValue& v, const std::string& name, bool allow_empty = true)
  {
    if (v.getType() != XmlRpc::XmlRpcValue::TypeString)
      throw ParamError(name, "expected a string, got " + describe(v));
    const std::string s = static_cast<std::string>(const_cast<XmlRpc::XmlRpcValue&>(v));
    if (!allow_empty && s.empty())
      throw ParamError(name, "must not be empty");
    return s;
  }

private:
  static void checkBounds(double d, const std::string& name, const Bounds& bounds, const XmlRpc::XmlRpcValue& v)
  {
    if (!bounds.contains(d))
      throw ParamError(name, "must be " + bounds.describe() + ", got " + describe(v));
  }

  /// The value at a '/'-separated key, or nullptr when any level is missing. A level that exists
  /// but is not a mapping (e.g. `robot: 3` when `robot/length` is asked for) is an error.
  const XmlRpc::XmlRpcValue* find(const std::string& key) const
  {
    read_.insert(key);
    const XmlRpc::XmlRpcValue* node = &root_;
    std::string done;
    std::size_t start = 0;
    while (start <= key.size())
    {
      const std::size_t slash = key.find('/', start);
      const std::string part = key.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
      if (node->getType() == XmlRpc::XmlRpcValue::TypeInvalid)
        return nullptr;
      if (node->getType() != XmlRpc::XmlRpcValue::TypeStruct)
        throw ParamError(fullName(done.empty() ? key : done), "expected a mapping, got " + describe(*node));
      if (!node->hasMember(part))
        return nullptr;
      node = &(*node)[part];
      done = done.empty() ? part : done + "/" + part;
      if (slash == std::string::npos)
        break;
      start = slash + 1;
    }
    return node;
  }

  const XmlRpc::XmlRpcValue& require(const std::string& key) const
  {
    const XmlRpc::XmlRpcValue* v = find(key);
    if (!v)
      throw ParamError(fullName(key), "is required but not set");
    return *v;
  }

  void collectUnread(const XmlRpc::XmlRpcValue& node, const std::string& prefix, std::vector<std::string>& out) const
  {
    for (auto it = node.begin(); it != node.end(); ++it)
    {
      const std::string key = prefix.empty() ? it->first : prefix + "/" + it->first;
      if (read_.count(key))
        continue;
      if (it->second.getType() == XmlRpc::XmlRpcValue::TypeStruct)
        collectUnread(it->second, key, out);
      else
        out.push_back(key);
    }
  }

  XmlRpc::XmlRpcValue root_;
  std::string ns_;
  mutable std::set<std::string> read_;  ///< keys asked for (for unreadKeys())
};

}  // namespace trolley

#endif  // TROLLEY_COMMON_PARAMS_H
