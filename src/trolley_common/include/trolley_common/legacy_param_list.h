#ifndef TROLLEY_COMMON_LEGACY_PARAM_LIST_H
#define TROLLEY_COMMON_LEGACY_PARAM_LIST_H

/// @file legacy_param_list.h
/// TRANSITIONAL (removed once trolley_ekf and trolley_nmpc use their ParamTable): the former
/// key -> field list of those nodelets. New code uses ParamTable (param_table.h).

#include <ros/ros.h>

#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "trolley_common/ros_params.h"

namespace trolley
{
class LegacyParamList
{
public:
  using Field = std::variant<double*, int*, bool*, std::string*>;
  LegacyParamList& add(const std::string& key, double& f) { return push(key, &f); }
  LegacyParamList& add(const std::string& key, int& f) { return push(key, &f); }
  LegacyParamList& add(const std::string& key, bool& f) { return push(key, &f); }
  LegacyParamList& add(const std::string& key, std::string& f) { return push(key, &f); }
  int load(const ros::NodeHandle& nh) const
  {
    int found = 0;
    for (const auto& [key, field] : entries_)
      found += std::visit([&](auto* f) { return readParam(nh, key, *f); }, field) ? 1 : 0;
    return found;
  }

private:
  LegacyParamList& push(const std::string& key, Field f)
  {
    entries_.emplace_back(key, f);
    return *this;
  }
  std::vector<std::pair<std::string, Field>> entries_;
};
}  // namespace trolley

#endif  // TROLLEY_COMMON_LEGACY_PARAM_LIST_H
