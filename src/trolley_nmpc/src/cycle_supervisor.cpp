#include "trolley_nmpc/cycle_supervisor.h"

#include "trolley_nmpc/nmpc_param_table.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace trolley_nmpc
{
namespace
{
std::string ages(const Age& a)
{
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%.2f s old in ROS time, %.2f s in wall time", a.ros, a.wall);
  return buf;
}
}  // namespace

void SupervisorSettings::validate() const
{
  supervisorSettingsTable().check(*this, "nmpc parameter ");
}

BehaviorRequest behaviorRequest(std::uint8_t mode, bool hold, double speed_scale)
{
  BehaviorRequest r;
  r.speed_scale = speed_scale;
  const auto m = static_cast<BehaviorMode>(mode);
  r.hold = hold || m == BehaviorMode::kDeceleration || m == BehaviorMode::kWaiting;
  return r;
}

namespace
{
/// A stop the behavior asked for or the goal: expected, not worth a warning.
bool plannedStop(StopCause c)
{
  return c == StopCause::kHold || c == StopCause::kAtGoal;
}
}  // namespace

CycleLog cycleLog(const CycleOutput& out)
{
  if (out.stop_cause == StopCause::kStateUnavailable || out.stop_cause == StopCause::kBehaviorStale)
    return CycleLog::kStopWarning;
  if (!out.message.empty() && !plannedStop(out.stop_cause))
    return CycleLog::kWarning;
  return CycleLog::kNone;
}

CycleHealth cycleHealth(const CycleOutput& out, int max_consecutive_failures)
{
  if (out.consecutive_failures >= max_consecutive_failures)
    return CycleHealth::kError;
  if (out.fallback || (!out.message.empty() && !plannedStop(out.stop_cause)))
    return CycleHealth::kWarn;
  return CycleHealth::kOk;
}

std::string cycleSummary(const CycleOutput& out, int max_consecutive_failures)
{
  if (cycleHealth(out, max_consecutive_failures) != CycleHealth::kOk)
    return out.message;
  return out.at_goal ? "at goal" : (out.stopping ? "holding" : "tracking");
}

const char* stateProblemName(StateProblem p)
{
  switch (p)
  {
    case StateProblem::kNone:
      return "none";
    case StateProblem::kNeverReceived:
      return "no state received";
    case StateProblem::kInvalid:
      return "state invalid";
    case StateProblem::kStale:
      return "state stale";
    case StateProblem::kFromFuture:
      return "state from the future";
  }
  return "unknown";
}

CycleSupervisor::CycleSupervisor(const SupervisorSettings& settings, NmpcController& controller)
  : settings_(settings)
  , controller_(controller)
{
  settings_.validate();
}

void CycleSupervisor::setState(const StateInput& state)
{
  state_ = state;
  have_state_ = true;
}

std::optional<SupervisedCycle> CycleSupervisor::onState(const StateInput& state, const ClockReading& now)
{
  setState(state);
  if (state.valid || !controller_.hasPath() || last_stopped_unusable_ || !(now.ros >= last_cycle_ros_))
    return std::nullopt;
  SupervisedCycle c = cycle(now);
  after_event_ = true;
  return c;
}

std::optional<Input> CycleSupervisor::repeatCommand(double now_ros) const
{
  const double max_age = kRepeatPeriods * controller_.params().control_period;
  if (last_cycle_ros_ < 0.0 || !(now_ros >= last_cycle_ros_) || !(now_ros - last_cycle_ros_ <= max_age))
    return std::nullopt;
  return last_command_;
}

void CycleSupervisor::setBehavior(const BehaviorInput& behavior)
{
  behavior_ = behavior;
  have_behavior_ = true;
}

SupervisedCycle CycleSupervisor::cycle(const ClockReading& now)
{
  SupervisedCycle c = runCycle(now);
  last_command_ = c.out.command;
  return c;
}

SupervisedCycle CycleSupervisor::runCycle(const ClockReading& now)
{
  // The first cycle after an event's stop cycle steps the ramp by the time since the event; every other
  // cycle by one control period (the timer's).
  const double elapsed = after_event_ ? now.ros - last_cycle_ros_ : -1.0;
  after_event_ = false;
  last_cycle_ros_ = now.ros;
  last_stopped_unusable_ = false;
  SupervisedCycle c;
  c.state_stamp = now.ros;
  if (!controller_.hasPath())
  {
    c.out = controller_.stop(StopCause::kNoPath, "no path", elapsed);
    return c;
  }

  std::string problem;
  if (!have_state_)
  {
    c.state_problem = StateProblem::kNeverReceived;
    problem = "no /trolley/state received";
  }
  else if (!state_.valid)
  {
    c.state_problem = StateProblem::kInvalid;
    problem = "state invalid: " + state_.status;
  }
  else
  {
    const Age age = checkAge(state_.arrival, now, settings_.state_timeout, settings_.stale_on_both_clocks);
    if (age.freshness == Freshness::Stale)
    {
      c.state_problem = StateProblem::kStale;
      problem = "state stale (" + ages(age) + ")";
    }
    else if (age.freshness == Freshness::FromFuture)
    {
      c.state_problem = StateProblem::kFromFuture;
      problem = "state stamped " + std::to_string(-age.ros) + " s in the future";
    }
  }
  if (c.state_problem != StateProblem::kNone)
  {
    c.out = controller_.stop(StopCause::kStateUnavailable, problem, elapsed);
    last_stopped_unusable_ = true;
    return c;
  }
  c.state_stamp = state_.arrival.stamp;

  BehaviorRequest request;
  std::string behavior_problem;
  if (have_behavior_)
  {
    request = behavior_.request;
    if (behavior_.stamped)
    {
      const Age age = checkAge(behavior_.arrival, now, settings_.behavior_timeout, settings_.stale_on_both_clocks);
      if (age.freshness != Freshness::Fresh)
      {
        c.behavior_stale = true;
        request.hold = true;
        behavior_problem = "/trolley/behavior stale (" + ages(age) + ") -> coordinated stop";
      }
    }
  }
  else if (settings_.require_behavior)
    request.hold = true;

  c.out = controller_.step(state_.x, request);
  if (c.behavior_stale && c.out.stop_cause == StopCause::kHold)
  {
    c.out.stop_cause = StopCause::kBehaviorStale;
    c.out.message = behavior_problem;
  }
  else if (!have_behavior_ && settings_.require_behavior && c.out.stop_cause == StopCause::kHold)
    c.out.message = "waiting for /trolley/behavior -> holding";
  return c;
}

}  // namespace trolley_nmpc
