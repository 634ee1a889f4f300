#include <algorithm>
#include <stdexcept>

#include "trolley_base_driver/transport.h"

namespace trolley
{
namespace can
{

std::shared_ptr<LoopbackEndpoint> LoopbackBus::endpoint(const std::string& name)
{
  return std::make_shared<LoopbackEndpoint>(shared_from_this(), name);
}

void LoopbackBus::setFailed(bool failed)
{
  std::lock_guard<std::mutex> lock(mutex_);
  failed_ = failed;
}

bool LoopbackBus::failed() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return failed_;
}

std::size_t LoopbackBus::framesSent() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return sent_;
}

void LoopbackBus::deliver(const LoopbackEndpoint* from, const Frame& f)
{
  std::lock_guard<std::mutex> lock(mutex_);
  ++sent_;
  for (LoopbackEndpoint* ep : endpoints_)
    if (ep != from)
      ep->push(f);
}

LoopbackEndpoint::LoopbackEndpoint(std::shared_ptr<LoopbackBus> bus, std::string name)
  : bus_(std::move(bus))
  , name_(std::move(name))
{
}

LoopbackEndpoint::~LoopbackEndpoint()
{
  close();
}

bool LoopbackEndpoint::open(std::string& error)
{
  if (bus_->failed())
  {
    error = "loopback bus is down";
    return false;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (open_)
      return true;
    open_ = true;
    rx_.clear();
  }
  std::lock_guard<std::mutex> lock(bus_->mutex_);
  bus_->endpoints_.push_back(this);
  return true;
}

void LoopbackEndpoint::close()
{
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!open_)
      return;
    open_ = false;
  }
  std::lock_guard<std::mutex> lock(bus_->mutex_);
  bus_->endpoints_.erase(std::remove(bus_->endpoints_.begin(), bus_->endpoints_.end(), this), bus_->endpoints_.end());
}

bool LoopbackEndpoint::isOpen() const
{
  std::lock_guard<std::mutex> lock(mutex_);
  return open_;
}

bool LoopbackEndpoint::send(const Frame& f, std::string& error)
{
  if (!isOpen())
  {
    error = "loopback endpoint " + name_ + " is closed";
    return false;
  }
  if (bus_->failed())
  {
    error = "loopback bus is down (bus-off)";
    return false;
  }
  if (!f.valid() || f.error)
  {
    error = "refusing to send invalid frame " + toCandump(f);
    return false;
  }
  bus_->deliver(this, f);
  return true;
}

void LoopbackEndpoint::push(const Frame& f)
{
  std::lock_guard<std::mutex> lock(mutex_);
  rx_.push_back(f);
}

RxStatus LoopbackEndpoint::receive(Frame& out, std::string& error)
{
  if (!isOpen())
  {
    error = "loopback endpoint " + name_ + " is closed";
    return RxStatus::kError;
  }
  if (bus_->failed())
  {
    error = "loopback bus is down (bus-off)";
    return RxStatus::kError;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (rx_.empty())
    return RxStatus::kEmpty;
  out = rx_.front();
  rx_.pop_front();
  return RxStatus::kFrame;
}

// ---------------------------------------------------------------------------------------------
void ScriptedBus::expect(const std::string& trigger, const std::vector<std::string>& replies)
{
  Frame f;
  std::string err;
  if (!parseCandump(trigger, f, &err))
    throw std::invalid_argument(err);
  for (const auto& r : replies)
    if (!parseCandump(r, f, &err))
      throw std::invalid_argument(err);
  Frame t;
  parseCandump(trigger, t);
  replies_.emplace(toCandump(t), replies);
}

void ScriptedBus::inject(const std::string& frame)
{
  Frame f;
  std::string err;
  if (!parseCandump(frame, f, &err))
    throw std::invalid_argument(err);
  rx_.push_back(f);
}

bool ScriptedBus::open(std::string& error)
{
  ++open_count_;
  if (fail_open_)
  {
    error = "scripted open failure";
    return false;
  }
  open_ = true;
  return true;
}

bool ScriptedBus::send(const Frame& f, std::string& error)
{
  if (!open_ || fail_io_)
  {
    error = "scripted bus is down";
    return false;
  }
  const std::string text = toCandump(f);
  sent_.push_back(text);
  auto it = replies_.find(text);
  if (it != replies_.end())
  {
    for (const auto& r : it->second)
      inject(r);
    replies_.erase(it);  // each scripted reply fires once
  }
  return true;
}

RxStatus ScriptedBus::receive(Frame& out, std::string& error)
{
  if (!open_ || fail_io_)
  {
    error = "scripted bus is down";
    return RxStatus::kError;
  }
  if (rx_.empty())
    return RxStatus::kEmpty;
  out = rx_.front();
  rx_.pop_front();
  return RxStatus::kFrame;
}

}  // namespace can
}  // namespace trolley
