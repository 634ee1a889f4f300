/// @file ekf_params.cpp
/// The parameter table of EkfParams (config/ekf.yaml) and its validate(). No ROS.

#include <stdexcept>
#include <string>

#include "trolley_common/param_table.h"
#include "trolley_common/validation.h"
#include "trolley_ekf/async_filter.h"

namespace trolley_ekf
{

using trolley::Bounds;

const trolley::ParamTable<EkfParams>& ekfParamTable()
{
  using P = EkfParams;
  using Q = ProcessNoise;
  const Bounds pos = Bounds::positive(), nonneg = Bounds::nonNegative();
  static const auto t =
      trolley::ParamTable<P>()
          .add("process_noise/position", &P::process, &Q::position, "m^2/s", "x/y diffusion at rest", nonneg)
          .add("process_noise/yaw", &P::process, &Q::yaw, "rad^2/s", "yaw diffusion at rest", nonneg)
          .add("process_noise/linear", &P::process, &Q::linear, "m^2/s", "along-track density at rest", nonneg)
          .add("process_noise/linear_per_speed2", &P::process, &Q::linear_per_speed2, "s",
               "along-track density per (m/s)^2", nonneg)
          .add("process_noise/angular", &P::process, &Q::angular, "rad^2/s", "yaw-rate density at rest", nonneg)
          .add("process_noise/angular_per_rate2", &P::process, &Q::angular_per_rate2, "s",
               "yaw-rate density per (rad/s)^2", nonneg)
          .add("process_noise/angular_per_speed2", &P::process, &Q::angular_per_speed2, "rad^2 s/m^2",
               "yaw-rate density per (m/s)^2", nonneg)
          .add("process_noise/no_odometry", &P::process, &Q::no_odometry, "m^2/s, rad^2/s",
               "added to x, y and yaw while a robot's odometry is stale", nonneg)
          .add("max_prediction_step", &P::max_prediction_step, "s", "longest single prediction step", pos)
          .add("history_length", &P::history_length, "s", "how late a measurement may arrive and still be fused",
               nonneg)
          .add("max_history_events", &P::max_history_events, "-", "hard cap on stored events", Bounds::atLeast(1))
          .add("pose_gate_chi2", &P::pose_gate_chi2, "-", "pose Mahalanobis gate on d^2 (3 dof)", pos)
          .add("marker_gate_chi2", &P::marker_gate_chi2, "-", "marker Mahalanobis gate on d^2 (2 dof)", pos)
          .add("jump_distance", &P::jump_distance, "m", "position innovation that counts as a localization jump", pos)
          .add("jump_yaw", &P::jump_yaw, "rad", "yaw innovation that counts as a jump", pos)
          .add("jump_confirmations", &P::jump_confirmations, "-", "consecutive agreeing jumped poses before a reset",
               Bounds::atLeast(1))
          .add("stuck_rejections", &P::stuck_rejections, "-",
               "consecutive gated poses of one robot before a reset (>= jump_confirmations)")
          .add("rejection_warning", &P::rejection_warning, "-", "consecutive gated poses/markers reported in status",
               Bounds::atLeast(1))
          .add("pose_timeout", &P::pose_timeout, "s", "a pose stream older than this is stale", pos)
          .add("odom_timeout", &P::odom_timeout, "s", "odometry older than this is stale (input dropped)", pos)
          .add("marker_timeout", &P::marker_timeout, "s", "the marker older than this is stale", pos)
          .add("stale_on_both_clocks", &P::stale_on_both_clocks, "stale only when also old on the wall clock")
          .add("odom_required", &P::odom_required, "stale odometry makes the estimate invalid")
          .add("marker_required", &P::marker_required, "a stale marker makes the estimate invalid")
          .add("max_position_stddev", &P::max_position_stddev, "m",
               "either robot's position std-dev beyond this makes the estimate invalid", pos)
          .add("default_pose_stddev_xy", &P::default_pose_stddev_xy, "m", "used for an unusable pose covariance", pos)
          .add("default_pose_stddev_yaw", &P::default_pose_stddev_yaw, "rad", "used for an unusable pose covariance",
               pos)
          .add("default_marker_stddev", &P::default_marker_stddev, "m", "used for an unusable marker covariance", pos)
          .add("min_pose_stddev_xy", &P::min_pose_stddev_xy, "m", "floor of reported pose std-devs", nonneg)
          .add("min_pose_stddev_yaw", &P::min_pose_stddev_yaw, "rad", "floor of reported pose yaw std-devs", nonneg)
          .add("min_marker_stddev", &P::min_marker_stddev, "m", "floor of reported marker std-devs", nonneg)
          .add("max_speed", &P::max_speed, "m/s", "odometry |v| beyond this is rejected", pos)
          .add("max_yaw_rate", &P::max_yaw_rate, "rad/s", "odometry |omega| beyond this is rejected", pos);
  return t;
}

void EkfParams::validate() const
{
  ekfParamTable().check(*this, "ekf parameter ");
  trolley::requireAtLeast(stuck_rejections, jump_confirmations,
                          "ekf parameter 'stuck_rejections' (>= jump_confirmations)");
}

}  // namespace trolley_ekf
