#ifndef TROLLEY_BASE_DRIVER_POWER_SUPERVISOR_H
#define TROLLEY_BASE_DRIVER_POWER_SUPERVISOR_H

/// @file power_supervisor.h
/// The driver's power supervision of one CiA 402 drive (std only): each control cycle the drive's
/// decoded state, whether the driver wants it enabled and the time are classified into one event;
/// the (supervisor state, event) row of the table gives the next supervisor state and the action,
/// and the action the controlword sent in the RPDO. Multi-hop paths to Operation enabled come from
/// cia402::planNext (one hop per cycle), each hop bounded by state_transition_timeout; a drive in
/// Fault is reset (transition 15) after a back-off that doubles up to fault_reset_backoff_max and
/// returns to fault_reset_backoff once the drive has stayed enabled longer than that bound.
/// A (state, event) pair without a row (none is reachable) gives kQuickStop.

#include <cstddef>
#include <cstdint>

#include "trolley_base_driver/cia402.h"

namespace trolley
{
namespace base_driver
{

/// Supervisor states.
enum class PowerState
{
  kIdle,          ///< no fault, no hop toward Operation enabled running
  kFaultBackoff,  ///< the drive is in Fault (reaction): waiting for the next fault reset
  kHopping,       ///< a hop toward Operation enabled is running (its deadline is armed)
};

/// Events, classified in this order of precedence.
enum class PowerEvent
{
  kFaultReaction,  ///< drive in Fault reaction active
  kFault,          ///< drive in Fault, no reset due (or the fault is new)
  kFaultResetDue,  ///< drive in Fault and the back-off has passed
  kHoldRequested,  ///< no fault; the driver wants the drive stopped
  kEnabled,        ///< no fault, wanted and in Operation enabled
  kNoPath,         ///< wanted, no transition leads on from here (Not ready to switch on, unknown)
  kHopStart,       ///< wanted, a hop is due from a state no hop has been timed from
  kHopRunning,     ///< wanted, the running hop is within its deadline
  kHopTimedOut,    ///< wanted, the running hop missed state_transition_timeout
};

/// Actions (each names its controlword).
enum class PowerAction
{
  kEnterFault,       ///< disable voltage (bit 7 low), first reset scheduled after the back-off
  kWaitFault,        ///< disable voltage: bit 7 low so that the next reset is a rising edge
  kFaultReset,       ///< fault reset (transition 15); the back-off doubles
  kQuickStop,        ///< quick stop (11 from Operation enabled; elsewhere it keeps the drive disabled)
  kEnableOperation,  ///< enable operation: stay in Operation enabled
  kWaitNotReady,     ///< disable voltage: wait for the drive to become ready
  kStartHop,         ///< the planned hop's command, its deadline armed now
  kContinueHop,      ///< the planned hop's command
  kRestartHop,       ///< disable voltage: restart the sequence from a defined state, deadline re-armed
};

/// One row of the table.
struct PowerRow
{
  PowerState from;
  PowerEvent event;
  PowerState to;
  PowerAction action;
  const char* why;
};

/// The table; find() returns the row of a pair or nullptr.
const PowerRow* powerTable(std::size_t& rows);
const PowerRow* findPowerRow(PowerState from, PowerEvent event);

const char* toString(PowerState s);
const char* toString(PowerEvent e);
const char* toString(PowerAction a);

/// What one step decided.
struct PowerOutcome
{
  PowerEvent event{ PowerEvent::kHoldRequested };
  const PowerRow* row{ nullptr };  ///< nullptr: no row (kQuickStop)
  PowerAction action{ PowerAction::kQuickStop };
  uint16_t controlword{ 0 };
  const cia402::Transition* hop{ nullptr };  ///< the planned hop (kStartHop, kContinueHop, kRestartHop)
};

class PowerSupervisor
{
public:
  struct Timing
  {
    double fault_reset_backoff{ 0.5 };       ///< first fault reset after this [s] (> 0)
    double fault_reset_backoff_max{ 8.0 };   ///< bound of the doubling; also the "stable" time [s]
    double state_transition_timeout{ 0.5 };  ///< each hop must complete within this [s]
  };

  explicit PowerSupervisor(const Timing& t);

  /// The event the inputs give in the current supervisor state (no change).
  PowerEvent classify(cia402::State drive, bool want_enabled, double now) const;
  /// One cycle at `now` [s]: classify, apply the row, return the controlword to send.
  PowerOutcome step(cia402::State drive, bool want_enabled, double now);
  /// The drive is being (re)configured: a running hop and the stability timer are dropped
  /// (a fault back-off is kept).
  void restart();

  PowerState state() const { return state_; }
  double faultBackoff() const { return fault_backoff_; }
  double nextFaultReset() const { return fault_next_reset_; }

private:
  Timing t_;
  PowerState state_{ PowerState::kIdle };
  double fault_next_reset_{ 0.0 };
  double fault_backoff_;
  double enabled_since_{ -1.0 };
  double hop_started_{ -1.0 };
  cia402::State hop_from_{ cia402::State::kUnknown };
};

}  // namespace base_driver
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_POWER_SUPERVISOR_H
