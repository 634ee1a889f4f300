#ifndef TROLLEY_LOCALIZATION_NODELET_NODE_SETTINGS_H
#define TROLLEY_LOCALIZATION_NODELET_NODE_SETTINGS_H

/// @file node_settings.h
/// The localization nodelet's own settings (topics, frames, timeouts, the initial pose) and their
/// parameter table (no ROS; config/localization.yaml, "ROS side"). The core's parameters are in
/// LocalizerParams (localizer_params.h). Two core keys whose core type is not a table type are
/// spelled here and converted by toCore(): matcher/loss (the enum RobustLoss) and scan/rings.

#include <cmath>
#include <string>
#include <vector>

#include "trolley_common/cloud_layout.h"
#include "trolley_common/param_table.h"
#include "trolley_localization/localizer.h"

namespace trolley_localization
{

/// ROS-side settings (the core's own parameters are in LocalizerParams).
struct NodeSettings
{
  std::string robot{ "leader" };  ///< topics under /<robot>/, frames <robot>/odom, <robot>/base_link
  std::string input{ "cloud" };   ///< "cloud" (PointCloud2) or "scan" (LaserScan)
  std::string cloud_topic;        ///< default /<robot>/lidar/points
  std::string scan_topic;         ///< default /<robot>/scan
  std::string map_topic{ "/map" };
  std::string map_frame{ "map" };
  std::string odom_frame;          ///< default <robot>/odom
  std::string base_frame;          ///< default <robot>/base_link
  std::string initial_pose_topic;  ///< optional one-shot initial pose source (simulation); empty: none
  bool publish_tf{ true };
  bool publish_unconverged{ false };  ///< publish the pose before the filter converged
  double transform_tolerance{ 0.1 };  ///< map->odom is stamped this far ahead (as AMCL) [s]
  double odom_timeout{ 0.2 };         ///< wait this long for odometry at the scan's stamp [s]
  double scan_timeout{ 0.5 };         ///< no usable scan for this long: ERROR, pose carried [s]
  double publish_rate{ 10.0 };        ///< rate of the watchdog that carries the pose without scans [Hz]
  double particles_rate{ 2.0 };       ///< PoseArray rate (0: off) [Hz]
  double min_score{ 0.3 };            ///< refinement score below this: WARN [-]
  bool set_initial_pose{ false };     ///< use initial_pose_x/y/a at start
  double initial_pose_x{ 0.0 }, initial_pose_y{ 0.0 }, initial_pose_a{ 0.0 };         ///< [m, m, rad]
  double initial_cov_xx{ 0.0625 }, initial_cov_yy{ 0.0625 }, initial_cov_aa{ 0.01 };  ///< [m^2, m^2, rad^2]
  trolley::CloudCoverageParams coverage{ 200, 0.02, 0.1 };
  std::string matcher_loss{ "cauchy" };  ///< matcher/loss: LocalizerParams::matcher.loss as text
  std::vector<double> scan_rings;        ///< scan/rings: LocalizerParams::scan.rings (integers)

  /// Throws trolley::ParamError / std::invalid_argument naming the first bad setting.
  void validate() const;
  /// Fills the defaults that depend on `robot` (topics, frames).
  void resolveDefaults();
  /// Writes matcher_loss and scan_rings into `p`.
  void toCore(trolley::localization::LocalizerParams& p) const;
};

/// The table of NodeSettings.
inline const trolley::ParamTable<NodeSettings>& nodeSettingsTable()
{
  using S = NodeSettings;
  using trolley::Bounds;
  using C = trolley::CloudCoverageParams;
  static const auto t = [] {
    auto table =
        trolley::ParamTable<S>()
            .add("robot", &S::robot, "topics /<robot>/..., frames <robot>/odom, <robot>/base_link", trolley::nonEmpty())
            .add("input", &S::input, "cloud (PointCloud2) or scan (LaserScan)", trolley::oneOf({ "cloud", "scan" }))
            .add("cloud_topic", &S::cloud_topic, "PointCloud2 input (empty: /<robot>/lidar/points)")
            .add("scan_topic", &S::scan_topic, "LaserScan input (empty: /<robot>/scan)")
            .add("map_topic", &S::map_topic, "nav_msgs/OccupancyGrid (latched)", trolley::nonEmpty())
            .add("map_frame", &S::map_frame, "frame of the map and the pose", trolley::nonEmpty())
            .add("odom_frame", &S::odom_frame, "odometry frame (empty: <robot>/odom)")
            .add("base_frame", &S::base_frame, "base frame (empty: <robot>/base_link)")
            .add("initial_pose_topic", &S::initial_pose_topic, "one-shot initial pose source (empty: none)")
            .add("publish_tf", &S::publish_tf, "publish tf map -> <robot>/odom")
            .add("publish_unconverged", &S::publish_unconverged, "also publish the pose before convergence")
            .add("transform_tolerance", &S::transform_tolerance, "s", "map->odom is stamped this far ahead",
                 Bounds::nonNegative())
            .add("odom_timeout", &S::odom_timeout, "s", "wait this long for the odometry at the scan's stamp",
                 Bounds::nonNegative())
            .add("scan_timeout", &S::scan_timeout, "s", "no usable scan for this long: ERROR", Bounds::nonNegative())
            .add("publish_rate", &S::publish_rate, "Hz", "rate of the watchdog", Bounds::positive())
            .add("particles_rate", &S::particles_rate, "Hz", "PoseArray rate (0: off)", Bounds::nonNegative())
            .add("min_score", &S::min_score, "-", "refinement score below this: WARN", Bounds::between(0.0, 1.0))
            .add("set_initial_pose", &S::set_initial_pose, "use initial_pose_x/y/a at start")
            .add("initial_pose_x", &S::initial_pose_x, "m", "initial pose [initial_pose_x]")
            .add("initial_pose_y", &S::initial_pose_y, "m", "initial pose [initial_pose_y]")
            .add("initial_pose_a", &S::initial_pose_a, "rad", "initial pose [initial_pose_a]")
            .add("initial_cov_xx", &S::initial_cov_xx, "m^2", "initial covariance [initial_cov_xx]", Bounds::positive())
            .add("initial_cov_yy", &S::initial_cov_yy, "m^2", "initial covariance [initial_cov_yy]", Bounds::positive())
            .add("initial_cov_aa", &S::initial_cov_aa, "rad^2", "initial covariance [initial_cov_aa]",
                 Bounds::positive())
            .add("cloud/min_valid_points", &S::coverage, &C::min_valid_points, "-",
                 "a cloud with fewer valid returns is a blind LiDAR", Bounds::atLeast(0))
            .add("cloud/min_valid_fraction", &S::coverage, &C::min_valid_fraction, "-",
                 "... or a smaller share of them", Bounds::between(0.0, 1.0))
            .add("cloud/min_return_range", &S::coverage, &C::min_return_range, "m", "closer points are no returns",
                 Bounds::nonNegative())
            .add("matcher/loss", &S::matcher_loss, "robust loss of the refinement",
                 trolley::oneOf({ "cauchy", "huber" }))
            .add("scan/rings", &S::scan_rings, "-", "rings kept (empty: all; integers, checked by validate())",
                 Bounds::between(0, 65535));
    return table;
  }();
  return t;
}

inline void NodeSettings::validate() const
{
  nodeSettingsTable().check(*this, "localization parameter ");
  for (double r : scan_rings)
    if (r != std::floor(r))
      throw trolley::ParamError("localization parameter 'scan/rings'",
                                "must hold integers (ring numbers), got " + trolley::formatNumber(r));
  coverage.validate();
}

inline void NodeSettings::resolveDefaults()
{
  const std::string ns = "/" + robot + "/";
  if (cloud_topic.empty())
    cloud_topic = ns + "lidar/points";
  if (scan_topic.empty())
    scan_topic = ns + "scan";
  if (odom_frame.empty())
    odom_frame = robot + "/odom";
  if (base_frame.empty())
    base_frame = robot + "/base_link";
}

inline void NodeSettings::toCore(trolley::localization::LocalizerParams& p) const
{
  p.matcher.loss = matcher_loss == "huber" ? trolley::localization::RobustLoss::kHuber
                                           : trolley::localization::RobustLoss::kCauchy;
  p.scan.rings.assign(scan_rings.begin(), scan_rings.end());
}

}  // namespace trolley_localization

#endif  // TROLLEY_LOCALIZATION_NODELET_NODE_SETTINGS_H
