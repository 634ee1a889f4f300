#ifndef TROLLEY_SIM_SIM_PARAMS_H
#define TROLLEY_SIM_SIM_PARAMS_H

/// @file sim_params.h
/// Parameters of the headless simulator core (no ROS). Defaults are member initialisers and
/// match config/sim.yaml; validate() throws std::invalid_argument naming the bad parameter.

#include <string>

namespace trolley_sim
{

/// Drive and ground model of one differential-drive robot.
struct RobotParams
{
  double velocity_lag{ 0.10 };      ///< first-order time constant of the wheel speeds [s] (0 = none)
  double max_accel{ 1.0 };          ///< |dv/dt| limit of the direct-mode command [m/s^2]
  double max_angular_accel{ 2.0 };  ///< |domega/dt| limit of the direct-mode command [rad/s^2]
  double max_wheel_speed{ 20.0 };   ///< saturation of each wheel [rad/s]
  double slip_sigma{ 0.02 };        ///< std-dev of the relative longitudinal slip [-]
  double yaw_slip_sigma{ 0.03 };    ///< std-dev of the relative yaw-rate slip [-]
  double slip_time_constant{ 0.5 }; ///< correlation time of the slip (Ornstein-Uhlenbeck) [s]
  double height{ 0.40 };            ///< chassis height seen by the LiDARs [m]
  double command_timeout{ 0.5 };    ///< a command older than this is replaced by zero [s]
};

/// The trolley stack: a stiff spring-damper along the axis between the rotation centres,
/// acting on each robot through the ground admittance of its wheels.
struct StackParams
{
  bool enabled{ true };                   ///< false: two independent robots
  double stiffness{ 20000.0 };            ///< k along the stack axis [N/m]
  double damping{ 2000.0 };               ///< c along the stack axis [N s/m]
  double longitudinal_admittance{ 1.0e-4 }; ///< robot drag along its heading per force [m/(N s)]
  double lateral_admittance{ 2.0e-5 };    ///< robot drag across its heading (skid) per force [m/(N s)]
  double detach_distance{ 0.10 };         ///< |r - l| beyond this detaches the stack [m]
  double detach_bearing{ 0.7854 };        ///< |phi| beyond this detaches the stack [rad]
};

/// Social-force pedestrians (Helbing & Molnar).
struct PeopleParams
{
  double radius{ 0.25 };             ///< body radius [m]
  double entry_clearance{ 1.0 };     ///< one-way people enter only this far from the assembly [m]
  double height{ 1.75 };             ///< [m]
  double relaxation_time{ 0.5 };     ///< tau of the driving force [s]
  double person_strength{ 2.0 };     ///< A between people [m/s^2]
  double person_range{ 0.3 };        ///< B between people [m]
  double wall_strength{ 5.0 };       ///< A of walls [m/s^2]
  double wall_range{ 0.2 };          ///< B of walls [m]
  double robot_strength{ 4.0 };      ///< A of the robots and the stack [m/s^2]
  double robot_range{ 0.3 };         ///< B of the robots and the stack [m]
  double interaction_distance{ 2.0 };///< forces beyond this distance are ignored [m]
  double anticipation_time{ 2.0 };   ///< people evade the predicted closest approach within [s]
  double anisotropy{ 0.3 };          ///< lambda: weight of obstacles behind [0, 1]
  double deflection{ 0.6 };          ///< tangential share of the people/body repulsion [-]
  double max_speed_factor{ 1.3 };    ///< speed cap relative to the desired speed [-]
  double waypoint_tolerance{ 0.4 };  ///< a waypoint counts as reached within this distance [m]
  /// Queueing behind the assembly: a person walking up behind a body that is in their way and not
  /// coming toward them overtakes it only where a wall leaves room to pass beside it (now and where
  /// the body will be when they draw level); otherwise they walk behind it at its speed.
  double follow_lookahead{ 4.0 };    ///< bodies this far ahead (gap along the walk) are considered [m]
  double follow_gap{ 0.6 };          ///< gap kept behind a body that cannot be passed [m]
  double follow_time{ 1.0 };         ///< time constant of closing that gap [s]
  double pass_clearance{ 0.15 };     ///< lateral clearance wanted beside the body and the wall [m]
};

/// Ouster OS1-like LiDAR.
struct LidarParams
{
  int rings{ 16 };                   ///< vertical channels (128 for the full OS1-128)
  int columns{ 1024 };               ///< horizontal samples per revolution
  double vertical_fov{ 0.7854 };     ///< symmetric vertical field of view [rad] (45 deg)
  double min_range{ 0.3 };           ///< [m]
  double max_range{ 60.0 };          ///< [m]
  double range_sigma{ 0.025 };       ///< std-dev of the range noise [m]
  double rate{ 10.0 };               ///< scans per second [Hz]
  bool ground_returns{ true };       ///< return floor hits (as a real sensor does)
  double intensity_floor{ 15.0 };    ///< intensity by material [-]
  double intensity_wall{ 40.0 };
  double intensity_person{ 25.0 };
  double intensity_robot{ 60.0 };
  double intensity_stack{ 80.0 };
  double intensity_marker{ 3000.0 }; ///< the retro-reflective marker
  double intensity_sigma{ 0.05 };    ///< relative intensity noise [-]
};

/// AMCL-like localization output.
struct LocalizationParams
{
  double rate{ 10.0 };               ///< [Hz]
  double position_sigma{ 0.02 };     ///< [m]
  double yaw_sigma{ 0.01745 };       ///< [rad] (1 deg)
  double latency{ 0.05 };            ///< publication delay after the measurement time [s]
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

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
};

}  // namespace trolley_sim

#endif  // TROLLEY_SIM_SIM_PARAMS_H
