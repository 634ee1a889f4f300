#ifndef TROLLEY_NMPC_NMPC_CONTROLLER_H
#define TROLLEY_NMPC_NMPC_CONTROLLER_H

/// @file nmpc_controller.h
/// One control cycle of the collaborative NMPC, without ROS: reference generation along the path,
/// behavior hooks (speed scale, hold), the Ipopt solve, failure handling (fallback to the previous
/// plan, then a coordinated stop) and output sanitising. The nodelet calls step() at `rate`.
///
/// Reference generation: the reference point (midpoint of the rotation centres) is projected on the
/// densified path (arc length s_0); a speed profile v_k = min(v_{k-1} + a_ref dt, v_lim(s), sqrt(2 a_ref
/// (s_stop - s))) starting at the current speed gives stage arc lengths s_k = s_{k-1} + v_k dt. v_lim is
/// the largest reference-point speed at which both robots stay below speed_margin * v_max^i on a curve
/// of curvature kappa (robot speed = v sqrt(1 + (kappa l / 2)^2)), times the behavior's speed scale;
/// s_stop is the goal or the next cusp. Each stage's path pose q_k gives the robot references of eq. 7,
/// used by the per-stage tracking terms and by the terminal (pure-pursuit) term at k = T.
///
/// Coordinated stop: every input of the last applied command is multiplied by a common factor that
/// decreases as fast as the tightest acceleration bound allows, so both robots keep their speed
/// ratios (the stack is neither stretched nor compressed), both reach zero in the same cycle (the
/// follower never pushes into a stopped leader) and every step respects the bounds. The bounds are
/// the NMPC's a_max / alpha_max and each robot's driver deceleration (NmpcParams::leader_driver,
/// follower_driver), so neither driver clips its ramp. Every reason to stop ends this way: a hold,
/// the goal, a non-finite or inconsistent state, repeated solver failures, the path withdrawn, and
/// the state unavailable (invalid or stale; stop(), which needs no state). The last one, a blind
/// stop, ramps at the drivers' max_deceleration (the fastest both follow unclipped, and the ramp of
/// a driver's own cmd_vel watchdog) to shorten the distance driven without a state.

#include <trolley_common/assembly.h>
#include <trolley_common/grid.h>

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "trolley_nmpc/nmpc_params.h"
#include "trolley_nmpc/nmpc_problem.h"
#include "trolley_nmpc/nmpc_solver.h"
#include "trolley_nmpc/people.h"
#include "trolley_nmpc/reference_path.h"

namespace trolley_nmpc
{

/// What the behavior selector asks for.
struct BehaviorRequest
{
  double speed_scale{ 1.0 };  ///< factor on both velocity limits, in [0, 1] [-]
  bool hold{ false };         ///< coordinated stop and stay
};

/// Why a cycle stops the assembly (CycleOutput::stop_cause).
enum class StopCause
{
  kNone,               ///< tracking
  kNoPath,             ///< no path (never had one, or it was withdrawn)
  kHold,               ///< the behavior asks for a stop (Deceleration, Waiting, hold)
  kBehaviorStale,      ///< the behavior stopped arriving (CycleSupervisor)
  kAtGoal,             ///< the reference point reached the goal
  kStateUnavailable,   ///< no usable state: never received, invalid or stale (CycleSupervisor)
  kStateNotFinite,     ///< the state has NaN/inf
  kStateInconsistent,  ///< |r - l| > max_stretch
  kSolverFailures      ///< max_consecutive_failures failed solves, or no previous plan left
};

/// "no path", "hold", "state unavailable", ... (logs, diagnostics).
const char* stopCauseName(StopCause c);

/// Result of one cycle.
struct CycleOutput
{
  Input command{};                           ///< [vL wL vF wF] to apply now (finite, within bounds)
  std::vector<State> plan;                   ///< predicted x_0 .. x_T (empty when none)
  bool solved{ false };                      ///< this cycle ran Ipopt successfully
  bool fallback{ false };                    ///< applied the next step of the previous plan
  bool stopping{ false };                    ///< coordinated stop in progress (or at rest after it)
  bool at_goal{ false };                     ///< the reference point reached the goal; stopping there
  StopCause stop_cause{ StopCause::kNone };  ///< why this cycle stops (None: not stopping)
  double stop_factor{ 1.0 };  ///< common factor on the command the stop started from (1: not stopping) [-]
  int consecutive_failures{ 0 };
  int ipopt_status{ -100 };
  std::string ipopt_status_text;
  int iterations{ 0 };
  double solve_ms{ 0.0 };  ///< wall-clock solve time [ms]
  double cpu_ms{ 0.0 };    ///< CPU time of the solve [ms]
  double cost{ 0.0 };
  double max_slack{ 0.0 };       ///< [m]
  double tracking_error{ 0.0 };  ///< distance of the reference point to the path [m]
  double e_p{ 0.0 };             ///< r - l [m]
  double speed_scale{ 1.0 };
  double progress{ 0.0 };  ///< arc length of the reference point's projection [m]
  int people{ 0 };         ///< people in this cycle's problem (people.h) [-]
  /// Smallest gap between a body disc and a person at the state of this cycle; +inf: no people [m]
  double min_person_clearance{ std::numeric_limits<double>::infinity() };
  std::string message;  ///< reason when not a normal cycle
};

/// The bearing guard (NmpcParams::bearing_guard): when command u applied for `period` from x would
/// turn a robot's bearing beyond `guard`, further from the axis than it is now, that robot's omega is
/// reduced so the bearing holds at max(|now|, guard). guard <= 0: u unchanged.
Input guardBearings(const State& x, Input u, double guard, double period);

class NmpcController
{
public:
  /// Throws std::invalid_argument when params or assembly are invalid.
  NmpcController(const NmpcParams& params, const trolley::AssemblyParams& assembly);

  /// Replaces the parameters (validated first; throws std::invalid_argument and keeps the old ones).
  void setParams(const NmpcParams& params);
  const NmpcParams& params() const { return params_; }
  double stackLength() const { return l_; }

  /// New global path (reference-point waypoints); an empty vector clears it. Throws
  /// std::invalid_argument on non-finite waypoints (path unchanged).
  void setPath(const std::vector<Pose2>& waypoints);
  bool hasPath() const { return !path_.empty(); }
  const ReferencePath& path() const { return path_; }

  /// Static map for the workspace corridor; an empty grid disables the corridor.
  void setMap(const trolley::Grid& grid);

  /// The people to keep the social distance from (people.h; the nearest max_people are used, unusable
  /// ones are skipped); an empty vector clears them. Used while params().people_avoidance.
  void setPeople(std::vector<PersonPrediction> people) { people_ = std::move(people); }

  /// One cycle from the current state. A non-finite or inconsistent state, a hold request, the goal,
  /// repeated solver failures or no path lead to a coordinated stop.
  CycleOutput step(const State& x, const BehaviorRequest& behavior);

  /// One cycle of a coordinated stop for a reason found outside the controller (the state is
  /// unavailable, the path was withdrawn): needs no state, ramps the last applied command down with
  /// the common factor (zero once at rest). When the state returns, step() solves again from the
  /// last applied command (from rest once the stop is complete: a cold start).
  /// `elapsed`: time since the previous cycle [s]. The first cycle of a stop steps the ramp by one
  /// control period (its command is the ramp one period ahead); later ones by min(elapsed, period),
  /// so a stop cycle run at once on an event, between two timer cycles, does not make the ramp
  /// steeper than the limits. Negative (or NaN): one period.
  CycleOutput stop(StopCause cause, const std::string& reason, double elapsed = -1.0);

  /// Forgets the command history and the solver's warm start: the next command ramps up from zero.
  /// (An immediate zero: the robots are NOT ramped down; use stop() while they may be moving.)
  void resetCommand();
  const Input& lastCommand() const { return last_command_; }

  /// The solver (to set extra Ipopt options in tests and the benchmark).
  NmpcSolver& solver() { return *solver_; }

  /// Builds the NMPC problem for state x (exposed for tests and the benchmark).
  NmpcProblem buildProblem(const State& x, double speed_scale);

private:
  void beginStop();
  /// The ramp's next command; `elapsed` as in stop().
  Input stopStep(double elapsed);
  /// One coordinated-stop cycle: the output for `cause`, with the plan rolled out from x when given.
  CycleOutput stopCycle(StopCause cause, const std::string& reason, const State* x, double elapsed);
  Input sanitize(const Input& u) const;
  /// Stop cycles: finite and within the velocity bounds (the ramp keeps its own rate limits).
  Input sanitizeStop(const Input& u) const;
  std::vector<State> rollout(const State& x, const std::vector<Input>& inputs, std::size_t first) const;
  /// Reference speed at arc length s: kinematic limit on the curvature and the bearing-rate limit.
  double referenceSpeedLimit(double s, double scale) const;

  NmpcParams params_;
  trolley::AssemblyParams assembly_;
  double l_;
  std::unique_ptr<NmpcSolver> solver_;
  ReferencePath path_;
  trolley::Grid map_;
  std::vector<PersonPrediction> people_;
  int people_used_{ 0 };
  double progress_{ 0.0 };
  bool at_goal_{ false };
  Input last_command_{};
  // Previous plan for the fallback: inputs and how many cycles ago it was computed.
  std::vector<Input> plan_inputs_;
  int plan_age_{ 0 };
  int failures_{ 0 };
  bool stopping_{ false };
  bool blind_stop_{ false };    ///< the stop runs without a state: at the drivers' decelerations
  bool stop_started_{ false };  ///< beginStop() ran since the last ramp step: the next one is a full period
  Input stop_base_{};
  double stop_factor_{ 0.0 };
};

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_NMPC_CONTROLLER_H
