#ifndef TROLLEY_NMPC_STALENESS_H
#define TROLLEY_NMPC_STALENESS_H

/// @file staleness.h
/// When is an input stale? The rule of the NMPC's state and behavior timeouts (no ROS).
///
/// A stream is stale only when it is overdue on BOTH clocks:
///  - ROS time (sim time under /use_sim_time): age_ros = now_ros - stamp > timeout, i.e. the world
///    moved on without it, and
///  - the wall clock: age_wall = (arrival_ros - stamp) + (now_wall - arrival_wall) > timeout, i.e.
///    its transport latency at arrival plus the wall time since then: the producing process had
///    `timeout` seconds of real time to deliver and did not.
/// On a robot ROS time is the wall clock, so age_wall == age_ros and the rule is the plain
/// "age > timeout" (behaviour unchanged). In a simulation that runs k times faster than the wall
/// clock, a process outside the simulator's lock-step gets only 1/k of a wall second per sim second:
/// a 100 ms scheduling hiccup at 5x is 0.5 s of sim time. Such a hiccup is a property of the
/// simulation, not a dead sensor, and no longer stops the robots; a stream that is really gone is
/// still declared stale once `timeout` has passed on the wall clock too (after k * timeout of sim
/// time). A stamp more than `timeout` ahead of ROS time is "from the future" (clock mismatch) and
/// is never used. Unknown wall clocks (NaN, e.g. in tests without one) reduce the rule to ROS time.

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolley_nmpc
{

/// One instant on both clocks [s]: ROS time (sim time in simulation) and a steady wall clock.
struct ClockReading
{
  double ros{ std::numeric_limits<double>::quiet_NaN() };
  double wall{ std::numeric_limits<double>::quiet_NaN() };  ///< NaN: no wall clock (ROS time only)
};

/// A message's stamp and when it arrived [s].
struct Arrival
{
  double stamp{ std::numeric_limits<double>::quiet_NaN() };  ///< header stamp (ROS time)
  ClockReading at;                                           ///< both clocks at arrival
};

enum class Freshness
{
  Fresh,
  Stale,      ///< overdue on both clocks
  FromFuture  ///< stamped more than the timeout ahead of ROS time
};

/// Ages of a message at one instant [s].
struct Age
{
  Freshness freshness{ Freshness::Fresh };
  double ros{ 0.0 };   ///< now_ros - stamp
  double wall{ 0.0 };  ///< latency at arrival + wall time since arrival (== ros on a robot)
};

/// Applies the rule of this file to `arrival` at `now` with `timeout` [s].
inline Age checkAge(const Arrival& arrival, const ClockReading& now, double timeout)
{
  Age a;
  a.ros = now.ros - arrival.stamp;
  const bool wall_known = std::isfinite(now.wall) && std::isfinite(arrival.at.wall) && std::isfinite(arrival.at.ros);
  a.wall = wall_known ? std::max(0.0, arrival.at.ros - arrival.stamp) + (now.wall - arrival.at.wall) : a.ros;
  if (a.ros < -timeout)
    a.freshness = Freshness::FromFuture;
  else if (!(a.ros <= timeout) && !(a.wall <= timeout))  // NaN ages count as stale
    a.freshness = Freshness::Stale;
  return a;
}

}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_STALENESS_H
