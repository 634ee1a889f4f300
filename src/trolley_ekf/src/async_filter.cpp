#include "trolley_ekf/async_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "trolley_common/assembly.h"

namespace trolley_ekf
{
namespace
{

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string format(const char* fmt, double a, double b = 0.0)
{
  char buf[160];
  std::snprintf(buf, sizeof(buf), fmt, a, b);
  return buf;
}

bool isDensePositiveDefinite3(const Eigen::Matrix3d& m)
{
  return Eigen::LLT<Eigen::Matrix3d>(m).info() == Eigen::Success && m.diagonal().minCoeff() > 0.0;
}

bool isDensePositiveDefinite2(const Eigen::Matrix2d& m)
{
  return Eigen::LLT<Eigen::Matrix2d>(m).info() == Eigen::Success && m.diagonal().minCoeff() > 0.0;
}

int robotIndex(Sensor s)
{
  return (s == Sensor::kLeaderOdom || s == Sensor::kLeaderPose) ? 0 : 1;
}

bool eventBefore(double stamp_a, Sensor a, double stamp_b, Sensor b)
{
  return stamp_a < stamp_b || (stamp_a == stamp_b && static_cast<int>(a) < static_cast<int>(b));
}

}  // namespace

const char* sensorName(Sensor s)
{
  switch (s)
  {
    case Sensor::kLeaderOdom:
      return "leader odom";
    case Sensor::kFollowerOdom:
      return "follower odom";
    case Sensor::kLeaderPose:
      return "leader pose";
    case Sensor::kFollowerPose:
      return "follower pose";
    case Sensor::kMarker:
      return "marker";
  }
  return "unknown";
}

const char* outcomeName(Outcome o)
{
  switch (o)
  {
    case Outcome::kAccepted:
      return "accepted";
    case Outcome::kInitialized:
      return "initialized";
    case Outcome::kReset:
      return "reset";
    case Outcome::kRejectedInvalid:
      return "rejected (invalid)";
    case Outcome::kRejectedGate:
      return "rejected (gate)";
    case Outcome::kRejectedTooOld:
      return "rejected (too old)";
    case Outcome::kNotReady:
      return "not ready";
  }
  return "unknown";
}

AsyncFilter::AsyncFilter(const EkfParams& params) : params_(params)
{
  params_.validate();
}

void AsyncFilter::reset()
{
  base_ = State();
  history_.clear();
  stats_ = {};
}

double AsyncFilter::time() const
{
  return current().t;
}

int AsyncFilter::resetCount(Robot r) const
{
  return current().resets[static_cast<int>(r)];
}

const ResetRecord& AsyncFilter::lastReset() const
{
  return current().last_reset;
}

AddResult AsyncFilter::addOdometry(double stamp, Robot robot, double v, double omega, const ClockReading& arrival)
{
  const Sensor sensor = robot == Robot::kLeader ? Sensor::kLeaderOdom : Sensor::kFollowerOdom;
  SensorStats& st = stats_[static_cast<int>(sensor)];
  ++st.received;
  AddResult res;
  if (!std::isfinite(stamp) || !std::isfinite(v) || !std::isfinite(omega))
    res.reason = "non-finite odometry";
  else if (std::abs(v) > params_.max_speed || std::abs(omega) > params_.max_yaw_rate)
    res.reason = format("odometry out of range (v %.3g m/s, omega %.3g rad/s)", v, omega);
  if (!res.reason.empty())
  {
    res.outcome = Outcome::kRejectedInvalid;
    ++st.rejected_invalid;
    return res;
  }
  Event e;
  e.stamp = stamp;
  e.sensor = sensor;
  e.z = Eigen::Vector3d(v, omega, 0.0);
  return add(e, arrival);
}

AddResult AsyncFilter::addPose(double stamp, Robot robot, const Eigen::Vector3d& z, const Eigen::Matrix3d& covariance,
                               const ClockReading& arrival)
{
  const Sensor sensor = robot == Robot::kLeader ? Sensor::kLeaderPose : Sensor::kFollowerPose;
  SensorStats& st = stats_[static_cast<int>(sensor)];
  ++st.received;
  if (!std::isfinite(stamp) || !z.allFinite() || !covariance.allFinite())
  {
    ++st.rejected_invalid;
    AddResult res;
    res.outcome = Outcome::kRejectedInvalid;
    res.reason = "non-finite pose or covariance";
    return res;
  }
  Event e;
  e.stamp = stamp;
  e.sensor = sensor;
  e.z = z;
  e.z(2) = wrapAngle(z(2));
  e.R = 0.5 * (covariance + covariance.transpose());
  if (!isDensePositiveDefinite3(e.R))
  {
    const double sxy = params_.default_pose_stddev_xy, syaw = params_.default_pose_stddev_yaw;
    e.R = Eigen::Vector3d(sxy * sxy, sxy * sxy, syaw * syaw).asDiagonal();
  }
  const double fxy = params_.min_pose_stddev_xy * params_.min_pose_stddev_xy;
  const double fyaw = params_.min_pose_stddev_yaw * params_.min_pose_stddev_yaw;
  e.R(0, 0) = std::max(e.R(0, 0), fxy);
  e.R(1, 1) = std::max(e.R(1, 1), fxy);
  e.R(2, 2) = std::max(e.R(2, 2), fyaw);
  return add(e, arrival);
}

AddResult AsyncFilter::addMarker(double stamp, const Eigen::Vector2d& z, const Eigen::Matrix2d& covariance,
                                 const ClockReading& arrival)
{
  SensorStats& st = stats_[static_cast<int>(Sensor::kMarker)];
  ++st.received;
  if (!std::isfinite(stamp) || !z.allFinite() || !covariance.allFinite())
  {
    ++st.rejected_invalid;
    AddResult res;
    res.outcome = Outcome::kRejectedInvalid;
    res.reason = "non-finite marker or covariance";
    return res;
  }
  Event e;
  e.stamp = stamp;
  e.sensor = Sensor::kMarker;
  e.z.head<2>() = z;
  Eigen::Matrix2d R = 0.5 * (covariance + covariance.transpose());
  if (!isDensePositiveDefinite2(R))
    R = Eigen::Matrix2d::Identity() * (params_.default_marker_stddev * params_.default_marker_stddev);
  const double f = params_.min_marker_stddev * params_.min_marker_stddev;
  R(0, 0) = std::max(R(0, 0), f);
  R(1, 1) = std::max(R(1, 1), f);
  e.R.topLeftCorner<2, 2>() = R;
  return add(e, arrival);
}

AddResult AsyncFilter::add(const Event& e, const ClockReading& arrival)
{
  SensorStats& st = stats_[static_cast<int>(e.sensor)];
  const double newest = current().t;
  if (e.stamp < base_.t || e.stamp < newest - params_.history_length)
  {
    ++st.rejected_old;
    AddResult res;
    res.outcome = Outcome::kRejectedTooOld;
    res.reason = format("stamp %.3f s is %.3f s older than the newest event", e.stamp, newest - e.stamp);
    return res;
  }

  // Insertion index: after every event that sorts before or equal to e.
  std::size_t pos = history_.size();
  while (pos > 0 && eventBefore(e.stamp, e.sensor, history_[pos - 1].event.stamp, history_[pos - 1].event.sensor))
    --pos;

  State s = pos == 0 ? base_ : history_[pos - 1].after;
  AddResult res = apply(s, e);
  history_.insert(history_.begin() + static_cast<std::ptrdiff_t>(pos), Entry{ e, s });
  if (pos + 1 < history_.size())
  {
    res.replayed = true;
    ++st.replays;
    for (std::size_t i = pos + 1; i < history_.size(); ++i)
    {
      apply(s, history_[i].event);
      history_[i].after = s;
    }
  }

  switch (res.outcome)
  {
    case Outcome::kAccepted:
    case Outcome::kInitialized:
    case Outcome::kReset:
      ++st.accepted;
      break;
    case Outcome::kNotReady:
      break;
    case Outcome::kRejectedGate:
      ++st.rejected_gate;
      break;
    case Outcome::kRejectedInvalid:
      ++st.rejected_invalid;
      break;
    case Outcome::kRejectedTooOld:
      ++st.rejected_old;
      break;
  }
  if (res.outcome != Outcome::kRejectedInvalid && e.stamp >= st.last_stamp)
  {
    st.last_stamp = e.stamp;
    st.last_arrival = arrival;
  }
  st.last_mahalanobis2 = res.mahalanobis2;
  prune();
  return res;
}

void AsyncFilter::prune()
{
  const double newest = current().t;
  while (!history_.empty() && (history_.front().event.stamp < newest - params_.history_length ||
                               history_.size() > static_cast<std::size_t>(params_.max_history_events)))
  {
    base_ = history_.front().after;
    history_.pop_front();
  }
}

void AsyncFilter::predictTo(State& s, double t) const
{
  if (!std::isfinite(s.t))
  {
    s.t = t;
    return;
  }
  const double dt = t - s.t;
  if (!(dt > 0.0))
    return;
  const int steps = std::max(1, static_cast<int>(std::ceil(dt / params_.max_prediction_step - 1e-9)));
  const double h = dt / steps;
  for (int k = 0; k < steps; ++k)
  {
    const double tau = s.t + k * h;
    const bool ok[2] = { tau - s.u_stamp[0] <= params_.odom_timeout, tau - s.u_stamp[1] <= params_.odom_timeout };
    predict(s.x, s.P, s.u, h, ok, params_.process);
  }
  s.t = t;
}

AddResult AsyncFilter::apply(State& s, const Event& e) const
{
  predictTo(s, e.stamp);
  AddResult res;
  switch (e.sensor)
  {
    case Sensor::kLeaderOdom:
    case Sensor::kFollowerOdom:
    {
      const int i = robotIndex(e.sensor);
      s.u(2 * i) = e.z(0);
      s.u(2 * i + 1) = e.z(1);
      s.u_stamp[i] = e.stamp;
      return res;
    }
    case Sensor::kLeaderPose:
    case Sensor::kFollowerPose:
      return applyPose(s, e);
    case Sensor::kMarker:
    {
      if (!s.init[0] || !s.init[1])
      {
        res.outcome = Outcome::kNotReady;
        res.reason = "marker before both robot poses are initialised";
        return res;
      }
      const UpdateOutcome u = updateMarker(s.x, s.P, e.z.head<2>(), e.R.topLeftCorner<2, 2>(),
                                           params_.marker_gate_chi2);
      res.mahalanobis2 = u.mahalanobis2;
      if (u.status == UpdateStatus::kGated)
        ++s.marker_rejection_streak;
      else if (u.status == UpdateStatus::kAccepted)
      {
        s.marker_rejection_streak = 0;
        s.marker_accept_stamp = e.stamp;
      }
      if (u.status == UpdateStatus::kGated)
      {
        res.outcome = Outcome::kRejectedGate;
        res.reason = format("marker gated: d2 %.1f > %.1f", u.mahalanobis2, params_.marker_gate_chi2);
      }
      else if (u.status != UpdateStatus::kAccepted)
      {
        res.outcome = Outcome::kRejectedInvalid;
        res.reason = "marker update numerically invalid";
      }
      return res;
    }
  }
  return res;
}

AddResult AsyncFilter::applyPose(State& s, const Event& e) const
{
  AddResult res;
  const int i = robotIndex(e.sensor);
  const int o = 3 * i, other = 3 - o;
  auto initialise = [&]() {
    s.x.segment<3>(o) = e.z;
    s.P.block<3, 3>(o, o) = e.R;
    s.P.block<3, 3>(o, other).setZero();
    s.P.block<3, 3>(other, o).setZero();
    s.init[i] = true;
    s.rejection_streak[i] = 0;
    s.pose_accept_stamp[i] = e.stamp;
  };
  if (!s.init[i])
  {
    initialise();
    res.outcome = Outcome::kInitialized;
    return res;
  }
  const UpdateOutcome u = updatePose(s.x, s.P, i == 0 ? Robot::kLeader : Robot::kFollower, e.z, e.R,
                                     params_.pose_gate_chi2);
  res.mahalanobis2 = u.mahalanobis2;
  if (u.status == UpdateStatus::kAccepted)
  {
    s.rejection_streak[i] = 0;
    s.pose_accept_stamp[i] = e.stamp;
    return res;
  }
  if (u.status != UpdateStatus::kGated)
  {
    res.outcome = Outcome::kRejectedInvalid;
    res.reason = std::string(sensorName(e.sensor)) + " update numerically invalid";
    return res;
  }
  const Eigen::Vector3d& nu = u.innovation;
  const double dist = std::hypot(nu(0), nu(1));
  const bool jumped = dist > params_.jump_distance || std::abs(nu(2)) > params_.jump_yaw;
  const Eigen::Vector3d& prev = s.streak_innovation[i];
  const bool agrees = s.rejection_streak[i] > 0 &&
                      std::hypot(nu(0) - prev(0), nu(1) - prev(1)) <= 0.5 * params_.jump_distance &&
                      std::abs(wrapAngle(nu(2) - prev(2))) <= 0.5 * params_.jump_yaw;
  s.rejection_streak[i] = agrees ? s.rejection_streak[i] + 1 : 1;
  s.streak_innovation[i] = nu;
  // The other robot's pose and the marker agree with the estimate: this localization is the odd one out.
  const int j = 1 - i;
  const bool corroborated = s.init[j] && s.rejection_streak[j] == 0 &&
                            e.stamp - s.pose_accept_stamp[j] <= params_.pose_timeout &&
                            s.marker_rejection_streak == 0 && e.stamp - s.marker_accept_stamp <= params_.marker_timeout;
  if (!corroborated && ((jumped && s.rejection_streak[i] >= params_.jump_confirmations) ||
                        s.rejection_streak[i] >= params_.stuck_rejections))
  {
    initialise();
    ++s.resets[i];
    s.last_reset.stamp = e.stamp;
    s.last_reset.robot = i == 0 ? Robot::kLeader : Robot::kFollower;
    s.last_reset.distance = dist;
    s.last_reset.yaw = nu(2);
    res.outcome = Outcome::kReset;
    res.reason = std::string(sensorName(e.sensor)) +
                 format(jumped ? " jumped %.2f m / %.2f rad: re-initialised"
                               : " gated repeatedly (%.2f m / %.2f rad): re-initialised",
                        dist, nu(2));
    return res;
  }
  res.outcome = Outcome::kRejectedGate;
  res.reason = std::string(sensorName(e.sensor)) +
               format(" gated: d2 %.1f > %.1f", u.mahalanobis2, params_.pose_gate_chi2) +
               (corroborated
                    ? std::string(" (contradicts the ") + (j == 0 ? "leader" : "follower") + " pose and the marker)"
                    : std::string());
  return res;
}

Estimate AsyncFilter::estimate(double stamp) const
{
  State s = current();
  if (std::isfinite(s.t) && stamp > s.t)
    predictTo(s, stamp);
  Estimate est;
  est.stamp = std::isfinite(s.t) ? s.t : stamp;
  est.x = s.x;
  est.P = s.P;
  est.initialized = s.init[0] && s.init[1];
  for (int i = 0; i < 2; ++i)
  {
    if (est.stamp - s.u_stamp[i] <= params_.odom_timeout)
      est.u.segment<2>(2 * i) = s.u.segment<2>(2 * i);
  }
  return est;
}

double AsyncFilter::timeout(Sensor s) const
{
  switch (s)
  {
    case Sensor::kLeaderPose:
    case Sensor::kFollowerPose:
      return params_.pose_timeout;
    case Sensor::kLeaderOdom:
    case Sensor::kFollowerOdom:
      return params_.odom_timeout;
    case Sensor::kMarker:
      return params_.marker_timeout;
  }
  return params_.pose_timeout;
}

Age AsyncFilter::age(Sensor s, const ClockReading& now) const
{
  const SensorStats& st = stats_[static_cast<int>(s)];
  Arrival a;
  a.stamp = st.last_stamp;
  a.at = st.last_arrival;
  return checkAge(a, now, timeout(s), params_.stale_on_both_clocks);
}

Health AsyncFilter::health(const ClockReading& clocks) const
{
  const double now = clocks.ros;
  Health h;
  h.valid = true;
  auto note = [&h](const std::string& msg, bool fatal) {
    if (!h.status.empty())
      h.status += "; ";
    h.status += msg;
    if (fatal)
      h.valid = false;
  };
  const State& cur = current();
  for (int k = 0; k < kSensorCount; ++k)
  {
    const Sensor sensor = static_cast<Sensor>(k);
    const bool is_pose = sensor == Sensor::kLeaderPose || sensor == Sensor::kFollowerPose;
    const bool is_odom = sensor == Sensor::kLeaderOdom || sensor == Sensor::kFollowerOdom;
    const bool required = is_pose || (is_odom && params_.odom_required) ||
                          (sensor == Sensor::kMarker && params_.marker_required);
    const SensorStats& st = stats_[k];
    if (!st.ever_received())
    {
      note(std::string(sensorName(sensor)) + " never received", required);
      continue;
    }
    const Age a = age(sensor, clocks);
    if (a.freshness == Freshness::Stale)
      note(std::string(sensorName(sensor)) + format(" stale %.2f s (wall %.2f s)", a.ros, a.wall), required);
  }
  if (cur.marker_rejection_streak >= params_.rejection_warning)
    note("marker gated " + std::to_string(cur.marker_rejection_streak) + " times in a row", params_.marker_required);
  for (int i = 0; i < 2; ++i)
  {
    if (cur.rejection_streak[i] >= params_.rejection_warning)
      note(std::string(i == 0 ? "leader" : "follower") + " pose gated " + std::to_string(cur.rejection_streak[i]) +
               " times in a row",
           false);
  }
  for (int i = 0; i < 2; ++i)
  {
    if (!cur.init[i] && stats_[2 + i].ever_received())
      note(std::string(i == 0 ? "leader" : "follower") + " pose not initialised", true);
  }
  if (h.valid)
  {
    const Estimate est = estimate(now);
    if (!est.x.allFinite() || !est.P.allFinite())
      note("estimate not finite", true);
    for (int i = 0; i < 2 && h.valid; ++i)
    {
      const double sd = std::sqrt(std::max(est.P(3 * i, 3 * i), est.P(3 * i + 1, 3 * i + 1)));
      if (!(sd <= params_.max_position_stddev))
        note(std::string(i == 0 ? "leader" : "follower") +
                 format(" position std-dev %.3f m > %.3f m", sd, params_.max_position_stddev),
             true);
    }
  }
  return h;
}

}  // namespace trolley_ekf
