// Unit tests of the behavior selector: one test per (mode, obstacle type) pair of the paper's FSA,
// plus the goal, the fail-safe timeout, the border hysteresis, the dwell time and two scripted
// pedestrian walks. Time is simulated (no clock): every step advances `t` by kDt.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "trolley_fsa/behavior_selector.h"

#include "selector_harness.h"

using trolley_fsa::Zone;

namespace
{
bool has(const Decision& d, const std::string& what)
{
  return d.reason.find(what) != std::string::npos;
}
}  // namespace

// ---- geometry --------------------------------------------------------------------------------

TEST(Polar, DeltaIsPiStraightAheadAndMeasuredFromTheStack)
{
  double rho = 0.0, delta = 0.0;
  trolley_fsa::polar(0.0, 0.0, -1.6, 0.0, 2.0, 0.0, rho, delta);
  EXPECT_NEAR(rho, 2.0, 1e-12);
  EXPECT_NEAR(delta, M_PI, 1e-12);
  // Counter-clockwise from the back direction: the right-hand side is pi/2, the left 3pi/2.
  trolley_fsa::polar(0.0, 0.0, -1.6, 0.0, 0.0, -2.0, rho, delta);
  EXPECT_NEAR(delta, M_PI / 2.0, 1e-12);
  trolley_fsa::polar(0.0, 0.0, -1.6, 0.0, 0.0, 2.0, rho, delta);
  EXPECT_NEAR(delta, 1.5 * M_PI, 1e-12);
  // The assembly turned by 90 deg: leader at (1, 1), follower below it: ahead is +y.
  trolley_fsa::polar(1.0, 1.0, 1.0, -0.6, 1.0, 3.0, rho, delta);
  EXPECT_NEAR(delta, M_PI, 1e-12);
}

TEST(Classify, PaperRegions)
{
  BehaviorSelector fsa;
  EXPECT_EQ(fsa.classify(2.0, M_PI, Zone::kOutside), Zone::kFront);
  EXPECT_EQ(fsa.classify(2.0, 2.0 * M_PI / 3.0 + 0.01, Zone::kOutside), Zone::kFront);
  EXPECT_EQ(fsa.classify(2.0, 2.0 * M_PI / 3.0 - 0.01, Zone::kOutside), Zone::kSide);
  EXPECT_EQ(fsa.classify(2.0, M_PI / 3.0 + 0.01, Zone::kOutside), Zone::kSide);
  EXPECT_EQ(fsa.classify(2.0, M_PI / 3.0 - 0.01, Zone::kOutside), Zone::kOutside);  // behind, beside the stack end
  EXPECT_EQ(fsa.classify(2.0, 5.0 * M_PI / 3.0 - 0.01, Zone::kOutside), Zone::kSide);
  EXPECT_EQ(fsa.classify(0.3, M_PI, Zone::kOutside), Zone::kOutside);  // inside rho_min
  EXPECT_EQ(fsa.classify(4.1, M_PI, Zone::kOutside), Zone::kOutside);  // beyond rho_max
}

TEST(Classify, HysteresisOnEveryBorder)
{
  BehaviorSelector fsa;  // hysteresis 0.2 m, 0.0873 rad
  // Outer radius: enters at 4.0, stays until 4.2.
  EXPECT_EQ(fsa.classify(4.1, M_PI, Zone::kOutside), Zone::kOutside);
  EXPECT_EQ(fsa.classify(4.1, M_PI, Zone::kFront), Zone::kFront);
  EXPECT_EQ(fsa.classify(4.25, M_PI, Zone::kFront), Zone::kOutside);
  // Front/side border at 2pi/3: a front obstacle stays front 5 deg beyond it.
  const double border = 2.0 * M_PI / 3.0;
  EXPECT_EQ(fsa.classify(2.0, border - 0.05, Zone::kFront), Zone::kFront);
  EXPECT_EQ(fsa.classify(2.0, border - 0.05, Zone::kSide), Zone::kSide);
  EXPECT_EQ(fsa.classify(2.0, border - 0.1, Zone::kFront), Zone::kSide);
  // ROI angular border at pi/3.
  EXPECT_EQ(fsa.classify(2.0, M_PI / 3.0 - 0.05, Zone::kSide), Zone::kSide);
  EXPECT_EQ(fsa.classify(2.0, M_PI / 3.0 - 0.05, Zone::kOutside), Zone::kOutside);
}

TEST(Params, ValidateNamesTheParameter)
{
  SelectorParams p;
  EXPECT_NO_THROW(p.validate());
  p.rho_max = 0.2;
  try
  {
    p.validate();
    FAIL() << "expected std::invalid_argument";
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("rho_max"), std::string::npos) << e.what();
  }
  p = SelectorParams();
  p.limited_speed_scale = std::nan("");
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = SelectorParams();
  p.front_delta_min = 0.5;  // front wider than the ROI
  EXPECT_THROW(p.validate(), std::invalid_argument);
  BehaviorSelector fsa;
  p.obstacle_timeout = -1.0;
  EXPECT_THROW(fsa.setParams(p), std::invalid_argument);
  EXPECT_DOUBLE_EQ(fsa.params().obstacle_timeout, SelectorParams().obstacle_timeout);  // old ones kept
}

// ---- (mode, obstacle type) pairs ------------------------------------------------------------

TEST(Navigation, NothingInRoiStaysNavigationAtFullSpeed)
{
  Harness h;
  h.person(1, kFarX, kFarY);
  const Decision d = h.run(3.0);
  EXPECT_EQ(d.mode, Mode::kNavigation);
  EXPECT_DOUBLE_EQ(d.speed_scale, 1.0);
  EXPECT_FALSE(d.hold);
  EXPECT_EQ(d.obstacle_id, -1);
}

TEST(Navigation, SideObstacleGivesLimitedNavigation)
{
  Harness h;
  h.step();
  h.person(7, kSideX, kSideY);
  const Decision d = h.step();
  EXPECT_EQ(d.mode, Mode::kLimitedNavigation);
  EXPECT_EQ(d.transition, 4);
  EXPECT_DOUBLE_EQ(d.speed_scale, 0.5);
  EXPECT_FALSE(d.hold);
  EXPECT_EQ(d.obstacle_id, 7);
  EXPECT_NE(d.reason.find("person 7 beside"), std::string::npos) << d.reason;
}

TEST(Navigation, FrontObstacleGivesDecelerationAtOnce)
{
  Harness h;
  h.step();
  h.person(3, kFrontX, kFrontY);
  const Decision d = h.step();
  EXPECT_EQ(d.mode, Mode::kDeceleration);
  EXPECT_EQ(d.transition, 3);
  EXPECT_TRUE(d.hold);
  EXPECT_EQ(d.obstacle_id, 3);
  EXPECT_NE(d.reason.find("person 3 in front at 2.0 m"), std::string::npos) << d.reason;
}

TEST(LimitedNavigation, ClearRoiReturnsToNavigationAfterDwell)
{
  Harness h;
  h.enter(Mode::kLimitedNavigation);
  h.person(1, kFarX, kFarY);
  h.run(0.5);  // < min_dwell (1 s) since entering Limited
  EXPECT_EQ(h.fsa.mode(), Mode::kLimitedNavigation);
  const Decision d = h.run(0.7);
  EXPECT_EQ(d.mode, Mode::kNavigation);
  EXPECT_DOUBLE_EQ(d.speed_scale, 1.0);
}

TEST(LimitedNavigation, SideObstacleKeepsLimited)
{
  Harness h;
  h.enter(Mode::kLimitedNavigation);
  const Decision d = h.run(5.0);
  EXPECT_EQ(d.mode, Mode::kLimitedNavigation);
  EXPECT_DOUBLE_EQ(d.speed_scale, 0.5);
}

TEST(LimitedNavigation, FrontObstacleGivesDeceleration)
{
  Harness h;
  h.enter(Mode::kLimitedNavigation);
  h.person(1, kFrontX, kFrontY);  // the same person steps in front
  const Decision d = h.step();
  EXPECT_EQ(d.mode, Mode::kDeceleration);
  EXPECT_EQ(d.transition, 5);
  // The ramp starts from Limited's speed scale.
  EXPECT_LE(d.speed_scale, 0.5);
}

TEST(Deceleration, ClearRoiBeforeTheStopReturnsToNavigationAfterDwell)
{
  Harness h;
  h.enter(Mode::kDeceleration);
  h.person(1, kFarX, kFarY);
  h.run(0.5);
  EXPECT_EQ(h.fsa.mode(), Mode::kDeceleration);
  const Decision d = h.run(0.7);
  EXPECT_EQ(d.mode, Mode::kNavigation);
  EXPECT_EQ(h.fired, 8);
}

TEST(Deceleration, SideObstacleBeforeTheStopGivesLimitedAfterDwell)
{
  Harness h;
  h.enter(Mode::kDeceleration);
  h.person(1, kSideX, kSideY);
  h.run(0.5);
  EXPECT_EQ(h.fsa.mode(), Mode::kDeceleration);
  const Decision d = h.run(0.7);
  EXPECT_EQ(d.mode, Mode::kLimitedNavigation);
  EXPECT_EQ(h.fired, 9);
}

TEST(Deceleration, FrontObstacleRampsDownThenWaitsWhenStopped)
{
  Harness h;
  h.enter(Mode::kDeceleration);
  Decision d = h.run(0.5);
  EXPECT_EQ(d.mode, Mode::kDeceleration);
  EXPECT_GT(d.speed_scale, 0.0);
  EXPECT_LT(d.speed_scale, 1.0);
  d = h.run(1.0);
  EXPECT_EQ(d.mode, Mode::kDeceleration);  // still moving: stays
  EXPECT_DOUBLE_EQ(d.speed_scale, 0.0);
  EXPECT_TRUE(d.hold);
  h.stopped();
  d = h.step();
  EXPECT_EQ(d.mode, Mode::kWaiting);
  EXPECT_EQ(d.transition, 7);
  EXPECT_TRUE(d.hold);
  EXPECT_DOUBLE_EQ(d.speed_scale, 0.0);
}

TEST(Waiting, ClearRoiResumesOnlyAfterClearTime)
{
  Harness h;
  h.enter(Mode::kWaiting);
  h.run(3.0);
  h.person(1, kFarX, kFarY);
  h.run(1.5);  // < clear_time (2 s)
  EXPECT_EQ(h.fsa.mode(), Mode::kWaiting);
  const Decision d = h.run(0.7);
  EXPECT_EQ(d.mode, Mode::kNavigation);
  EXPECT_EQ(h.fired, 10);
}

TEST(Waiting, SideObstacleResumesInLimitedAfterClearTime)
{
  Harness h;
  h.enter(Mode::kWaiting);
  h.person(1, kSideX, kSideY);
  h.run(1.5);
  EXPECT_EQ(h.fsa.mode(), Mode::kWaiting);
  const Decision d = h.run(0.7);
  EXPECT_EQ(d.mode, Mode::kLimitedNavigation);
  EXPECT_EQ(h.fired, 11);
}

TEST(Waiting, FrontObstacleKeepsWaiting)
{
  SelectorParams p;
  p.inch_after = 0.0;  // the paper's automaton: waits for as long as the person stands there
  Harness h(p);
  h.enter(Mode::kWaiting);
  const Decision d = h.run(10.0);
  EXPECT_EQ(d.mode, Mode::kWaiting);
  EXPECT_TRUE(d.hold);
  EXPECT_EQ(d.obstacle_id, 1);
}

// ---- goal -----------------------------------------------------------------------------------

TEST(Goal, EveryModeEndsInWaitingAtTheGoal)
{
  for (Mode m : { Mode::kNavigation, Mode::kLimitedNavigation, Mode::kDeceleration, Mode::kWaiting })
  {
    Harness h;
    h.enter(m);
    h.in.at_goal = true;
    const Decision d = h.step();
    EXPECT_EQ(d.mode, Mode::kWaiting) << trolley_fsa::modeName(m);
    EXPECT_TRUE(d.hold);
    EXPECT_NE(d.reason.find("at goal"), std::string::npos) << d.reason;
  }
}

TEST(Goal, StaysWaitingAtGoalAndLeavesOnANewGoal)
{
  Harness h;
  h.clearObstacles();
  h.in.at_goal = true;
  h.run(5.0);
  EXPECT_EQ(h.fsa.mode(), Mode::kWaiting);  // a clear area does not resume at the goal
  h.in.at_goal = false;                     // new ACTIVE goal
  h.step();
  EXPECT_EQ(h.fsa.mode(), Mode::kNavigation);  // the area has long been clear
}

// ---- fail-safe --------------------------------------------------------------------------------

TEST(FailSafe, StaleObstacleDataIsTreatedAsBlocked)
{
  Harness h;
  h.clearObstacles();
  h.run(1.0);
  ASSERT_EQ(h.fsa.mode(), Mode::kNavigation);
  const double last_msg = h.t;
  h.step();
  // No new obstacle message: advance time without refreshing the stamp.
  Decision d;
  for (int i = 0; i < 4; ++i)  // 0.4 s < timeout 0.5 s
  {
    h.in.now = h.t;
    h.in.state_stamp = h.t;
    h.in.obstacles_stamp = last_msg;
    d = h.fsa.update(h.in);
    h.t += kDt;
  }
  EXPECT_EQ(d.mode, Mode::kNavigation);
  for (int i = 0; i < 3; ++i)
  {
    h.in.now = h.t;
    h.in.state_stamp = h.t;
    h.in.obstacles_stamp = last_msg;
    d = h.fsa.update(h.in);
    h.t += kDt;
  }
  EXPECT_EQ(d.mode, Mode::kDeceleration);
  EXPECT_TRUE(d.hold);
  EXPECT_NE(d.reason.find("stale"), std::string::npos) << d.reason;
}

TEST(FailSafe, NoDataOrInvalidStateIsBlocked)
{
  {
    BehaviorSelector fsa;
    SelectorInput in;  // nothing received yet
    in.now = 1.0;
    const Decision d = fsa.update(in);
    EXPECT_EQ(d.mode, Mode::kDeceleration);
    EXPECT_NE(d.reason.find("no obstacle data"), std::string::npos) << d.reason;
  }
  {
    Harness h;
    h.clearObstacles();
    h.in.state_valid = false;
    h.in.state_status = "leader pose stale 0.6 s";
    const Decision d = h.step();
    EXPECT_EQ(d.mode, Mode::kDeceleration);
    EXPECT_NE(d.reason.find("leader pose stale"), std::string::npos) << d.reason;
  }
  {
    Harness h;
    h.clearObstacles();
    h.in.xl = std::nan("");
    EXPECT_EQ(h.step().mode, Mode::kDeceleration);
  }
  {
    // Without headings or velocities the fields cannot be swept: blocked, not "clear".
    Harness h;
    h.clearObstacles();
    h.in.theta_follower = std::nan("");
    const Decision d = h.step();
    EXPECT_EQ(d.mode, Mode::kDeceleration);
    EXPECT_NE(d.reason.find("non-finite headings"), std::string::npos) << d.reason;
    Harness h2;
    h2.clearObstacles();
    h2.in.omega_leader = std::nan("");
    EXPECT_EQ(h2.step().mode, Mode::kDeceleration);
  }
}

TEST(FailSafe, NonFiniteObstaclesAndStaticOnesAreIgnored)
{
  Harness h;
  h.person(1, std::nan(""), 0.0);
  h.add(2, kFrontX, kFrontY);
  h.in.obstacles.back().classification = 2;  // CLASS_STATIC: the planner's business
  const Decision d = h.run(1.0);
  EXPECT_EQ(d.mode, Mode::kNavigation);
}

TEST(Classes, UnknownObstaclesCountLikePeopleInEveryMode)
{
  // The detector reports unclassified clusters as CLASS_UNKNOWN: they must stop the assembly too.
  for (Mode m : { Mode::kNavigation, Mode::kLimitedNavigation, Mode::kDeceleration, Mode::kWaiting })
  {
    Harness h;
    h.enter(m);
    h.person(2, kFrontX, kFrontY);
    h.in.obstacles.back().classification = 0;  // CLASS_UNKNOWN
    const Decision d = h.step();
    EXPECT_TRUE(d.mode == Mode::kDeceleration || d.mode == Mode::kWaiting) << trolley_fsa::modeName(m);
    EXPECT_TRUE(d.hold);
    EXPECT_NE(d.reason.find("obstacle 2 in front"), std::string::npos) << d.reason;
  }
}

TEST(Roi, ObstacleRadiusCountsTowardRho)
{
  Harness h;
  h.person(1, 4.3, 0.0, 0.4);  // centre beyond rho_max, edge at 3.9 m inside
  EXPECT_EQ(h.step().mode, Mode::kDeceleration);
}

// ---- hysteresis and dwell -------------------------------------------------------------------

TEST(Hysteresis, PersonStandingOnTheOuterBorderDoesNotChatter)
{
  Harness h;
  int changes = 0;
  Mode prev = h.fsa.mode();
  for (int i = 0; i < 100; ++i)  // 10 s, jitter of +-0.1 m around rho_max on the side
  {
    const double r = 4.0 + ((i % 2) ? 0.1 : -0.1);
    h.person(5, 0.0, r);
    const Decision d = h.step();
    if (d.mode != prev)
      ++changes;
    prev = d.mode;
  }
  EXPECT_EQ(changes, 1);  // Navigation -> Limited once, then steady
  EXPECT_EQ(prev, Mode::kLimitedNavigation);
}

TEST(Hysteresis, PersonOnTheFrontSideBorderDoesNotChatter)
{
  Harness h;
  int changes = 0;
  Mode prev = h.fsa.mode();
  const double border = 2.0 * M_PI / 3.0;
  for (int i = 0; i < 100; ++i)  // +-2 deg jitter around the front/side border
  {
    const double delta = border + ((i % 2) ? -0.035 : 0.035);
    // delta measured from -x (toward the follower): point = 2 m at angle (pi + delta) in the map.
    h.person(5, 2.0 * std::cos(M_PI + delta), 2.0 * std::sin(M_PI + delta));
    const Decision d = h.step();
    if (d.mode != prev)
      ++changes;
    prev = d.mode;
  }
  EXPECT_EQ(changes, 1);  // Navigation -> Deceleration once (first sample in front), then steady
  EXPECT_EQ(prev, Mode::kDeceleration);
}

TEST(Dwell, FlickeringDetectionIsBoundedByDwellTime)
{
  SelectorParams p;
  p.hysteresis_rho = 0.0;  // no hysteresis: only the dwell time protects
  p.hysteresis_delta = 0.0;
  Harness h(p);
  int changes = 0;
  Mode prev = h.fsa.mode();
  for (int i = 0; i < 100; ++i)  // a side detection that flickers at 5 Hz for 10 s
  {
    if (i % 2)
      h.person(5, kSideX, kSideY);
    else
      h.clearObstacles();
    const Decision d = h.step();
    if (d.mode != prev)
      ++changes;
    prev = d.mode;
  }
  // Without the dwell it would change 100 times; with min_dwell = 1 s at most 2 changes per ~1.1 s.
  EXPECT_LE(changes, 20);
  EXPECT_GE(changes, 2);
}

// ---- scripted pedestrians ---------------------------------------------------------------------

TEST(Scenario, PedestrianCrossingInFront)
{
  // The assembly drives along +x at 0.4 m/s; a person crosses its path 3 m ahead from y = -5 to
  // y = +5 at 1 m/s. Expected: Navigation -> Deceleration -> Waiting -> Navigation (the paper's
  // automaton; with inching on, the assembly would creep on 4 s after the person held it).
  SelectorParams p;
  p.inch_after = 0.0;
  Harness h(p);
  std::vector<Mode> seen{ h.fsa.mode() };
  double speed = 0.4;
  for (int i = 0; i < 200; ++i)
  {
    const double tt = i * kDt;
    const double py = -5.0 + 1.0 * tt;
    if (py < 6.0)
      h.person(9, 3.0, py);
    else
      h.clearObstacles();
    h.in.v_leader = h.in.v_follower = speed;
    const Decision d = h.step();
    // The robots follow the behavior: slow down with 0.4 m/s^2 while holding, resume otherwise.
    speed = d.hold ? std::max(0.0, speed - 0.04) : std::min(0.4 * d.speed_scale, speed + 0.04);
    if (d.mode != seen.back())
      seen.push_back(d.mode);
  }
  // The line x = 3 m meets the ROI's outer circle (4 m) 41 deg off the heading: the person enters O1
  // directly and leaves it the same way.
  const std::vector<Mode> expected{ Mode::kNavigation, Mode::kDeceleration, Mode::kWaiting, Mode::kNavigation };
  std::string got;
  for (Mode m : seen)
    got += std::string(trolley_fsa::modeName(m)) + " ";
  EXPECT_EQ(seen, expected) << got;
}

TEST(Scenario, PedestrianWalkingAlongTheSide)
{
  // A person walks past the assembly on its left, 1.5 m from the stack axis, from behind the
  // follower to past the leader's side at 1 m/s: Navigation -> Limited -> Navigation, never a stop.
  Harness h;
  std::vector<Mode> seen{ h.fsa.mode() };
  for (int i = 0; i < 120; ++i)
  {
    const double px = -6.0 + 1.0 * i * kDt;  // the person stays beside, x <= 0.8 m
    if (px <= 0.8)
      h.person(4, px, 1.5);
    else  // then turns away to the left
      h.person(4, 0.8, 1.5 + (px - 0.8));
    const Decision d = h.step();
    EXPECT_FALSE(d.hold) << "at step " << i << ": " << d.reason;
    if (d.mode != seen.back())
      seen.push_back(d.mode);
  }
  const std::vector<Mode> expected{ Mode::kNavigation, Mode::kLimitedNavigation, Mode::kNavigation };
  EXPECT_EQ(seen, expected);
}

// ---- the detector goes silent (LiDAR missing or without returns) ----------------------------------

TEST(FailSafe, SilentDetectorStopsFromEveryModeAndWaitsUntilItSpeaksAgain)
{
  // The obstacle detector stops publishing when the LiDAR is missing or returns far fewer points than
  // it should: the selector must bring the assembly to a coordinated stop and keep it there.
  for (Mode m : { Mode::kNavigation, Mode::kLimitedNavigation, Mode::kDeceleration, Mode::kWaiting })
  {
    Harness h;
    h.enter(m);
    h.silent = true;
    h.moving();
    Decision d = h.run(0.7);  // > obstacle_timeout 0.5 s
    EXPECT_EQ(d.mode, m == Mode::kWaiting ? Mode::kWaiting : Mode::kDeceleration) << trolley_fsa::modeName(m);
    EXPECT_TRUE(d.hold);
    EXPECT_TRUE(has(d, "obstacle data stale")) << d.reason;
    h.stopped();
    d = h.run(10.0);
    EXPECT_EQ(d.mode, Mode::kWaiting) << trolley_fsa::modeName(m);
    EXPECT_TRUE(d.hold);
    EXPECT_DOUBLE_EQ(d.speed_scale, 0.0);
    // Data again, the area clear: resumes after data_clear_time (0.5 s) of fresh clear data, not before.
    h.silent = false;
    h.clearObstacles();
    h.run(0.3);
    EXPECT_EQ(h.fsa.mode(), Mode::kWaiting);
    h.run(0.4);
    EXPECT_EQ(h.fsa.mode(), Mode::kNavigation);
  }
}

// The two-machine test bed (issue 21): after a 1 s link drop the state was valid again 0.03 s after the
// link's return, but the selector counted the invalid state as "something in front" and held Waiting
// for clear_time (2 s). A blind spell needs data_clear_time of fresh clear data; a person seen before it
// still needs clear_time since they were last seen.
TEST(FailSafe, AfterABlindSpellFreshClearDataResumeSoonButAPersonSeenBeforeStillCounts)
{
  {
    Harness h;  // the link drops while the area is clear
    h.clearObstacles();
    h.run(3.0);
    h.in.state_valid = false;
    h.in.state_status = "follower odom stale 0.22 s";
    h.run(0.5);
    h.stopped();
    h.run(0.5);
    ASSERT_EQ(h.fsa.mode(), Mode::kDeceleration);  // no valid state: not known to be stopped
    ASSERT_TRUE(h.last.hold);
    h.in.state_valid = true;  // the link is back: stopped -> Waiting
    h.run(0.3);
    EXPECT_EQ(h.fsa.mode(), Mode::kWaiting) << "before data_clear_time";
    h.run(0.9);  // min_dwell (1 s) in Waiting, 1.2 s of fresh clear data: was clear_time (2 s)
    EXPECT_EQ(h.fsa.mode(), Mode::kNavigation) << h.last.reason;
  }
  {
    Harness h;  // a person in front, then the data go stale for 0.4 s, then the area is clear
    h.person(1, kFrontX, kFrontY);
    h.run(1.0);
    h.stopped();
    h.run(1.0);
    ASSERT_EQ(h.fsa.mode(), Mode::kWaiting);
    h.clearObstacles();
    h.silent = true;
    h.run(0.7);
    h.silent = false;
    h.run(0.8);  // 1.5 s since the person was last seen, 0.8 s of fresh clear data
    EXPECT_EQ(h.fsa.mode(), Mode::kWaiting) << "clear_time since the person was seen has not passed";
    h.run(0.7);
    EXPECT_EQ(h.fsa.mode(), Mode::kNavigation) << h.last.reason;
  }
}
