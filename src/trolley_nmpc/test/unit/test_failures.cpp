// Failure handling (issue item 5): NaN state, inconsistent start, solver failures -> coordinated stop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "trolley_nmpc/closed_loop.h"
#include "trolley_nmpc/nmpc_solver.h"
#include "trolley_nmpc/nmpc_tnlp.h"

using namespace trolley_nmpc;

namespace
{
constexpr double kTol = 1e-9;

/// Every command finite, within the velocity bounds and within one period's acceleration of the last.
void expectWithinBounds(const NmpcParams& p, const Input& u, const Input& last)
{
  const double vmax[4] = { p.v_max_leader, p.w_max_leader, p.v_max_follower, p.w_max_follower };
  const double amax[4] = { p.a_max_leader, p.alpha_max_leader, p.a_max_follower, p.alpha_max_follower };
  for (int j = 0; j < 4; ++j)
  {
    ASSERT_TRUE(std::isfinite(u[j]));
    EXPECT_LE(std::abs(u[j]), vmax[j] + kTol);
    EXPECT_LE(std::abs(u[j] - last[j]), amax[j] * p.control_period + kTol);
  }
}

struct Fixture : public ::testing::Test
{
  Fixture() : controller(params(), trolley::AssemblyParams{})
  {
    controller.setPath(trackingPath());
    x = assemblyAt(trackingPath().front(), controller.stackLength());
  }
  static NmpcParams params()
  {
    NmpcParams p;
    p.max_cpu_time = 2.0;
    p.max_consecutive_failures = 4;
    return p;
  }
  /// Drives normally for `seconds`, returning the last command.
  Input drive(double seconds)
  {
    Input last{};
    for (double t = 0.0; t < seconds; t += controller.params().control_period)
    {
      const CycleOutput out = controller.step(x, BehaviorRequest{});
      EXPECT_TRUE(out.solved) << out.message;
      expectWithinBounds(controller.params(), out.command, last);
      last = out.command;
      x = integrateUnicycles(x, out.command, controller.params().control_period);
    }
    return last;
  }
  /// Runs cycles with `measured` (possibly corrupted) until the command is zero; checks the stop.
  void expectCoordinatedStop(const State& measured, Input last, const std::string& reason)
  {
    const Input base = last;
    int cycles = 0;
    for (; cycles < 200; ++cycles)
    {
      const CycleOutput out = controller.step(measured, BehaviorRequest{});
      EXPECT_TRUE(out.stopping);
      EXPECT_FALSE(out.solved);
      EXPECT_NE(out.message.find(reason), std::string::npos) << out.message;
      expectWithinBounds(controller.params(), out.command, last);
      // Equal speed ratios: the command stays proportional to the one before the stop.
      const double ratio = out.command[0] / base[0];
      for (int j = 0; j < 4; ++j)
        EXPECT_NEAR(out.command[j], ratio * base[j], 1e-9);
      last = out.command;
      if (std::all_of(last.begin(), last.end(), [](double v) { return v == 0.0; }))
        break;
    }
    EXPECT_LT(cycles, 200);
    // Ramp time bounded by the tightest acceleration bound: v / a_max.
    EXPECT_LE(cycles * controller.params().control_period, std::abs(base[0]) / controller.params().a_max_leader + 0.1);
  }

  NmpcController controller;
  State x{};
};
}  // namespace

TEST_F(Fixture, NanStateGivesCoordinatedStop)
{
  const Input last = drive(3.0);
  ASSERT_GT(std::abs(last[0]), 0.3);
  State bad = x;
  bad[1] = std::numeric_limits<double>::quiet_NaN();
  expectCoordinatedStop(bad, last, "state not finite");
  // Recovery once the state is valid again: the next cycle solves and ramps up from rest.
  const CycleOutput out = controller.step(x, BehaviorRequest{});
  EXPECT_TRUE(out.solved);
  expectWithinBounds(controller.params(), out.command, Input{});
}

TEST_F(Fixture, InconsistentStateGivesCoordinatedStop)
{
  const Input last = drive(2.0);
  State broken = x;
  broken[0] += 1.0;  // leader 1 m away from where the stack allows: |r - l| > max_stretch
  expectCoordinatedStop(broken, last, "state inconsistent");
}

TEST_F(Fixture, InfeasibleStartFromRestStaysAtRest)
{
  State broken = x;
  broken[3] = broken[0];  // both rotation centres on one point: r = 0
  broken[4] = broken[1];
  for (int i = 0; i < 5; ++i)
  {
    const CycleOutput out = controller.step(broken, BehaviorRequest{});
    EXPECT_TRUE(out.stopping);
    EXPECT_EQ(out.command, Input{});
    EXPECT_EQ(out.consecutive_failures, i + 1);
  }
}

TEST_F(Fixture, SolverFailuresUseThePreviousPlanThenStop)
{
  const Input last = drive(3.0);
  // From now on Ipopt cannot converge (one iteration allowed, strict tolerance).
  NmpcParams p = controller.params();
  p.max_iter = 1;
  p.real_time_iterations = 0;
  controller.setParams(p);
  controller.solver().setOption("tol", 1e-12);
  controller.solver().setOption("acceptable_iter", 0);
  Input prev = last;
  int fallbacks = 0;
  for (int i = 0; i < controller.params().max_consecutive_failures - 1; ++i)
  {
    const CycleOutput out = controller.step(x, BehaviorRequest{});
    EXPECT_FALSE(out.solved);
    EXPECT_EQ(out.consecutive_failures, i + 1);
    expectWithinBounds(controller.params(), out.command, prev);
    if (out.fallback)
    {
      ++fallbacks;
      EXPECT_FALSE(out.stopping);
      EXPECT_GE(out.plan.size(), 2u);
    }
    prev = out.command;
    x = integrateUnicycles(x, out.command, controller.params().control_period);
  }
  EXPECT_EQ(fallbacks, controller.params().max_consecutive_failures - 1);
  // The next failure reaches max_consecutive_failures: coordinated stop down to rest.
  const Input base = prev;
  for (int i = 0; i < 200; ++i)
  {
    const CycleOutput out = controller.step(x, BehaviorRequest{});
    EXPECT_TRUE(out.stopping);
    EXPECT_FALSE(out.fallback);
    expectWithinBounds(controller.params(), out.command, prev);
    const double ratio = out.command[0] / base[0];
    for (int j = 0; j < 4; ++j)
      EXPECT_NEAR(out.command[j], ratio * base[j], 1e-9);
    prev = out.command;
    x = integrateUnicycles(x, out.command, controller.params().control_period);
    if (prev == Input{})
      break;
  }
  EXPECT_EQ(prev, Input{});
}

TEST(Params, ValidateNamesTheBadParameter)
{
  NmpcParams p;
  EXPECT_NO_THROW(p.validate());
  p.v_max_leader = -1.0;
  try
  {
    p.validate();
    FAIL() << "no exception";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("v_max_leader"), std::string::npos);
  }
  p = NmpcParams{};
  p.mu_strategy = "bogus";
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = NmpcParams{};
  p.control_period = 0.2;  // slower than dt
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(Controller, NoPathGivesZeroCommands)
{
  NmpcController c(NmpcParams{}, trolley::AssemblyParams{});
  const CycleOutput out = c.step(State{ 0.8, 0, 0, -0.8, 0, 0 }, BehaviorRequest{});
  EXPECT_EQ(out.command, Input{});
  EXPECT_EQ(out.message, "no path");
}

namespace
{
/// The assembly standing straight on x, references at its pose, the given speed limits on every stage.
NmpcProblem standingProblem(int horizon, double v_max_leader, double v_max_follower)
{
  NmpcProblem p;
  p.horizon = horizon;
  p.dt = 0.1;
  p.l = 1.5929;
  p.x0 = { 0.8, 0.0, 0.0, -0.8, 0.0, 0.0 };
  p.refs.assign(horizon, { 0.8, 0.0, -0.8, 0.0 });
  p.v_max_leader.assign(horizon, v_max_leader);
  p.v_max_follower.assign(horizon, v_max_follower);
  return p;
}
}  // namespace

// The soak's crash (2026-12-25): the last command was reversing (-0.33 m/s) when reversing stopped being
// allowed (max_reverse_speed 0, v_max 0): the first-step box [u_prev - du_first, u_prev + du_first] and
// the velocity box [0, 0] did not meet, and Ipopt 3.11 crashed on lower > upper. The velocity limit wins.
TEST(Bounds, FirstStepBoxThatMissesTheVelocityLimitTakesTheLimit)
{
  NmpcProblem p = standingProblem(5, 0.0, 0.4);
  p.max_reverse_speed = 0.0;
  p.u_prev = { -0.33, 0.0, 0.6, 0.0 };  // leader reversing; follower faster than its limit
  p.du_first = { 0.1, 0.2, 0.1, 0.2 };
  p.du = { 0.1, 0.2, 0.1, 0.2 };
  ASSERT_TRUE(p.consistent());
  Ipopt::SmartPtr<NmpcTnlp> tnlp = new NmpcTnlp(p);
  const int n = p.numVariables(), m = p.numConstraints();
  std::vector<double> xl(n), xu(n), gl(m), gu(m);
  ASSERT_TRUE(tnlp->get_bounds_info(n, xl.data(), xu.data(), m, gl.data(), gu.data()));
  for (int i = 0; i < n; ++i)
    EXPECT_LE(xl[i], xu[i]) << "variable " << i;
  EXPECT_EQ(xl[p.iu(0, 0)], 0.0);  // the leader's limit end nearest -0.33: 0
  EXPECT_EQ(xu[p.iu(0, 0)], 0.0);
  EXPECT_EQ(xl[p.iu(0, 2)], 0.4);  // the follower's: its limit 0.4
  EXPECT_EQ(xu[p.iu(0, 2)], 0.4);
  // The solver takes it (no crash) and keeps within the limits.
  NmpcParams params;
  NmpcSolver solver(params);
  const SolveResult r = solver.solve(p, 0.0);
  ASSERT_FALSE(r.inputs.empty()) << r.status_text;
  EXPECT_NEAR(r.inputs[0][0], 0.0, 1e-6);
  EXPECT_LE(r.inputs[0][2], 0.4 + 1e-6);
}

TEST(Bounds, NegativeLimitsAreInconsistentNotHandedToIpopt)
{
  NmpcProblem p = standingProblem(3, -0.1, 0.4);  // a leader limit below zero: x_l = 0.1 > x_u = -0.1
  EXPECT_FALSE(p.consistent());
  NmpcParams params;
  NmpcSolver solver(params);
  const SolveResult r = solver.solve(p, 0.0);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.status, static_cast<int>(Ipopt::Invalid_Problem_Definition));
}
