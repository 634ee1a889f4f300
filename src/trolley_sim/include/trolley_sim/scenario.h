#ifndef TROLLEY_SIM_SCENARIO_H
#define TROLLEY_SIM_SCENARIO_H

/// @file scenario.h
/// A simulation scenario (config/scenarios/*.yaml): map, trolleys, start and goal of the
/// assembly reference point, speed limits, people and injected faults (no ROS).

#include <stdexcept>
#include <string>
#include <vector>

#include "trolley_sim/world.h"

namespace trolley_sim
{

/// Planar pose [m, m, rad].
struct Pose2
{
  double x{ 0.0 };
  double y{ 0.0 };
  double yaw{ 0.0 };
};

/// People walking a route: cyclically (after the last waypoint back to the first), or once
/// (`loop: false`: they stay at the last waypoint). They stand still until `start_time`.
struct PersonGroup
{
  int count{ 1 };              ///< people on this route
  std::vector<Vec2> route;     ///< waypoints in the map frame [m] (>= 2)
  double speed{ 1.0 };         ///< desired walking speed [m/s]
  double speed_sigma{ 0.1 };   ///< per-person spread of the desired speed [m/s]
  double spacing{ 2.0 };       ///< distance between consecutive people along the route [m]
  double start_offset{ 0.0 };  ///< arc length along the route where the first person starts [m]
  bool loop{ true };           ///< false: walk the route once and stay at its last waypoint
  double start_time{ 0.0 };    ///< sim time when they start walking [s]
};

/// A fault injected at a given sim time (the fault campaign of issue 17, see the README's table).
/// Each raises a FAULT_INJECTED event when it starts and, if it has a duration, when it ends.
struct Fault
{
  enum class Type
  {
    LocalizationJump,     ///< localization of `robot` offset by (dx, dy, dyaw) (map frame) for `duration`
    LocalizationDropout,  ///< no localization of `robot` for `duration`
    LidarDropout,         ///< no LiDAR scans of `robot` for `duration`
    SlipBurst,            ///< slip noise of `robot` multiplied by `factor` for `duration`
    MarkerOcclusion       ///< the follower's LiDAR does not see the leader's marker for `duration`
                          ///< (`robot` is the observer and must be the follower, its default)
  };
  Type type{ Type::LocalizationJump };
  std::string robot{ "leader" };  ///< "leader" or "follower" (marker_occlusion: "follower")
  double time{ 0.0 };             ///< start, sim time since the scenario start [s]
  double duration{ 1.0 };         ///< [s]; 0 = until the end
  double dx{ 0.0 };               ///< [m]
  double dy{ 0.0 };               ///< [m]
  double dyaw{ 0.0 };             ///< [rad]
  double factor{ 5.0 };           ///< slip multiplier [-]
};

/// An unmapped object placed in the scene (a parked cart, a moved queue barrier): a box or a disc,
/// not in the map, seen by the simulated LiDARs, colliding with the assembly (Collision events with
/// body "object_<name>"), avoided by the people (a body standing still for them). It is there from
/// appear_time until remove_time (sim time since the scenario start).
struct SceneObject
{
  enum class Shape
  {
    Box,  ///< oriented rectangle length x width, yaw = heading of its length
    Disc  ///< circle of radius
  };
  std::string name{ "object" };  ///< unique within the scenario; events name it "object_<name>"
  Shape shape{ Shape::Box };
  Pose2 pose;                  ///< centre and yaw in the map frame [m, m, rad]
  double length{ 1.0 };        ///< box: extent along yaw [m]
  double width{ 0.6 };         ///< box: extent across yaw [m]
  double radius{ 0.4 };        ///< disc [m]
  double height{ 1.0 };        ///< top seen by the LiDARs [m]
  double appear_time{ 0.0 };   ///< [s]
  double remove_time{ -1.0 };  ///< [s]; < 0: stays to the end

  /// True while the object is in the scene at sim time t [s] (1 us tolerance as Simulator::reached).
  bool presentAt(double t) const { return t >= appear_time - 1e-6 && (remove_time < 0.0 || t < remove_time - 1e-6); }
};

/// The scenario name of a fault type ("localization_jump", ..., "marker_occlusion").
const char* faultTypeName(Fault::Type type);

/// Parses a fault type name; false for anything else.
bool parseFaultType(const std::string& name, Fault::Type& type);

/// Speed limits the scenario asks of the motion planner (the paper's per-experiment values).
struct SpeedLimits
{
  double leader_v_max{ 0.6 };    ///< [m/s]
  double follower_v_max{ 0.7 };  ///< [m/s]
  double w_max{ 1.0 };           ///< [rad/s]
  double a_max{ 0.5 };           ///< [m/s^2]
  double alpha_max{ 1.0 };       ///< [rad/s^2]
};

struct Scenario
{
  std::string name{ "unnamed" };
  std::string map;         ///< map YAML, relative to the workspace's maps/ [-]
  int trolley_count{ 3 };  ///< must match /trolley/assembly/trolley_count
  Pose2 start;             ///< assembly reference point at t = 0 [m, m, rad]
  Pose2 goal;              ///< goal of the reference point [m, m, rad]
  SpeedLimits limits;
  unsigned int seed{ 1 };    ///< seeds every random process of the run
  double duration{ 120.0 };  ///< suggested run length [s]
  std::vector<PersonGroup> people;
  std::vector<Fault> faults;
  std::vector<SceneObject> objects;  ///< unmapped objects (key `objects`)

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Error loading a scenario file; what() names the file and the field.
class ScenarioError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// Parses a scenario YAML file (top-level key `scenario`). Throws ScenarioError.
Scenario loadScenario(const std::string& path);

/// Parses scenario YAML text; `source` names it in error messages. Throws ScenarioError.
Scenario parseScenario(const std::string& yaml_text, const std::string& source = "<string>");

}  // namespace trolley_sim

#endif  // TROLLEY_SIM_SCENARIO_H
