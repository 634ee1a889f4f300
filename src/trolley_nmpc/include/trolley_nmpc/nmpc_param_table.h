#ifndef TROLLEY_NMPC_NMPC_PARAM_TABLE_H
#define TROLLEY_NMPC_NMPC_PARAM_TABLE_H

/// @file nmpc_param_table.h
/// The NMPC's parameter tables (trolley_common/param_table.h, no ROS): the keys of
/// config/nmpc.yaml, bound to NmpcParams, the nodelet's NodeSettings (with the supervisor's
/// timeouts) and a base driver's DriveLimits. cfg/Nmpc.cfg's keys are entries of nmpcParamTable().

#include <string>

#include "trolley_common/param_table.h"
#include "trolley_nmpc/cycle_supervisor.h"
#include "trolley_nmpc/nmpc_params.h"

namespace trolley_nmpc
{

/// ROS-side settings of NmpcNodelet that are not part of the controller.
struct NodeSettings
{
  double rate{ 30.0 };                                     ///< control rate [Hz]; NmpcParams::control_period = 1 / rate
  std::string frame_id{ "map" };                           ///< frame of the state, path and plans
  std::string leader_driver{ "/leader_base_driver" };      ///< namespace of the leader driver's parameters
  std::string follower_driver{ "/follower_base_driver" };  ///< namespace of the follower driver's parameters
  SupervisorSettings supervision;                          ///< the cycle supervisor's timeouts (same namespace)
  double people_timeout{ 0.5 };                            ///< /trolley/obstacles older than this is ignored [s]
  double unknown_moving_speed{ 0.3 };                      ///< CLASS_UNKNOWN tracks faster than this are people [m/s]
  /// The last cycle's cmd_vel re-published at this rate between cycles (CycleSupervisor::repeatCommand()); 0:
  /// only the cycles' own; else above `rate` (validate()) [Hz]
  double cmd_repeat_rate{ 0.0 };

  /// Throws trolley::ParamError naming the first bad setting (the supervisor's: its validate()).
  void validate() const;
};

/// TrackingPathPublisherNodelet's settings: the paper's tracking reference (trackingPath()).
struct TrackingPathSettings
{
  std::string frame_id{ "map" };     ///< frame of the published path
  double start_x{ 0.0 };             ///< [m]
  double start_y{ 0.0 };             ///< [m]
  double start_heading_deg{ 0.41 };  ///< [deg]
  double curvature{ 0.44 };          ///< of the first arc, the second has the opposite sign [1/m]
  double sweep_deg{ 85.24 };         ///< of each arc [deg]
  int waypoints{ 30 };               ///< [-]
};
const trolley::ParamTable<TrackingPathSettings>& trackingPathTable();

/// NmpcParams (every key of config/nmpc.yaml that the controller uses).
const trolley::ParamTable<NmpcParams>& nmpcParamTable();
/// A base driver's limits, read from its namespace (`linear/max_acceleration`, ...).
const trolley::ParamTable<DriveLimits>& driveLimitsTable();
/// The nodelet's settings, including supervisorSettingsTable() at the top level.
const trolley::ParamTable<NodeSettings>& nodeSettingsTable();
/// SupervisorSettings.
const trolley::ParamTable<SupervisorSettings>& supervisorSettingsTable();

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_NMPC_PARAM_TABLE_H
