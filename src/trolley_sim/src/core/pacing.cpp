#include "trolley_sim/pacing.h"

#include <algorithm>
#include <cmath>

namespace trolley_sim
{

int periodSteps(double rate, double dt)
{
  return rate > 0.0 ? std::max(1, static_cast<int>(std::lround(1.0 / (rate * dt)))) : 0;
}

ControllerLockstep::Cycle ControllerLockstep::onCycle(bool stamped, double cycle_time, double period)
{
  if (!std::isfinite(period) || period <= 0.0 || !stamped)
    return Cycle::kIgnored;
  const bool first = until_ < 0.0;
  // Sim-relative time until which the simulation may run before the controller's next cycle.
  until_ = std::max(until_, cycle_time + period + latency_);
  return first ? Cycle::kEngaged : Cycle::kAdvanced;
}

ControllerLockstep::Gate ControllerLockstep::gate(double t) const
{
  if (until_ < 0.0)
    return Gate::kFree;
  return t < until_ - 1e-9 ? Gate::kClear : Gate::kWait;
}

void Pacer::start(double wall)
{
  anchor_wall_ = window_wall_ = wall;
  anchor_sim_ = window_sim_ = 0.0;
  waited_ = 0.0;
  pace_rtf_ = -1.0;
}

Pacer::Window Pacer::window(double wall, double t)
{
  Window w;
  if (wall - window_wall_ < 1.0)
    return w;
  w.closed = true;
  w.achieved_rtf = (t - window_sim_) / (wall - window_wall_);
  w.wait_share = waited_ / (wall - window_wall_);
  waited_ = 0.0;
  window_wall_ = wall;
  window_sim_ = t;
  return w;
}

Pacer::Decision Pacer::pace(double wall, double t, bool lockstep, bool engaged)
{
  Decision d;
  d.rtf = lockstep && !engaged ? (rtf_ > 0.0 ? std::min(rtf_, 1.0) : 1.0) : rtf_;
  if (d.rtf != pace_rtf_)
  {
    pace_rtf_ = d.rtf;
    anchor_wall_ = wall;
    anchor_sim_ = t;
  }
  if (d.rtf <= 0.0)
    return d;
  const double target = anchor_wall_ + (t - anchor_sim_) / d.rtf;
  if (target > wall)
  {
    d.action = Action::kSleep;
    d.sleep = target - wall;
  }
  else if (wall - target > max_lag_)
  {
    // Far behind (the machine is loaded): re-anchor instead of sprinting to catch up.
    d.action = Action::kReanchored;
    anchor_wall_ = wall;
    anchor_sim_ = t;
  }
  else
    d.action = Action::kOnTime;
  return d;
}

LocalizationQueue::Pop LocalizationQueue::pop(double t, PendingLocalization& out)
{
  if (q_.empty())
    return Pop::kEmpty;
  if (q_.front().publish_at > t + 1e-9)
    return Pop::kNotYet;
  out = q_.front();
  q_.pop_front();
  return Pop::kDue;
}

}  // namespace trolley_sim
