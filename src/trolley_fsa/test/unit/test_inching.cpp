/// @file test_inching.cpp
/// Inching (not in the paper; README "Inching toward people who hold the assembly"): after inch_after held
/// in Waiting by people alone, far enough and not walking into it, the assembly creeps on in Limited
/// Navigation and stops again at inch_distance. Time is simulated (selector_harness.h).
#include <gtest/gtest.h>

#include <string>

#include "trolley_fsa/behavior_selector.h"

#include "selector_harness.h"

namespace
{
/// The deployed parameters with inching on (it is off by default).
SelectorParams inching(SelectorParams p = SelectorParams())
{
  p.inch_after = 4.0;
  return p;
}

/// Person 1 standing 3 m ahead (rho 2.75 m) of the assembly, which stops for them.
void standingAhead(Harness& h)
{
  h.person(1, 3.0, 0.0, 0.25);
  h.step();
  h.stopped();
}
}  // namespace

TEST(Inching, APersonStandingAheadIsInchedTowardAfterInchAfterThenWaitedForAtInchDistance)
{
  Harness h(inching());
  standingAhead(h);
  h.run(1.0);
  ASSERT_EQ(h.fsa.mode(), Mode::kWaiting);
  // Held 4 s (inch_after) by the person in front alone: creeps on in Limited Navigation at 0.25.
  EXPECT_EQ(h.run(2.5).mode, Mode::kWaiting);
  EXPECT_NE(h.last.reason.find("person 1 in front at 2.8 m (inching in 0."), std::string::npos) << h.last.reason;
  Decision d = h.run(0.7);
  EXPECT_EQ(d.mode, Mode::kLimitedNavigation) << d.reason;
  EXPECT_EQ(h.fired, 26);
  EXPECT_FALSE(d.hold);
  EXPECT_DOUBLE_EQ(d.speed_scale, 0.25);
  EXPECT_EQ(d.obstacle_id, 1);
  EXPECT_NE(d.reason.find("inching toward person 1 in front at 2.8 m"), std::string::npos) << d.reason;
  // It keeps inching while the person is at least inch_distance away (rho 1.55 m)...
  h.moving();
  h.person(1, 1.8, 0.0, 0.25);
  EXPECT_EQ(h.run(1.0).mode, Mode::kLimitedNavigation) << h.last.reason;
  // ...and stops once they are nearer (rho 1.45 m): Deceleration at once, then Waiting.
  h.person(1, 1.7, 0.0, 0.25);
  EXPECT_EQ(h.step().mode, Mode::kDeceleration);
  h.stopped();
  EXPECT_EQ(h.run(0.5).mode, Mode::kWaiting);
  // Standing there, short of inch_distance + hysteresis_rho (1.7 m): it waits, however long.
  h.person(1, 1.9, 0.0, 0.25);  // rho 1.65 m
  EXPECT_EQ(h.run(10.0).mode, Mode::kWaiting) << h.last.reason;
  EXPECT_NE(h.last.reason.find("(not inched: nearer than 1.7 m)"), std::string::npos) << h.last.reason;
  // Stepping back to rho 1.85 m: inching again, at once (held since the first detection).
  h.person(1, 2.1, 0.0, 0.25);
  EXPECT_EQ(h.run(1.1).mode, Mode::kLimitedNavigation) << h.last.reason;
  // The front clears: on in Navigation after min_dwell.
  h.clearObstacles();
  h.moving();
  EXPECT_EQ(h.run(1.1).mode, Mode::kNavigation);
}

TEST(Inching, AFrontThatFlickersForLessThanClearTimeDoesNotRestartTheHold)
{
  Harness h(inching());
  standingAhead(h);
  h.run(2.0);
  // The track is lost for 1 s (< clear_time) and a new one takes its place.
  h.clearObstacles();
  h.run(1.0);
  h.person(7, 3.0, 0.1, 0.25);
  EXPECT_EQ(h.run(0.5).mode, Mode::kWaiting);
  const Decision d = h.run(0.6);  // 4.1 s after the first detection
  EXPECT_EQ(d.mode, Mode::kLimitedNavigation) << d.reason;
  EXPECT_NE(d.reason.find("inching toward person 7"), std::string::npos) << d.reason;
}

TEST(Inching, ATrackFlickeringWhileInchingDoesNotStopTheAssembly)
{
  Harness h(inching());
  standingAhead(h);
  h.run(4.5);
  ASSERT_EQ(h.fsa.mode(), Mode::kLimitedNavigation) << h.last.reason;
  h.moving();
  // The person is not reported for one step, then comes back as a new track: still inching.
  h.clearObstacles();
  EXPECT_EQ(h.step().mode, Mode::kLimitedNavigation);
  h.person(2, 3.0, 0.0, 0.25);
  for (int i = 0; i < 10; ++i)
    EXPECT_EQ(h.step().mode, Mode::kLimitedNavigation) << h.last.reason;
  EXPECT_NE(h.last.reason.find("inching toward person 2"), std::string::npos) << h.last.reason;
  // A new person in front of an assembly passing a bystander in Limited Navigation is not inched toward.
  Harness g(inching());
  g.person(5, kSideX, kSideY);
  EXPECT_EQ(g.run(1.0).mode, Mode::kLimitedNavigation);
  g.add(6, 3.0, 0.0, 0.25);
  EXPECT_EQ(g.step().mode, Mode::kDeceleration) << g.last.reason;
}

TEST(Inching, AWalkerComingTowardTheAssemblyIsWaitedFor)
{
  Harness h(inching());
  h.person(1, 3.5, 0.0, 0.25);  // rho 3.25 m
  h.in.obstacles[0].vx = -1.7;  // in inch_time_horizon (1 s) at 1.55 m: nearer than 1.7 m
  h.step();
  h.stopped();
  EXPECT_EQ(h.run(8.0).mode, Mode::kWaiting) << h.last.reason;
  EXPECT_NE(h.last.reason.find("(not inched: coming closer at 1.7 m/s)"), std::string::npos) << h.last.reason;
  // The same person slowing to 1.3 m/s (at 1.95 m in 1 s) is inched toward.
  h.in.obstacles[0].vx = -1.3;
  EXPECT_EQ(h.run(1.1).mode, Mode::kLimitedNavigation) << h.last.reason;
}

TEST(Inching, NeverTowardAStaticObjectNorWithAProtectiveFieldOrStaleData)
{
  SelectorParams p;
  p.ignore_static = false;
  {
    Harness h(inching(p));
    h.person(1, 3.0, 0.0, 0.25);
    h.in.obstacles[0].classification = 2;  // a parked cart: the planner's business
    h.step();
    h.stopped();
    EXPECT_EQ(h.run(8.0).mode, Mode::kWaiting) << h.last.reason;
  }
  {
    Harness h(inching());
    h.person(1, 3.0, 0.0, 0.25);
    h.add(2, -0.8, 0.9, 0.25);  // beside the stack, within the protective field (0.4 m)
    h.step();
    h.stopped();
    EXPECT_EQ(h.run(8.0).mode, Mode::kWaiting) << h.last.reason;
  }
  {
    Harness h(inching());
    standingAhead(h);
    h.run(3.5);
    h.silent = true;  // the detector stops publishing: blocked, the hold starts over afterwards
    h.run(1.0);
    h.silent = false;
    EXPECT_EQ(h.run(3.5).mode, Mode::kWaiting) << h.last.reason;
    EXPECT_EQ(h.run(0.7).mode, Mode::kLimitedNavigation) << h.last.reason;
  }
}
