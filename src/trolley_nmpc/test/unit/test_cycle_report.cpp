/// The nodelet's rules moved into the core (issue 18, part 3): behavior -> hold, and how a cycle is
/// logged and diagnosed, as enums.
#include <gtest/gtest.h>

#include "trolley_nmpc/cycle_supervisor.h"

using namespace trolley_nmpc;

TEST(BehaviorRule, DecelerationAndWaitingHoldWhateverTheFlag)
{
  for (std::uint8_t mode : { 0, 1, 2, 3, 9 })
    for (bool hold : { false, true })
    {
      const BehaviorRequest r = behaviorRequest(mode, hold, 0.5);
      const bool stops = mode == static_cast<std::uint8_t>(BehaviorMode::kDeceleration) ||
                         mode == static_cast<std::uint8_t>(BehaviorMode::kWaiting);
      EXPECT_EQ(r.hold, hold || stops) << int(mode) << " " << hold;
      EXPECT_DOUBLE_EQ(r.speed_scale, 0.5);
    }
}

TEST(CycleReport, LogLevelFollowsTheStopCause)
{
  CycleOutput o;
  EXPECT_EQ(cycleLog(o), CycleLog::kNone);
  o.stop_cause = StopCause::kStateUnavailable;
  o.message = "state invalid: x";
  EXPECT_EQ(cycleLog(o), CycleLog::kStopWarning);
  o.stop_cause = StopCause::kBehaviorStale;
  EXPECT_EQ(cycleLog(o), CycleLog::kStopWarning);
  o.stop_cause = StopCause::kHold;
  EXPECT_EQ(cycleLog(o), CycleLog::kNone);
  o.stop_cause = StopCause::kAtGoal;
  EXPECT_EQ(cycleLog(o), CycleLog::kNone);
  o.stop_cause = StopCause::kStateInconsistent;
  EXPECT_EQ(cycleLog(o), CycleLog::kWarning);
  o.stop_cause = StopCause::kNone;
  o.message.clear();
  EXPECT_EQ(cycleLog(o), CycleLog::kNone);
}

TEST(CycleReport, HealthAndSummary)
{
  CycleOutput o;
  EXPECT_EQ(cycleHealth(o, 5), CycleHealth::kOk);
  EXPECT_EQ(cycleSummary(o, 5), "tracking");
  o.stopping = true;
  o.stop_cause = StopCause::kHold;
  o.message = "hold";
  EXPECT_EQ(cycleHealth(o, 5), CycleHealth::kOk);
  EXPECT_EQ(cycleSummary(o, 5), "holding");
  o.at_goal = true;
  o.stop_cause = StopCause::kAtGoal;
  EXPECT_EQ(cycleSummary(o, 5), "at goal");
  o = CycleOutput();
  o.fallback = true;
  o.message = "solve failed; previous plan";
  EXPECT_EQ(cycleHealth(o, 5), CycleHealth::kWarn);
  EXPECT_EQ(cycleSummary(o, 5), "solve failed; previous plan");
  o.consecutive_failures = 5;
  EXPECT_EQ(cycleHealth(o, 5), CycleHealth::kError);
}
