// The simulation loop's pacing decisions (pacing.h): controller lock-step, wall-clock pacing and the
// localization latency queue, each outcome asserted as its enum.
#include <gtest/gtest.h>

#include "trolley_sim/pacing.h"

using namespace trolley_sim;

TEST(PeriodSteps, RoundsToWholeStepsAndZeroIsOff)
{
  EXPECT_EQ(periodSteps(10.0, 0.01), 10);
  EXPECT_EQ(periodSteps(30.0, 0.01), 3);
  EXPECT_EQ(periodSteps(1000.0, 0.01), 1) << "at least every step";
  EXPECT_EQ(periodSteps(0.0, 0.01), 0);
}

TEST(ControllerLockstep, BadCyclesAreIgnoredAndTheFirstEngages)
{
  ControllerLockstep l(0.01);
  EXPECT_EQ(l.gate(0.0), ControllerLockstep::Gate::kFree);
  EXPECT_EQ(l.onCycle(false, 1.0, 0.033), ControllerLockstep::Cycle::kIgnored) << "no cycle_time";
  EXPECT_EQ(l.onCycle(true, 1.0, 0.0), ControllerLockstep::Cycle::kIgnored) << "period 0";
  EXPECT_EQ(l.onCycle(true, 1.0, std::nan("")), ControllerLockstep::Cycle::kIgnored);
  EXPECT_FALSE(l.engaged());
  EXPECT_EQ(l.onCycle(true, 1.0, 0.03), ControllerLockstep::Cycle::kEngaged);
  EXPECT_DOUBLE_EQ(l.until(), 1.0 + 0.03 + 0.01);
  EXPECT_EQ(l.onCycle(true, 1.03, 0.03), ControllerLockstep::Cycle::kAdvanced);
  EXPECT_EQ(l.onCycle(true, 0.5, 0.03), ControllerLockstep::Cycle::kAdvanced);
  EXPECT_DOUBLE_EQ(l.until(), 1.03 + 0.03 + 0.01) << "an older cycle does not move it back";
}

TEST(ControllerLockstep, GateClearsUpToTheNextCycleAndGivingUpRunsFree)
{
  ControllerLockstep l;
  l.onCycle(true, 2.0, 0.1);
  EXPECT_EQ(l.gate(2.05), ControllerLockstep::Gate::kClear);
  EXPECT_EQ(l.gate(2.1 - 1e-8), ControllerLockstep::Gate::kClear);
  EXPECT_EQ(l.gate(2.1), ControllerLockstep::Gate::kWait);
  EXPECT_EQ(l.gate(2.1 - 1e-10), ControllerLockstep::Gate::kWait) << "1e-9 s tolerance";
  l.giveUp();
  EXPECT_EQ(l.gate(2.1), ControllerLockstep::Gate::kFree);
  EXPECT_EQ(l.onCycle(true, 2.2, 0.1), ControllerLockstep::Cycle::kEngaged) << "engaged again by the next cycle";
}

TEST(Pacer, SleepsAheadOnTimeBehindAndReanchorsFarBehind)
{
  Pacer p(2.0, 0.5);
  p.start(100.0);
  Pacer::Decision d = p.pace(100.0, 0.0, false, false);
  EXPECT_EQ(d.action, Pacer::Action::kOnTime);
  d = p.pace(100.1, 1.0, false, false);  // 1 s of sim time due at 100.5
  EXPECT_EQ(d.action, Pacer::Action::kSleep);
  EXPECT_NEAR(d.sleep, 0.4, 1e-12);
  EXPECT_DOUBLE_EQ(d.rtf, 2.0);
  EXPECT_EQ(p.pace(100.8, 1.2, false, false).action, Pacer::Action::kOnTime) << "0.2 s behind";
  EXPECT_EQ(p.pace(101.9, 1.4, false, false).action, Pacer::Action::kReanchored) << "1.2 s behind";
  d = p.pace(101.95, 1.5, false, false);  // anchored at (101.9, 1.4): 1.5 due at 101.95
  EXPECT_EQ(d.action, Pacer::Action::kOnTime);
}

TEST(Pacer, LockstepNotEngagedRunsAtMostRealTimeAndZeroIsUnpaced)
{
  Pacer fast(5.0);
  fast.start(0.0);
  EXPECT_DOUBLE_EQ(fast.pace(0.0, 0.0, true, false).rtf, 1.0);
  EXPECT_DOUBLE_EQ(fast.pace(0.0, 0.01, true, true).rtf, 5.0);
  EXPECT_DOUBLE_EQ(fast.pace(0.0, 0.01, false, false).rtf, 5.0);
  Pacer unpaced(0.0);
  unpaced.start(0.0);
  EXPECT_EQ(unpaced.pace(0.0, 10.0, false, false).action, Pacer::Action::kUnpaced);
  Pacer::Decision d = unpaced.pace(0.0, 10.0, true, false);
  EXPECT_DOUBLE_EQ(d.rtf, 1.0) << "lock-step not engaged: real time even when unpaced";
  EXPECT_EQ(d.action, Pacer::Action::kOnTime) << "a new rate re-anchors at the current step";
  d = unpaced.pace(0.1, 10.5, true, false);
  EXPECT_EQ(d.action, Pacer::Action::kSleep);
  EXPECT_NEAR(d.sleep, 0.4, 1e-12);
}

TEST(Pacer, WindowReportsAchievedRateAndWaitShareOncePerSecond)
{
  Pacer p(1.0);
  p.start(10.0);
  p.waited(0.25);
  EXPECT_FALSE(p.window(10.9, 1.8).closed);
  p.waited(0.25);
  const Pacer::Window w = p.window(12.0, 4.0);
  ASSERT_TRUE(w.closed);
  EXPECT_DOUBLE_EQ(w.achieved_rtf, 2.0);
  EXPECT_DOUBLE_EQ(w.wait_share, 0.25);
  EXPECT_FALSE(p.window(12.5, 5.0).closed) << "a new window started";
}

TEST(LocalizationQueue, ReleasesInOrderOnceTheLatencyPassed)
{
  LocalizationQueue q;
  PendingLocalization out;
  EXPECT_EQ(q.pop(0.0, out), LocalizationQueue::Pop::kEmpty);
  for (std::size_t robot : { 0u, 1u })
  {
    PendingLocalization p;
    p.robot = robot;
    p.stamp = 1.0;
    p.publish_at = 1.05;
    p.estimate.x = static_cast<double>(robot);
    q.push(p);
  }
  PendingLocalization later;
  later.stamp = 1.1;
  later.publish_at = 1.15;
  q.push(later);
  EXPECT_EQ(q.pop(1.04, out), LocalizationQueue::Pop::kNotYet);
  EXPECT_EQ(q.pop(1.05 - 1e-10, out), LocalizationQueue::Pop::kDue) << "1e-9 s tolerance";
  EXPECT_EQ(out.robot, 0u);
  EXPECT_EQ(q.pop(1.05, out), LocalizationQueue::Pop::kDue);
  EXPECT_EQ(out.robot, 1u);
  EXPECT_DOUBLE_EQ(out.estimate.x, 1.0);
  EXPECT_EQ(q.pop(1.05, out), LocalizationQueue::Pop::kNotYet);
  EXPECT_EQ(q.size(), 1u);
  EXPECT_EQ(q.pop(1.2, out), LocalizationQueue::Pop::kDue);
  EXPECT_DOUBLE_EQ(out.stamp, 1.1) << "the measurement time travels with it";
  EXPECT_EQ(q.pop(1.2, out), LocalizationQueue::Pop::kEmpty);
}
