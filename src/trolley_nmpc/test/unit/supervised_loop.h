#ifndef TROLLEY_NMPC_TEST_SUPERVISED_LOOP_H
#define TROLLEY_NMPC_TEST_SUPERVISED_LOOP_H

/// Shared by the cycle-supervisor tests (test_supervisor, test_event_stop): the drivers' limits, the
/// controller's parameters and a controller + supervisor on the tracking path.

#include "trolley_nmpc/closed_loop.h"
#include "trolley_nmpc/cycle_supervisor.h"

namespace trolley_nmpc
{
namespace test
{

/// The drivers' limits: acceleration 1.0 m/s^2 and 3.0 rad/s^2 (config/base_driver.yaml), the given
/// decelerations [m/s^2, rad/s^2].
inline DriveLimits driveLimits(double max_deceleration, double max_angular_deceleration)
{
  DriveLimits d;
  d.max_acceleration = 1.0;
  d.max_deceleration = max_deceleration;
  d.max_angular_acceleration = 3.0;
  d.max_angular_deceleration = max_angular_deceleration;
  return d;
}

/// A controller on the tracking path with a supervisor (default settings), both drivers at `limits`,
/// the assembly at the path's start.
struct SupervisedLoop
{
  explicit SupervisedLoop(const DriveLimits& limits)
    : controller(params(limits), trolley::AssemblyParams{})
    , supervisor(SupervisorSettings{}, controller)
  {
    controller.setPath(trackingPath());
    x = assemblyAt(trackingPath().front(), controller.stackLength());
  }
  static NmpcParams params(const DriveLimits& limits)
  {
    NmpcParams p;
    p.max_cpu_time = 2.0;  // a loaded machine must not change the result
    p.cold_start_time = 2.0;
    p.leader_driver = limits;
    p.follower_driver = limits;
    return p;
  }
  double period() const { return controller.params().control_period; }

  NmpcController controller;
  CycleSupervisor supervisor;
  State x;
};

}  // namespace test
}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_TEST_SUPERVISED_LOOP_H
