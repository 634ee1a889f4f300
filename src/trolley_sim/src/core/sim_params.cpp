/// @file sim_params.cpp
/// The parameter table of SimParams (sim_params.h).

#include "trolley_sim/sim_params.h"

namespace trolley_sim
{

const trolley::ParamTable<SimParams>& simParamTable()
{
  using P = SimParams;
  // Units and docs as in the field comments of sim_params.h; ranges: SimParams::validate().
  static const auto t =
      trolley::ParamTable<P>()
          .add("dt", &P::dt, "s", "physics step")
          .add("wall_height", &P::wall_height, "m", "height of the map's occupied cells")
          .add("occupied_threshold", &P::occupied_threshold, "-",
               "OccupancyGrid value at or above which a cell is a wall")
          .add("unknown_is_obstacle", &P::unknown_is_obstacle, "unknown (-1) cells are walls")
          .add("robot/velocity_lag", &P::robot, &RobotParams::velocity_lag, "s",
               "first-order time constant of the wheel speeds [s] (0 = none)")
          .add("robot/max_accel", &P::robot, &RobotParams::max_accel, "m/s^2",
               "|dv/dt| limit of the direct-mode command")
          .add("robot/max_angular_accel", &P::robot, &RobotParams::max_angular_accel, "rad/s^2",
               "|domega/dt| limit of the direct-mode command")
          .add("robot/max_wheel_speed", &P::robot, &RobotParams::max_wheel_speed, "rad/s", "saturation of each wheel")
          .add("robot/slip_sigma", &P::robot, &RobotParams::slip_sigma, "-",
               "std-dev of the relative longitudinal slip")
          .add("robot/yaw_slip_sigma", &P::robot, &RobotParams::yaw_slip_sigma, "-",
               "std-dev of the relative yaw-rate slip")
          .add("robot/slip_time_constant", &P::robot, &RobotParams::slip_time_constant, "s",
               "correlation time of the slip (Ornstein-Uhlenbeck)")
          .add("robot/height", &P::robot, &RobotParams::height, "m", "chassis height seen by the LiDARs")
          .add("robot/command_timeout", &P::robot, &RobotParams::command_timeout, "-", "robot/command_timeout")
          .add("robot/quick_stop_deceleration", &P::robot, &RobotParams::quick_stop_deceleration, "-",
               "robot/quick_stop_deceleration")
          .add("stack/enabled", &P::stack, &StackParams::enabled, "false: two independent robots")
          .add("stack/stiffness", &P::stack, &StackParams::stiffness, "N/m", "k along the stack axis")
          .add("stack/damping", &P::stack, &StackParams::damping, "N s/m", "c along the stack axis")
          .add("stack/longitudinal_admittance", &P::stack, &StackParams::longitudinal_admittance, "m/(N s)",
               "robot drag along its heading per force")
          .add("stack/lateral_admittance", &P::stack, &StackParams::lateral_admittance, "m/(N s)",
               "robot drag across its heading (skid) per force")
          .add("stack/detach_distance", &P::stack, &StackParams::detach_distance, "m",
               "|r - l| beyond this detaches the stack")
          .add("stack/detach_bearing", &P::stack, &StackParams::detach_bearing, "rad",
               "|phi| beyond this detaches the stack")
          .add("people/radius", &P::people, &PeopleParams::radius, "m", "body radius")
          .add("people/entry_clearance", &P::people, &PeopleParams::entry_clearance, "m",
               "one-way people enter only this far from the assembly")
          .add("people/height", &P::people, &PeopleParams::height, "m", "people/height")
          .add("people/relaxation_time", &P::people, &PeopleParams::relaxation_time, "s", "tau of the driving force")
          .add("people/person_strength", &P::people, &PeopleParams::person_strength, "m/s^2", "A between people")
          .add("people/person_range", &P::people, &PeopleParams::person_range, "m", "B between people")
          .add("people/wall_strength", &P::people, &PeopleParams::wall_strength, "m/s^2", "A of walls")
          .add("people/wall_range", &P::people, &PeopleParams::wall_range, "m", "B of walls")
          .add("people/robot_strength", &P::people, &PeopleParams::robot_strength, "m/s^2",
               "A of the robots and the stack")
          .add("people/robot_range", &P::people, &PeopleParams::robot_range, "m", "B of the robots and the stack")
          .add("people/interaction_distance", &P::people, &PeopleParams::interaction_distance, "m",
               "forces beyond this distance are ignored")
          .add("people/anticipation_time", &P::people, &PeopleParams::anticipation_time, "s",
               "people evade the predicted closest approach within")
          .add("people/anisotropy", &P::people, &PeopleParams::anisotropy, "0, 1", "lambda: weight of obstacles behind")
          .add("people/deflection", &P::people, &PeopleParams::deflection, "-",
               "tangential share of the people/body repulsion")
          .add("people/max_speed_factor", &P::people, &PeopleParams::max_speed_factor, "-",
               "speed cap relative to the desired speed")
          .add("people/waypoint_tolerance", &P::people, &PeopleParams::waypoint_tolerance, "m",
               "a waypoint counts as reached within this distance")
          .add("people/follow_lookahead", &P::people, &PeopleParams::follow_lookahead, "m",
               "bodies this far ahead (gap along the walk) are considered")
          .add("people/follow_gap", &P::people, &PeopleParams::follow_gap, "m",
               "gap kept behind a body that cannot be passed")
          .add("people/follow_time", &P::people, &PeopleParams::follow_time, "s", "time constant of closing that gap")
          .add("people/pass_clearance", &P::people, &PeopleParams::pass_clearance, "m",
               "lateral clearance wanted beside the body and the wall")
          .add("people/queue_patience", &P::people, &PeopleParams::queue_patience, "-", "people/queue_patience")
          .add("lidar/rings", &P::lidar, &LidarParams::rings, "-", "vertical channels (128 for the full OS1-128)")
          .add("lidar/columns", &P::lidar, &LidarParams::columns, "-", "horizontal samples per revolution")
          .add("lidar/vertical_fov", &P::lidar, &LidarParams::vertical_fov, "rad",
               "symmetric vertical field of view [rad] (45 deg)")
          .add("lidar/min_range", &P::lidar, &LidarParams::min_range, "m", "lidar/min_range")
          .add("lidar/max_range", &P::lidar, &LidarParams::max_range, "m", "lidar/max_range")
          .add("lidar/range_sigma", &P::lidar, &LidarParams::range_sigma, "m", "std-dev of the range noise")
          .add("lidar/rate", &P::lidar, &LidarParams::rate, "Hz", "scans per second")
          .add("lidar/ground_returns", &P::lidar, &LidarParams::ground_returns,
               "return floor hits (as a real sensor does)")
          .add("lidar/intensity_sigma", &P::lidar, &LidarParams::intensity_sigma, "-", "relative intensity noise")
          .add("lidar/intensity/floor", &P::lidar, &LidarParams::intensity_floor, "-", "intensity by material")
          .add("lidar/intensity/wall", &P::lidar, &LidarParams::intensity_wall, "-", "lidar/intensity/wall")
          .add("lidar/intensity/person", &P::lidar, &LidarParams::intensity_person, "-", "lidar/intensity/person")
          .add("lidar/intensity/robot", &P::lidar, &LidarParams::intensity_robot, "-", "lidar/intensity/robot")
          .add("lidar/intensity/stack", &P::lidar, &LidarParams::intensity_stack, "-", "lidar/intensity/stack")
          .add("lidar/intensity/marker", &P::lidar, &LidarParams::intensity_marker, "-", "the retro-reflective marker")
          .add("localization/rate", &P::localization, &LocalizationParams::rate, "Hz", "localization/rate")
          .add("localization/position_sigma", &P::localization, &LocalizationParams::position_sigma, "m",
               "localization/position_sigma")
          .add("localization/yaw_sigma", &P::localization, &LocalizationParams::yaw_sigma, "rad", "[rad] (1 deg)")
          .add("localization/latency", &P::localization, &LocalizationParams::latency, "s",
               "publication delay after the measurement time")
          .add("runaway/speed", &P::runaway, &RunawayParams::speed, "m/s", "|v| above this is moving")
          .add("runaway/yaw_rate", &P::runaway, &RunawayParams::yaw_rate, "rad/s", "|omega| above this is moving")
          .add("runaway/controller_timeout", &P::runaway, &RunawayParams::controller_timeout, "s",
               "older cmd_vel (driver mode: or odom) = no controller")
          .add("runaway/time", &P::runaway, &RunawayParams::time, "s",
               "moving without a controller this long -> RUNAWAY");
  return t;
}

}  // namespace trolley_sim
