#ifndef TROLLEY_EKF_SENSOR_HEALTH_H
#define TROLLEY_EKF_SENSOR_HEALTH_H

/// @file sensor_health.h
/// Per-sensor health of the EKF's five inputs, as the nodelet reports it on /diagnostics (no ROS):
/// never received / stale (ERROR when the stream is required, else WARN), rejections since the
/// last report (WARN), otherwise OK; with the receive rate since the last report.

#include <array>
#include <cstdint>
#include <string>

#include "trolley_common/staleness.h"
#include "trolley_ekf/async_filter.h"

namespace trolley_ekf
{

/// Level of one sensor's health (maps to diagnostic_msgs/DiagnosticStatus OK, WARN, ERROR).
enum class HealthLevel
{
  kOk,
  kWarn,
  kError,
};

/// One sensor's health at one report.
struct SensorHealth
{
  HealthLevel level{ HealthLevel::kOk };
  std::string message;      ///< "ok", "never received", "stale 0.62 s (wall 0.12 s)", "3 rejected since last report"
  bool required{ false };   ///< poses always; odometry / marker as configured
  double rate{ 0.0 };       ///< messages per second (ROS time) since the previous report [Hz]
  double age{ -1.0 };       ///< ROS-time age of the newest message, -1 when never received [s]
  double wall_age{ -1.0 };  ///< wall-clock age, -1 when never received [s]
  std::uint64_t rejected_since_last{ 0 };  ///< rejections (gate, invalid, too old) since the previous report
};

/// Keeps the counters of the previous report per sensor; report() is called once per
/// diagnostics period for each sensor.
class SensorHealthMonitor
{
public:
  /// The health of `s` now (both clocks), and remembers this report for the next rate.
  SensorHealth report(const AsyncFilter& filter, Sensor s, const ClockReading& now);

private:
  std::array<double, kSensorCount> last_time_{};  ///< ROS time of the previous report (0: none) [s]
  std::array<std::uint64_t, kSensorCount> last_received_{};
  std::array<std::uint64_t, kSensorCount> last_rejected_{};
};

}  // namespace trolley_ekf

#endif  // TROLLEY_EKF_SENSOR_HEALTH_H
