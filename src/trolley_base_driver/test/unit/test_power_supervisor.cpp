// The drive power supervisor (power_supervisor.h): one test per row of its (state, event) table,
// each asserting the row that fired, the next state, the action and the controlword.
#include <gtest/gtest.h>

#include <set>
#include <utility>

#include "trolley_base_driver/power_supervisor.h"

using namespace trolley::base_driver;
using trolley::cia402::Command;
using trolley::cia402::State;

namespace
{
constexpr double kBackoff = 0.5, kBackoffMax = 8.0, kHopTimeout = 0.5;

PowerSupervisor::Timing timing()
{
  return { kBackoff, kBackoffMax, kHopTimeout };
}

/// A supervisor in `s`: idle fresh; fault back-off after a fault at t = 0; enabling after the
/// first hop from Switch on disabled at t = 0.
PowerSupervisor in(PowerState s)
{
  PowerSupervisor p(timing());
  if (s == PowerState::kFaultBackoff)
    p.step(State::kFault, true, 0.0);
  else if (s == PowerState::kHopping)
    p.step(State::kSwitchOnDisabled, true, 0.0);
  EXPECT_EQ(p.state(), s);
  return p;
}

uint16_t cw(Command c)
{
  return trolley::cia402::controlword(c);
}
uint16_t hopCw(State s)
{
  return cw(trolley::cia402::planNext(s, State::kOperationEnabled)->command);
}

/// Steps `p` (in `from`) with the inputs and checks the row (from, event) fired with its outcome.
void expectRow(PowerSupervisor& p, PowerState from, State drive, bool want, double now, PowerEvent event, PowerState to,
               PowerAction action, uint16_t controlword)
{
  ASSERT_EQ(p.state(), from);
  EXPECT_EQ(p.classify(drive, want, now), event);
  const PowerOutcome o = p.step(drive, want, now);
  ASSERT_NE(o.row, nullptr) << toString(from) << " / " << toString(event);
  EXPECT_EQ(o.row, findPowerRow(from, event));
  EXPECT_EQ(o.row->from, from);
  EXPECT_EQ(o.event, event);
  EXPECT_EQ(o.row->to, to);
  EXPECT_EQ(p.state(), to);
  EXPECT_EQ(o.action, action);
  EXPECT_EQ(o.controlword, controlword);
}
}  // namespace

// ---- fault rows
TEST(PowerTable, IdleFaultReaction)
{
  auto p = in(PowerState::kIdle);
  expectRow(p, PowerState::kIdle, State::kFaultReactionActive, true, 1.0, PowerEvent::kFaultReaction,
            PowerState::kFaultBackoff, PowerAction::kEnterFault, cw(Command::kDisableVoltage));
  EXPECT_DOUBLE_EQ(p.nextFaultReset(), 1.0 + kBackoff);
}

TEST(PowerTable, IdleFault)
{
  auto p = in(PowerState::kIdle);
  expectRow(p, PowerState::kIdle, State::kFault, false, 1.0, PowerEvent::kFault, PowerState::kFaultBackoff,
            PowerAction::kEnterFault, cw(Command::kDisableVoltage));
  EXPECT_DOUBLE_EQ(p.nextFaultReset(), 1.0 + kBackoff) << "the first reset waits for the back-off";
}

TEST(PowerTable, HoppingFaultReaction)
{
  auto p = in(PowerState::kHopping);
  expectRow(p, PowerState::kHopping, State::kFaultReactionActive, true, 0.1, PowerEvent::kFaultReaction,
            PowerState::kFaultBackoff, PowerAction::kEnterFault, cw(Command::kDisableVoltage));
}

TEST(PowerTable, HoppingFault)
{
  auto p = in(PowerState::kHopping);
  expectRow(p, PowerState::kHopping, State::kFault, true, 0.1, PowerEvent::kFault, PowerState::kFaultBackoff,
            PowerAction::kEnterFault, cw(Command::kDisableVoltage));
}

TEST(PowerTable, FaultBackoffFaultReaction)
{
  auto p = in(PowerState::kFaultBackoff);
  expectRow(p, PowerState::kFaultBackoff, State::kFaultReactionActive, true, 1.0, PowerEvent::kFaultReaction,
            PowerState::kFaultBackoff, PowerAction::kWaitFault, cw(Command::kDisableVoltage));
  EXPECT_DOUBLE_EQ(p.nextFaultReset(), kBackoff) << "waiting does not move the reset";
}

TEST(PowerTable, FaultBackoffFaultWaits)
{
  auto p = in(PowerState::kFaultBackoff);
  expectRow(p, PowerState::kFaultBackoff, State::kFault, true, kBackoff - 0.01, PowerEvent::kFault,
            PowerState::kFaultBackoff, PowerAction::kWaitFault, cw(Command::kDisableVoltage));
}

TEST(PowerTable, FaultBackoffResetDue)
{
  auto p = in(PowerState::kFaultBackoff);
  expectRow(p, PowerState::kFaultBackoff, State::kFault, true, kBackoff, PowerEvent::kFaultResetDue,
            PowerState::kFaultBackoff, PowerAction::kFaultReset, cw(Command::kFaultReset));
  EXPECT_DOUBLE_EQ(p.faultBackoff(), 2.0 * kBackoff) << "the back-off doubles";
  EXPECT_DOUBLE_EQ(p.nextFaultReset(), kBackoff + 2.0 * kBackoff);
}

// ---- hold rows
TEST(PowerTable, IdleHold)
{
  auto p = in(PowerState::kIdle);
  expectRow(p, PowerState::kIdle, State::kOperationEnabled, false, 0.0, PowerEvent::kHoldRequested, PowerState::kIdle,
            PowerAction::kQuickStop, cw(Command::kQuickStop));
}

TEST(PowerTable, HoppingHold)
{
  auto p = in(PowerState::kHopping);
  expectRow(p, PowerState::kHopping, State::kReadyToSwitchOn, false, 0.1, PowerEvent::kHoldRequested, PowerState::kIdle,
            PowerAction::kQuickStop, cw(Command::kQuickStop));
}

TEST(PowerTable, FaultBackoffHold)
{
  auto p = in(PowerState::kFaultBackoff);
  expectRow(p, PowerState::kFaultBackoff, State::kSwitchOnDisabled, false, 1.0, PowerEvent::kHoldRequested,
            PowerState::kIdle, PowerAction::kQuickStop, cw(Command::kQuickStop));
}

// ---- enabled rows
TEST(PowerTable, IdleEnabled)
{
  auto p = in(PowerState::kIdle);
  expectRow(p, PowerState::kIdle, State::kOperationEnabled, true, 0.0, PowerEvent::kEnabled, PowerState::kIdle,
            PowerAction::kEnableOperation, cw(Command::kEnableOperation));
}

TEST(PowerTable, HoppingEnabled)
{
  auto p = in(PowerState::kHopping);
  expectRow(p, PowerState::kHopping, State::kOperationEnabled, true, 0.1, PowerEvent::kEnabled, PowerState::kIdle,
            PowerAction::kEnableOperation, cw(Command::kEnableOperation));
}

TEST(PowerTable, FaultBackoffEnabled)
{
  auto p = in(PowerState::kFaultBackoff);
  expectRow(p, PowerState::kFaultBackoff, State::kOperationEnabled, true, 1.0, PowerEvent::kEnabled, PowerState::kIdle,
            PowerAction::kEnableOperation, cw(Command::kEnableOperation));
}

// ---- no path rows
TEST(PowerTable, IdleNoPath)
{
  auto p = in(PowerState::kIdle);
  expectRow(p, PowerState::kIdle, State::kNotReadyToSwitchOn, true, 0.0, PowerEvent::kNoPath, PowerState::kIdle,
            PowerAction::kWaitNotReady, cw(Command::kDisableVoltage));
}

TEST(PowerTable, HoppingNoPathKeepsTheDeadline)
{
  auto p = in(PowerState::kHopping);
  expectRow(p, PowerState::kHopping, State::kUnknown, true, 0.1, PowerEvent::kNoPath, PowerState::kHopping,
            PowerAction::kWaitNotReady, cw(Command::kDisableVoltage));
  // back in the state the hop was timed from: the deadline armed at t = 0 still runs
  EXPECT_EQ(p.classify(State::kSwitchOnDisabled, true, kHopTimeout + 0.01), PowerEvent::kHopTimedOut);
}

TEST(PowerTable, FaultBackoffNoPath)
{
  auto p = in(PowerState::kFaultBackoff);
  expectRow(p, PowerState::kFaultBackoff, State::kNotReadyToSwitchOn, true, 1.0, PowerEvent::kNoPath, PowerState::kIdle,
            PowerAction::kWaitNotReady, cw(Command::kDisableVoltage));
}

// ---- hop rows
TEST(PowerTable, IdleHopStart)
{
  auto p = in(PowerState::kIdle);
  expectRow(p, PowerState::kIdle, State::kSwitchOnDisabled, true, 0.0, PowerEvent::kHopStart, PowerState::kHopping,
            PowerAction::kStartHop, hopCw(State::kSwitchOnDisabled));
}

TEST(PowerTable, HoppingHopStartWhenTheDriveMovedOn)
{
  auto p = in(PowerState::kHopping);
  expectRow(p, PowerState::kHopping, State::kReadyToSwitchOn, true, 0.4, PowerEvent::kHopStart, PowerState::kHopping,
            PowerAction::kStartHop, hopCw(State::kReadyToSwitchOn));
  EXPECT_EQ(p.classify(State::kReadyToSwitchOn, true, 0.4 + kHopTimeout), PowerEvent::kHopRunning)
      << "the deadline restarted at the new hop";
}

TEST(PowerTable, FaultBackoffHopStart)
{
  auto p = in(PowerState::kFaultBackoff);
  expectRow(p, PowerState::kFaultBackoff, State::kSwitchOnDisabled, true, 1.0, PowerEvent::kHopStart,
            PowerState::kHopping, PowerAction::kStartHop, hopCw(State::kSwitchOnDisabled));
}

TEST(PowerTable, HoppingHopRunning)
{
  auto p = in(PowerState::kHopping);
  expectRow(p, PowerState::kHopping, State::kSwitchOnDisabled, true, kHopTimeout, PowerEvent::kHopRunning,
            PowerState::kHopping, PowerAction::kContinueHop, hopCw(State::kSwitchOnDisabled));
}

TEST(PowerTable, HoppingHopTimedOut)
{
  auto p = in(PowerState::kHopping);
  const PowerOutcome o = p.step(State::kSwitchOnDisabled, true, kHopTimeout + 0.01);
  ASSERT_NE(o.row, nullptr);
  EXPECT_EQ(o.row, findPowerRow(PowerState::kHopping, PowerEvent::kHopTimedOut));
  EXPECT_EQ(o.action, PowerAction::kRestartHop);
  EXPECT_EQ(o.controlword, cw(Command::kDisableVoltage));
  ASSERT_NE(o.hop, nullptr) << "the hop that missed its deadline is named";
  EXPECT_EQ(o.hop->from, State::kSwitchOnDisabled);
  EXPECT_EQ(p.state(), PowerState::kHopping);
  EXPECT_EQ(p.classify(State::kSwitchOnDisabled, true, kHopTimeout + 0.02), PowerEvent::kHopRunning)
      << "the deadline is re-armed";
}

// ---- the table as a whole
TEST(PowerTable, OneTestPerRowAndNoDuplicatePairs)
{
  std::size_t n = 0;
  const PowerRow* rows = powerTable(n);
  EXPECT_EQ(n, 21u) << "a new row needs its own test above";
  std::set<std::pair<int, int>> pairs;
  for (std::size_t i = 0; i < n; ++i)
    EXPECT_TRUE(pairs.insert({ static_cast<int>(rows[i].from), static_cast<int>(rows[i].event) }).second)
        << toString(rows[i].from) << " / " << toString(rows[i].event);
}

TEST(PowerTable, EveryReachablePairHasARow)
{
  const State drives[] = { State::kNotReadyToSwitchOn,
                           State::kSwitchOnDisabled,
                           State::kReadyToSwitchOn,
                           State::kSwitchedOn,
                           State::kOperationEnabled,
                           State::kQuickStopActive,
                           State::kFaultReactionActive,
                           State::kFault,
                           State::kUnknown };
  for (PowerState from : { PowerState::kIdle, PowerState::kFaultBackoff, PowerState::kHopping })
    for (State d : drives)
      for (bool want : { false, true })
        for (double t : { 0.1, 0.6, 20.0 })
        {
          auto p = in(from);
          const PowerOutcome o = p.step(d, want, t);
          EXPECT_NE(o.row, nullptr) << toString(from) << " / " << toString(o.event);
        }
}

TEST(PowerSupervisor, BackoffDoublesToItsBoundAndResetsAfterStableOperation)
{
  PowerSupervisor p(timing());
  double t = 0.0;
  p.step(State::kFault, true, t);
  double expected = kBackoff;
  for (int i = 0; i < 6; ++i)
  {
    t = p.nextFaultReset();
    EXPECT_EQ(p.step(State::kFault, true, t).action, PowerAction::kFaultReset);
    expected = std::min(2.0 * expected, kBackoffMax);
    EXPECT_DOUBLE_EQ(p.faultBackoff(), expected);
  }
  EXPECT_DOUBLE_EQ(p.faultBackoff(), kBackoffMax);
  p.step(State::kOperationEnabled, true, t);
  p.step(State::kOperationEnabled, true, t + kBackoffMax);
  EXPECT_DOUBLE_EQ(p.faultBackoff(), kBackoffMax) << "not longer than the bound yet";
  p.step(State::kOperationEnabled, true, t + kBackoffMax + 0.01);
  EXPECT_DOUBLE_EQ(p.faultBackoff(), kBackoff) << "stable: earlier faults forgotten";
}

TEST(PowerSupervisor, RestartDropsTheHopButKeepsTheFaultBackoff)
{
  auto h = in(PowerState::kHopping);
  h.restart();
  EXPECT_EQ(h.state(), PowerState::kIdle);
  auto f = in(PowerState::kFaultBackoff);
  f.restart();
  EXPECT_EQ(f.state(), PowerState::kFaultBackoff);
  EXPECT_EQ(f.classify(State::kFault, true, kBackoff), PowerEvent::kFaultResetDue);
}
