#ifndef TROLLEY_COMMON_VALIDATION_H
#define TROLLEY_COMMON_VALIDATION_H

/// @file validation.h
/// The one validation helper of the workspace (no ROS): every params struct's validate(), every
/// parameter table (param_table.h) and every strict reader (params.h) reports a bad value through
/// these functions, as a ParamError (a std::invalid_argument) whose what() starts with the
/// parameter's name: "rate: must be > 0, got 0", "/ekf/jump_yaw: must be in [0, 3.14159], got 4".
/// @code
///   trolley::requirePositive(rate, "rate");                     // finite and > 0
///   trolley::requireNonNegative(margin, "safety_margin");       // finite and >= 0
///   trolley::requireInRange(speed_margin, 0.0, 1.0, "speed_margin");
///   trolley::requireInRange(horizon, 2, 200, "horizon");        // integers
///   trolley::requireInRange(x, trolley::Bounds{ 0.0, 1.0, true, false }, "x");   // (0, 1]
///   trolley::requireNonEmpty(frame_id, "frame_id");
/// @endcode

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace trolley
{

/// A bad parameter; what() = "<name>: <reason>".
class ParamError : public std::invalid_argument
{
public:
  ParamError(const std::string& key, const std::string& reason)
    : std::invalid_argument(key + ": " + reason)
    , key_(key)
    , reason_(reason)
  {
  }
  const std::string& key() const { return key_; }        ///< the parameter's (full) name
  const std::string& reason() const { return reason_; }  ///< what is wrong with it

private:
  std::string key_;
  std::string reason_;
};

/// A number as the messages and YAML templates print it: shortest text that reads back to the
/// same double ("0.1", "20", "1e-04" -> "0.0001"), "nan", "inf", "-inf".
inline std::string formatNumber(double v)
{
  if (std::isnan(v))
    return "nan";
  if (std::isinf(v))
    return v > 0 ? "inf" : "-inf";
  for (int precision = 6; precision <= 17; ++precision)
  {
    std::ostringstream os;
    os.precision(precision);
    os << v;
    if (std::stod(os.str()) == v)
      return os.str();
  }
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

/// A bound as messages print it: 6 significant digits ("1.5708" for pi/2).
inline std::string formatBound(double v)
{
  std::ostringstream os;
  os << v;
  return os.str();
}

/// Allowed range of a number; both ends optional, open or closed.
struct Bounds
{
  double lo{ -std::numeric_limits<double>::infinity() };
  double hi{ std::numeric_limits<double>::infinity() };
  bool lo_open{ false };  ///< true: value > lo; false: value >= lo
  bool hi_open{ false };  ///< true: value < hi; false: value <= hi

  static Bounds any() { return {}; }
  static Bounds positive() { return { 0.0, std::numeric_limits<double>::infinity(), true, false }; }
  static Bounds nonNegative() { return { 0.0, std::numeric_limits<double>::infinity(), false, false }; }
  static Bounds atLeast(double lo) { return { lo, std::numeric_limits<double>::infinity(), false, false }; }
  static Bounds atMost(double hi) { return { -std::numeric_limits<double>::infinity(), hi, false, false }; }
  static Bounds between(double lo, double hi) { return { lo, hi, false, false }; }

  /// True when no end is finite (every finite number is allowed).
  bool unbounded() const { return !std::isfinite(lo) && !std::isfinite(hi); }

  bool contains(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }

  /// For messages: "> 0", ">= 1", "in [0, 1]", "in (0, 1]", "finite".
  std::string describe() const
  {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi)
      return std::string("in ") + (lo_open ? "(" : "[") + formatBound(lo) + ", " + formatBound(hi) +
             (hi_open ? ")" : "]");
    if (has_lo)
      return (lo_open ? "> " : ">= ") + formatBound(lo);
    if (has_hi)
      return (hi_open ? "< " : "<= ") + formatBound(hi);
    return "finite";
  }

  /// For YAML templates: "0..1" (closed), "> 0", ">= 1", "0..1, > 0" (an open end is named), "any".
  std::string range() const
  {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi)
    {
      std::string s = formatBound(lo) + ".." + formatBound(hi);
      if (lo_open)
        s += ", > " + formatBound(lo);
      if (hi_open)
        s += ", < " + formatBound(hi);
      return s;
    }
    if (!has_lo && !has_hi)
      return "any";
    return describe();
  }
};

/// Throws ParamError(name, "must be a finite number, got nan") unless v is finite. Returns v.
inline double requireFinite(double v, const std::string& name)
{
  if (!std::isfinite(v))
    throw ParamError(name, "must be a finite number, got " + formatNumber(v));
  return v;
}

/// v finite and inside `bounds`, else ParamError(name, "must be > 0, got -1"). Returns v.
inline double requireInRange(double v, const Bounds& bounds, const std::string& name)
{
  requireFinite(v, name);
  if (!bounds.contains(v))
    throw ParamError(name, "must be " + bounds.describe() + ", got " + formatNumber(v));
  return v;
}

/// v finite and in the closed interval [lo, hi]. Returns v.
inline double requireInRange(double v, double lo, double hi, const std::string& name)
{
  return requireInRange(v, Bounds::between(lo, hi), name);
}

/// An integer in [lo, hi]. Returns v.
inline int requireInRange(int v, int lo, int hi, const std::string& name)
{
  if (v < lo || v > hi)
    throw ParamError(name,
                     "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
  return v;
}

/// An integer >= lo. Returns v.
inline int requireAtLeast(int v, int lo, const std::string& name)
{
  if (v < lo)
    throw ParamError(name, "must be >= " + std::to_string(lo) + ", got " + std::to_string(v));
  return v;
}

/// v finite and > 0. Returns v.
inline double requirePositive(double v, const std::string& name)
{
  return requireInRange(v, Bounds::positive(), name);
}

/// v finite and >= 0. Returns v.
inline double requireNonNegative(double v, const std::string& name)
{
  return requireInRange(v, Bounds::nonNegative(), name);
}

/// s not empty. Returns s.
inline const std::string& requireNonEmpty(const std::string& s, const std::string& name)
{
  if (s.empty())
    throw ParamError(name, "must not be empty");
  return s;
}

}  // namespace trolley

#endif  // TROLLEY_COMMON_VALIDATION_H
