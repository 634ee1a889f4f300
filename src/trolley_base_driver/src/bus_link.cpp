#include "trolley_base_driver/bus_link.h"

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace trolley
{
namespace base_driver
{

BusLink::BusLink(std::shared_ptr<can::Transport> transport, double reopen_backoff, double reopen_backoff_max,
                 ErrorFrames error_frames)
  : transport_(std::move(transport))
  , reopen_backoff_(reopen_backoff)
  , reopen_backoff_max_(reopen_backoff_max)
  , error_frames_policy_(error_frames)
  , backoff_(reopen_backoff)
{
  if (!transport_)
    throw std::invalid_argument("BusLink: transport must not be null");
}

BusLink::LinkState BusLink::poll(double now)
{
  if (session_ && transport_->isOpen())
    return LinkState::kUp;
  session_ = false;
  if (now < reopen_at_)
    return LinkState::kWaiting;
  std::string err;
  // an already open transport is adopted; otherwise opened here
  if (transport_->isOpen() || transport_->open(err))
  {
    session_ = true;
    ++opens_;
    open_error_.clear();
    return LinkState::kOpened;
  }
  open_error_ = err;
  scheduleReopen(now);
  return LinkState::kOpenFailed;
}

bool BusLink::send(const can::Frame& f, double now)
{
  std::string err;
  if (transport_->send(f, err))
    return true;
  error_ = err;
  fail(now);
  return false;
}

void BusLink::fail(double now)
{
  transport_->close();
  session_ = false;
  ++failures_;
  scheduleReopen(now);
}

void BusLink::scheduleReopen(double now)
{
  retry_delay_ = backoff_;
  reopen_at_ = now + backoff_;
  backoff_ = std::min(2.0 * backoff_, reopen_backoff_max_);
}

}  // namespace base_driver
}  // namespace trolley
