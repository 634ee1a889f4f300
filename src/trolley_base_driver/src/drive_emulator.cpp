/// @file drive_emulator.cpp
/// Two emulated drives behind one transport (the bus link of bus_link.h), with injected bus faults.

#include "trolley_base_driver/drive_emulator.h"

#include <algorithm>

namespace trolley
{
namespace base_driver
{

// =============================================================================================
DriveEmulator::DriveEmulator(const EmulatedDriveParams& left, const EmulatedDriveParams& right,
                             std::shared_ptr<can::Transport> transport, double drop_probability, unsigned seed)
  : transport_(std::move(transport))
  , link_(transport_, kReopenPeriod, kReopenPeriod, BusLink::ErrorFrames::kDeliver)
  , drop_probability_(std::clamp(drop_probability, 0.0, 1.0))
  , rng_(seed)
{
  drives_.push_back(std::make_unique<EmulatedDrive>(left));
  drives_.push_back(std::make_unique<EmulatedDrive>(right));
}

void DriveEmulator::update(double now)
{
  std::vector<can::Frame> tx;
  tx.swap(pending_);
  switch (link_.poll(now))
  {
    case BusLink::LinkState::kUp:
    case BusLink::LinkState::kOpened:
      break;
    case BusLink::LinkState::kOpenFailed:
      error_ = link_.openError();
      return;
    case BusLink::LinkState::kWaiting:
      return;
  }
  if (!powered_)
  {
    powered_ = true;
    last_ = now;
    for (auto& d : drives_)
      d->powerOn(now, tx);
  }
  const BusLink::DrainResult drained = link_.drain(now, [this, now](const can::Frame& f) {
    if (lose(now, false))
      ++dropped_;
    else
      hold(rx_hold_, f, now);
  });
  if (drained != BusLink::DrainResult::kDrained)
  {
    linkFailed();
    return;
  }
  while (!rx_hold_.empty() && rx_hold_.front().release <= now)
  {
    const can::Frame f = rx_hold_.front().frame;
    rx_hold_.pop_front();
    for (auto& d : drives_)
      d->handle(f, now, tx);
  }
  const double dt = now - last_;
  last_ = now;
  for (auto& d : drives_)
    d->step(now, dt, tx);
  for (const auto& f : tx)
  {
    if (lose(now, true))
    {
      ++dropped_;
      continue;
    }
    hold(tx_hold_, f, now);
  }
  while (!tx_hold_.empty() && tx_hold_.front().release <= now)
  {
    if (!link_.send(tx_hold_.front().frame, now))
    {
      linkFailed();
      return;
    }
    tx_hold_.pop_front();
  }
}

void DriveEmulator::linkFailed()
{
  error_ = link_.error();
  rx_hold_.clear();
  tx_hold_.clear();
}

bool DriveEmulator::lose(double now, bool transmitted)
{
  std::uniform_real_distribution<double> u(0.0, 1.0);
  if (now < loss_until_ && u(rng_) < loss_fraction_)
    return true;
  return transmitted && drop_probability_ > 0.0 && u(rng_) < drop_probability_;
}

void DriveEmulator::hold(std::deque<Timed>& q, const can::Frame& f, double now)
{
  const double extra = now < delay_until_ ? delay_ : 0.0;
  double release = now + extra;
  if (!q.empty())
    release = std::max(release, q.back().release);  // a gateway does not reorder
  if (release > now)
    ++delayed_;
  q.push_back(Timed{ release, f });
}

void DriveEmulator::inject(const FaultRequest& r, double now)
{
  std::vector<EmulatedDrive*> targets;
  if (r.drive < 0)
    targets = { drives_[0].get(), drives_[1].get() };
  else
    targets = { drives_[static_cast<std::size_t>(std::min(r.drive, 1))].get() };
  switch (r.kind)
  {
    case FaultRequest::Kind::kCanLoss:
      loss_fraction_ = std::clamp(r.fraction, 0.0, 1.0);
      loss_until_ = now + r.duration;
      break;
    case FaultRequest::Kind::kLatency:
      delay_ = std::max(0.0, r.delay);
      delay_until_ = now + r.duration;
      break;
    case FaultRequest::Kind::kEmcy:
      for (EmulatedDrive* d : targets)
      {
        if (d->silent(now))
          continue;  // off or cut off: its EMCY would not reach the bus
        d->injectFault(r.code, now, pending_, r.duration > 0.0);
        if (r.duration > 0.0)
          d->unlatchAt(now + r.duration);
      }
      break;
    case FaultRequest::Kind::kHeartbeatLoss:
      for (EmulatedDrive* d : targets)
        d->muteHeartbeat(now, r.duration);
      break;
    case FaultRequest::Kind::kDropout:
    case FaultRequest::Kind::kPowerLoss:
      for (EmulatedDrive* d : targets)
        d->dropout(now, r.duration, r.kind == FaultRequest::Kind::kPowerLoss);
      break;
  }
}

}  // namespace base_driver
}  // namespace trolley
