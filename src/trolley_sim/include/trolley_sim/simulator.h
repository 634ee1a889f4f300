#ifndef TROLLEY_SIM_SIMULATOR_H
#define TROLLEY_SIM_SIMULATOR_H

/// @file simulator.h
/// The headless simulator core (no ROS): two differential-drive robots joined by the trolley
/// stack, walking people, AMCL-like localization and two OS1-like LiDARs, stepped at a fixed dt.
///
/// Robot model (per robot): the wheel speed targets (direct mode: the accel-limited (v, omega)
/// command through the inverse kinematics wR,L = (v +- omega s / 2) / r; driver mode: the drive
/// emulator's commanded wheel speeds) pass a first-order lag tau; the body velocities
/// v = r (wR + wL) / 2, omega = r (wR - wL) / s then slip over the ground by relative
/// Ornstein-Uhlenbeck noise. Encoders (wheels/state, direct-mode odometry) see the wheels, not
/// the slip.
///
/// Stack model: the stack is rigid, its grippers are passive joints (no torque) with a little
/// compliance, modelled as a stiff spring-damper along the axis u = (pL - pF) / r with force
/// F = k (r - l) + c dr/dt. The robots are massless at this time scale: each is dragged off its
/// wheel velocity by its ground admittance A_i = a_long h h^T + a_lat n n^T (h heading, n normal)
/// times the force it feels (-F u on the leader, +F u on the follower). Solving dr/dt with the
/// drag gives F = (k e_p + c d0) / (1 + c u^T (A_L + A_F) u), d0 = u . (vL_wheel - vF_wheel).
/// The stack detaches (event, coupling off) when |e_p| or a bearing exceeds its limit.

#include <array>
#include <cstdint>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "trolley_common/assembly.h"
#include "trolley_sim/lidar.h"
#include "trolley_sim/people.h"
#include "trolley_sim/scenario.h"
#include "trolley_sim/sim_params.h"
#include "trolley_sim/world.h"

namespace trolley_sim
{

enum class RobotId : int
{
  Leader = 0,
  Follower = 1
};

/// "leader" / "follower".
const char* robotName(RobotId id);

enum class ActuationMode
{
  Direct,  ///< (v, omega) commands, the simulator integrates odometry itself
  Driver   ///< wheel speed commands from the drive emulator, wheel states back
};

/// State of one simulated robot.
struct RobotState
{
  Pose2 pose;                         ///< true pose of the rotation centre (map) [m, m, rad]
  double v{ 0.0 };                    ///< true forward ground speed [m/s]
  double omega{ 0.0 };                ///< true yaw rate [rad/s]
  std::array<double, 2> wheel_pos{};  ///< [left, right] wheel angle [rad]
  std::array<double, 2> wheel_vel{};  ///< [left, right] wheel speed [rad/s]
  Pose2 odom;                         ///< wheel odometry from the start (odom frame)
  double odom_v{ 0.0 };               ///< [m/s]
  double odom_omega{ 0.0 };           ///< [rad/s]
  bool quick_stop{ false };           ///< driver mode: the drives quick-stop by themselves (their wheel
                                      ///< commands stopped; false before the first command)
  bool runaway{ false };              ///< moving without a controller for longer than runaway/time
};

/// What tells the simulator that a robot still has a controller (see RunawayParams).
enum class ControllerLink
{
  CmdVel,     ///< a /<robot>/cmd_vel message (the motion planner is alive)
  DriverOdom  ///< driver mode: a /<robot>/odom message (the base driver is alive)
};

/// Geometry of the stack relative to the robots.
struct StackState
{
  bool attached{ true };
  double l{ 0.0 };             ///< nominal rotation-centre distance [m]
  double r{ 0.0 };             ///< |pL - pF| [m]
  double e_p{ 0.0 };           ///< r - l [m]
  double phi_leader{ 0.0 };    ///< thL - atan2(yL - yF, xL - xF) [rad]
  double phi_follower{ 0.0 };  ///< [rad]
  double force{ 0.0 };         ///< axial force, > 0 stretched [N]
  OrientedBox body;            ///< the stack's footprint (map)
};

/// A simulator event (collision, detachment, fault injection, drive stop, runaway).
struct Event
{
  enum class Type
  {
    Collision,      ///< body_a touches body_b
    Detached,       ///< the stack detached (body_b: the robot whose bearing exceeded, or "")
    FaultInjected,  ///< a scenario fault starts or ends (body_a: robot, body_b: fault type, value: duration)
    Info,           ///< anything else (a runaway or a quick stop ended, ...)
    DriveStopped,   ///< driver mode: no wheel command for command_timeout, the drives quick-stop
                    ///< (body_a: robot, value: the faster wheel's speed then [rad/s])
    Runaway         ///< a robot moves without a controller (body_a: robot, value: |v| [m/s])
  };
  double time{ 0.0 };
  Type type{ Type::Info };
  std::string body_a, body_b;
  Vec2 where;
  double value{ 0.0 };
  std::string description;
};

/// The footprint of a scene object as a box (a disc: its bounding square; the people's forces and
/// queueing take every body as a box).
OrientedBox objectBox(const SceneObject& o);

/// Distance from p to a scene object's outline (0 inside) [m].
double distanceToObject(const SceneObject& o, const Vec2& p);

/// True when a scene object overlaps the box (exact for both shapes).
bool objectOverlapsBox(const SceneObject& o, const OrientedBox& b);

class Simulator
{
public:
  /// Throws std::invalid_argument on bad parameters (params, assembly, scenario).
  Simulator(const SimParams& params, const trolley::AssemblyParams& assembly, const Scenario& scenario,
            const World& world);

  void setActuation(ActuationMode mode) { mode_ = mode; }
  ActuationMode actuation() const { return mode_; }

  /// Direct mode command [m/s, rad/s], stamped now. Returns false (and ignores it) if non-finite.
  bool commandVelocity(RobotId id, double v, double omega);
  /// Driver mode command: wheel speeds [rad/s], stamped now. False (ignored) if non-finite.
  bool commandWheels(RobotId id, double left, double right);
  /// A sign of life of a robot's controller, now (direct mode: commandVelocity counts as CmdVel).
  void heardController(RobotId id, ControllerLink link);

  /// Advances the world by one dt.
  void step();

  double time() const { return time_; }
  uint64_t steps() const { return steps_; }
  const SimParams& params() const { return p_; }
  const trolley::AssemblyParams& assembly() const { return a_; }
  const Scenario& scenario() const { return scenario_; }
  const World& world() const { return world_; }
  const RobotState& robot(RobotId id) const { return robots_[static_cast<std::size_t>(id)]; }
  const StackState& stack() const { return stack_; }
  const std::vector<Person>& people() const { return crowd_.people(); }
  /// The scenario's objects in the scene now (appeared, not yet removed).
  std::vector<SceneObject> presentObjects() const;
  /// Footprint of a robot's chassis (map).
  OrientedBox robotBody(RobotId id) const;

  /// Events since the last call.
  std::vector<Event> takeEvents();

  /// AMCL-like pose of a robot now: truth + injected jump + Gaussian noise. False during a
  /// localization dropout.
  bool localize(RobotId id, Pose2& out);

  /// The robot's LiDAR pose (map).
  LidarPose lidarPose(RobotId id) const;
  /// One scan of a robot's LiDAR in its sensor frame. False during a LiDAR dropout.
  bool scan(RobotId id, std::vector<LidarPoint>& out);

  /// Places the assembly: reference point q, leader at q + l/2 (cos, sin), follower at q - l/2.
  void placeAssembly(const Pose2& reference);
  /// Places one robot (tests).
  void placeRobot(RobotId id, const Pose2& pose);
  /// Adds a person walking a route (tests).
  void addPerson(const Vec2& position, const std::vector<Vec2>& route, double speed);

private:
  struct Drive
  {
    double cmd_v{ 0.0 }, cmd_omega{ 0.0 }, cmd_time{ -1e9 };
    double ramp_v{ 0.0 }, ramp_omega{ 0.0 };
    std::array<double, 2> wheel_cmd{};
    double wheel_cmd_time{ -1e9 };
    double slip_v{ 0.0 }, slip_omega{ 0.0 };
    bool stopping{ false };                            ///< driver mode: no fresh wheel command, ramping to zero
    std::array<double, 2> quick_stop_target{};         ///< wheel speeds ramping to zero [rad/s]
    double cmd_vel_heard{ -1e9 }, odom_heard{ -1e9 };  ///< controller links, sim time [s]
    double uncontrolled_since{ -1.0 };                 ///< start of moving without a controller; < 0: not
  };

  enum class FaultPhase
  {
    Pending,
    Active,
    Ended
  };

  /// Sim time has reached t [s] (within 1 us: time_ sums dt, so 300 steps of 0.01 s end just below 3 s).
  bool reached(double t) const { return time_ >= t - 1e-6; }
  bool faultActive(Fault::Type type, RobotId id, const Fault** which = nullptr) const;
  void announceFaults();
  /// Updates which scene objects are present (an Info event when one appears or is removed).
  void updateObjects();
  /// Wheel speed targets of driver mode, with the drives' own quick stop [rad/s].
  std::array<double, 2> driverTargets(std::size_t i);
  void checkRunaway();
  void updateStackGeometry();
  void checkDetachment();
  void checkCollisions();
  void contact(const std::string& a, const std::string& b, const Vec2& where, std::set<std::string>& now);

  SimParams p_;
  trolley::AssemblyParams a_;
  Scenario scenario_;
  World world_;
  ActuationMode mode_{ ActuationMode::Direct };
  double time_{ 0.0 };
  uint64_t steps_{ 0 };
  std::array<RobotState, 2> robots_;
  std::array<Drive, 2> drives_;
  StackState stack_;
  Crowd crowd_;
  LidarCaster lidar_;
  std::mt19937_64 rng_physics_, rng_people_, rng_localization_, rng_lidar_;
  std::vector<Event> events_;
  std::set<std::string> contacts_;
  std::vector<FaultPhase> fault_phase_;
  std::vector<char> object_present_;  ///< per scenario object: in the scene now
};

}  // namespace trolley_sim

#endif  // TROLLEY_SIM_SIMULATOR_H
