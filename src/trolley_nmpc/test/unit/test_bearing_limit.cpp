// The bearing limit (nmpc_problem.h): a solve from rest whose references pull the leader sideways
// would turn it in place under the stack; with the soft limit the planned bearings stay in range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "trolley_nmpc/nmpc_controller.h"
#include "trolley_nmpc/nmpc_solver.h"

using namespace trolley_nmpc;

namespace
{
/// The assembly at rest on the x axis, the leader's references swinging 90 deg to the left of it.
NmpcProblem sidewaysFromRest(const NmpcParams& prm)
{
  NmpcProblem p;
  p.horizon = prm.horizon;
  p.dt = prm.dt;
  p.l = 1.5929;
  p.x0 = { 0.5 * p.l, 0.0, 0.0, -0.5 * p.l, 0.0, 0.0 };
  p.u_prev = {};
  p.v_max_leader.assign(p.horizon, prm.v_max_leader);
  p.v_max_follower.assign(p.horizon, prm.v_max_follower);
  p.max_reverse_speed = prm.max_reverse_speed;
  p.w_max_leader = prm.w_max_leader;
  p.w_max_follower = prm.w_max_follower;
  const double c = 1.0 / prm.control_period;
  p.du_first = { prm.a_max_leader / c, prm.alpha_max_leader / c, prm.a_max_follower / c, prm.alpha_max_follower / c };
  p.du = { prm.a_max_leader * p.dt, prm.alpha_max_leader * p.dt, prm.a_max_follower * p.dt,
           prm.alpha_max_follower * p.dt };
  p.weights = { prm.p_leader, prm.p_follower, prm.q_leader, prm.q_follower,  prm.lambda_r,  prm.lambda_phi,
                prm.r_v,      prm.r_w,        prm.w_eps,    prm.w_workspace, prm.w_bearing, prm.bearing_soft_limit };
  p.refs.resize(p.horizon);
  for (int k = 0; k < p.horizon; ++k)
  {
    const double s = 0.05 * (k + 1);  // slowly, straight to the left of the leader
    p.refs[k] = { 0.5 * p.l, 3.0 * s, -0.5 * p.l, 0.0 };
  }
  return p;
}

double maxPlannedBearing(const SolveResult& r)
{
  double m = 0.0;
  for (const State& x : r.states)
    m = std::max({ m, std::abs(leaderBearing(x.data())), std::abs(followerBearing(x.data())) });
  return m;
}
}  // namespace

TEST(BearingLimit, WithoutItTheLeaderTurnsInPlacePastTheJointLimit)
{
  NmpcParams prm;
  prm.w_bearing = 0.0;
  prm.max_cpu_time = prm.cold_start_time = 5.0;
  NmpcSolver solver(prm);
  const SolveResult r = solver.solve(sidewaysFromRest(prm), 0.0);
  ASSERT_TRUE(r.success) << r.status_text;
  EXPECT_GT(maxPlannedBearing(r), 0.7854);  // the situation the limit is for
}

TEST(BearingLimit, KeepsBothPlannedBearingsInsideTheJointLimit)
{
  NmpcParams prm;
  prm.max_cpu_time = prm.cold_start_time = 5.0;
  NmpcSolver solver(prm);
  const SolveResult r = solver.solve(sidewaysFromRest(prm), 0.0);
  ASSERT_TRUE(r.success) << r.status_text;
  EXPECT_LT(maxPlannedBearing(r), 0.7854 - 0.05);
  EXPECT_GT(maxPlannedBearing(r), 0.3);  // it still turns toward the references
}

TEST(BearingGuard, HoldsABearingThatWouldPassTheGuard)
{
  const double l = 1.98, tc = 1.0 / 30.0, guard = 0.70;
  // Leader at bearing 0.69 rad, turning further at 1 rad/s; the follower turning back toward the axis.
  const State x{ 0.5 * l, 0.0, 0.69, -0.5 * l, 0.0, -0.3 };
  const Input u{ 0.2, 1.0, 0.2, 0.8 };
  const Input g = guardBearings(x, u, guard, tc);
  const State x1 = predict(x, g, tc);
  EXPECT_NEAR(std::abs(leaderBearing(x1.data())), guard, 1e-3);
  EXPECT_LT(g[1], u[1]);
  EXPECT_DOUBLE_EQ(g[3], u[3]);  // toward the axis: untouched
  EXPECT_DOUBLE_EQ(g[0], u[0]);
  EXPECT_DOUBLE_EQ(g[2], u[2]);
  // Inside the guard, and with the guard off: unchanged.
  const Input slow{ 0.2, 0.1, 0.2, 0.0 };
  const State inside{ 0.5 * l, 0.0, 0.3, -0.5 * l, 0.0, 0.0 };
  EXPECT_EQ(guardBearings(inside, slow, guard, tc), slow);
  EXPECT_EQ(guardBearings(x, u, 0.0, tc), u);
}
