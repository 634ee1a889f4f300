#ifndef TROLLEY_NMPC_CYCLE_SUPERVISOR_H
#define TROLLEY_NMPC_CYCLE_SUPERVISOR_H

/// @file cycle_supervisor.h
/// What the NMPC may use this cycle (no ROS): the latest /trolley/state and /trolley/behavior with
/// their arrival times go in, the supervisor decides whether the state is usable (received, valid,
/// not stale by the two-clock rule of staleness.h) and whether the behavior is stale, and runs one
/// controller cycle: NmpcController::step() with a usable state, otherwise a coordinated stop
/// (NmpcController::stop(), from the last applied command, no state needed). The nodelet only
/// converts messages and reads the clocks.
///
/// Decision table (first matching row):
/// | condition                                   | cycle                                  |
/// |---------------------------------------------|----------------------------------------|
/// | no path                                     | stop(NoPath)                           |
/// | no state received                           | stop(StateUnavailable) "no state"      |
/// | state.valid false                           | stop(StateUnavailable) "state invalid" |
/// | state stamped > state_timeout in the future | stop(StateUnavailable)                 |
/// | state stale (> state_timeout, staleness.h)  | stop(StateUnavailable) "state stale"   |
/// | behavior stale (stamped, > behavior_timeout)| step() with hold -> BehaviorStale      |
/// | no behavior yet and require_behavior        | step() with hold                       |
/// | otherwise                                   | step() with the behavior's request     |
///
/// An invalid state need not wait for the next timer cycle: onState() runs the stop cycle at once
/// when a state arrives marked invalid while the last cycle still ran on a usable one (the leader's
/// EKF marks it invalid when the follower's odometry goes stale: the link dropped, and the follower's
/// own watchdog is already counting). The timer cycle after it steps the ramp only by the time since
/// the event (NmpcController::stop()), so the event does not steepen it.

#include <cstdint>
#include <optional>
#include <string>

#include "trolley_nmpc/nmpc_controller.h"
#include "trolley_common/staleness.h"

namespace trolley_nmpc
{
// The two-clock staleness rule is shared with the EKF (trolley_common/staleness.h).
using trolley::Age;
using trolley::Arrival;
using trolley::checkAge;
using trolley::ClockReading;
using trolley::Freshness;

/// Timeouts of the supervisor (config/nmpc.yaml).
struct SupervisorSettings
{
  double state_timeout{ 0.2 };     ///< /trolley/state older than this is stale [s]
  double behavior_timeout{ 1.0 };  ///< /trolley/behavior older than this -> hold [s]
  bool require_behavior{ false };  ///< hold until the first behavior arrives
  /// staleness.h: false (default) stale when older than the timeout in ROS time; true only when
  /// also older on the wall clock
  bool stale_on_both_clocks{ false };

  /// Throws std::invalid_argument naming the bad parameter.
  void validate() const;
};

/// Why the state cannot be used this cycle.
enum class StateProblem
{
  kNone,
  kNeverReceived,
  kInvalid,    ///< the estimator marks it invalid (its status says why)
  kStale,      ///< older than state_timeout (staleness.h)
  kFromFuture  ///< stamped more than state_timeout ahead of ROS time
};

const char* stateProblemName(StateProblem p);

/// The latest /trolley/state.
struct StateInput
{
  State x{};
  bool valid{ false };
  std::string status;  ///< the estimator's reason when invalid
  Arrival arrival;     ///< stamp (its arrival ROS time when the header stamp is zero) and arrival clocks
};

/// The latest /trolley/behavior.
struct BehaviorInput
{
  BehaviorRequest request;
  Arrival arrival;
  bool stamped{ true };  ///< false (zero header stamp): never stale
};

/// trolley_msgs/Behavior's modes (same values; the core does not include the message).
enum class BehaviorMode : std::uint8_t
{
  kNavigation = 0,
  kLimitedNavigation = 1,
  kDeceleration = 2,
  kWaiting = 3,
};

/// The behavior-to-hold rule: Deceleration and Waiting both mean "coordinated stop and stay",
/// whatever the message's hold flag says; any other mode holds only with the flag. `mode` is the
/// message's raw value (an unknown value does not hold by itself).
BehaviorRequest behaviorRequest(std::uint8_t mode, bool hold, double speed_scale);

/// How a cycle is logged by the nodelet (throttled WARN).
enum class CycleLog
{
  kNone,         ///< a normal cycle, a hold or the goal: nothing to say
  kStopWarning,  ///< the state is unavailable or the behavior stale: "<message> -> coordinated stop (factor f)"
  kWarning,      ///< anything else with a message (fallback, solver failures, inconsistent state, ...)
};
CycleLog cycleLog(const CycleOutput& out);

/// The cycle's diagnostic level (diagnostic_msgs OK / WARN / ERROR) and its summary.
enum class CycleHealth
{
  kOk,     ///< tracking, holding or at the goal: summary "tracking" / "holding" / "at goal"
  kWarn,   ///< a fallback, or a stop for another reason than a hold or the goal: summary = message
  kError,  ///< max_consecutive_failures failed solves in a row: summary = message
};
CycleHealth cycleHealth(const CycleOutput& out, int max_consecutive_failures);
/// "tracking", "holding", "at goal" for kOk; the cycle's message otherwise.
std::string cycleSummary(const CycleOutput& out, int max_consecutive_failures);

/// Result of one supervised cycle.
struct SupervisedCycle
{
  CycleOutput out;
  StateProblem state_problem{ StateProblem::kNone };
  bool behavior_stale{ false };
  double state_stamp{ 0.0 };  ///< stamp of the state used; now (ROS) when none was [s]
};

class CycleSupervisor
{
public:
  /// Throws std::invalid_argument when the settings are invalid. `controller` must outlive this.
  CycleSupervisor(const SupervisorSettings& settings, NmpcController& controller);

  void setState(const StateInput& state);
  /// setState(), then the event rule above: the stop cycle to publish now when `state` is invalid, a
  /// path is set and the last cycle (at or before `now`) was not already stopping for an unusable
  /// state; none otherwise (the next timer cycle decides as usual).
  std::optional<SupervisedCycle> onState(const StateInput& state, const ClockReading& now);
  void setBehavior(const BehaviorInput& behavior);
  /// One control cycle at `now`.
  SupervisedCycle cycle(const ClockReading& now);
  /// The command to publish again at `now_ros`, between two cycles: the last cycle's (timer or event),
  /// while that cycle is at most kRepeatPeriods control periods old; none before the first cycle, once the
  /// cycles stopped (a hung solve, a dead timer: the drivers' cmd_vel watchdogs must see it) or with ROS
  /// time gone back. Repeating it keeps the last command's arrival at the follower within a fraction of a
  /// period of a link drop, so its watchdog fires a fixed time after the drop (README deployment).
  std::optional<Input> repeatCommand(double now_ros) const;
  static constexpr double kRepeatPeriods = 1.5;

  const SupervisorSettings& settings() const { return settings_; }

private:
  SupervisedCycle runCycle(const ClockReading& now);

  SupervisorSettings settings_;
  NmpcController& controller_;
  bool have_state_{ false };
  StateInput state_;
  bool have_behavior_{ false };
  BehaviorInput behavior_;
  double last_cycle_ros_{ -1.0 };        ///< ROS time of the last cycle (timer or event) [s]; < 0: none
  bool last_stopped_unusable_{ false };  ///< the last cycle stopped for an unusable state
  bool after_event_{ false };            ///< the last cycle was an event's (onState())
  Input last_command_{};                 ///< the last cycle's command
};

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_CYCLE_SUPERVISOR_H
