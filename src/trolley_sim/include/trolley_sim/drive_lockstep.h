#ifndef TROLLEY_SIM_DRIVE_LOCKSTEP_H
#define TROLLEY_SIM_DRIVE_LOCKSTEP_H

/// @file drive_lockstep.h
/// Lock-step of the simulation with each robot's base driver (driver mode, no ROS).
///
/// Why: the drives supervise their master on sim time (consumer heartbeat 0x1016, RPDO deadline
/// 0x1400:5, 0.2-0.25 s) and the EKF declares a robot's odometry stale after 0.5 s of sim time. At 2x
/// or 5x a driver whose process is starved for 0.1 s of wall time looks, in sim time, like a dead
/// master: its drives quick-stop on their own while the other robot drives on, and the stack detaches
/// (airport run at 2x on a loaded machine: follower drives stopped at t = 53 s, |e_p| 10 cm). A real
/// robot has no such effect: its clocks are the wall clock. So, as with the NMPC's cycles, sim time may
/// not run more than `lag` past the newest odometry of a live driver: a starved driver slows the
/// simulation down instead of letting the world run ahead of it.
///
/// A driver that stays silent for `timeout` of wall time is not waited for any more (it died, or the
/// fault campaign killed it: the drives' own supervision and the simulator's drive quick stop then
/// act, on sim time, as they would on a robot); it is waited for again once its odometry is back
/// within `lag` of sim time.
///
/// Times: sim-relative seconds (scenario start = 0) for stamps, wall seconds for the timeout.

#include <array>
#include <cstddef>

namespace trolley_sim
{

class DriveLockstep
{
public:
  struct Params
  {
    double lag{ 0.1 };      ///< sim time may run this far past a live driver's newest odometry [s]
    double timeout{ 0.5 };  ///< wall time without it before a driver is not waited for [s]
  };

  DriveLockstep() = default;
  explicit DriveLockstep(const Params& p) : params_(p) {}

  /// A driver's odometry stamped `stamp` (sim-relative) arrived. The first one engages that robot.
  void heard(std::size_t robot, double stamp)
  {
    Robot& r = robots_.at(robot);
    if (stamp > r.stamp)
      r.stamp = stamp;
    r.heard = true;
  }

  /// Whether the step that takes sim time past `t` must wait for `robot` (its driver is live and
  /// behind): engaged and its newest odometry older than t - lag. A robot given up on (timedOut) is
  /// engaged again as soon as its odometry is within lag of t.
  bool mustWait(std::size_t robot, double t)
  {
    Robot& r = robots_.at(robot);
    if (!r.heard)
      return false;
    const bool behind = r.stamp < t - params_.lag - 1e-9;
    if (r.given_up && !behind)
      r.given_up = false;
    return behind && !r.given_up;
  }

  /// The wait for `robot` lasted `timeout` of wall time: not waited for until it catches up.
  void giveUp(std::size_t robot) { robots_.at(robot).given_up = true; }

  bool givenUp(std::size_t robot) const { return robots_.at(robot).given_up; }
  const Params& params() const { return params_; }

private:
  struct Robot
  {
    double stamp{ -1.0e300 };
    bool heard{ false };
    bool given_up{ false };
  };
  Params params_{};
  std::array<Robot, 2> robots_{};
};

}  // namespace trolley_sim

#endif  // TROLLEY_SIM_DRIVE_LOCKSTEP_H
