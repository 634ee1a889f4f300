#ifndef TROLLEY_COMMON_PARAM_TABLE_H
#define TROLLEY_COMMON_PARAM_TABLE_H

/// @file param_table.h
/// One parameter table per params struct (no ROS): each entry binds a key to a member of the
/// struct, with its unit, a one-line doc and its bounds (or a validator). The same table
///  1. reads rosparams strictly (ros_param_table.h: loadParams()),
///  2. applies a dynamic_reconfigure update generically and reports a rejected value back
///     (reconfigure_table.h: applyReconfigure()),
///  3. prints a documented YAML template (yamlTemplate()),
///  4. checks a struct's values (check(), called from the struct's validate()),
/// so the key list is written once. The struct's member initialisers are the defaults.
/// @code
///   const trolley::ParamTable<EkfParams>& ekfTable()
///   {
///     using P = EkfParams;
///     static const auto table = trolley::ParamTable<P>()
///         .add("rate", &P::rate, "Hz", "output rate on ROS time", trolley::Bounds::positive())
///         .add("process_noise/yaw", &P::process, &ProcessNoise::yaw, "rad^2/s", "yaw random walk",
///              trolley::Bounds::nonNegative())
///         .add("publish_tf", &P::publish_tf, "publish map -> assembly")
///         .add("map_frame", &P::map_frame, "frame of the poses", trolley::nonEmpty());
///     return table;
///   }
/// @endcode
/// Rules of set() (what every reader of a value goes through): the value must have the entry's
/// type (a double entry also takes an integer; an integer entry takes only integers; a bool only
/// true/false), numbers must be finite and inside the bounds, lists must have at least min_size
/// elements, the validator must accept it; otherwise a ParamError (std::invalid_argument) naming the
/// key, the value and the bounds: "/ekf/rate: must be > 0, got integer 0".
/// Keys are relative to the node's private namespace and may contain '/' ("process_noise/yaw").

#include <cctype>
#include <cmath>
#include <cstddef>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "trolley_common/validation.h"

namespace trolley
{

/// A parameter value as a parameter server, a reconfigure request or a YAML file gives it.
using ParamValue = std::variant<bool, int, double, std::string, std::vector<double>>;

/// The type of a table entry (of its struct member).
enum class ParamType
{
  kBool,
  kInt,
  kDouble,
  kString,
  kDoubleList,
};

/// A value for messages: "'abc' (a string)", "true (a boolean)", "3 (an integer)", "nan (a double)",
/// "a list of 2".
inline std::string describeValue(const ParamValue& v)
{
  switch (v.index())
  {
    case 0:
      return std::string(std::get<bool>(v) ? "true" : "false") + " (a boolean)";
    case 1:
      return std::to_string(std::get<int>(v)) + " (an integer)";
    case 2:
      return formatNumber(std::get<double>(v)) + " (a double)";
    case 3:
      return "'" + std::get<std::string>(v) + "' (a string)";
    default:
      return "a list of " + std::to_string(std::get<std::vector<double>>(v).size());
  }
}

/// Extra check of a value that passed the type and bounds checks: "" = accepted, else the reason
/// ("must be 'adaptive' or 'monotone'").
using ParamValidator = std::function<std::string(const ParamValue&)>;

/// A string entry that must not be empty.
inline ParamValidator nonEmpty()
{
  return [](const ParamValue& v) {
    return std::holds_alternative<std::string>(v) && std::get<std::string>(v).empty() ? "must not be empty" : "";
  };
}

/// A string entry that must be one of `choices`.
inline ParamValidator oneOf(std::vector<std::string> choices)
{
  return [choices](const ParamValue& v) -> std::string {
    if (!std::holds_alternative<std::string>(v))
      return "";
    for (const auto& c : choices)
      if (std::get<std::string>(v) == c)
        return "";
    std::string s = "must be one of";
    for (std::size_t i = 0; i < choices.size(); ++i)
      s += (i ? ", '" : " '") + choices[i] + "'";
    return s + ", got '" + std::get<std::string>(v) + "'";
  };
}

/// A value as YAML text: 0.1, 20.0, 1.0e-04, .nan, .inf, true, map, '' , [1.0, 2.0].
/// Doubles always carry a '.' (YAML 1.1 readers such as rosparam read "1e-4" as a string).
inline std::string yamlValue(const ParamValue& v)
{
  const auto number = [](double d) {
    if (std::isnan(d))
      return std::string(".nan");
    if (std::isinf(d))
      return std::string(d > 0 ? ".inf" : "-.inf");
    std::string s = formatNumber(d);
    const std::size_t e = s.find_first_of("eE");
    if (s.find('.') == std::string::npos)
      s = e == std::string::npos ? s + ".0" : s.substr(0, e) + ".0" + s.substr(e);
    return s;
  };
  switch (v.index())
  {
    case 0:
      return std::get<bool>(v) ? "true" : "false";
    case 1:
      return std::to_string(std::get<int>(v));
    case 2:
      return number(std::get<double>(v));
    case 3:
    {
      const std::string& s = std::get<std::string>(v);
      static const char* const kReserved[] = { "true", "false", "yes", "no", "on", "off", "null", "~", "y", "n" };
      bool plain = !s.empty() &&
                   s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_/.-") ==
                       std::string::npos &&
                   std::isalpha(static_cast<unsigned char>(s[0])) != 0;
      for (const char* r : kReserved)
        plain = plain && s != r;
      if (plain || (!s.empty() && s[0] == '/' && s.find_first_of(" :#'\"") == std::string::npos))
        return s;
      std::string q = "'";
      for (char c : s)
        q += c == '\'' ? std::string("''") : std::string(1, c);
      return q + "'";
    }
    default:
    {
      std::string s = "[";
      const auto& l = std::get<std::vector<double>>(v);
      for (std::size_t i = 0; i < l.size(); ++i)
        s += (i ? ", " : "") + number(l[i]);
      return s + "]";
    }
  }
}

/// What a value of a parameter must be (the checked part of a table entry).
struct ParamSpec
{
  ParamType type{ ParamType::kDouble };
  Bounds bounds;              ///< numbers and list elements, in the key's (YAML) unit
  std::size_t min_size{ 0 };  ///< lists: at least this many elements
  ParamValidator validator;   ///< extra check, may be empty
};

/// `v` converted to the type of `e` (an integer to a double) and checked against its bounds, size
/// and validator; throws ParamError(name, ...). The one check every read of a parameter goes through.
inline ParamValue checkParamValue(const ParamSpec& e, const ParamValue& v, const std::string& name)
{
  const auto bad = [&](const std::string& wanted) {
    throw ParamError(name, "must be " + wanted + ", got " + describeValue(v));
  };
  const auto number = [&](double d, const std::string& what) {
    if (!std::isfinite(d))
      throw ParamError(name, "must be a finite number, got " + what);
    if (!e.bounds.contains(d))
      throw ParamError(name, "must be " + e.bounds.describe() + ", got " + what);
  };
  ParamValue out = v;
  switch (e.type)
  {
    case ParamType::kBool:
      if (!std::holds_alternative<bool>(v))
        bad("true or false");
      break;
    case ParamType::kInt:
      if (!std::holds_alternative<int>(v))
        bad("an integer");
      number(std::get<int>(v), describeValue(v));
      break;
    case ParamType::kDouble:
      if (std::holds_alternative<int>(v))
        out = static_cast<double>(std::get<int>(v));
      else if (!std::holds_alternative<double>(v))
        bad("a number");
      number(std::get<double>(out), describeValue(v));
      break;
    case ParamType::kString:
      if (!std::holds_alternative<std::string>(v))
        bad("a string");
      break;
    case ParamType::kDoubleList:
    {
      if (!std::holds_alternative<std::vector<double>>(v))
        bad("a list of numbers");
      const auto& l = std::get<std::vector<double>>(v);
      for (std::size_t i = 0; i < l.size(); ++i)
        number(l[i], formatNumber(l[i]) + " at [" + std::to_string(i) + "]");
      if (l.size() < e.min_size)
        throw ParamError(name, "must have at least " + std::to_string(e.min_size) + " numbers, got " +
                                   std::to_string(l.size()));
      break;
    }
  }
  if (e.validator)
  {
    const std::string reason = e.validator(out);
    if (!reason.empty())
      throw ParamError(name, reason);
  }
  return out;
}

/// `T` in a parameter that must not take part in template argument deduction (std::type_identity_t).
template <class T>
struct NonDeduced
{
  using type = T;
};

/// The table of one params struct S. Build it once (a function-local static) and share it.
template <class S>
class ParamTable
{
public:
  using Struct = S;  ///< the params struct of this table

  /// One parameter.
  struct Entry : ParamSpec
  {
    std::string name;                                ///< key, relative to the node's private namespace, '/'-separated
    std::string unit;                                ///< "m/s", "Hz", "-" ("" for bools and strings)
    std::string doc;                                 ///< one line
    double scale{ 1.0 };                             ///< doubles: member = YAML value * scale (e.g. deg -> rad)
    bool required{ false };                          ///< loadParams(): an unset key is an error (no default)
    std::function<ParamValue(const S&)> get;         ///< the member's value, in the YAML unit
    std::function<void(S&, const ParamValue&)> put;  ///< stores a checked value (applies scale)
  };

  // ---- building ------------------------------------------------------------------------------

  /// A number (double member); `bounds` in `unit`.
  ParamTable& add(const std::string& name, double S::*m, const std::string& unit, const std::string& doc,
                  const Bounds& bounds = Bounds::any(), ParamValidator validator = {})
  {
    return addScaled(name, m, 1.0, unit, doc, bounds, std::move(validator));
  }
  /// A number whose YAML unit differs from the member's: member = value * scale (value in `unit`).
  ParamTable& addScaled(const std::string& name, double S::*m, double scale, const std::string& unit,
                        const std::string& doc, const Bounds& bounds = Bounds::any(), ParamValidator validator = {})
  {
    return addField<double>(name, ParamType::kDouble, unit, doc, bounds, std::move(validator), scale,
                            [m](S& s) -> double& { return s.*m; });
  }
  /// An integer; `bounds` in `unit`.
  ParamTable& add(const std::string& name, int S::*m, const std::string& unit, const std::string& doc,
                  const Bounds& bounds = Bounds::any(), ParamValidator validator = {})
  {
    return addField<int>(name, ParamType::kInt, unit, doc, bounds, std::move(validator), 1.0,
                         [m](S& s) -> int& { return s.*m; });
  }
  /// A boolean.
  ParamTable& add(const std::string& name, bool S::*m, const std::string& doc)
  {
    return addField<bool>(name, ParamType::kBool, "", doc, Bounds::any(), {}, 1.0, [m](S& s) -> bool& { return s.*m; });
  }
  /// A string (e.g. a frame id: validator nonEmpty()).
  ParamTable& add(const std::string& name, std::string S::*m, const std::string& doc, ParamValidator validator = {})
  {
    return addField<std::string>(name, ParamType::kString, "", doc, Bounds::any(), std::move(validator), 1.0,
                                 [m](S& s) -> std::string& { return s.*m; });
  }
  /// A list of numbers, each inside `bounds`, at least `min_size` of them.
  ParamTable& add(const std::string& name, std::vector<double> S::*m, const std::string& unit, const std::string& doc,
                  const Bounds& bounds, std::size_t min_size = 0)
  {
    addField<std::vector<double>>(name, ParamType::kDoubleList, unit, doc, bounds, {}, 1.0,
                                  [m](S& s) -> std::vector<double>& { return s.*m; });
    entries_.back().min_size = min_size;
    return *this;
  }
  /// A member of a nested struct (S::*outer).*inner, e.g. (&EkfParams::process, &ProcessNoise::yaw); the
  /// remaining arguments are those of the add() for the inner member's type.
  template <class M, class T, class... Rest>
  ParamTable& add(const std::string& name, M S::*outer, T M::*inner, Rest&&... rest)
  {
    ParamTable<M> sub;
    sub.add(name, inner, std::forward<Rest>(rest)...);
    return adopt<M>(sub.entries().back(), [outer](S& s) -> M& { return s.*outer; });
  }
  /// Every entry of `other` (the table of a member struct S::*m, e.g. the tracker's table inside
  /// the detector node's settings), its keys prefixed with `prefix` ("tracker/" or "").
  template <class M>
  ParamTable& include(const std::string& prefix, M S::*m, const ParamTable<M>& other)
  {
    for (typename ParamTable<M>::Entry e : other.entries())
    {
      e.name = prefix + e.name;
      adopt<M>(e, [m](S& s) -> M& { return s.*m; });
    }
    return *this;
  }

  /// Marks the entry added last as required: loadParams() fails when it is not set.
  ParamTable& required()
  {
    if (entries_.empty())
      throw std::logic_error("parameter table: required() before any add()");
    entries_.back().required = true;
    return *this;
  }

  // ---- using ---------------------------------------------------------------------------------

  const std::vector<Entry>& entries() const { return entries_; }

  /// The entry of `name`, or nullptr.
  const Entry* find(const std::string& name) const
  {
    const auto it = index_.find(name);
    return it == index_.end() ? nullptr : &entries_[it->second];
  }

  /// Checks `v` against entry `e` (type, finiteness, bounds, size, validator) and stores it in s.
  /// `full_name` names the key in the error (e.g. the resolved "/ekf/rate"; default: e.name).
  /// Throws ParamError; s is unchanged then.
  void set(S& s, const Entry& e, const ParamValue& v, const std::string& full_name = "") const
  {
    e.put(s, checkParamValue(e, v, full_name.empty() ? e.name : full_name));
  }

  /// As above by key; an unknown key is a ParamError too.
  void set(S& s, const std::string& name, const ParamValue& v, const std::string& full_name = "") const
  {
    const Entry* e = find(name);
    if (!e)
      throw ParamError(full_name.empty() ? name : full_name, "is not a parameter of this component");
    set(s, *e, v, full_name);
  }

  /// The value of entry `name` in s (YAML unit). Throws ParamError for an unknown key.
  ParamValue get(const S& s, const std::string& name) const
  {
    const Entry* e = find(name);
    if (!e)
      throw ParamError(name, "is not a parameter of this component");
    return e->get(s);
  }

  /// Checks every entry's value in s (bounds, size, validator): the per-key part of a struct's
  /// validate(). Throws ParamError naming the first bad key as `prefix'name'`, e.g. check(p, "ekf
  /// parameter ") -> "ekf parameter 'jump_yaw': must be > 0, got 0 (a double)".
  void check(const S& s, const std::string& prefix = "") const
  {
    for (const Entry& e : entries_)
      checkParamValue(e, e.get(s), prefix + "'" + e.name + "'");
  }

  /// The documented YAML template of s (default: the struct's defaults): per entry
  /// "# doc [unit] (min..max)" then "name: value"; keys with '/' are nested mappings.
  std::string yamlTemplate(const S& s = S{}) const
  {
    // Group by path, in the order of first appearance.
    struct Node
    {
      std::vector<std::string> order;
      std::map<std::string, Node> children;
      const Entry* entry{ nullptr };
    };
    Node root;
    for (const Entry& e : entries_)
    {
      Node* n = &root;
      std::size_t start = 0;
      while (true)
      {
        const std::size_t slash = e.name.find('/', start);
        const std::string part = e.name.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
        if (!n->children.count(part))
          n->order.push_back(part);
        n = &n->children[part];
        if (slash == std::string::npos)
          break;
        start = slash + 1;
      }
      n->entry = &e;
    }
    std::string out;
    const std::function<void(const Node&, const std::string&)> print = [&](const Node& n, const std::string& indent) {
      for (const std::string& key : n.order)
      {
        const Node& c = n.children.at(key);
        if (c.entry)
        {
          const Entry& e = *c.entry;
          out += indent + "# " + e.doc;
          if (!e.unit.empty())
            out += " [" + e.unit + "]";
          if ((e.type == ParamType::kDouble || e.type == ParamType::kInt || e.type == ParamType::kDoubleList) &&
              !e.bounds.unbounded())
            out += " (" + e.bounds.range() + ")";
          out += "\n" + indent + key + ": " + yamlValue(e.get(s)) + "\n";
        }
        else
        {
          out += indent + key + ":\n";
          print(c, indent + "  ");
        }
      }
    };
    print(root, "");
    return out;
  }

private:
  template <class M>
  friend class ParamTable;

  template <class T>
  ParamTable& addField(const std::string& name, ParamType type, const std::string& unit, const std::string& doc,
                       const Bounds& bounds, ParamValidator validator, double scale, std::function<T&(S&)> ref)
  {
    Entry e;
    e.name = name;
    e.type = type;
    e.unit = unit;
    e.doc = doc;
    e.bounds = bounds;
    e.scale = scale;
    e.validator = std::move(validator);
    e.get = [ref, scale](const S& s) -> ParamValue {
      const T& v = ref(const_cast<S&>(s));  // read only
      if constexpr (std::is_same_v<T, double>)
        return v / scale;
      else
        return v;
    };
    e.put = [ref, scale](S& s, const ParamValue& v) {
      if constexpr (std::is_same_v<T, double>)
        ref(s) = std::get<double>(v) * scale;
      else
        ref(s) = std::get<T>(v);
    };
    return push(std::move(e));
  }

  /// An entry of a member struct's table, reached through `ref`.
  template <class M>
  ParamTable& adopt(const typename ParamTable<M>::Entry& in, std::function<M&(S&)> ref)
  {
    Entry e;
    e.name = in.name;
    e.type = in.type;
    e.unit = in.unit;
    e.doc = in.doc;
    e.bounds = in.bounds;
    e.min_size = in.min_size;
    e.scale = in.scale;
    e.validator = in.validator;
    e.required = in.required;
    const auto get = in.get;
    const auto put = in.put;
    e.get = [ref, get](const S& s) { return get(ref(const_cast<S&>(s))); };
    e.put = [ref, put](S& s, const ParamValue& v) { put(ref(s), v); };
    return push(std::move(e));
  }

  ParamTable& push(Entry e)
  {
    if (index_.count(e.name))
      throw std::logic_error("parameter table: key '" + e.name + "' added twice");
    index_[e.name] = entries_.size();
    entries_.push_back(std::move(e));
    return *this;
  }

  std::vector<Entry> entries_;
  std::map<std::string, std::size_t> index_;
};

}  // namespace trolley

#endif  // TROLLEY_COMMON_PARAM_TABLE_H
