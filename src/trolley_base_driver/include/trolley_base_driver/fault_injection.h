#ifndef TROLLEY_BASE_DRIVER_FAULT_INJECTION_H
#define TROLLEY_BASE_DRIVER_FAULT_INJECTION_H

/// @file fault_injection.h
/// Fault requests for the drive emulator (std only), the grammar of its `~inject_fault` topic.
/// One request per message: a kind, then `key=value` pairs in any order, separated by blanks.
///
///   can_loss       fraction=F duration=S     lose each frame with probability F in (0, 1], both
///                                            directions, for S seconds
///   latency        delay=D duration=S        deliver every frame D seconds late (0 < D <= 5),
///                                            both directions, for S seconds (order kept)
///   emcy           code=C [drive=W] [duration=S]
///                                            drive fault with EMCY code C (0x0001..0xFFFF, hex
///                                            with 0x or decimal); with duration the fault is
///                                            latched (resets fail) for S seconds
///   heartbeat_loss duration=S [drive=W]      the drive stops producing its heartbeat for S s
///   dropout        duration=S [drive=W]      the drive neither sends nor receives for S s, keeps
///                                            running its motion and supervision (cable glitch)
///   powerloss      duration=S [drive=W]      the drive is off for S s, then boots again
///
/// W = left | right | both (default left). Durations in [s] of ROS time (sim time), finite,
/// 0 < S <= 3600. The legacy `~inject` forms "fault <W> <code>", "dropout <W> <s>" and
/// "powerloss <W> <s>" are accepted too.

#include <cstdint>
#include <string>

namespace trolley
{
namespace base_driver
{

/// One parsed fault request.
struct FaultRequest
{
  enum class Kind
  {
    kCanLoss,
    kLatency,
    kEmcy,
    kHeartbeatLoss,
    kDropout,
    kPowerLoss,
  };
  Kind kind{ Kind::kCanLoss };
  double fraction{ 0.0 };  ///< can_loss: probability of losing each frame [-]
  double delay{ 0.0 };     ///< latency: extra delay [s]
  double duration{ 0.0 };  ///< [s]; emcy: latch time (0 = not latched)
  uint16_t code{ 0 };      ///< emcy: emergency error code
  int drive{ 0 };          ///< 0 left, 1 right, -1 both
};

const char* toString(FaultRequest::Kind k);

/// Parses one request. Returns false and fills `error` (naming the offending word and the
/// expected form) on a malformed request; `out` is only written on success.
bool parseFaultRequest(const std::string& text, FaultRequest& out, std::string& error);

/// Canonical text of a request ("can_loss fraction=0.3 duration=2").
std::string describe(const FaultRequest& r);

/// The grammar, one line per kind (for error messages and the README).
const char* faultGrammar();

}  // namespace base_driver
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_FAULT_INJECTION_H
