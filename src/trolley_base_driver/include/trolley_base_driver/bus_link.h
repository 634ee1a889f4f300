#ifndef TROLLEY_BASE_DRIVER_BUS_LINK_H
#define TROLLEY_BASE_DRIVER_BUS_LINK_H

/// @file bus_link.h
/// The one open / drain / send / close-and-reopen loop over a can::Transport (std only), shared
/// by the driver (BaseDriver) and the drive emulator (DriveEmulator).
///
/// A link session starts when the transport is opened (or an already open transport is adopted:
/// an adapter may open it at start-up to fail early on a port conflict) and ends when a receive
/// or send fails, or the controller reports bus-off: the transport is closed and reopened after
/// a back-off that doubles from `reopen_backoff` up to `reopen_backoff_max` (resetBackoff() once
/// the link works again). Non-blocking: call poll() from the owner's cycle.

#include <cstddef>
#include <memory>
#include <string>

#include "trolley_base_driver/transport.h"

namespace trolley
{
namespace base_driver
{

class BusLink
{
public:
  /// What to do with received error frames.
  enum class ErrorFrames
  {
    kSupervise,  ///< counted, bus-off ends the session, never handed on (the driver)
    kDeliver,    ///< handed on like any frame (the emulator: its drives ignore them)
  };
  /// Result of poll().
  enum class LinkState
  {
    kUp,          ///< the session goes on
    kOpened,      ///< a session started in this call (transport opened or adopted)
    kWaiting,     ///< down, the next open attempt is not due yet
    kOpenFailed,  ///< an open attempt failed: openError(), retried after retryDelay()
  };
  /// Result of drain().
  enum class DrainResult
  {
    kDrained,        ///< nothing more pending (or the per-call frame bound was reached)
    kReceiveFailed,  ///< the transport failed (error(): its text); session ended
    kBusOff,         ///< the controller reported bus-off; session ended
  };

  /// Frames received per drain() at most.
  static constexpr int kMaxFramesPerDrain = 4096;

  /// `reopen_backoff`, `reopen_backoff_max` [s]: first delay before a reopen and its bound.
  BusLink(std::shared_ptr<can::Transport> transport, double reopen_backoff, double reopen_backoff_max,
          ErrorFrames error_frames);

  /// Keeps the session or (re)opens the transport when due at `now` [s].
  LinkState poll(double now);
  /// Receives every pending frame and calls `on_frame(const can::Frame&)` for each (error frames
  /// per ErrorFrames). On a failure the session ends (transport closed, reopen scheduled).
  template <typename OnFrame>
  DrainResult drain(double now, OnFrame&& on_frame);
  /// Sends one frame; false: the session ended (error() says why, "send failed: ..." is up to the caller).
  bool send(const can::Frame& f, double now);
  /// Ends the session at `now` (closes the transport, schedules the reopen after the back-off).
  void fail(double now);
  /// The link works again: the next reopen comes after reopen_backoff.
  void resetBackoff() { backoff_ = reopen_backoff_; }

  bool up() const { return session_ && transport_->isOpen(); }
  /// The transport's text of the last failed receive or send ("" before any).
  const std::string& error() const { return error_; }
  /// The transport's text of the last failed open.
  const std::string& openError() const { return open_error_; }
  /// Delay of the reopen scheduled by the last failure or failed open [s].
  double retryDelay() const { return retry_delay_; }
  /// Delay the next failure will schedule [s].
  double nextDelay() const { return backoff_; }
  int opens() const { return opens_; }
  int failures() const { return failures_; }
  std::size_t errorFrames() const { return error_frames_; }
  can::Transport& transport() { return *transport_; }
  const can::Transport& transport() const { return *transport_; }

private:
  void scheduleReopen(double now);

  std::shared_ptr<can::Transport> transport_;
  double reopen_backoff_;
  double reopen_backoff_max_;
  ErrorFrames error_frames_policy_;
  bool session_{ false };
  double reopen_at_{ 0.0 };
  double backoff_;
  double retry_delay_{ 0.0 };
  int opens_{ 0 };
  int failures_{ 0 };
  std::size_t error_frames_{ 0 };
  std::string error_;
  std::string open_error_;
};

template <typename OnFrame>
BusLink::DrainResult BusLink::drain(double now, OnFrame&& on_frame)
{
  for (int n = 0; n < kMaxFramesPerDrain; ++n)
  {
    can::Frame f;
    std::string err;
    const can::RxStatus st = transport_->receive(f, err);
    if (st == can::RxStatus::kEmpty)
      break;
    if (st == can::RxStatus::kError)
    {
      error_ = err;
      fail(now);
      return DrainResult::kReceiveFailed;
    }
    if (f.error && error_frames_policy_ == ErrorFrames::kSupervise)
    {
      ++error_frames_;
      if (f.isBusOff())
      {
        fail(now);
        return DrainResult::kBusOff;
      }
      continue;
    }
    on_frame(static_cast<const can::Frame&>(f));
  }
  return DrainResult::kDrained;
}

}  // namespace base_driver
}  // namespace trolley

#endif  // TROLLEY_BASE_DRIVER_BUS_LINK_H
