#ifndef TROLLEY_DESCRIPTION_BRIDGE_SETTINGS_H
#define TROLLEY_DESCRIPTION_BRIDGE_SETTINGS_H

/// @file bridge_settings.h
/// joint_state_bridge's parameters and their table (no ROS): ~robot (required), ~rate.

#include <string>

#include "trolley_common/param_table.h"

namespace trolley_description
{

struct BridgeSettings
{
  std::string robot;    ///< "leader" or "follower" (required)
  double rate{ 10.0 };  ///< joint_states rate, ROS time [Hz]
};

inline const trolley::ParamTable<BridgeSettings>& bridgeSettingsTable()
{
  using S = BridgeSettings;
  static const auto t = trolley::ParamTable<S>()
                            .add("robot", &S::robot, "the robot whose joints are bridged",
                                 trolley::oneOf({ "leader", "follower" }))
                            .required()
                            .add("rate", &S::rate, "Hz", "joint_states rate on ROS time",
                                 trolley::Bounds{ 0.0, 1000.0, true, false });
  return t;
}

}  // namespace trolley_description

#endif  // TROLLEY_DESCRIPTION_BRIDGE_SETTINGS_H
