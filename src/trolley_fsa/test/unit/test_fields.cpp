// Unit tests of the behavior selector's protective and warning fields around the whole assembly
// (issue 17) and of static objects (issue 19: left to the planner unless contact is imminent).
// Time is simulated (no clock): every step advances `t` by kDt.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "trolley_fsa/behavior_selector.h"

#include "selector_harness.h"

using trolley_fsa::Zone;

// ---- protective fields around the whole assembly (issue 17) -------------------------------------

namespace
{
constexpr double kPersonRadius = 0.25;

/// The assembly in a left bend at 0.5 m/s (issue 17): stack axis along +x, the leader turned 0.4 rad,
/// the follower 0.3 rad (its rear swings out to the right), both turning at 0.3 rad/s.
void bend(Harness& h)
{
  h.in.theta_leader = 0.4;
  h.in.theta_follower = 0.3;
  h.in.v_leader = h.in.v_follower = 0.5;
  h.in.omega_leader = h.in.omega_follower = 0.3;
}

/// Map position of a point given in the follower's frame.
void followerPoint(const Harness& h, double lx, double ly, double& x, double& y)
{
  const double c = std::cos(h.in.theta_follower), s = std::sin(h.in.theta_follower);
  x = h.in.xf + c * lx - s * ly;
  y = h.in.yf + s * lx + c * ly;
}

/// The zone the paper's ROI alone gives an obstacle (no memory).
Zone roiZone(const Harness& h, double x, double y, double radius)
{
  double rho = 0.0, delta = 0.0;
  trolley_fsa::polar(h.in.xl, h.in.yl, h.in.xf, h.in.yf, x, y, rho, delta);
  return h.fsa.classify(rho - radius, delta, Zone::kOutside);
}

bool has(const Decision& d, const std::string& what)
{
  return d.reason.find(what) != std::string::npos;
}
}  // namespace

TEST(Fields, PersonBesideTheFollowerInABendStopsTheAssembly)
{
  // The case of issue 17: a person 0.19 m from the follower's side while both robots move at
  // 0.5 m/s in a bend, nothing ahead of the leader. The ROI alone reported "clear" throughout.
  Harness h;
  bend(h);
  h.clearObstacles();
  ASSERT_EQ(h.step().mode, Mode::kNavigation);
  double x = 0.0, y = 0.0;
  followerPoint(h, -0.28, -(0.25 + 0.19 + kPersonRadius), x, y);  // beside its right side, near the rear
  ASSERT_EQ(roiZone(h, x, y, kPersonRadius), Zone::kOutside) << "the ROI alone sees nothing";
  h.person(7, x, y, kPersonRadius);
  Decision d = h.step();
  EXPECT_EQ(d.mode, Mode::kDeceleration) << d.reason;
  EXPECT_EQ(d.transition, 12);
  EXPECT_TRUE(d.hold);
  EXPECT_EQ(d.obstacle_id, 7);
  EXPECT_EQ(d.field, trolley_fsa::Field::kProtective);
  // Turning left, the follower's rear swings out to the right: the sweep comes nearer than 0.19 m.
  EXPECT_LE(d.body_distance, 0.19 + 1e-9);
  EXPECT_GT(d.body_distance, 0.15);
  EXPECT_TRUE(has(d, "person 7 at 0.1")) << d.reason;
  EXPECT_TRUE(has(d, "m from the follower's side")) << d.reason;
  EXPECT_TRUE(has(d, "protective field")) << d.reason;
  EXPECT_FALSE(has(d, "clear")) << d.reason;
  // A coordinated stop: the scale ramps to 0 while the robots still move, Waiting once they stand.
  d = h.run(1.5);
  EXPECT_EQ(d.mode, Mode::kDeceleration);
  EXPECT_DOUBLE_EQ(d.speed_scale, 0.0);
  h.stopped();
  d = h.step();
  EXPECT_EQ(d.mode, Mode::kWaiting);
  EXPECT_EQ(d.transition, 7);
  // It waits as long as the person stays there.
  d = h.run(10.0);
  EXPECT_EQ(d.mode, Mode::kWaiting);
  EXPECT_TRUE(d.hold);
}

TEST(Fields, PersonBesideTheStackSlowsThenStops)
{
  Harness h;  // straight along +x at 0.4 m/s
  h.step();
  h.person(5, -0.8, -(0.28 + 0.6));  // 0.6 m from the stack's side, behind the ROI's border
  ASSERT_EQ(roiZone(h, -0.8, -0.88, 0.0), Zone::kOutside);
  Decision d = h.step();
  EXPECT_EQ(d.mode, Mode::kLimitedNavigation) << d.reason;
  EXPECT_EQ(d.transition, 14);
  EXPECT_FALSE(d.hold);
  EXPECT_NEAR(d.speed_scale, 0.3 + 0.7 * (0.6 - 0.4) / 0.6, 1e-9);  // falls with the distance
  EXPECT_TRUE(has(d, "person 5 at 0.60 m from the stack's side: warning field")) << d.reason;
  EXPECT_EQ(d.field, trolley_fsa::Field::kWarning);
  const double limited = d.speed_scale;
  h.person(5, -0.8, -(0.28 + 0.3));  // closer: protective
  d = h.step();
  EXPECT_EQ(d.mode, Mode::kDeceleration) << d.reason;
  EXPECT_EQ(d.transition, 13);
  EXPECT_LE(d.speed_scale, limited);  // the ramp starts from the scale Limited had
  EXPECT_TRUE(has(d, "from the stack's side: protective field")) << d.reason;
}

TEST(Fields, PersonAheadIsStillTheRois)
{
  Harness h;
  h.step();
  h.person(3, kFrontX, kFrontY);  // 1.3 m from the leader's swept front: outside the fields
  const Decision d = h.step();
  EXPECT_EQ(d.mode, Mode::kDeceleration);
  EXPECT_EQ(d.transition, 3);
  EXPECT_EQ(d.field, trolley_fsa::Field::kNone);
  EXPECT_NEAR(d.body_distance, 2.0 - 0.3 - 0.4, 0.03);
  EXPECT_TRUE(has(d, "person 3 in front at 2.0 m")) << d.reason;
  EXPECT_FALSE(has(d, "field")) << d.reason;
}

TEST(Fields, PersonTooCloseForTheRoiIsStopped)
{
  // The ROI starts at rho_min = 0.5 m from the leader's centre: closer is outside it. The fields
  // close that gap.
  Harness h;
  h.step();
  h.person(4, 0.45, 0.0);
  ASSERT_EQ(roiZone(h, 0.45, 0.0, 0.0), Zone::kOutside);
  const Decision d = h.step();
  EXPECT_EQ(d.mode, Mode::kDeceleration);
  EXPECT_EQ(d.transition, 12);
  EXPECT_TRUE(has(d, "from the leader's front")) << d.reason;
}

TEST(Fields, PeopleFarAwayLeaveFullSpeed)
{
  Harness h;
  bend(h);
  h.person(1, kFarX, kFarY);
  h.add(2, -0.8, 4.0);
  h.add(3, -6.0, 0.0);
  const Decision d = h.run(3.0);
  EXPECT_EQ(d.mode, Mode::kNavigation);
  EXPECT_DOUBLE_EQ(d.speed_scale, 1.0);
  EXPECT_EQ(d.field, trolley_fsa::Field::kNone);
  EXPECT_GT(d.body_distance, 1.0);
  EXPECT_TRUE(has(d, "clear")) << d.reason;
}

TEST(Fields, PlanSweepCatchesWhatTheFootprintDoesNot)
{
  // The NMPC's plan swings the follower 0.5 m to the left within the next second.
  auto setPlan = [](Harness& h) {
    h.in.have_plan = true;
    h.in.leader_plan.clear();
    h.in.follower_plan.clear();
    for (int k = 0; k <= 20; ++k)
    {
      h.in.leader_plan.push_back({ 0.05 * k, 0.0, 0.0 });
      h.in.follower_plan.push_back({ -1.6 + 0.05 * k, std::min(0.05 * k, 0.5), 0.0 });
    }
  };
  const double px = -1.35, py = 0.25 + 0.8;  // 0.77 m from the stack's side now, outside the ROI
  {
    Harness h;
    setPlan(h);
    h.plan_fresh = true;
    h.step();
    ASSERT_EQ(roiZone(h, px, py, 0.0), Zone::kOutside);
    h.person(8, px, py);
    const Decision d = h.step();
    EXPECT_EQ(d.mode, Mode::kDeceleration) << d.reason;
    EXPECT_EQ(d.transition, 12);
    EXPECT_TRUE(d.swept_plan);
    EXPECT_TRUE(has(d, "from the follower's side (in ")) << d.reason;
  }
  {
    // The same with the current footprint only: the warning field at the stack's side.
    SelectorParams p;
    p.sweep_horizon = 0.0;
    Harness h(p);
    setPlan(h);
    h.plan_fresh = true;
    h.step();
    h.person(8, px, py);
    const Decision d = h.step();
    EXPECT_EQ(d.mode, Mode::kLimitedNavigation) << d.reason;
    EXPECT_EQ(d.transition, 14);
    EXPECT_TRUE(has(d, "0.77 m from the stack's side")) << d.reason;
  }
  {
    // A stale plan is not used: the velocities (straight on at 0.4 m/s) say warning only.
    Harness h;
    setPlan(h);
    h.in.plan_stamp = h.t - 1.0;
    h.step();
    h.person(8, px, py);
    const Decision d = h.step();
    EXPECT_FALSE(d.swept_plan);
    EXPECT_EQ(d.mode, Mode::kLimitedNavigation) << d.reason;
  }
  {
    // A plan with a NaN is not used either.
    Harness h;
    setPlan(h);
    h.plan_fresh = true;
    h.in.follower_plan[3].y = std::nan("");
    h.person(8, px, py);
    const Decision d = h.step();
    EXPECT_FALSE(d.swept_plan);
  }
}

TEST(Fields, TheMoreRestrictiveOfRoiAndFieldsWins)
{
  Harness h;
  h.step();
  h.person(1, kSideX, kSideY);  // ROI side alone: limited_speed_scale 0.5
  EXPECT_DOUBLE_EQ(h.step().speed_scale, 0.5);
  h.add(2, -0.8, -(0.28 + 0.45));  // and someone 0.45 m from the stack's other side
  Decision d = h.step();
  EXPECT_EQ(d.mode, Mode::kLimitedNavigation);
  EXPECT_NEAR(d.speed_scale, 0.3 + 0.7 * 0.05 / 0.6, 1e-9);
  EXPECT_TRUE(has(d, "person 1 beside the stack")) << d.reason;
  EXPECT_TRUE(has(d, "person 2 at 0.45 m from the stack's side: warning field")) << d.reason;
  h.in.obstacles.back().y = -(0.28 + 0.9);  // the field's scale 0.88 is now the milder one
  EXPECT_DOUBLE_EQ(h.step().speed_scale, 0.5);
  h.in.obstacles.back().y = -(0.28 + 0.2);  // protective beats the ROI's side
  d = h.step();
  EXPECT_EQ(d.mode, Mode::kDeceleration);
  EXPECT_EQ(d.transition, 13);
  EXPECT_EQ(d.obstacle_id, 2);
}

TEST(Fields, LeavingTheProtectiveFieldBeforeTheStopGivesLimitedAfterDwell)
{
  Harness h;
  h.step();
  h.person(6, -0.8, -(0.28 + 0.2));
  ASSERT_EQ(h.step().mode, Mode::kDeceleration);
  h.person(6, -0.8, -(0.28 + 0.45));  // within the hysteresis (0.4 + 0.1): still protective
  EXPECT_EQ(h.run(1.5).mode, Mode::kDeceleration);
  h.person(6, -0.8, -(0.28 + 0.7));  // warning field only
  h.run(0.5);
  EXPECT_EQ(h.fsa.mode(), Mode::kLimitedNavigation);
  EXPECT_EQ(h.fired, 15);
  EXPECT_NEAR(h.last.speed_scale, 0.65, 1e-9);
  h.person(6, -0.8, -8.0);  // gone: Navigation after the dwell
  h.run(1.2);
  EXPECT_EQ(h.fsa.mode(), Mode::kNavigation);
  EXPECT_EQ(h.fired, 6);
}

TEST(Fields, WaitingResumesInLimitedWhenOnlyTheWarningFieldIsOccupied)
{
  Harness h;
  h.step();
  h.person(6, -0.8, -(0.28 + 0.2));
  h.step();
  h.stopped();
  h.step();
  ASSERT_EQ(h.fsa.mode(), Mode::kWaiting);
  h.person(6, -0.8, -(0.28 + 0.8));  // steps back into the warning field
  h.run(1.5);                        // < clear_time
  EXPECT_EQ(h.fsa.mode(), Mode::kWaiting);
  h.run(0.7);
  EXPECT_EQ(h.fsa.mode(), Mode::kLimitedNavigation);
  EXPECT_EQ(h.fired, 16);
  EXPECT_FALSE(h.last.hold);
}

TEST(Fields, StaticObstaclesAreLeftToThePlanner)
{
  Harness h;
  h.person(1, -0.8, -(0.28 + 0.15));
  h.in.obstacles.back().classification = 2;  // CLASS_STATIC
  EXPECT_EQ(h.run(1.5).mode, Mode::kNavigation);
  h.in.obstacles.back().classification = 0;  // CLASS_UNKNOWN counts like a person
  EXPECT_EQ(h.step().mode, Mode::kDeceleration);
  EXPECT_TRUE(has(h.last, "obstacle 1 at 0.15 m from the stack's side")) << h.last.reason;
}

TEST(Fields, StaticObstacleAboutToBeHitStillStopsTheAssembly)
{
  // The planner plans around a parked cart; should the plan (or an overshoot) still run into it, the
  // selector stops the assembly once the cart is closer than static_stop_distance to a swept body.
  Harness h;
  h.person(1, -0.8, -(0.28 + 0.05));
  h.in.obstacles.back().classification = 2;  // CLASS_STATIC, 0.05 m from the stack's side
  EXPECT_EQ(h.step().mode, Mode::kDeceleration);
  EXPECT_TRUE(has(h.last, "obstacle 1 at 0.05 m from the stack's side")) << h.last.reason;
  SelectorParams p;
  p.static_stop_distance = 0.0;  // contact check off: left to the planner entirely
  Harness off(p);
  off.person(1, -0.8, -(0.28 + 0.05));
  off.in.obstacles.back().classification = 2;
  EXPECT_EQ(off.run(1.5).mode, Mode::kNavigation);
}

TEST(Fields, ParametersAreValidatedByName)
{
  auto rejects = [](SelectorParams p, const char* key) {
    try
    {
      p.validate();
    }
    catch (const std::invalid_argument& e)
    {
      return std::string(e.what()).find(key) != std::string::npos;
    }
    return false;
  };
  SelectorParams p;
  p.protective_distance = 1.2;  // beyond warning_distance 1.0
  EXPECT_TRUE(rejects(p, "warning_distance"));
  p = SelectorParams();
  p.protective_distance = std::nan("");
  EXPECT_TRUE(rejects(p, "protective_distance"));
  p = SelectorParams();
  p.field_hysteresis = 0.7;  // 0.4 + 0.7 >= 1.0
  EXPECT_TRUE(rejects(p, "field_hysteresis"));
  p = SelectorParams();
  p.warning_min_speed_scale = 0.0;
  EXPECT_TRUE(rejects(p, "warning_min_speed_scale"));
  p = SelectorParams();
  p.sweep_horizon = -1.0;
  EXPECT_TRUE(rejects(p, "sweep_horizon"));
  p = SelectorParams();
  p.plan_timeout = std::nan("");
  EXPECT_TRUE(rejects(p, "plan_timeout"));
  p = SelectorParams();
  p.plan_dt = 0.0;
  EXPECT_TRUE(rejects(p, "plan_dt"));
  p = SelectorParams();
  p.sweep_resolution = 0.0;
  EXPECT_TRUE(rejects(p, "sweep_resolution"));
}

TEST(Fields, PersonQueueingBehindTheTailDoesNotHoldTheAssembly)
{
  // Seen in the airport run: a traveller queued behind the stopped follower ("0.00 m from the
  // follower's rear") and held the assembly in Waiting. The assembly never reverses: behind its tail,
  // and not approached by the sweep, nobody is in its way.
  const double behind_x = -1.6 - 0.3 - 0.2;  // 0.2 m behind the follower's rear edge
  {
    Harness h;
    h.step();
    h.person(9, behind_x, 0.0);
    Decision d = h.run(2.0);
    EXPECT_EQ(d.mode, Mode::kNavigation) << d.reason;
    // Stopped for someone in front, with the person still queued behind: resumes once the front clears.
    h.add(3, kFrontX, kFrontY);
    h.step();
    h.stopped();
    h.step();
    ASSERT_EQ(h.fsa.mode(), Mode::kWaiting);
    h.person(9, behind_x, 0.0);
    d = h.run(2.2);
    EXPECT_EQ(d.mode, Mode::kNavigation) << d.reason;
    EXPECT_EQ(h.fired, 10);
  }
  {
    SelectorParams p;
    p.ignore_behind_tail = false;  // the plain rule: the nearest body, whichever side
    Harness h(p);
    h.step();
    h.person(9, behind_x, 0.0);
    const Decision d = h.step();
    EXPECT_EQ(d.mode, Mode::kDeceleration);
    EXPECT_EQ(d.transition, 12);
    EXPECT_TRUE(has(d, "from the follower's rear")) << d.reason;
  }
}

TEST(Fields, TailSwingingTowardSomeoneBehindCounts)
{
  // Both robots turn on the spot; a person 0.15 m behind the follower's rear edge, near its right corner.
  // Clockwise the corner swings toward them (the sweep comes nearer: counted); counter-clockwise away.
  double x = 0.0, y = 0.0;
  for (double omega : { -0.8, 0.8 })
  {
    Harness h;
    h.in.v_leader = h.in.v_follower = 0.0;
    h.in.omega_leader = h.in.omega_follower = omega;
    h.step();
    followerPoint(h, -0.45, -0.2, x, y);
    h.person(9, x, y);
    const Decision d = h.step();
    if (omega < 0.0)
    {
      EXPECT_EQ(d.mode, Mode::kDeceleration) << d.reason;
      EXPECT_LT(d.body_distance, 0.15);
    }
    else
    {
      EXPECT_EQ(d.mode, Mode::kNavigation) << d.reason;
    }
  }
}

TEST(Fields, APersonWalkingIntoTheStacksSideEntersTheProtectiveFieldAStepEarlier)
{
  // The soak's soak_1_010 (airport, 11 trolleys): a person crossing toward the stack's side at 1.3 m/s
  // met the protective field (0.4 m) only 0.3 s before contact, and reached 0.17 m while the assembly
  // still decelerated. Taken where the velocity carries it over the sweep, the same person 0.9 m from
  // the stack's side stops the assembly at once; standing there, or walking away, it only slows it.
  const double y = 0.28 + kPersonRadius + 0.9;  // 0.9 m from the stack's side (harness: stack along -x)
  for (double vy : { 0.0, -1.3, 1.3 })
  {
    Harness h;
    h.person(1, -0.8, y, kPersonRadius);
    h.in.obstacles[0].vy = vy;
    const Decision d = h.step();
    if (vy < 0.0)
      EXPECT_EQ(d.mode, Mode::kDeceleration) << d.reason;
    else
      EXPECT_EQ(d.mode, Mode::kLimitedNavigation) << vy << ": " << d.reason;
    EXPECT_NEAR(d.body_distance, 0.9, 0.02);  // reported where it stands
  }
  // The core: the disc's own motion, capped at 2.5 m/s; a non-finite velocity counts as standing still.
  Harness h;
  bool plan = false;
  const std::vector<trolley_fsa::AssemblySample> sweep = h.fsa.sweep(h.in, plan);
  const double still = trolley_fsa::distanceToSweep(h.fsa.geometry(), sweep, -0.8, y, kPersonRadius).distance;
  EXPECT_NEAR(still, 0.9, 0.02);
  EXPECT_LT(trolley_fsa::distanceToSweep(h.fsa.geometry(), sweep, -0.8, y, kPersonRadius, 0.0, -1.3).distance, 0.1);
  EXPECT_NEAR(trolley_fsa::distanceToSweep(h.fsa.geometry(), sweep, -0.8, y, kPersonRadius, 0.0, NAN).distance, still,
              1e-12);
  EXPECT_GT(trolley_fsa::distanceToSweep(h.fsa.geometry(), sweep, -0.8, y + 3.0, kPersonRadius, 0.0, -30.0).distance,
            0.0);  // 3.9 m away at 2.5 m/s: 1.4 m left after the 1 s sweep
}
