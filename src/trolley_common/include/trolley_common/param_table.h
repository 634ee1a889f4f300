#ifndef TROLLEY_COMMON_PARAM_TABLE_H
#define TROLLEY_COMMON_PARAM_TABLE_H

/// @file param_table.h
/// ROS side only (nodelet): one table of parameter keys bound to the fields they fill, read with a
/// type check. `NodeHandle::param()` silently keeps the default when a value has the wrong type
/// (`rate: abc`) and passes NaN on; here a key that is set must have the field's type (a double also
/// takes an integer) and a number must be finite, otherwise load() throws std::invalid_argument
/// naming the key. A key that is not set keeps the field's default.
/// Used by the EKF and NMPC nodelets.

#include <ros/ros.h>

#include "trolley_common/ros_params.h"

#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace trolley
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
      if (std::visit([&](auto* f) { return readParam(nh, key, *f); }, field))
        ++found;
    }
    return found;
  }

private:
  ParamTable& push(const std::string& key, Field field)
  {
    entries_.emplace_back(key, field);
    return *this;
  }

  std::vector<std::pair<std::string, Field>> entries_;
};

}  // namespace trolley

#endif  // TROLLEY_COMMON_PARAM_TABLE_H
