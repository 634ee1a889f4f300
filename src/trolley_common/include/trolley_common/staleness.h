#ifndef TROLLEY_COMMON_STALENESS_H
#define TROLLEY_COMMON_STALENESS_H

/// @file staleness.h
/// When is an input stale? The rule of the EKF's pose, odometry and marker timeouts and of the NMPC's
/// state and behavior timeouts (no ROS).
///
/// Two clocks are read for every message: ROS time (sim time under /use_sim_time) and a steady
/// wall clock, and two ages computed:
///  - age_ros = now_ros - stamp: how far the world moved on without it;
///  - age_wall = (arrival_ros - stamp) + (now_wall - arrival_wall): its transport latency at arrival
///    plus the wall time since then, i.e. how long its producer had, in real time, to deliver.
/// On a robot ROS time is the wall clock and the two are equal. In a simulation k times faster than
/// real time they differ for a producer outside the simulator's lock-step: a 100 ms scheduling
/// hiccup of the follower's process at 5x is age_ros 0.5 s but age_wall 0.1 s.
///
/// Rule (`both_clocks` false, the default): stale when age_ros > timeout. The timeouts protect the
/// physics, and the physics (the simulated robots, the drives' and drivers' watchdogs, the
/// simulator's command timeout) runs on ROS time: a follower whose process is starved for 0.5 s of
/// sim time has really received no command for 0.5 s of the simulated world, and its watchdogs stop
/// it on that clock. Measured (narrow space at 5x, follower's manager stopped 0.25 s of wall time
/// every 1.5 s): with the two-clock rule the leader drove on while the simulator's 0.5 s command
/// timeout stopped the follower, e_p 61 cm, detached (src/trolley_nmpc/README.md).
/// `both_clocks` true: stale only when age_ros > timeout AND age_wall > timeout, i.e. a producer is
/// not blamed for the simulation outrunning it; valid only where every watchdog downstream uses the
/// same rule (or the simulator keeps that producer in its lock-step). On a robot both settings are
/// the plain age check. Either way the ages are reported, so a starved producer (age_wall well
/// below age_ros) is told apart from a dead one in the logs.
/// A stamp more than `timeout` ahead of ROS time is "from the future" (clock mismatch) and never
/// used. Unknown wall clocks (NaN, e.g. in tests without one): age_wall = age_ros.

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolley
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
  Stale,      ///< overdue (by the rule in use)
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
inline Age checkAge(const Arrival& arrival, const ClockReading& now, double timeout, bool both_clocks = false)
{
  Age a;
  a.ros = now.ros - arrival.stamp;
  const bool wall_known = std::isfinite(now.wall) && std::isfinite(arrival.at.wall) && std::isfinite(arrival.at.ros);
  a.wall = wall_known ? std::max(0.0, arrival.at.ros - arrival.stamp) + (now.wall - arrival.at.wall) : a.ros;
  if (a.ros < -timeout)
    a.freshness = Freshness::FromFuture;
  else if (!(a.ros <= timeout) && (!both_clocks || !(a.wall <= timeout)))  // NaN ages count as stale
    a.freshness = Freshness::Stale;
  return a;
}

}  // namespace trolley

#endif  // TROLLEY_COMMON_STALENESS_H
