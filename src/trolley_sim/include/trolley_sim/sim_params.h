#ifndef TROLLEY_SIM_SIM_PARAMS_H
#define TROLLEY_SIM_SIM_PARAMS_H

/// @file sim_params.h
/// Parameters of the headless simulator core (no ROS). Defaults are member initialisers and
/// match config/sim.yaml; validate() throws std::invalid_argument naming the bad parameter.

#include <string>

#include "trolley_common/param_table.h"

namespace trolley_sim
{

/// Drive and ground model of one differential-drive robot.
struct RobotParams
{
  double velocity_lag{ 0.10 };       ///< first-order time constant of the wheel speeds [s] (0 = none)
  double max_accel{ 1.0 };           ///< |dv/dt| limit of the direct-mode command [m/s^2]
  double max_angular_accel{ 2.0 };   ///< |domega/dt| limit of the direct-mode command [rad/s^2]
  double max_wheel_speed{ 20.0 };    ///< saturation of each wheel [rad/s]
  double slip_sigma{ 0.02 };         ///< std-dev of the relative longitudinal slip [-]
  double yaw_slip_sigma{ 0.03 };     ///< std-dev of the relative yaw-rate slip [-]
  double slip_time_constant{ 0.5 };  ///< correlation time of the slip (Ornstein-Uhlenbeck) [s]
  double height{ 0.40 };             ///< chassis height seen by the LiDARs [m]
  /// The drives' watchdog [s]. Direct mode: an older (v, omega) command counts as zero (ramped at
  /// max_accel). Driver mode: an older wheel command (the drive emulator, e.g. its nodelet manager,
  /// is gone) makes each drive quick-stop by itself at quick_stop_deceleration, as a CiA 402 drive
  /// does on an RPDO timeout.
  double command_timeout{ 0.5 };
  /// Driver mode: each wheel's deceleration in the drive's own quick stop [rad/s^2 of the wheel]
  /// (as quick_stop_deceleration, 0x6085, in config/base_driver.yaml).
  double quick_stop_deceleration{ 60.0 };
};

/// The trolley stack: a stiff spring-damper along the axis between the rotation centres,
/// acting on each robot through the ground admittance of its wheels.
struct StackParams
{
  bool enabled{ true };                      ///< false: two independent robots
  double stiffness{ 20000.0 };               ///< k along the stack axis [N/m]
  double damping{ 2000.0 };                  ///< c along the stack axis [N s/m]
  double longitudinal_admittance{ 1.0e-4 };  ///< robot drag along its heading per force [m/(N s)]
  double lateral_admittance{ 2.0e-5 };       ///< robot drag across its heading (skid) per force [m/(N s)]
  double detach_distance{ 0.10 };            ///< |r - l| beyond this detaches the stack [m]
  double detach_bearing{ 0.7854 };           ///< |phi| beyond this detaches the stack [rad]
};

/// Social-force pedestrians (Helbing & Molnar).
struct PeopleParams
{
  double radius{ 0.25 };               ///< body radius [m]
  double entry_clearance{ 1.0 };       ///< one-way people enter only this far from the assembly [m]
  double height{ 1.75 };               ///< [m]
  double relaxation_time{ 0.5 };       ///< tau of the driving force [s]
  double person_strength{ 2.0 };       ///< A between people [m/s^2]
  double person_range{ 0.3 };          ///< B between people [m]
  double wall_strength{ 5.0 };         ///< A of walls [m/s^2]
  double wall_range{ 0.2 };            ///< B of walls [m]
  double robot_strength{ 4.0 };        ///< A of the robots and the stack [m/s^2]
  double robot_range{ 0.3 };           ///< B of the robots and the stack [m]
  double interaction_distance{ 2.0 };  ///< forces beyond this distance are ignored [m]
  double anticipation_time{ 2.0 };     ///< people evade the predicted closest approach within [s]
  double anisotropy{ 0.3 };            ///< lambda: weight of obstacles behind [0, 1]
  double deflection{ 0.6 };            ///< tangential share of the people/body repulsion [-]
  double max_speed_factor{ 1.3 };      ///< speed cap relative to the desired speed [-]
  double waypoint_tolerance{ 0.4 };    ///< a waypoint counts as reached within this distance [m]
  /// Queueing behind the assembly: a person walking up behind a body that is in their way and not
  /// coming toward them overtakes it only where a wall leaves room to pass beside it (now and where
  /// the body will be when they draw level); otherwise they walk behind it at its speed.
  double follow_lookahead{ 4.0 };  ///< bodies this far ahead (gap along the walk) are considered [m]
  double follow_gap{ 0.6 };        ///< gap kept behind a body that cannot be passed [m]
  double follow_time{ 1.0 };       ///< time constant of closing that gap [s]
  double pass_clearance{ 0.15 };   ///< lateral clearance wanted beside the body and the wall [m]
  /// A person who has waited this long behind a body that stands still and cannot be passed (or been
  /// held in place within 1 m of it, walking at under a fifth of their speed) turns
  /// round and walks their route back (a one-way walker leaves through the door they came in by):
  /// people do not wait forever for an assembly that itself waits for them [s].
  double queue_patience{ 5.0 };
};

/// Ouster OS1-like LiDAR.
struct LidarParams
{
  int rings{ 16 };                 ///< vertical channels (128 for the full OS1-128)
  int columns{ 1024 };             ///< horizontal samples per revolution
  double vertical_fov{ 0.7854 };   ///< symmetric vertical field of view [rad] (45 deg)
  double min_range{ 0.3 };         ///< [m]
  double max_range{ 60.0 };        ///< [m]
  double range_sigma{ 0.025 };     ///< std-dev of the range noise [m]
  double rate{ 10.0 };             ///< scans per second [Hz]
  bool ground_returns{ true };     ///< return floor hits (as a real sensor does)
  double intensity_floor{ 15.0 };  ///< intensity by material [-]
  double intensity_wall{ 40.0 };
  double intensity_person{ 25.0 };
  double intensity_robot{ 60.0 };
  double intensity_stack{ 80.0 };
  double intensity_marker{ 3000.0 };  ///< the retro-reflective marker
  double intensity_sigma{ 0.05 };     ///< relative intensity noise [-]
};

/// AMCL-like localization output.
struct LocalizationParams
{
  double rate{ 10.0 };            ///< [Hz]
  double position_sigma{ 0.02 };  ///< [m]
  double yaw_sigma{ 0.01745 };    ///< [rad] (1 deg)
  double latency{ 0.05 };         ///< publication delay after the measurement time [s]
};

/// Runaway detection (the campaign's "no robot moving without a controller"). A robot has no
/// controller while its newest /<robot>/cmd_vel -- and in driver mode also its base driver's newest
/// /<robot>/odom -- is older than `controller_timeout`. It moves while its true |v| > `speed` or
/// |omega| > `yaw_rate`. Moving without a controller for longer than `time` (continuously) raises
/// one RUNAWAY event; the episode ends (INFO event) when it stops or its controller is back.
struct RunawayParams
{
  double speed{ 0.05 };              ///< |v| above this is moving [m/s]
  double yaw_rate{ 0.1 };            ///< |omega| above this is moving [rad/s]
  double controller_timeout{ 0.5 };  ///< older cmd_vel (driver mode: or odom) = no controller [s]
  double time{ 1.0 };                ///< moving without a controller this long -> RUNAWAY [s]
};

/// Everything the core needs.
struct SimParams
{
  double dt{ 0.01 };                 ///< physics step [s]
  double wall_height{ 2.0 };         ///< height of the map's occupied cells [m]
  int occupied_threshold{ 65 };      ///< OccupancyGrid value at or above which a cell is a wall
  bool unknown_is_obstacle{ true };  ///< unknown (-1) cells are walls
  RobotParams robot;
  StackParams stack;
  PeopleParams people;
  LidarParams lidar;
  LocalizationParams localization;
  RunawayParams runaway;

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
};

/// The parameter table of SimParams (trolley_common/param_table.h): every field with its key as in
/// config/sim.yaml (nested keys joined by '/'), each documented in sim_params.h above and in
/// config/sim.yaml. The nodelet reads it from its private namespace (a wrong type fails naming the
/// key); the ranges are validate()'s.
const trolley::ParamTable<SimParams>& simParamTable();

/// Calls `visit(key, field)` for every entry of simParamTable() (fields are double, int or bool);
/// a value the visitor changes is stored back.
template <typename Visitor>
void visitParams(SimParams& p, Visitor&& visit)
{
  for (const auto& e : simParamTable().entries())
    switch (e.type)
    {
      case trolley::ParamType::kDouble:
      {
        double v = std::get<double>(e.get(p));
        visit(e.name, v);
        e.put(p, trolley::ParamValue(v));
        break;
      }
      case trolley::ParamType::kInt:
      {
        int v = std::get<int>(e.get(p));
        visit(e.name, v);
        e.put(p, trolley::ParamValue(v));
        break;
      }
      case trolley::ParamType::kBool:
      {
        bool v = std::get<bool>(e.get(p));
        visit(e.name, v);
        e.put(p, trolley::ParamValue(v));
        break;
      }
      default:
        break;
    }
}

}  // namespace trolley_sim

#endif  // TROLLEY_SIM_SIM_PARAMS_H
