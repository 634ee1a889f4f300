#ifndef TROLLEY_NMPC_CLOSED_LOOP_H
#define TROLLEY_NMPC_CLOSED_LOOP_H

/// @file closed_loop.h
/// Closed-loop simulation without ROS: the NMPC controller driving a perfect-unicycle plant (exact
/// integration of each robot's constant (v, omega) over one control period). Used by the
/// closed-loop test and by nmpc_bench.

#include <trolley_common/assembly.h>

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "trolley_nmpc/nmpc_controller.h"

namespace trolley_nmpc
{

/// Exact unicycle motion of both robots over `duration` with constant inputs.
State integrateUnicycles(const State& x, const Input& u, double duration);

/// Initial state of the assembly at rest on a waypoint: reference point at q, both robots aligned
/// with the stack, distance l.
State assemblyAt(const Pose2& q, double l);

struct ClosedLoopConfig
{
  NmpcParams params;
  trolley::AssemblyParams assembly;
  std::vector<Pose2> path;    ///< reference-point waypoints
  double max_time{ 30.0 };    ///< simulated time limit [s]
  double goal_radius{ 0.3 };  ///< the paper's "at goal" radius for time_to_goal [m]
  /// Called before each cycle with the time; may corrupt the measured state or the behavior.
  std::function<void(double, State&, BehaviorRequest&)> disturb;
  /// People at time t (true positions and velocities, age 0), given to the controller before each
  /// cycle (NmpcController::setPeople). Empty: none.
  std::function<std::vector<PersonPrediction>(double)> people;
  /// Occupancy map given to the controller (NmpcController::setMap: the workspace corridor). Empty: none.
  trolley::Grid map;
  /// Extra Ipopt options (name, value) applied to the controller's solver; the value is parsed as an
  /// integer, a number or a string, in that order.
  std::vector<std::pair<std::string, std::string>> ipopt_options;
};

struct ClosedLoopResult
{
  int steps{ 0 };
  std::vector<double> solve_ms;        ///< per solved cycle, wall clock [ms]
  std::vector<double> cpu_ms;          ///< per solved cycle, CPU time [ms]
  std::vector<int> iterations;         ///< per solved cycle
  std::vector<double> tracking_error;  ///< per cycle, until at rest [m]
  std::vector<double> e_p;             ///< per cycle [m]
  std::vector<Input> commands;         ///< per cycle
  std::vector<CycleOutput> outputs;    ///< per cycle (plans dropped)
  std::vector<State> states;           ///< true state per cycle (before the cycle's command)
  double time_to_goal{ -1.0 };         ///< first time within goal_radius of the goal [s], -1 if never
  double time_to_rest{ -1.0 };         ///< time the controller reported at goal with zero command [s]
  double final_goal_distance{ 0.0 };   ///< [m]
  bool reached{ false };               ///< at goal and at rest
  int bound_violations{ 0 };           ///< commands beyond velocity or per-period acceleration bounds
  std::string first_violation;
  int failures{ 0 };  ///< cycles whose solve failed
  int fallbacks{ 0 };
  State final_state{};
  /// Smallest gap between a body disc and a person over the run (people.h, minPersonClearance) [m]
  double min_person_clearance{ std::numeric_limits<double>::infinity() };
  double max_bearing{ 0.0 };  ///< largest |bearing| of either robot over the run [rad]
};

/// Runs the loop from `initial` until the controller is at rest at the goal or max_time.
ClosedLoopResult runClosedLoop(const ClosedLoopConfig& config, const State& initial);

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_CLOSED_LOOP_H
