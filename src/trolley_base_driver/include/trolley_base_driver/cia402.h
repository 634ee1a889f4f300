#ifndef TROLLEY_BASE_DRIVER_CIA402_H
#define TROLLEY_BASE_DRIVER_CIA402_H

/// @file cia402.h
/// The CiA 402 (IEC 61800-7-201) drive power state machine as data: states decoded from the
/// statusword (0x6041), device-control commands encoded in the controlword (0x6040), and the
/// standard's transition table with its transition numbers. Used by the driver (to plan
/// multi-hop transitions) and by the drive emulator (to execute them). Std only.

#include <cstdint>
#include <vector>

namespace trolley
{
namespace cia402
{

// Object dictionary indices used by the profile velocity mode.
constexpr uint16_t kAbortConnectionOptionCode = 0x6007;  ///< INTEGER16: action on loss of the master
constexpr uint16_t kControlword = 0x6040;
constexpr uint16_t kStatusword = 0x6041;
constexpr uint16_t kQuickStopOptionCode = 0x605A;
constexpr uint16_t kModesOfOperation = 0x6060;
constexpr uint16_t kModesOfOperationDisplay = 0x6061;
constexpr uint16_t kPositionActual = 0x6064;
constexpr uint16_t kVelocityActual = 0x606C;
constexpr uint16_t kProfileAcceleration = 0x6083;
constexpr uint16_t kProfileDeceleration = 0x6084;
constexpr uint16_t kQuickStopDeceleration = 0x6085;
constexpr uint16_t kTargetVelocity = 0x60FF;
constexpr uint16_t kErrorCode = 0x603F;
constexpr int8_t kModeProfileVelocity = 3;

/// Abort connection option codes (0x6007, CiA 402-2 6.2.1): what a drive does in Operation
/// enabled when it loses its master (heartbeat consumer 0x1016 or RPDO deadline 0x1400:5 expired,
/// bus-off, NMT leaving operational).
constexpr int16_t kAbortNoAction = 0;
constexpr int16_t kAbortFaultSignal = 1;     ///< transition 13: fault reaction, then Fault
constexpr int16_t kAbortDisableVoltage = 2;  ///< transition 9: power stage off (the wheel coasts)
constexpr int16_t kAbortQuickStop = 3;       ///< transition 11: ramp down with 0x6085, Quick stop active

/// Power states (CiA 402 figure "state machine").
enum class State : uint8_t
{
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,  ///< statusword not received yet or not decodable
};
const char* toString(State s);

/// Device-control commands (controlword bits 7, 3, 2, 1, 0).
enum class Command : uint8_t
{
  kNone,             ///< automatic transition (no command)
  kShutdown,         ///< 0x0006
  kSwitchOn,         ///< 0x0007 (also "disable operation" from Operation enabled)
  kEnableOperation,  ///< 0x000F
  kDisableVoltage,   ///< 0x0000
  kQuickStop,        ///< 0x0002
  kFaultReset,       ///< 0x0080 (rising edge of bit 7)
};
const char* toString(Command c);

/// Controlword of a command (bits 4..6, 8 left 0: profile velocity uses only halt = bit 8).
uint16_t controlword(Command c);
/// Command encoded in a controlword (bit 7 is reported as kFaultReset; edge detection is the
/// caller's job). Follows the CiA 402 "device control commands" table.
Command decodeControlword(uint16_t cw);

/// State shown by a statusword (masks 0x4F / 0x6F of CiA 402).
State decodeStatusword(uint16_t sw);
/// Statusword bits 0..6 for a state (emulator side); voltage enabled (bit 4) set when powered.
uint16_t statusword(State s);

/// One edge of the state machine.
struct Transition
{
  int number;  ///< the standard's transition number (0 = power on, 1..16)
  State from;
  State to;
  Command command;  ///< kNone for automatic transitions (0, 1, 13 on fault, 14, 12 after stop)
};

/// The whole table (CiA 402 section "state transitions of the drive").
const std::vector<Transition>& transitions();

/// Transition from `from` triggered by `command`, or nullptr if the command is not valid there.
const Transition* findTransition(State from, Command command);

/// First commandable transition on a shortest path from `from` to `to` (breadth-first over the
/// table), or nullptr when `from == to` or no commanded path exists (Fault needs kFaultReset
/// first, which is a commandable transition 15 and therefore found too).
const Transition* planNext(State from, State to);

/// Statusword bit masks.
constexpr uint16_t kSwVoltageEnabled = 1u << 4;
constexpr uint16_t kSwWarning = 1u << 7;
constexpr uint16_t kSwRemote = 1u << 9;
constexpr uint16_t kSwTargetReached = 1u << 10;

}  // namespace cia402
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_CIA402_H
