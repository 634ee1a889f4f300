#ifndef TROLLEY_LOCALIZATION_NODELET_PARAMS_H
#define TROLLEY_LOCALIZATION_NODELET_PARAMS_H

/// @file params.h
/// ROS side only: the localizer's parameters (config/localization.yaml) read through the parameter
/// tables (trolley::ParamTable: nodeSettingsTable() and the core's localizerParamTable()), then
/// validated; a bad value throws trolley::ParamError / std::invalid_argument naming the key.

#include <ros/ros.h>

#include "node_settings.h"
#include "trolley_common/ros_param_table.h"
#include "trolley_localization/localizer_params.h"

namespace trolley_localization
{

/// Loads and validates everything under the nodelet's private namespace.
inline void loadParams(const ros::NodeHandle& pnh, NodeSettings& s, trolley::localization::LocalizerParams& p)
{
  trolley::loadParams(pnh, nodeSettingsTable(), s);
  trolley::loadParams(pnh, trolley::localization::localizerParamTable(), p);
  s.validate();
  s.resolveDefaults();
  s.toCore(p);
  p.validate();
}

}  // namespace trolley_localization

#endif  // TROLLEY_LOCALIZATION_NODELET_PARAMS_H
