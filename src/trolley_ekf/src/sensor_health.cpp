#include "trolley_ekf/sensor_health.h"

#include <cstdio>

namespace trolley_ekf
{

SensorHealth SensorHealthMonitor::report(const AsyncFilter& filter, Sensor s, const ClockReading& now)
{
  const int k = static_cast<int>(s);
  const SensorStats& st = filter.stats(s);
  SensorHealth h;
  if (last_time_[k] != 0.0 && now.ros > last_time_[k])
    h.rate = static_cast<double>(st.received - last_received_[k]) / (now.ros - last_time_[k]);
  const std::uint64_t rejected = st.rejected_gate + st.rejected_invalid + st.rejected_old;
  h.rejected_since_last = rejected - last_rejected_[k];
  last_time_[k] = now.ros;
  last_received_[k] = st.received;
  last_rejected_[k] = rejected;

  const EkfParams& p = filter.params();
  const bool is_pose = s == Sensor::kLeaderPose || s == Sensor::kFollowerPose;
  const bool is_odom = s == Sensor::kLeaderOdom || s == Sensor::kFollowerOdom;
  h.required = is_pose || (is_odom && p.odom_required) || (s == Sensor::kMarker && p.marker_required);
  const Age a = filter.age(s, now);
  h.age = st.ever_received() ? a.ros : -1.0;
  h.wall_age = st.ever_received() ? a.wall : -1.0;
  const HealthLevel bad = h.required ? HealthLevel::kError : HealthLevel::kWarn;
  char buf[96];
  if (!st.ever_received())
  {
    h.level = bad;
    h.message = "never received";
  }
  else if (a.freshness == Freshness::Stale)
  {
    h.level = bad;
    std::snprintf(buf, sizeof(buf), "stale %.2f s (wall %.2f s)", a.ros, a.wall);
    h.message = buf;
  }
  else if (h.rejected_since_last > 0)
  {
    h.level = HealthLevel::kWarn;
    std::snprintf(buf, sizeof(buf), "%llu rejected since last report",
                  static_cast<unsigned long long>(h.rejected_since_last));
    h.message = buf;
  }
  else
  {
    h.level = HealthLevel::kOk;
    h.message = "ok";
  }
  return h;
}

}  // namespace trolley_ekf
