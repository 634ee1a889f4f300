// Actuation latency compensation (NmpcParams::latency_compensation). The soak's soak_3_002 (tracking
// area, 3 trolleys) detached: in its tight bend the leader's bearing reached 45 deg. The plan assumed
// that a command acts at once; on the robots (and in the simulator) it acts after the CAN transport
// and the chassis' velocity lag. A closed loop with such a plant reproduces the overshoot on that
// run's path; solving from the state predicted over the latency keeps the joints in range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>

#include "trolley_nmpc/closed_loop.h"
#include "trolley_nmpc/nmpc_controller.h"

using namespace trolley_nmpc;

namespace
{
/// soak_3_002's global path (reference-point waypoints from the planner, map frame).
const std::vector<Pose2> kSoak3002Path = {
  { -1.1457, 5.1441, -2.6853 }, { -1.3562, 5.0102, -2.4655 }, { -1.5325, 4.8337, -2.2457 },
  { -1.6661, 4.6230, -2.0259 }, { -1.7505, 4.3882, -1.8061 }, { -1.7818, 4.1407, -1.5863 },
  { -1.7582, 3.8923, -1.3665 }, { -1.6811, 3.6550, -1.1467 }, { -1.5542, 3.4403, -0.9270 },
  { -1.3834, 3.2584, -0.7072 }, { -1.1771, 3.1180, -0.4874 }, { -0.9452, 3.0261, -0.2676 },
  { -0.6988, 2.9869, -0.0478 }, { -0.4498, 3.0024, 0.1720 },  { -0.2101, 3.0718, 0.3918 },
  { 0.0086, 3.1918, 0.6116 },   { 0.1959, 3.3566, 0.8314 },   { 0.3428, 3.5583, 1.0512 },
  { 0.4422, 3.7871, 1.2710 },   { 0.4893, 4.0321, 1.4908 },   { 0.4662, 4.2770, 1.6872 },
  { 0.3453, 4.4957, 1.7909 },   { 0.2159, 4.7095, 1.7314 },   { 0.1382, 4.9425, 1.6246 },
  { 0.1522, 5.1916, 1.4050 },   { 0.2201, 5.4317, 1.1853 },   { 0.3387, 5.6512, 0.9656 },
  { 0.5023, 5.8396, 0.7459 },   { 0.7030, 5.9878, 0.5262 },   { 0.9312, 6.0887, 0.3065 },
  { 1.1758, 6.1374, 0.0868 },   { 1.4253, 6.1317, -0.1328 },  { 1.6674, 6.0717, -0.3525 },
  { 1.8907, 5.9605, -0.5722 },  { 2.0844, 5.8032, -0.7919 },  { 2.2392, 5.6075, -1.0116 },
  { 2.3476, 5.3828, -1.2313 },  { 2.4043, 5.1398, -1.4509 },  { 2.4069, 4.8903, -1.6706 },
  { 2.3549, 4.6463, -1.8903 },  { 2.2519, 4.4190, -2.0533 },  { 2.1611, 4.1866, -1.8336 },
  { 2.1231, 3.9400, -1.6139 },  { 2.1220, 3.8910, -1.5708 },
};

constexpr double kDetachBearing = 0.7854;  // the simulator's stack/detach_bearing (45 deg) [rad]

struct LaggedRun
{
  double max_bearing{ 0.0 };  ///< max |bearing| of either robot [rad]
  bool at_goal{ false };
};

/// The NMPC (the values config/nmpc.yaml changes from the struct's) driving a plant whose wheels
/// follow the command after delay_periods control periods, with a first-order lag of lag [s].
LaggedRun runLagged(double compensation, double lag, int delay_periods)
{
  NmpcParams p;
  p.w_turn = 20.0;
  p.max_bearing_rate = 0.8;
  p.real_time_iterations = 1;
  p.real_time_recovery = true;
  p.real_time_max_violation = 0.01;
  p.max_cpu_time = 2.0;  // deterministic: never cut by wall time
  p.latency_compensation = compensation;
  trolley::AssemblyParams assembly;  // 3 trolleys, as in the run
  NmpcController controller(p, assembly);
  controller.setPath(kSoak3002Path);
  State x = assemblyAt(kSoak3002Path.front(), assembly.stackLength());
  Input wheels{};
  std::deque<Input> transport(static_cast<std::size_t>(delay_periods), Input{});
  const double tc = p.control_period;
  constexpr int kSubsteps = 10;
  LaggedRun run;
  for (double t = 0.0; t < 40.0 && !run.at_goal; t += tc)
  {
    const CycleOutput out = controller.step(x, BehaviorRequest{});
    run.at_goal = out.at_goal;
    transport.push_back(out.command);
    const Input command = transport.front();
    transport.pop_front();
    const double a = lag > 0.0 ? 1.0 - std::exp(-tc / kSubsteps / lag) : 1.0;
    for (int k = 0; k < kSubsteps; ++k)
    {
      for (int j = 0; j < 4; ++j)
        wheels[j] += (command[j] - wheels[j]) * a;
      x = integrateUnicycles(x, wheels, tc / kSubsteps);
    }
    run.max_bearing = std::max(
        { run.max_bearing, std::abs(leaderBearing(x.data())), std::abs(followerBearing(x.data())) });
  }
  return run;
}
}  // namespace

TEST(LatencyCompensation, KeepsThePassiveJointsInRangeBehindALaggingChassis)
{
  // 0.1 s velocity lag (the simulator's robot/velocity_lag) and 0.1 s of transport.
  const LaggedRun off = runLagged(0.0, 0.1, 3);
  EXPECT_GT(off.max_bearing, kDetachBearing) << "the plant no longer reproduces soak_3_002's overshoot";
  const LaggedRun on = runLagged(0.1, 0.1, 3);
  EXPECT_LT(on.max_bearing, 0.72);  // 40 deg measured (45 deg: detached)
  EXPECT_TRUE(on.at_goal);
}

TEST(LatencyCompensation, CostsNothingOnAPerfectPlantAndWithShortLatency)
{
  const LaggedRun perfect = runLagged(0.0, 0.0, 0);
  const LaggedRun perfect_compensated = runLagged(0.1, 0.0, 0);
  EXPECT_TRUE(perfect.at_goal);
  EXPECT_TRUE(perfect_compensated.at_goal);
  EXPECT_LT(perfect_compensated.max_bearing, perfect.max_bearing + 0.01);
  // One period of transport and the lag (without compensation that run had not reached the goal after 40 s).
  const LaggedRun short_latency = runLagged(0.1, 0.1, 1);
  EXPECT_TRUE(short_latency.at_goal);
  EXPECT_LT(short_latency.max_bearing, 0.66);
}
