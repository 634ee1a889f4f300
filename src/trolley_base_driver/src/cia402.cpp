#include "trolley_base_driver/cia402.h"

#include <deque>
#include <map>

namespace trolley
{
namespace cia402
{

const char* toString(State s)
{
  switch (s)
  {
    case State::kNotReadyToSwitchOn:
      return "not ready to switch on";
    case State::kSwitchOnDisabled:
      return "switch on disabled";
    case State::kReadyToSwitchOn:
      return "ready to switch on";
    case State::kSwitchedOn:
      return "switched on";
    case State::kOperationEnabled:
      return "operation enabled";
    case State::kQuickStopActive:
      return "quick stop active";
    case State::kFaultReactionActive:
      return "fault reaction active";
    case State::kFault:
      return "fault";
    case State::kUnknown:
      break;
  }
  return "unknown";
}

const char* toString(Command c)
{
  switch (c)
  {
    case Command::kNone:
      return "none";
    case Command::kShutdown:
      return "shutdown";
    case Command::kSwitchOn:
      return "switch on";
    case Command::kEnableOperation:
      return "enable operation";
    case Command::kDisableVoltage:
      return "disable voltage";
    case Command::kQuickStop:
      return "quick stop";
    case Command::kFaultReset:
      return "fault reset";
  }
  return "?";
}

uint16_t controlword(Command c)
{
  switch (c)
  {
    case Command::kShutdown:
      return 0x0006;
    case Command::kSwitchOn:
      return 0x0007;
    case Command::kEnableOperation:
      return 0x000F;
    case Command::kQuickStop:
      return 0x0002;
    case Command::kFaultReset:
      return 0x0080;
    case Command::kDisableVoltage:
    case Command::kNone:
      break;
  }
  return 0x0000;
}

Command decodeControlword(uint16_t cw)
{
  if (cw & 0x0080)
    return Command::kFaultReset;
  if ((cw & 0x0002) == 0)
    return Command::kDisableVoltage;  // x x x 0 x
  if ((cw & 0x0006) == 0x0002)
    return Command::kQuickStop;  // x x 0 1 x
  if ((cw & 0x0007) == 0x0006)
    return Command::kShutdown;  // x 1 1 0
  if ((cw & 0x000F) == 0x0007)
    return Command::kSwitchOn;       // 0 1 1 1
  return Command::kEnableOperation;  // 1 1 1 1
}

State decodeStatusword(uint16_t sw)
{
  switch (sw & 0x4F)
  {
    case 0x00:
      return State::kNotReadyToSwitchOn;
    case 0x40:
      return State::kSwitchOnDisabled;
    case 0x0F:
      return State::kFaultReactionActive;
    case 0x08:
      return State::kFault;
    default:
      break;
  }
  switch (sw & 0x6F)
  {
    case 0x21:
      return State::kReadyToSwitchOn;
    case 0x23:
      return State::kSwitchedOn;
    case 0x27:
      return State::kOperationEnabled;
    case 0x07:
      return State::kQuickStopActive;
    default:
      break;
  }
  return State::kUnknown;
}

uint16_t statusword(State s)
{
  switch (s)
  {
    case State::kNotReadyToSwitchOn:
      return 0x0000;
    case State::kSwitchOnDisabled:
      return 0x0040;
    case State::kReadyToSwitchOn:
      return 0x0021 | kSwVoltageEnabled;
    case State::kSwitchedOn:
      return 0x0023 | kSwVoltageEnabled;
    case State::kOperationEnabled:
      return 0x0027 | kSwVoltageEnabled;
    case State::kQuickStopActive:
      return 0x0007 | kSwVoltageEnabled;
    case State::kFaultReactionActive:
      return 0x000F | kSwVoltageEnabled;
    case State::kFault:
      return 0x0008;
    case State::kUnknown:
      break;
  }
  return 0x0000;
}

const std::vector<Transition>& transitions()
{
  using S = State;
  using C = Command;
  // clang-format off
  static const std::vector<Transition> kTable = {
    { 0,  S::kUnknown,             S::kNotReadyToSwitchOn,  C::kNone },             // power on / reset
    { 1,  S::kNotReadyToSwitchOn,  S::kSwitchOnDisabled,    C::kNone },             // self-test done
    { 2,  S::kSwitchOnDisabled,    S::kReadyToSwitchOn,     C::kShutdown },
    { 3,  S::kReadyToSwitchOn,     S::kSwitchedOn,          C::kSwitchOn },
    { 4,  S::kSwitchedOn,          S::kOperationEnabled,    C::kEnableOperation },
    { 5,  S::kOperationEnabled,    S::kSwitchedOn,          C::kSwitchOn },         // disable operation
    { 6,  S::kSwitchedOn,          S::kReadyToSwitchOn,     C::kShutdown },
    { 7,  S::kReadyToSwitchOn,     S::kSwitchOnDisabled,    C::kDisableVoltage },
    { 7,  S::kReadyToSwitchOn,     S::kSwitchOnDisabled,    C::kQuickStop },
    { 8,  S::kOperationEnabled,    S::kReadyToSwitchOn,     C::kShutdown },
    { 9,  S::kOperationEnabled,    S::kSwitchOnDisabled,    C::kDisableVoltage },
    { 10, S::kSwitchedOn,          S::kSwitchOnDisabled,    C::kDisableVoltage },
    { 10, S::kSwitchedOn,          S::kSwitchOnDisabled,    C::kQuickStop },
    { 11, S::kOperationEnabled,    S::kQuickStopActive,     C::kQuickStop },
    { 12, S::kQuickStopActive,     S::kSwitchOnDisabled,    C::kDisableVoltage },   // also automatic after the stop
    { 13, S::kUnknown,             S::kFaultReactionActive, C::kNone },             // fault from any state
    { 14, S::kFaultReactionActive, S::kFault,               C::kNone },             // reaction finished
    { 15, S::kFault,               S::kSwitchOnDisabled,    C::kFaultReset },
    { 16, S::kQuickStopActive,     S::kOperationEnabled,    C::kEnableOperation },  // quick stop option 5..8
  };
  // clang-format on
  return kTable;
}

const Transition* findTransition(State from, Command command)
{
  if (command == Command::kNone)
    return nullptr;
  for (const auto& t : transitions())
    if (t.from == from && t.command == command)
      return &t;
  return nullptr;
}

const Transition* planNext(State from, State to)
{
  if (from == to)
    return nullptr;
  // Breadth-first search over commandable edges; remember the first edge of each path.
  std::map<State, const Transition*> first;
  std::deque<State> open{ from };
  first[from] = nullptr;
  while (!open.empty())
  {
    const State s = open.front();
    open.pop_front();
    for (const auto& t : transitions())
    {
      if (t.from != s || t.command == Command::kNone || first.count(t.to))
        continue;
      first[t.to] = (s == from) ? &t : first[s];
      if (t.to == to)
        return first[t.to];
      open.push_back(t.to);
    }
  }
  return nullptr;
}

}  // namespace cia402
}  // namespace trolley
