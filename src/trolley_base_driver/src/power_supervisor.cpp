#include "trolley_base_driver/power_supervisor.h"

#include <algorithm>

namespace trolley
{
namespace base_driver
{

using cia402::Command;
using cia402::State;

namespace
{
using S = PowerState;
using E = PowerEvent;
using A = PowerAction;

// clang-format off
/// (from, event) -> (to, action). Transition numbers are CiA 402's (cia402.h).
const PowerRow kRows[] = {
  // a fault ends everything else; the first reset waits for the back-off
  { S::kIdle,         E::kFaultReaction, S::kFaultBackoff, A::kEnterFault,      "fault reaction (13) while idle" },
  { S::kIdle,         E::kFault,         S::kFaultBackoff, A::kEnterFault,      "fault while idle" },
  { S::kHopping,      E::kFaultReaction, S::kFaultBackoff, A::kEnterFault,      "fault reaction (13) while enabling" },
  { S::kHopping,      E::kFault,         S::kFaultBackoff, A::kEnterFault,      "fault while enabling" },
  { S::kFaultBackoff, E::kFaultReaction, S::kFaultBackoff, A::kWaitFault,       "fault reaction still active (14 pending)" },
  { S::kFaultBackoff, E::kFault,         S::kFaultBackoff, A::kWaitFault,       "back-off not over: bit 7 low" },
  { S::kFaultBackoff, E::kFaultResetDue, S::kFaultBackoff, A::kFaultReset,      "fault reset (15), back-off doubles" },
  // stop when not wanted
  { S::kIdle,         E::kHoldRequested, S::kIdle,         A::kQuickStop,       "hold: quick stop (11)" },
  { S::kHopping,      E::kHoldRequested, S::kIdle,         A::kQuickStop,       "hold while enabling: quick stop" },
  { S::kFaultBackoff, E::kHoldRequested, S::kIdle,         A::kQuickStop,       "fault cleared, hold: quick stop" },
  // stay enabled
  { S::kIdle,         E::kEnabled,       S::kIdle,         A::kEnableOperation, "enabled: enable operation" },
  { S::kHopping,      E::kEnabled,       S::kIdle,         A::kEnableOperation, "hop completed: enable operation" },
  { S::kFaultBackoff, E::kEnabled,       S::kIdle,         A::kEnableOperation, "fault cleared, enabled" },
  // no transition from here (not ready to switch on, unknown): wait, a running hop keeps its deadline
  { S::kIdle,         E::kNoPath,        S::kIdle,         A::kWaitNotReady,    "not ready: disable voltage" },
  { S::kHopping,      E::kNoPath,        S::kHopping,      A::kWaitNotReady,    "not ready while enabling" },
  { S::kFaultBackoff, E::kNoPath,        S::kIdle,         A::kWaitNotReady,    "fault cleared, not ready" },
  // multi-hop enabling (2, 3, 4; 16 from quick stop active), one hop per cycle, each with a deadline
  { S::kIdle,         E::kHopStart,      S::kHopping,      A::kStartHop,        "wanted: first hop" },
  { S::kHopping,      E::kHopStart,      S::kHopping,      A::kStartHop,        "next hop (the drive moved on)" },
  { S::kFaultBackoff, E::kHopStart,      S::kHopping,      A::kStartHop,        "fault cleared, wanted: first hop" },
  { S::kHopping,      E::kHopRunning,    S::kHopping,      A::kContinueHop,     "hop within its deadline" },
  { S::kHopping,      E::kHopTimedOut,   S::kHopping,      A::kRestartHop,      "hop missed its deadline: restart" },
};
// clang-format on
}  // namespace

const PowerRow* powerTable(std::size_t& rows)
{
  rows = sizeof(kRows) / sizeof(kRows[0]);
  return kRows;
}

const PowerRow* findPowerRow(PowerState from, PowerEvent event)
{
  for (const PowerRow& r : kRows)
    if (r.from == from && r.event == event)
      return &r;
  return nullptr;
}

const char* toString(PowerState s)
{
  switch (s)
  {
    case S::kIdle:
      return "idle";
    case S::kFaultBackoff:
      return "fault back-off";
    case S::kHopping:
      return "enabling";
  }
  return "?";
}

const char* toString(PowerEvent e)
{
  switch (e)
  {
    case E::kFaultReaction:
      return "fault reaction active";
    case E::kFault:
      return "fault";
    case E::kFaultResetDue:
      return "fault reset due";
    case E::kHoldRequested:
      return "hold requested";
    case E::kEnabled:
      return "operation enabled";
    case E::kNoPath:
      return "no path to operation enabled";
    case E::kHopStart:
      return "hop start";
    case E::kHopRunning:
      return "hop running";
    case E::kHopTimedOut:
      return "hop timed out";
  }
  return "?";
}

const char* toString(PowerAction a)
{
  switch (a)
  {
    case A::kEnterFault:
      return "enter fault";
    case A::kWaitFault:
      return "wait in fault";
    case A::kFaultReset:
      return "fault reset";
    case A::kQuickStop:
      return "quick stop";
    case A::kEnableOperation:
      return "enable operation";
    case A::kWaitNotReady:
      return "wait until ready";
    case A::kStartHop:
      return "start hop";
    case A::kContinueHop:
      return "continue hop";
    case A::kRestartHop:
      return "restart hop";
  }
  return "?";
}

PowerSupervisor::PowerSupervisor(const Timing& t) : t_(t), fault_backoff_(t.fault_reset_backoff) {}

PowerEvent PowerSupervisor::classify(State s, bool want_enabled, double now) const
{
  if (s == State::kFaultReactionActive)
    return E::kFaultReaction;
  if (s == State::kFault)
    return state_ == S::kFaultBackoff && now >= fault_next_reset_ ? E::kFaultResetDue : E::kFault;
  if (!want_enabled)
    return E::kHoldRequested;
  if (s == State::kOperationEnabled)
    return E::kEnabled;
  if (cia402::planNext(s, State::kOperationEnabled) == nullptr)
    return E::kNoPath;
  if (state_ != S::kHopping || hop_from_ != s)
    return E::kHopStart;
  return now - hop_started_ > t_.state_transition_timeout ? E::kHopTimedOut : E::kHopRunning;
}

PowerOutcome PowerSupervisor::step(State s, bool want_enabled, double now)
{
  PowerOutcome o;
  o.event = classify(s, want_enabled, now);
  o.row = findPowerRow(state_, o.event);
  o.action = o.row ? o.row->action : A::kQuickStop;

  // Stability timer (outside the table): enabled longer than the back-off bound forgets earlier faults.
  if (s == State::kFault || s == State::kFaultReactionActive)
    enabled_since_ = -1.0;
  else if (s == State::kOperationEnabled)
  {
    if (enabled_since_ < 0.0)
      enabled_since_ = now;
    if (now - enabled_since_ > t_.fault_reset_backoff_max)
      fault_backoff_ = t_.fault_reset_backoff;
  }
  else
    enabled_since_ = -1.0;

  switch (o.action)
  {
    case A::kEnterFault:
      hop_started_ = -1.0;
      fault_next_reset_ = now + fault_backoff_;
      o.controlword = cia402::controlword(Command::kDisableVoltage);
      break;
    case A::kWaitFault:
      hop_started_ = -1.0;
      o.controlword = cia402::controlword(Command::kDisableVoltage);  // bit 7 low: the next reset is an edge
      break;
    case A::kFaultReset:
      hop_started_ = -1.0;
      fault_backoff_ = std::min(2.0 * fault_backoff_, t_.fault_reset_backoff_max);
      fault_next_reset_ = now + fault_backoff_;
      o.controlword = cia402::controlword(Command::kFaultReset);  // transition 15 on the rising edge of bit 7
      break;
    case A::kQuickStop:
      hop_started_ = -1.0;
      // Operation enabled -> quick stop active (11); elsewhere quick stop keeps the drive disabled.
      o.controlword = cia402::controlword(Command::kQuickStop);
      break;
    case A::kEnableOperation:
      hop_started_ = -1.0;
      o.controlword = cia402::controlword(Command::kEnableOperation);
      break;
    case A::kWaitNotReady:
      o.controlword = cia402::controlword(Command::kDisableVoltage);  // not ready / unknown: wait
      break;
    case A::kStartHop:
      o.hop = cia402::planNext(s, State::kOperationEnabled);
      hop_from_ = s;
      hop_started_ = now;
      o.controlword = cia402::controlword(o.hop->command);
      break;
    case A::kContinueHop:
      o.hop = cia402::planNext(s, State::kOperationEnabled);
      o.controlword = cia402::controlword(o.hop->command);
      break;
    case A::kRestartHop:
      o.hop = cia402::planNext(s, State::kOperationEnabled);
      hop_started_ = now;
      o.controlword = cia402::controlword(Command::kDisableVoltage);  // restart the sequence from a defined state
      break;
  }
  state_ = o.row ? o.row->to : S::kIdle;
  if (!o.row)
    hop_started_ = -1.0;
  return o;
}

void PowerSupervisor::restart()
{
  enabled_since_ = -1.0;
  hop_started_ = -1.0;
  if (state_ == S::kHopping)
    state_ = S::kIdle;
}

}  // namespace base_driver
}  // namespace trolley
