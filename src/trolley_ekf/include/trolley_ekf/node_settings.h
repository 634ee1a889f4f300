#ifndef TROLLEY_EKF_NODE_SETTINGS_H
#define TROLLEY_EKF_NODE_SETTINGS_H

/// @file node_settings.h
/// The EKF nodelet's own settings (output rate, frames) and their parameter table (no ROS): the
/// filter's parameters are EkfParams (async_filter.h, ekfParamTable()).

#include <string>

#include "trolley_common/param_table.h"

namespace trolley_ekf
{

/// ROS-side settings of EkfNodelet (config/ekf.yaml, "ROS side").
struct NodeSettings
{
  double rate{ 50.0 };                                      ///< output rate [Hz] (ROS time)
  std::string map_frame{ "map" };                           ///< frame of the poses and the output
  std::string assembly_frame{ "assembly" };                 ///< child frame of the published tf
  std::string follower_base_frame{ "follower/base_link" };  ///< frame of the marker measurement
  bool publish_tf{ true };                                  ///< publish map -> assembly
  double future_tolerance{ 0.5 };                           ///< measurements stamped further ahead are rejected [s]

  /// Throws trolley::ParamError naming the first bad setting.
  void validate() const;
};

/// The table of NodeSettings.
inline const trolley::ParamTable<NodeSettings>& nodeSettingsTable()
{
  using S = NodeSettings;
  static const auto t =
      trolley::ParamTable<S>()
          .add("rate", &S::rate, "Hz", "output rate of /trolley/state and tf on ROS time", trolley::Bounds::positive())
          .add("map_frame", &S::map_frame, "frame of the localization poses and of the output", trolley::nonEmpty())
          .add("assembly_frame", &S::assembly_frame, "child frame of the published tf", trolley::nonEmpty())
          .add("follower_base_frame", &S::follower_base_frame, "frame of the marker measurement", trolley::nonEmpty())
          .add("publish_tf", &S::publish_tf, "publish tf map -> assembly")
          .add("future_tolerance", &S::future_tolerance, "s", "measurements stamped further ahead are dropped",
               trolley::Bounds::nonNegative());
  return t;
}

inline void NodeSettings::validate() const
{
  nodeSettingsTable().check(*this, "ekf parameter ");
}

}  // namespace trolley_ekf

#endif  // TROLLEY_EKF_NODE_SETTINGS_H
