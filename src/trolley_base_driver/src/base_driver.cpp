#include "trolley_base_driver/base_driver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace trolley
{
namespace base_driver
{

using canopen::SdoRequest;
using cia402::Command;
using cia402::State;

namespace
{
std::string hex(uint32_t v, int digits)
{
  char buf[16];
  std::snprintf(buf, sizeof(buf), "0x%0*X", digits, static_cast<unsigned>(v));
  return buf;
}

const char* phaseText(DriveChannel::Phase p)
{
  switch (p)
  {
    case DriveChannel::Phase::kOffline:
      return "offline";
    case DriveChannel::Phase::kConfiguring:
      return "configuring";
    case DriveChannel::Phase::kConfigFailed:
      return "configuration failed";
    case DriveChannel::Phase::kRunning:
      return "running";
  }
  return "?";
}
}  // namespace

// =============================================================================================
BaseDriver::BaseDriver(const BaseDriverParams& params, std::shared_ptr<can::Transport> transport)
  : p_(params)
  , transport_(std::move(transport))
{
  p_.validate();
  if (!transport_)
    throw std::invalid_argument("base_driver: transport must not be null");
  link_ = std::make_unique<BusLink>(transport_, p_.reopen_backoff, p_.reopen_backoff_max,
                                    BusLink::ErrorFrames::kSupervise);
  kin_ = DiffDriveKinematics(p_.wheel_radius, p_.wheel_separation);
  lim_v_ = SpeedLimiter(p_.max_linear_velocity, p_.max_linear_acceleration, p_.max_linear_deceleration);
  lim_w_ = SpeedLimiter(p_.max_angular_velocity, p_.max_angular_acceleration, p_.max_angular_deceleration);
  odom_.setKinematics(kin_);
  drives_[0] = std::make_unique<DriveChannel>(p_.left, p_);
  drives_[1] = std::make_unique<DriveChannel>(p_.right, p_);
  malformed_seen_ = malformed_reported_ = transport_->malformedCount();
}

void BaseDriver::emit(DriverStatus::Level level, const std::string& key, const std::string& text, double now)
{
  Throttle& t = throttle_[key];
  if (now - t.last < p_.log_throttle)
  {
    ++t.suppressed;
    return;
  }
  DriverEvent e;
  e.level = level;
  e.text = text;
  if (t.suppressed > 0)
    e.text += " (" + std::to_string(t.suppressed) + " more like it in the last " +
              std::to_string(static_cast<int>(std::ceil(now - t.last))) + " s)";
  t.last = now;
  t.suppressed = 0;
  events_.push_back(std::move(e));
}

void BaseDriver::recordFault(DriveChannel& d, const std::string& text)
{
  constexpr std::size_t kMaxLatched = 8;
  ++d.faults_total;
  ++d.faults_unreported;
  d.unreported_faults.push_back(text);
  if (d.unreported_faults.size() > kMaxLatched)
    d.unreported_faults.erase(d.unreported_faults.begin());
}

void BaseDriver::superviseFaults(double now)
{
  for (auto& dp : drives_)
  {
    DriveChannel& d = *dp;
    const std::string n = d.params().name + " drive (node " + std::to_string(d.params().node_id) + ")";
    for (const canopen::Emcy& e : d.takeEmcy())
    {
      if (e.code != canopen::kEmcyNoError)
      {
        recordFault(d, "EMCY " + e.describe());
        d.fault_episode = true;
        emit(DriverStatus::kError, n + " EMCY " + hex(e.code, 4), n + " EMCY " + e.describe(), now);
      }
      else
      {
        emit(DriverStatus::kOk, n + " EMCY reset", n + " EMCY " + e.describe() + ": the drive cleared its errors", now);
      }
    }
    const bool in_fault = d.state() == State::kFault || d.state() == State::kFaultReactionActive;
    if (in_fault && !d.fault_episode)
    {
      const std::string text = std::string("fault state (") + cia402::toString(d.state()) + ", statusword " +
                               hex(d.statusword(), 4) + ") without EMCY";
      recordFault(d, text);
      d.fault_episode = true;
      emit(DriverStatus::kError, n + " fault state", n + " " + text, now);
    }
    if (!in_fault && !d.emcyActive())
      d.fault_episode = false;
  }
  const std::size_t m = transport_->malformedCount();
  if (m > malformed_seen_)
  {
    emit(DriverStatus::kWarn, "malformed",
         std::to_string(m - malformed_seen_) + " malformed datagram(s) from " + transport_->describe() + " dropped (" +
             std::to_string(m) + " in total); last: " + transport_->lastMalformed(),
         now);
    malformed_seen_ = m;
  }
}

void BaseDriver::acknowledgeReport()
{
  for (auto& d : drives_)
  {
    d->faults_unreported = 0;
    d->unreported_faults.clear();
  }
  malformed_reported_ = transport_->malformedCount();
}

CommandResult BaseDriver::setCommand(double v, double omega, double now)
{
  if (!std::isfinite(v) || !std::isfinite(omega))
    return CommandResult::kRejectedNonFinite;
  if (std::fabs(v) > p_.reject_linear_velocity || std::fabs(omega) > p_.reject_angular_velocity)
    return CommandResult::kRejectedRange;
  if (estop_)
    return CommandResult::kIgnoredEStop;
  CommandResult r = CommandResult::kAccepted;
  if (std::fabs(v) > p_.max_linear_velocity || std::fabs(omega) > p_.max_angular_velocity)
    r = CommandResult::kClamped;
  cmd_v_ = std::clamp(v, -p_.max_linear_velocity, p_.max_linear_velocity);
  cmd_w_ = std::clamp(omega, -p_.max_angular_velocity, p_.max_angular_velocity);
  last_cmd_ = now;
  have_cmd_ = true;
  watchdog_fired_ = false;
  ramped_to_zero_ = false;
  return r;
}

void BaseDriver::setEStop(bool engaged, double /*now*/)
{
  if (engaged && !estop_)
  {
    have_cmd_ = false;  // a command from before the e-stop never resumes motion
    cmd_v_ = cmd_w_ = 0.0;
    v_out_ = w_out_ = 0.0;
    ramped_to_zero_ = true;
    watchdog_fired_ = false;
  }
  estop_ = engaged;
}

bool BaseDriver::takeOdometry(double& stamp)
{
  if (!odom_new_)
    return false;
  odom_new_ = false;
  stamp = odom_stamp_;
  return true;
}

void BaseDriver::startSession(double now)
{
  bus_error_.clear();
  next_master_hb_ = now;
  std::vector<can::Frame> tx;
  for (auto& d : drives_)
    d->beginConfiguration(now, tx);
  send(tx, now);
}

void BaseDriver::busFailure(const std::string& why, double now)
{
  // the link has closed the transport and scheduled the reopen
  bus_error_ = transport_->describe() + ": " + why;
  emit(DriverStatus::kError, "bus failure",
       "transport failed, both drives stop on their own (master silent): " + bus_error_ + "; reopening in " +
           std::to_string(link_->retryDelay()) + " s",
       now);
  for (auto& d : drives_)
    d->goOffline();
  motion_allowed_ = false;
  v_out_ = w_out_ = 0.0;
  wheel_cmd_ = WheelSpeeds();
  odom_ref_ = false;
  got_counts_ = { { false, false } };
  hold_reason_ = "transport down: " + bus_error_;
}

void BaseDriver::send(std::vector<can::Frame>& tx, double now)
{
  for (const auto& f : tx)
    if (!link_->send(f, now))
    {
      busFailure("send failed: " + link_->error(), now);
      break;
    }
  tx.clear();
}

void BaseDriver::dispatch(const can::Frame& f, double now)
{
  for (auto& d : drives_)
    if (d->handle(f, now))
      return;
}

uint16_t BaseDriver::powerCommand(DriveChannel& d, bool want_enabled, double now)
{
  const PowerOutcome o = d.power.step(d.state(), want_enabled, now);
  if (o.action == PowerAction::kFaultReset)
    ++d.fault_resets;
  else if (o.action == PowerAction::kRestartHop)
    d.hop_error = "transition " + std::to_string(o.hop->number) + " (" + cia402::toString(o.hop->from) + " -> " +
                  cia402::toString(o.hop->to) + ") did not complete within " +
                  std::to_string(p_.state_transition_timeout) + " s";
  return o.controlword;
}

void BaseDriver::update(double now)
{
  odom_new_ = false;
  const BusLink::LinkState link = link_->poll(now);
  if (link == BusLink::LinkState::kOpenFailed)
  {
    bus_error_ = "cannot open " + transport_->describe() + ": " + link_->openError();
    emit(DriverStatus::kError, "open failed",
         bus_error_ + "; retrying in " + std::to_string(link_->retryDelay()) + " s", now);
  }
  else if (link == BusLink::LinkState::kOpened)
    startSession(now);
  if (!link_->up())
  {
    motion_allowed_ = false;
    v_out_ = w_out_ = 0.0;
    wheel_cmd_ = WheelSpeeds();
    hold_reason_ = "transport down: " + bus_error_;
    return;
  }

  // 1. drain the bus
  switch (link_->drain(now, [this, now](const can::Frame& f) { dispatch(f, now); }))
  {
    case BusLink::DrainResult::kDrained:
      break;
    case BusLink::DrainResult::kReceiveFailed:
      busFailure("receive failed: " + link_->error(), now);
      return;
    case BusLink::DrainResult::kBusOff:
      busFailure("bus-off reported by the CAN controller", now);
      return;
  }
  superviseFaults(now);

  // 2. link management per drive
  std::vector<can::Frame> tx;
  bool all_running = true;
  for (auto& d : drives_)
  {
    d->update(now, tx);
    all_running = all_running && d->phase() == DriveChannel::Phase::kRunning;
  }
  if (all_running)
    link_->resetBackoff();

  // 3. odometry from synchronous encoder samples of both wheels
  if (!all_running)
  {
    odom_ref_ = false;
    got_counts_ = { { false, false } };
  }
  for (std::size_t i = 0; i < 2; ++i)
  {
    int32_t c = 0;
    if (drives_[i]->takePosition(c))
    {
      new_counts_[i] = c;
      got_counts_[i] = true;
    }
  }
  if (all_running && got_counts_[0] && got_counts_[1])
  {
    const double t = p_.use_sync ? sync_time_ : now;
    if (odom_ref_)
    {
      const double k = 1.0 / p_.countsPerRadian();
      const auto delta = [](int32_t a, int32_t b) {  // wrap-safe a - b
        return static_cast<int32_t>(static_cast<uint32_t>(a) - static_cast<uint32_t>(b));
      };
      const double dl = p_.left.polarity * k * delta(new_counts_[0], last_counts_[0]);
      const double dr = p_.right.polarity * k * delta(new_counts_[1], last_counts_[1]);
      odom_.update(dl, dr, t - last_sample_time_);
      odom_.setTwistFromWheels({ p_.left.polarity * k * drives_[0]->velocityActual(),
                                 p_.right.polarity * k * drives_[1]->velocityActual() });
      odom_new_ = true;
      odom_stamp_ = t;
    }
    odom_ref_ = true;
    last_counts_ = new_counts_;
    last_sample_time_ = t;
    got_counts_ = { { false, false } };
  }

  // Frames lost or late: no complete encoder sample of both wheels for longer than kLateSamplePeriods
  // cycles while running (below the feedback timeout, which stops the robot). Odometry then integrates
  // over the gap; the line says why (the soak's CAN frame-loss bursts left no trace in the log).
  constexpr double kLateSamplePeriods = 2.5;
  if (all_running && odom_ref_ && now - last_sample_time_ > kLateSamplePeriods * p_.control_period)
  {
    char text[160];
    std::snprintf(text, sizeof text,
                  "wheel feedback late: no complete encoder sample of both wheels for %.0f ms (cycle %.0f ms): CAN "
                  "frames lost or delayed",
                  1e3 * (now - last_sample_time_), 1e3 * p_.control_period);
    emit(DriverStatus::kWarn, "feedback_late", text, now);
  }

  // 4. safety: why must the robot stand still? (`hard_error`: a failure, logged as ERROR)
  std::string hard;
  bool hard_error = false;
  for (auto& d : drives_)
  {
    const std::string n = d->params().name + " drive (node " + std::to_string(d->params().node_id) + ")";
    hard_error = true;
    if (d->phase() != DriveChannel::Phase::kRunning)
    {
      hard = n + " " + phaseText(d->phase());
      hard_error = d->phase() == DriveChannel::Phase::kConfigFailed;
      if (hard_error)
        hard += ": " + d->error();
    }
    else if (d->heartbeatLost(now))
      hard = n + " heartbeat lost";
    else if (d->feedbackLost(now))
      hard = n + " PDO feedback lost";
    else if (d->state() == State::kFault || d->state() == State::kFaultReactionActive)
      hard = n + " in fault: " + (d->lastEmcy().empty() ? std::string("no EMCY received") : d->lastEmcy());
    if (!hard.empty())
      break;
    hard_error = false;
  }
  // A drive that left Operation enabled although we told it to stay there stopped on its own:
  // it lost us (consumer heartbeat 0x1016 or RPDO deadline 0x1400:5 -> 0x6007 action). Hold both,
  // so the robot does not turn on one wheel, then re-enable on a fresh command.
  for (auto& d : drives_)
  {
    const State st = d->state();
    if (d->enabled_by_us && d->phase() == DriveChannel::Phase::kRunning && st != State::kOperationEnabled &&
        st != State::kFault && st != State::kFaultReactionActive && st != State::kUnknown)
    {
      const std::string n = d->params().name + " drive (node " + std::to_string(d->params().node_id) + ")";
      drive_stop_until_ = now + p_.drive_stop_hold;
      drive_stop_reason_ = n + " stopped on its own (" + cia402::toString(st) + ", last EMCY " +
                           (d->lastEmcy().empty() ? std::string("none") : d->lastEmcy()) +
                           "): it lost the master (heartbeat or RPDO deadline)";
    }
  }
  if (hard.empty() && now < drive_stop_until_)
  {
    hard = drive_stop_reason_;
    hard_error = true;
  }
  if (estop_)
  {
    hard = "e-stop engaged";
    hard_error = false;
  }
  if (hard_error && hard != last_hard_)
    emit(DriverStatus::kError, "hold " + hard, "holding both drives (quick stop): " + hard, now);
  else if (hard.empty() && !last_hard_.empty())
    emit(DriverStatus::kOk, "recovered", "drives available again after: " + last_hard_, now);
  last_hard_ = hard_error ? hard : std::string();
  const bool cmd_fresh = have_cmd_ && now - last_cmd_ <= p_.cmd_timeout;
  if (have_cmd_ && !cmd_fresh && !watchdog_fired_)
  {
    watchdog_fired_ = true;
    watchdog_fired_at_ = now;
    // One line per fire (throttled): a deployment over Wi-Fi sees how often jitter or a link drop trips it.
    char text[160];
    std::snprintf(text, sizeof text,
                  "watchdog: no cmd_vel for %.3f s (cmd_timeout %.3f s): ramping to zero at %.1f m/s^2",
                  now - last_cmd_, p_.cmd_timeout, p_.max_linear_deceleration);
    emit(DriverStatus::kWarn, "watchdog", text, now);
  }
  const bool want_enabled = hard.empty() && (cmd_fresh || !ramped_to_zero_);

  uint16_t cw[2];
  bool both_enabled = true;
  for (std::size_t i = 0; i < 2; ++i)
  {
    cw[i] = powerCommand(*drives_[i], want_enabled, now);
    both_enabled = both_enabled && drives_[i]->state() == State::kOperationEnabled;
    drives_[i]->enabled_by_us = drives_[i]->state() == State::kOperationEnabled &&
                                cw[i] == cia402::controlword(Command::kEnableOperation);
  }
  const bool was_allowed = motion_allowed_;
  motion_allowed_ = want_enabled && both_enabled;

  if (motion_allowed_)
  {
    double tv = cmd_fresh ? cmd_v_ : 0.0, tw = cmd_fresh ? cmd_w_ : 0.0;
    const WheelSpeeds tws = kin_.inverse(tv, tw);
    const double peak = std::max(std::fabs(tws.left), std::fabs(tws.right));
    if (peak > p_.max_wheel_velocity)
    {
      const double s = p_.max_wheel_velocity / peak;  // keep the curvature
      tv *= s;
      tw *= s;
    }
    v_out_ = lim_v_.limit(tv, v_out_, p_.control_period);
    w_out_ = lim_w_.limit(tw, w_out_, p_.control_period);
    hold_reason_.clear();
  }
  else
  {
    v_out_ = w_out_ = 0.0;
    if (!hard.empty())
      hold_reason_ = hard;
    else if (!have_cmd_)
      hold_reason_ = "waiting for cmd_vel";
    else if (!cmd_fresh)
      hold_reason_ = "watchdog: no cmd_vel for more than " + std::to_string(p_.cmd_timeout) + " s";
    else
      hold_reason_ = "enabling drives";
  }
  if (was_allowed && !motion_allowed_ && !hard_error && !hold_reason_.empty())
    emit(DriverStatus::kWarn, "holding", "holding: " + hold_reason_, now);
  if (!cmd_fresh && v_out_ == 0.0 && w_out_ == 0.0)
    ramped_to_zero_ = true;  // the watchdog ramp is done: quick stop from the next cycle
  wheel_cmd_ = motion_allowed_ ? kin_.inverse(v_out_, w_out_) : WheelSpeeds();

  // 5. RPDOs and SYNC
  bool any_running = false;
  const double cpr = p_.countsPerRadian();
  for (std::size_t i = 0; i < 2; ++i)
  {
    const DriveChannel& d = *drives_[i];
    if (d.phase() != DriveChannel::Phase::kRunning)
      continue;
    any_running = true;
    const double wheel = i == 0 ? wheel_cmd_.left : wheel_cmd_.right;
    const double counts = std::clamp(std::round(wheel * cpr * d.params().polarity), -2147483647.0, 2147483647.0);
    can::Frame f(d.params().rpdo(), { 0, 0, 0, 0, 0, 0 });
    can::putU16(&f.data[0], cw[i]);
    can::putU32(&f.data[2], static_cast<uint32_t>(static_cast<int32_t>(counts)));
    tx.push_back(f);
  }
  if (p_.use_sync && any_running)
  {
    tx.push_back(canopen::makeSync());
    sync_time_ = now;
  }
  // 6. our heartbeat (NMT master, operational): the drives' consumers (0x1016) watch it
  if (now >= next_master_hb_)
  {
    tx.push_back(canopen::makeHeartbeat(static_cast<uint8_t>(p_.master_node_id), canopen::NmtState::kOperational));
    ++master_heartbeats_;
    next_master_hb_ += p_.master_heartbeat_period;
    if (next_master_hb_ <= now)
      next_master_hb_ = now + p_.master_heartbeat_period;
  }
  send(tx, now);
}

DriverStatus BaseDriver::status(double now) const
{
  DriverStatus s;
  auto raise = [&s](DriverStatus::Level l, const std::string& msg) {
    if (l > s.level || (l == s.level && s.message.empty()))
    {
      s.level = l;
      s.message = msg;
    }
  };
  if (!transport_->isOpen())
    raise(DriverStatus::kError, "transport down: " + bus_error_);
  for (const auto& d : drives_)
  {
    const std::string n = d->params().name + " drive";
    const std::string pre = d->params().name + " ";
    switch (d->phase())
    {
      case DriveChannel::Phase::kConfigFailed:
        raise(DriverStatus::kError, n + " configuration failed: " + d->error());
        break;
      case DriveChannel::Phase::kConfiguring:
        raise(DriverStatus::kWarn, n + " configuring");
        break;
      default:
        break;
    }
    if (d->heartbeatLost(now))
      raise(DriverStatus::kError, n + " heartbeat lost");
    if (d->feedbackLost(now))
      raise(DriverStatus::kError, n + " PDO feedback lost");
    if (d->state() == State::kFault || d->state() == State::kFaultReactionActive)
      raise(DriverStatus::kError, n + " fault: " + d->lastEmcy());
    if (d->faults_unreported > 0)
      raise(DriverStatus::kError,
            n + " fault since the last report: " + d->unreported_faults.back() +
                (d->faults_unreported > 1 ? " (and " + std::to_string(d->faults_unreported - 1) + " more)"
                                          : std::string()));
    if (!d->hop_error.empty())
      raise(DriverStatus::kWarn, n + ": " + d->hop_error);
    s.values.emplace_back(pre + "node id", std::to_string(d->params().node_id));
    s.values.emplace_back(pre + "link", phaseText(d->phase()));
    s.values.emplace_back(pre + "NMT state", canopen::toString(d->nmtState()));
    s.values.emplace_back(pre + "CiA 402 state", cia402::toString(d->state()));
    s.values.emplace_back(pre + "statusword", hex(d->statusword(), 4));
    s.values.emplace_back(pre + "last EMCY", d->lastEmcy().empty() ? "none" : d->lastEmcy());
    s.values.emplace_back(pre + "fault resets", std::to_string(d->fault_resets));
    s.values.emplace_back(pre + "faults (total)", std::to_string(d->faults_total));
    s.values.emplace_back(pre + "faults since last report", std::to_string(d->faults_unreported));
    if (!d->unreported_faults.empty())
    {
      std::string list;
      for (auto it = d->unreported_faults.rbegin(); it != d->unreported_faults.rend(); ++it)
        list += (list.empty() ? "" : " | ") + *it;
      s.values.emplace_back(pre + "faults since last report (latest first)", list);
    }
    s.values.emplace_back(pre + "configurations", std::to_string(d->configAttempts()));
    if (!d->error().empty())
      s.values.emplace_back(pre + "last error", d->error());
  }
  if (now < drive_stop_until_)
    raise(DriverStatus::kError, drive_stop_reason_);
  const std::size_t malformed = transport_->malformedCount();
  if (malformed > malformed_reported_)
    raise(DriverStatus::kWarn,
          std::to_string(malformed - malformed_reported_) +
              " malformed datagram(s) dropped since the last report; last: " + transport_->lastMalformed());
  if (estop_)
    raise(DriverStatus::kWarn, "e-stop engaged");
  if (s.message.empty())
    s.message = motion_allowed_ ? "running" : "idle: " + hold_reason_;
  s.values.emplace_back("transport", transport_->describe());
  s.values.emplace_back("transport opens", std::to_string(link_->opens()));
  s.values.emplace_back("bus failures", std::to_string(link_->failures()));
  s.values.emplace_back("error frames", std::to_string(link_->errorFrames()));
  s.values.emplace_back("malformed datagrams", std::to_string(malformed));
  if (malformed > 0)
    s.values.emplace_back("last malformed", transport_->lastMalformed());
  s.values.emplace_back("master node id", std::to_string(p_.master_node_id));
  s.values.emplace_back("master heartbeats sent", std::to_string(master_heartbeats_));
  s.values.emplace_back("drive supervision",
                        "consumer heartbeat " + std::to_string(std::lround(p_.master_heartbeat_timeout * 1000.0)) +
                            " ms, RPDO deadline " + std::to_string(std::lround(p_.rpdo_deadline * 1000.0)) +
                            " ms, abort connection option " + std::to_string(p_.abort_connection_option_code));
  if (!bus_error_.empty())
    s.values.emplace_back("last bus error", bus_error_);
  s.values.emplace_back("hold reason", hold_reason_.empty() ? "none" : hold_reason_);
  s.values.emplace_back("watchdog fired", watchdog_fired_ ? "yes" : "no");
  s.values.emplace_back("command v [m/s]", std::to_string(cmd_v_));
  s.values.emplace_back("command omega [rad/s]", std::to_string(cmd_w_));
  s.values.emplace_back("output v [m/s]", std::to_string(v_out_));
  s.values.emplace_back("output omega [rad/s]", std::to_string(w_out_));
  return s;
}

}  // namespace base_driver
}  // namespace trolley
