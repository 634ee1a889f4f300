#include "trolley_nmpc/cycle_supervisor.h"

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
  if (!std::isfinite(state_timeout) || state_timeout <= 0.0)
    throw std::invalid_argument("nmpc parameter 'state_timeout' must be > 0, got " + std::to_string(state_timeout));
  if (!std::isfinite(behavior_timeout) || behavior_timeout <= 0.0)
    throw std::invalid_argument("nmpc parameter 'behavior_timeout' must be > 0, got " +
                                std::to_string(behavior_timeout));
}

const char* stateProblemName(StateProblem p)
{
  switch (p)
  {
    case StateProblem::None:
      return "none";
    case StateProblem::NeverReceived:
      return "no state received";
    case StateProblem::Invalid:
      return "state invalid";
    case StateProblem::Stale:
      return "state stale";
    case StateProblem::FromFuture:
      return "state from the future";
  }
  return "unknown";
}

CycleSupervisor::CycleSupervisor(const SupervisorSettings& settings, NmpcController& controller)
  : settings_(settings), controller_(controller)
{
  settings_.validate();
}

void CycleSupervisor::setState(const StateInput& state)
{
  state_ = state;
  have_state_ = true;
}

void CycleSupervisor::setBehavior(const BehaviorInput& behavior)
{
  behavior_ = behavior;
  have_behavior_ = true;
}

SupervisedCycle CycleSupervisor::cycle(const ClockReading& now)
{
  SupervisedCycle c;
  c.state_stamp = now.ros;
  if (!controller_.hasPath())
  {
    c.out = controller_.stop(StopCause::NoPath, "no path");
    return c;
  }

  std::string problem;
  if (!have_state_)
  {
    c.state_problem = StateProblem::NeverReceived;
    problem = "no /trolley/state received";
  }
  else if (!state_.valid)
  {
    c.state_problem = StateProblem::Invalid;
    problem = "state invalid: " + state_.status;
  }
  else
  {
    const Age age = checkAge(state_.arrival, now, settings_.state_timeout, settings_.stale_on_both_clocks);
    if (age.freshness == Freshness::Stale)
    {
      c.state_problem = StateProblem::Stale;
      problem = "state stale (" + ages(age) + ")";
    }
    else if (age.freshness == Freshness::FromFuture)
    {
      c.state_problem = StateProblem::FromFuture;
      problem = "state stamped " + std::to_string(-age.ros) + " s in the future";
    }
  }
  if (c.state_problem != StateProblem::None)
  {
    c.out = controller_.stop(StopCause::StateUnavailable, problem);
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
  if (c.behavior_stale && c.out.stop_cause == StopCause::Hold)
  {
    c.out.stop_cause = StopCause::BehaviorStale;
    c.out.message = behavior_problem;
  }
  else if (!have_behavior_ && settings_.require_behavior && c.out.stop_cause == StopCause::Hold)
    c.out.message = "waiting for /trolley/behavior -> holding";
  return c;
}

}  // namespace trolley_nmpc
