#ifndef TROLLEY_COMMON_RECONFIGURE_TABLE_H
#define TROLLEY_COMMON_RECONFIGURE_TABLE_H

/// @file reconfigure_table.h
/// dynamic_reconfigure through a parameter table (param_table.h), generically: the generated
/// `<Name>Config` lists its parameters (`__getParamDescriptions__()`: name, type "double" / "int" /
/// "bool" / "str", and the member each fills), and they are matched to table entries by name. No
/// ROS include here: the Config type is a template parameter (its header is the package's own), so
/// gtests use a hand-written Config with the same interface. The nodelet side (a WARN per rejected
/// key) is trolley::reconfigure() in ros_param_table.h.
/// @code
///   // in the dynamic_reconfigure callback, under the nodelet's mutex:
///   Params p = core_.params();
///   const auto r = trolley::applyReconfigure(paramsTable(), config, p, [](const Params& q) { q.validate(); });
///   if (!r.applied.empty()) core_.setParams(p);
///   // r.rejected: each refused key with its reason; `config` holds the old value of each (reported back)
/// @endcode

#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "trolley_common/param_table.h"

namespace trolley
{

/// A key of a reconfigure request that was refused; its old value is back in the Config.
struct ReconfigureRejection
{
  std::string key;
  std::string reason;
  ParamValue kept;  ///< the value kept (and reported back)
};

/// What applyReconfigure() did.
struct ReconfigureResult
{
  std::vector<std::string> applied;            ///< keys whose new value is now in the struct
  std::vector<ReconfigureRejection> rejected;  ///< keys refused (the struct keeps their old value)
};

namespace detail
{
/// The Config's value of description `d` as a ParamValue; false for a type the table cannot hold.
template <class Config, class Desc>
bool readConfig(const Desc& d, const Config& config, ParamValue& out)
{
  if (const auto* p = dynamic_cast<const typename Config::template ParamDescription<double>*>(&d))
    out = config.*(p->field);
  else if (const auto* p = dynamic_cast<const typename Config::template ParamDescription<int>*>(&d))
    out = config.*(p->field);
  else if (const auto* p = dynamic_cast<const typename Config::template ParamDescription<bool>*>(&d))
    out = config.*(p->field);
  else if (const auto* p = dynamic_cast<const typename Config::template ParamDescription<std::string>*>(&d))
    out = config.*(p->field);
  else
    return false;
  return true;
}

/// Writes `v` into the Config's member of description `d` (converting a number to the member's type).
template <class Config, class Desc>
void writeConfig(const Desc& d, Config& config, const ParamValue& v)
{
  const auto num = [&v]() {
    return std::holds_alternative<int>(v)      ? static_cast<double>(std::get<int>(v))
           : std::holds_alternative<double>(v) ? std::get<double>(v)
                                               : 0.0;
  };
  if (const auto* p = dynamic_cast<const typename Config::template ParamDescription<double>*>(&d))
    config.*(p->field) = num();
  else if (const auto* p = dynamic_cast<const typename Config::template ParamDescription<int>*>(&d))
    config.*(p->field) = static_cast<int>(num());
  else if (const auto* p = dynamic_cast<const typename Config::template ParamDescription<bool>*>(&d))
    config.*(p->field) = std::holds_alternative<bool>(v) && std::get<bool>(v);
  else if (const auto* p = dynamic_cast<const typename Config::template ParamDescription<std::string>*>(&d))
    config.*(p->field) = std::holds_alternative<std::string>(v) ? std::get<std::string>(v) : std::string();
}
}  // namespace detail

/// Applies the keys of `config` that are entries of `table` and differ from `s` to `s`, each
/// checked as at start-up (ParamTable::set()); then `validate` (the struct's cross-field checks)
/// on the result. A refused key keeps its old value in `s` and gets it back in `config` (so the
/// reconfigure GUI shows what runs). When `validate` throws, the whole set is refused: every
/// changed key is restored in `config` and `s` is unchanged. Keys of `config` that are not in
/// `table` are left alone (they belong to another table of the same node).
template <class Config, class S>
ReconfigureResult applyReconfigure(const ParamTable<S>& table, Config& config, S& s,
                                   const typename NonDeduced<std::function<void(const S&)>>::type& validate = {})
{
  ReconfigureResult result;
  S next = s;
  std::vector<std::pair<const typename Config::AbstractParamDescription*, ParamValue>> changed;
  for (const auto& d : Config::__getParamDescriptions__())
  {
    const auto* e = table.find(d->name);
    ParamValue v;
    if (!e || !detail::readConfig(*d, config, v))
      continue;
    ParamValue old = e->get(next);
    if (v == old)
      continue;
    try
    {
      table.set(next, *e, v);
      changed.emplace_back(d.get(), old);
      result.applied.push_back(d->name);
    }
    catch (const ParamError& err)
    {
      detail::writeConfig(*d, config, old);
      result.rejected.push_back({ d->name, err.reason(), old });
    }
  }
  if (validate && !changed.empty())
  {
    try
    {
      validate(next);
    }
    catch (const std::invalid_argument& err)
    {
      for (const auto& [d, old] : changed)
      {
        detail::writeConfig(*d, config, old);
        result.rejected.push_back({ d->name, err.what(), old });
      }
      result.applied.clear();
      return result;
    }
  }
  s = next;
  return result;
}

/// Writes the values of `s` into every key of `config` that is an entry of `table` (e.g. to start
/// the reconfigure server from the values loaded at start-up: server.updateConfig(config)).
template <class Config, class S>
void toConfig(const ParamTable<S>& table, const S& s, Config& config)
{
  for (const auto& d : Config::__getParamDescriptions__())
    if (const auto* e = table.find(d->name))
      detail::writeConfig(*d, config, e->get(s));
}

/// The Config's defaults (the .cfg file's), by key: for the drift gtests (a struct default that
/// differs from its .cfg default fails them).
template <class Config>
std::vector<std::pair<std::string, ParamValue>> configDefaults()
{
  std::vector<std::pair<std::string, ParamValue>> out;
  const Config& def = Config::__getDefault__();
  for (const auto& d : Config::__getParamDescriptions__())
  {
    ParamValue v;
    if (detail::readConfig(*d, def, v))
      out.emplace_back(d->name, v);
  }
  return out;
}

}  // namespace trolley

#endif  // TROLLEY_COMMON_RECONFIGURE_TABLE_H
