#include <gtest/gtest.h>

#include "trolley_base_driver/cia402.h"

using namespace trolley::cia402;

TEST(Cia402, StatuswordDecoding)
{
  EXPECT_EQ(decodeStatusword(0x0000), State::kNotReadyToSwitchOn);
  EXPECT_EQ(decodeStatusword(0x0250), State::kSwitchOnDisabled);
  EXPECT_EQ(decodeStatusword(0x0231), State::kReadyToSwitchOn);
  EXPECT_EQ(decodeStatusword(0x0233), State::kSwitchedOn);
  EXPECT_EQ(decodeStatusword(0x0637), State::kOperationEnabled);
  EXPECT_EQ(decodeStatusword(0x0217), State::kQuickStopActive);
  EXPECT_EQ(decodeStatusword(0x021F), State::kFaultReactionActive);
  EXPECT_EQ(decodeStatusword(0x0218), State::kFault);
  EXPECT_EQ(decodeStatusword(0x0003), State::kUnknown);
  for (State s : { State::kNotReadyToSwitchOn, State::kSwitchOnDisabled, State::kReadyToSwitchOn, State::kSwitchedOn,
                   State::kOperationEnabled, State::kQuickStopActive, State::kFaultReactionActive, State::kFault })
    EXPECT_EQ(decodeStatusword(statusword(s)), s) << toString(s);
}

TEST(Cia402, ControlwordCommands)
{
  EXPECT_EQ(controlword(Command::kShutdown), 0x0006);
  EXPECT_EQ(controlword(Command::kSwitchOn), 0x0007);
  EXPECT_EQ(controlword(Command::kEnableOperation), 0x000F);
  EXPECT_EQ(controlword(Command::kDisableVoltage), 0x0000);
  EXPECT_EQ(controlword(Command::kQuickStop), 0x0002);
  EXPECT_EQ(controlword(Command::kFaultReset), 0x0080);
  for (Command c : { Command::kShutdown, Command::kSwitchOn, Command::kEnableOperation, Command::kDisableVoltage,
                     Command::kQuickStop, Command::kFaultReset })
    EXPECT_EQ(decodeControlword(controlword(c)), c) << toString(c);
  EXPECT_EQ(decodeControlword(0x000B), Command::kQuickStop);        // 1 0 1 1
  EXPECT_EQ(decodeControlword(0x000D), Command::kDisableVoltage);   // bit 1 low
  EXPECT_EQ(decodeControlword(0x010F), Command::kEnableOperation);  // halt bit ignored here
}

// One test per (state, command): the table must give exactly the standard's transition.
TEST(Cia402, TransitionTableMatchesStandard)
{
  struct Case
  {
    State from;
    Command cmd;
    int number;  // 0 = none
    State to;
  };
  const State X = State::kUnknown;
  const Case cases[] = {
    { State::kSwitchOnDisabled, Command::kShutdown, 2, State::kReadyToSwitchOn },
    { State::kSwitchOnDisabled, Command::kSwitchOn, 0, X },
    { State::kSwitchOnDisabled, Command::kEnableOperation, 0, X },
    { State::kSwitchOnDisabled, Command::kDisableVoltage, 0, X },
    { State::kSwitchOnDisabled, Command::kQuickStop, 0, X },
    { State::kSwitchOnDisabled, Command::kFaultReset, 0, X },
    { State::kReadyToSwitchOn, Command::kSwitchOn, 3, State::kSwitchedOn },
    { State::kReadyToSwitchOn, Command::kDisableVoltage, 7, State::kSwitchOnDisabled },
    { State::kReadyToSwitchOn, Command::kQuickStop, 7, State::kSwitchOnDisabled },
    { State::kReadyToSwitchOn, Command::kShutdown, 0, X },
    { State::kReadyToSwitchOn, Command::kEnableOperation, 0, X },
    { State::kSwitchedOn, Command::kEnableOperation, 4, State::kOperationEnabled },
    { State::kSwitchedOn, Command::kShutdown, 6, State::kReadyToSwitchOn },
    { State::kSwitchedOn, Command::kDisableVoltage, 10, State::kSwitchOnDisabled },
    { State::kSwitchedOn, Command::kQuickStop, 10, State::kSwitchOnDisabled },
    { State::kSwitchedOn, Command::kSwitchOn, 0, X },
    { State::kOperationEnabled, Command::kSwitchOn, 5, State::kSwitchedOn },
    { State::kOperationEnabled, Command::kShutdown, 8, State::kReadyToSwitchOn },
    { State::kOperationEnabled, Command::kDisableVoltage, 9, State::kSwitchOnDisabled },
    { State::kOperationEnabled, Command::kQuickStop, 11, State::kQuickStopActive },
    { State::kOperationEnabled, Command::kEnableOperation, 0, X },
    { State::kQuickStopActive, Command::kDisableVoltage, 12, State::kSwitchOnDisabled },
    { State::kQuickStopActive, Command::kEnableOperation, 16, State::kOperationEnabled },
    { State::kQuickStopActive, Command::kShutdown, 0, X },
    { State::kQuickStopActive, Command::kQuickStop, 0, X },
    { State::kFault, Command::kFaultReset, 15, State::kSwitchOnDisabled },
    { State::kFault, Command::kEnableOperation, 0, X },
    { State::kFault, Command::kShutdown, 0, X },
    { State::kFaultReactionActive, Command::kFaultReset, 0, X },
    { State::kNotReadyToSwitchOn, Command::kShutdown, 0, X },
  };
  for (const auto& c : cases)
  {
    const Transition* t = findTransition(c.from, c.cmd);
    if (c.number == 0)
    {
      EXPECT_EQ(t, nullptr) << toString(c.from) << " + " << toString(c.cmd);
    }
    else
    {
      ASSERT_NE(t, nullptr) << toString(c.from) << " + " << toString(c.cmd);
      EXPECT_EQ(t->number, c.number);
      EXPECT_EQ(t->to, c.to);
    }
  }
  // automatic transitions carry their numbers too
  int automatic = 0;
  for (const auto& t : transitions())
    if (t.command == Command::kNone)
    {
      ++automatic;
      EXPECT_TRUE(t.number == 0 || t.number == 1 || t.number == 13 || t.number == 14);
    }
  EXPECT_EQ(automatic, 4);
}

TEST(Cia402, PlannerFindsMultiHopPaths)
{
  auto first = [](State from) {
    const Transition* t = planNext(from, State::kOperationEnabled);
    return t ? t->number : -1;
  };
  EXPECT_EQ(first(State::kSwitchOnDisabled), 2);
  EXPECT_EQ(first(State::kReadyToSwitchOn), 3);
  EXPECT_EQ(first(State::kSwitchedOn), 4);
  EXPECT_EQ(first(State::kQuickStopActive), 16);
  EXPECT_EQ(first(State::kFault), 15);
  EXPECT_EQ(first(State::kNotReadyToSwitchOn), -1);  // automatic only: wait
  EXPECT_EQ(first(State::kFaultReactionActive), -1);
  EXPECT_EQ(first(State::kOperationEnabled), -1);
  // walk the full path from fault: 15, 2, 3, 4
  State s = State::kFault;
  std::vector<int> path;
  while (const Transition* t = planNext(s, State::kOperationEnabled))
  {
    path.push_back(t->number);
    s = t->to;
  }
  EXPECT_EQ(path, (std::vector<int>{ 15, 2, 3, 4 }));
  const Transition* qs = planNext(State::kOperationEnabled, State::kQuickStopActive);
  ASSERT_NE(qs, nullptr);
  EXPECT_EQ(qs->number, 11);
}
