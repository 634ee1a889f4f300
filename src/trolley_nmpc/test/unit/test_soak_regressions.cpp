/// @file test_soak_regressions.cpp
/// Runs of the randomized soak (scripts/soak, issue 17) that failed in the NMPC, replayed without ROS:
/// the run's global path and start, the real map (the workspace corridor) and the deployed
/// configuration (config/nmpc.yaml), a perfect-unicycle plant.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "trolley_common/param_drift.h"
#include "trolley_map_server/map_loader.h"
#include "trolley_nmpc/closed_loop.h"
#include "trolley_nmpc/nmpc_param_table.h"

using namespace trolley_nmpc;

namespace
{
/// config/nmpc.yaml over the struct's defaults (the keys of nmpcParamTable()).
NmpcParams deployedParams()
{
  NmpcParams p;
  for (const auto& kv : trolley::yamlValues(TROLLEY_CONFIG_DIR "/nmpc.yaml"))
    if (nmpcParamTable().find(kv.first))
      nmpcParamTable().set(p, kv.first, kv.second);
  p.max_cpu_time = 2.0;  // deterministic: never cut by wall time
  return p;
}

/// soak_1_002 (master seed 1, run 2): narrow space, 10 trolleys (l = 2.946 m), the narrow-space speed
/// profile; the planner's path starts with a 0.45 m forward nudge that moves the stack 0.31 m sideways,
/// then a cusp and 13 m in reverse to the goal.
const std::vector<Pose2> kSoak1002Path = {
  { 15.3633, 0.8190, 3.1168 },  { 15.1622, 0.9674, 3.1168 },  { 14.9610, 1.1158, 3.1168 },
  { 14.9245, 1.1340, 3.1207 },  { 15.1744, 1.1387, -3.0833 }, { 15.4231, 1.1631, -3.0041 },
  { 15.6691, 1.2071, -2.9249 }, { 15.9109, 1.2705, -2.8457 }, { 16.1469, 1.3528, -2.7665 },
  { 16.3757, 1.4534, -2.6874 }, { 16.5957, 1.5719, -2.6082 }, { 16.8057, 1.7074, -2.5290 },
  { 17.0044, 1.8591, -2.4498 }, { 17.1904, 2.0260, -2.3764 }, { 17.3772, 2.1921, -2.4544 },
  { 17.5765, 2.3428, -2.5336 }, { 17.7872, 2.4774, -2.6128 }, { 17.9996, 2.6091, -2.6097 },
  { 18.2221, 2.7228, -2.7285 }, { 18.4565, 2.8094, -2.8473 }, { 18.6994, 2.8675, -2.9661 },
  { 18.9476, 2.8965, -3.0848 }, { 19.1975, 2.8958, 3.0796 },  { 19.4455, 2.8656, 2.9608 },
  { 19.5238, 2.8497, 2.9228 },  { 19.3592, 2.8934, 2.8419 },  { 19.5931, 2.8055, 2.7231 },
  { 19.8150, 2.6907, 2.6043 },  { 20.0224, 2.5513, 2.5201 },  { 20.2257, 2.4057, 2.5201 },
  { 20.4289, 2.2602, 2.5201 },  { 20.6322, 2.1146, 2.5201 },  { 20.8354, 1.9690, 2.5201 },
  { 21.0387, 1.8235, 2.5281 },  { 21.2512, 1.6921, 2.6469 },  { 21.4778, 1.5867, 2.7657 },
  { 21.7152, 1.5089, 2.8845 },  { 21.9602, 1.4599, 3.0033 },  { 22.2093, 1.4401, 3.1220 },
  { 22.4589, 1.4501, -3.0424 }, { 22.7056, 1.4896, -2.9236 }, { 22.9459, 1.5580, -2.8048 },
  { 23.1764, 1.6544, -2.6860 }, { 23.3939, 1.7775, -2.5672 }, { 23.5952, 1.9255, -2.4483 },
  { 23.7777, 2.0961, -2.3417 }, { 23.9519, 2.2755, -2.3417 }, { 24.1261, 2.4548, -2.3417 },
  { 24.3067, 2.6274, -2.4356 }, { 24.5061, 2.7779, -2.5544 }, { 24.7220, 2.9037, -2.6733 },
  { 24.9513, 3.0031, -2.7921 }, { 25.1907, 3.0745, -2.9110 }, { 25.4369, 3.1171, -3.0298 },
  { 25.6864, 3.1302, 3.1345 },  { 25.7237, 3.1296, 3.1168 },  { 25.5225, 3.2780, 3.1168 },
  { 25.3214, 3.4265, 3.1168 },  { 25.2584, 3.4729, 3.1168 },
};
}  // namespace

TEST(SoakRegressions, Soak1002ForwardNudgeBeforeACuspInTheNarrowSpace)
{
  // Before the fix every cycle ended at max_iter (50): the cold start's workspace slack was 0, so the
  // guess started Ipopt 0.9 m infeasible against the corridor, and the assembly never moved.
  NmpcParams p = deployedParams();
  p.v_max_leader = 0.6;
  p.v_max_follower = 0.7;
  p.w_max_leader = p.w_max_follower = 1.0;
  p.a_max_leader = p.a_max_follower = 0.5;
  p.alpha_max_leader = p.alpha_max_follower = 1.0;
  ClosedLoopConfig cfg;
  cfg.params = p;
  cfg.assembly.trolley_count = 10;
  cfg.path = kSoak1002Path;
  cfg.map = trolley::loadMap(TROLLEY_MAPS_DIR "/narrow_space.yaml");
  ASSERT_FALSE(cfg.map.empty());
  cfg.max_time = 90.0;
  // The run's start: both robots where the simulator placed them (leader ahead along yaw 3.12).
  const State start{ 13.8923, 0.8578, 3.12, 16.8377, 0.7942, 3.12 };
  const ClosedLoopResult r = runClosedLoop(cfg, start);
  ASSERT_FALSE(r.outputs.empty());
  EXPECT_TRUE(r.outputs.front().solved) << r.outputs.front().ipopt_status_text;
  EXPECT_EQ(r.failures, 0);
  // Through the cusp and the 13 m in reverse to the goal's neighbourhood. The path ends with a second
  // 0.4 m forward nudge that moves the stack 0.3 m sideways, which a 2.9 m stack cannot follow within
  // its bearing limits: the assembly stops 0.34 m short (a planner finding, left open).
  EXPECT_LT(r.final_goal_distance, 0.4);
  EXPECT_GT(r.time_to_goal, 0.0);    // within the 0.3 m goal radius on the way
  EXPECT_LT(r.max_bearing, 0.7854);  // the simulator detaches the stack at 45 deg
}
