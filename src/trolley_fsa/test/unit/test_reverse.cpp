/// @file test_reverse.cpp
/// The ROI while reversing (issue 19's cusp manoeuvres): mirrored onto the follower, so a person
/// behind the follower's rear stops a reversing assembly and is ignored by one going forward.
#include <gtest/gtest.h>

#include <string>

#include "selector_harness.h"

namespace
{
using trolley_fsa::Pose2;

// 2 m behind the follower's rotation centre (the follower is at x = -1.6): outside the leader's ROI
// (delta = 0) and beyond the warning field of the current footprint.
constexpr double kBehindX = -3.6, kBehindY = 0.0;

void reversing(Harness& h, double v = -0.3)
{
  h.in.v_leader = h.in.v_follower = v;
}

/// A fresh NMPC plan of both robots moving `dx` along +x (negative: backward) over 0.6 s.
void plan(Harness& h, double dx)
{
  h.in.have_plan = true;
  h.plan_fresh = true;
  h.in.leader_plan.clear();
  h.in.follower_plan.clear();
  h.in.plan_times.clear();
  for (int k = 0; k <= 6; ++k)
  {
    const double s = dx * k / 6.0;
    h.in.leader_plan.push_back(Pose2{ h.in.xl + s, h.in.yl, 0.0 });
    h.in.follower_plan.push_back(Pose2{ h.in.xf + s, h.in.yf, 0.0 });
    h.in.plan_times.push_back(0.1 * k);
  }
}

TEST(Reverse, PersonBehindTheFollowerIsIgnoredGoingForward)
{
  Harness h;
  h.person(4, kBehindX, kBehindY);
  const Decision d = h.run(1.0);
  EXPECT_EQ(d.mode, Mode::kNavigation) << d.reason;
  EXPECT_FALSE(h.fsa.lastReversing());
}

TEST(Reverse, PersonBehindTheFollowerStopsAReversingAssembly)
{
  Harness h;
  h.step();
  reversing(h);
  h.person(4, kBehindX, kBehindY);
  const Decision d = h.step();
  EXPECT_TRUE(h.fsa.lastReversing());
  EXPECT_EQ(d.mode, Mode::kDeceleration);
  EXPECT_TRUE(d.hold);
  EXPECT_EQ(d.obstacle_id, 4);
  EXPECT_NE(d.reason.find("person 4 behind (reversing) at 2.0 m"), std::string::npos) << d.reason;
}

TEST(Reverse, PersonAheadOfTheLeaderDoesNotStopAReversingAssembly)
{
  Harness h;
  reversing(h);
  h.person(5, kFrontX + 1.0, kFrontY);  // 3 m ahead of the leader: where it is not going
  const Decision d = h.run(1.5);
  EXPECT_TRUE(h.fsa.lastReversing());
  EXPECT_EQ(d.mode, Mode::kNavigation) << d.reason;
}

TEST(Reverse, SideOfTheFollowerIsTheSideSectorWhenReversing)
{
  Harness h;
  reversing(h);
  h.person(6, -1.6, 2.0);  // 2 m to the left of the follower: delta = pi/2 about it
  const Decision d = h.step();
  EXPECT_EQ(d.mode, Mode::kLimitedNavigation) << d.reason;
}

TEST(Reverse, ThePlanTurnsTheRoiBeforeTheRobotsMove)
{
  // Standing at a cusp, the NMPC already plans backward: the ROI looks behind the follower.
  Harness h;
  h.stopped();
  plan(h, -0.3);
  h.person(7, kBehindX, kBehindY);
  const Decision d = h.step();
  EXPECT_TRUE(h.fsa.lastReversing());
  EXPECT_TRUE(d.hold) << d.reason;
  EXPECT_EQ(d.obstacle_id, 7);
  // A forward plan turns it back even while the last velocities were backward.
  reversing(h, -0.01);  // below stop_speed: the plan decides
  plan(h, 0.3);
  h.step();
  EXPECT_FALSE(h.fsa.lastReversing());
}

TEST(Reverse, DirectionIsStickyWhileStandingWithoutAPlan)
{
  Harness h;
  reversing(h);
  h.step();
  ASSERT_TRUE(h.fsa.lastReversing());
  h.stopped();
  h.step();
  EXPECT_TRUE(h.fsa.lastReversing());
  h.moving();
  h.step();
  EXPECT_FALSE(h.fsa.lastReversing());
}

TEST(Reverse, NonFiniteStateKeepsTheLastDirection)
{
  Harness h;
  reversing(h);
  h.step();
  h.in.v_leader = std::nan("");
  EXPECT_TRUE(h.fsa.reversing(h.in));
  h.in.theta_leader = std::nan("");
  EXPECT_TRUE(h.fsa.reversing(h.in));
}

TEST(Reverse, ResetLooksForwardAgain)
{
  Harness h;
  reversing(h);
  h.step();
  h.fsa.reset();
  EXPECT_FALSE(h.fsa.lastReversing());
}
}  // namespace
