#ifndef TROLLEY_LOCALIZATION_NODELET_PARAMS_H
#define TROLLEY_LOCALIZATION_NODELET_PARAMS_H

/// @file params.h
/// ROS side only: the localizer's parameters (config/localization.yaml) read through one type-checked
/// table (trolley_common/param_table.h), then validated; a bad value throws std::invalid_argument
/// naming the key.

#include <ros/ros.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "trolley_common/cloud_layout.h"
#include "trolley_common/ros_params.h"
#include "trolley_localization/localizer.h"

namespace trolley_localization
{

/// ROS-side settings (the core's own parameters are in LocalizerParams).
struct NodeSettings
{
  std::string robot{ "leader" };         ///< topics under /<robot>/, frames <robot>/odom, <robot>/base_link
  std::string input{ "cloud" };          ///< "cloud" (PointCloud2) or "scan" (LaserScan)
  std::string cloud_topic;               ///< default /<robot>/lidar/points
  std::string scan_topic;                ///< default /<robot>/scan
  std::string map_topic{ "/map" };
  std::string map_frame{ "map" };
  std::string odom_frame;                ///< default <robot>/odom
  std::string base_frame;                ///< default <robot>/base_link
  std::string initial_pose_topic;        ///< optional one-shot initial pose source (simulation); empty: none
  bool publish_tf{ true };
  bool publish_unconverged{ false };     ///< publish the pose before the filter converged
  double transform_tolerance{ 0.1 };     ///< map->odom is stamped this far ahead (as AMCL) [s]
  double odom_timeout{ 0.2 };            ///< wait this long for odometry at the scan's stamp [s]
  double scan_timeout{ 0.5 };            ///< no usable scan for this long: ERROR, pose carried [s]
  double publish_rate{ 10.0 };           ///< rate of the watchdog that carries the pose without scans [Hz]
  double particles_rate{ 2.0 };          ///< PoseArray rate (0: off) [Hz]
  double min_score{ 0.3 };               ///< refinement score below this: WARN [-]
  bool set_initial_pose{ false };        ///< use initial_pose_x/y/a at start
  double initial_pose_x{ 0.0 }, initial_pose_y{ 0.0 }, initial_pose_a{ 0.0 };  ///< [m, m, rad]
  double initial_cov_xx{ 0.0625 }, initial_cov_yy{ 0.0625 }, initial_cov_aa{ 0.01 };  ///< [m^2, m^2, rad^2]
  trolley::CloudCoverageParams coverage{ 200, 0.02, 0.1 };

  void validate() const
  {
    auto fail = [](const std::string& key, const std::string& what) {
      throw std::invalid_argument("localization parameter '" + key + "' " + what);
    };
    if (robot.empty())
      fail("robot", "must be set");
    if (input != "cloud" && input != "scan")
      fail("input", "must be 'cloud' or 'scan', got '" + input + "'");
    if (map_frame.empty() || map_topic.empty())
      fail("map_frame", "and 'map_topic' must be set");
    const double pos[] = { transform_tolerance, odom_timeout, scan_timeout, publish_rate };
    const char* names[] = { "transform_tolerance", "odom_timeout", "scan_timeout", "publish_rate" };
    for (int i = 0; i < 4; ++i)
      if (!std::isfinite(pos[i]) || pos[i] < 0.0 || (i == 3 && pos[i] <= 0.0))
        fail(names[i], i == 3 ? "must be > 0" : "must be >= 0");
    if (!std::isfinite(particles_rate) || particles_rate < 0.0)
      fail("particles_rate", "must be >= 0");
    if (!std::isfinite(min_score) || min_score < 0.0 || min_score > 1.0)
      fail("min_score", "must be in [0, 1]");
    if (!(initial_cov_xx > 0.0) || !(initial_cov_yy > 0.0) || !(initial_cov_aa > 0.0))
      fail("initial_cov_xx", "(and _yy, _aa) must be > 0");
    coverage.validate();
  }
};

/// Reads `key` as a list of integers (absent: `out` kept). Throws naming the key otherwise.
inline void readIntList(const ros::NodeHandle& nh, const std::string& key, std::vector<int>& out)
{
  XmlRpc::XmlRpcValue v;
  if (!nh.getParam(key, v))
    return;
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray)
    throw std::invalid_argument("parameter '" + nh.resolveName(key) + "' must be a list of integers");
  out.clear();
  for (int i = 0; i < v.size(); ++i)
  {
    if (v[i].getType() != XmlRpc::XmlRpcValue::TypeInt)
      throw std::invalid_argument("parameter '" + nh.resolveName(key) + "' must be a list of integers (entry " +
                                  std::to_string(i) + ")");
    out.push_back(static_cast<int>(v[i]));
  }
}

/// Keys bound to the fields they fill, each read with trolley::readParam's strict type check (a set key
/// of the wrong type or NaN throws naming it; an unset key keeps the field's default). (Still to move to
/// a trolley::ParamTable<S> with units, docs and bounds, issue 18.)
class KeyList
{
public:
  using Field = std::variant<double*, int*, bool*, std::string*>;
  KeyList& add(const std::string& key, double& f) { return push(key, &f); }
  KeyList& add(const std::string& key, int& f) { return push(key, &f); }
  KeyList& add(const std::string& key, bool& f) { return push(key, &f); }
  KeyList& add(const std::string& key, std::string& f) { return push(key, &f); }
  void load(const ros::NodeHandle& nh) const
  {
    for (const auto& [key, field] : entries_)
      std::visit([&](auto* f) { trolley::readParam(nh, key, *f); }, field);
  }

private:
  KeyList& push(const std::string& key, Field f)
  {
    entries_.emplace_back(key, f);
    return *this;
  }
  std::vector<std::pair<std::string, Field>> entries_;
};

/// Loads and validates everything under the nodelet's private namespace.
inline void loadParams(const ros::NodeHandle& pnh, NodeSettings& s, trolley::localization::LocalizerParams& p)
{
  using trolley::localization::RobustLoss;
  KeyList t;
  int seed = static_cast<int>(p.filter.seed);
  std::string loss = p.matcher.loss == RobustLoss::kCauchy ? "cauchy" : "huber";
  t.add("robot", s.robot).add("input", s.input).add("cloud_topic", s.cloud_topic).add("scan_topic", s.scan_topic)
      .add("map_topic", s.map_topic).add("map_frame", s.map_frame).add("odom_frame", s.odom_frame)
      .add("base_frame", s.base_frame).add("initial_pose_topic", s.initial_pose_topic)
      .add("publish_tf", s.publish_tf).add("publish_unconverged", s.publish_unconverged)
      .add("transform_tolerance", s.transform_tolerance).add("odom_timeout", s.odom_timeout)
      .add("scan_timeout", s.scan_timeout).add("publish_rate", s.publish_rate)
      .add("particles_rate", s.particles_rate).add("min_score", s.min_score)
      .add("set_initial_pose", s.set_initial_pose).add("initial_pose_x", s.initial_pose_x)
      .add("initial_pose_y", s.initial_pose_y).add("initial_pose_a", s.initial_pose_a)
      .add("initial_cov_xx", s.initial_cov_xx).add("initial_cov_yy", s.initial_cov_yy)
      .add("initial_cov_aa", s.initial_cov_aa)
      .add("cloud/min_valid_points", s.coverage.min_valid_points)
      .add("cloud/min_valid_fraction", s.coverage.min_valid_fraction)
      .add("cloud/min_return_range", s.coverage.min_return_range)
      // scan
      .add("scan/z_min", p.scan.z_min).add("scan/z_max", p.scan.z_max).add("scan/range_min", p.scan.range_min)
      .add("scan/range_max", p.scan.range_max).add("scan/voxel", p.scan.voxel).add("scan/max_points", p.scan.max_points)
      // distance field
      .add("field/max_distance", p.field.max_distance).add("field/occupied_threshold", p.field.occupied_threshold)
      // particle filter
      .add("filter/min_particles", p.filter.min_particles).add("filter/max_particles", p.filter.max_particles)
      .add("filter/kld_err", p.filter.kld_err).add("filter/kld_z", p.filter.kld_z)
      .add("filter/bin_xy", p.filter.bin_xy).add("filter/bin_yaw", p.filter.bin_yaw)
      .add("filter/resample_ess_ratio", p.filter.resample_ess_ratio)
      .add("filter/alpha_slow", p.filter.alpha_slow).add("filter/alpha_fast", p.filter.alpha_fast)
      .add("filter/injection_threshold", p.filter.injection_threshold)
      .add("filter/candidate_density", p.filter.candidate_density)
      .add("filter/min_candidates", p.filter.min_candidates)
      .add("filter/max_candidates", p.filter.max_candidates).add("filter/candidate_yaws", p.filter.candidate_yaws)
      .add("filter/candidate_beams", p.filter.candidate_beams).add("filter/polish", p.filter.polish)
      .add("filter/free_clearance", p.filter.free_clearance).add("filter/cluster_radius", p.filter.cluster_radius)
      .add("filter/converged_std_xy", p.filter.converged_std_xy)
      .add("filter/converged_std_yaw", p.filter.converged_std_yaw)
      .add("filter/converged_weight", p.filter.converged_weight)
      .add("filter/mode_weight", p.filter.mode_weight).add("filter/max_modes", p.filter.max_modes).add("filter/seed", seed)
      .add("motion/alpha1", p.filter.motion.alpha1).add("motion/alpha2", p.filter.motion.alpha2)
      .add("motion/alpha3", p.filter.motion.alpha3).add("motion/alpha4", p.filter.motion.alpha4)
      .add("sensor/z_hit", p.filter.sensor.z_hit).add("sensor/z_rand", p.filter.sensor.z_rand)
      .add("sensor/sigma_hit", p.filter.sensor.sigma_hit).add("sensor/max_beams", p.filter.sensor.max_beams)
      .add("sensor/independent_beams", p.filter.sensor.independent_beams)
      // refinement
      .add("matcher/loss", loss).add("matcher/loss_scale", p.matcher.loss_scale)
      .add("matcher/max_iterations", p.matcher.max_iterations)
      .add("matcher/inlier_distance", p.matcher.inlier_distance).add("matcher/min_points", p.matcher.min_points)
      .add("matcher/covariance_floor_xy", p.matcher.covariance_floor_xy)
      .add("matcher/covariance_floor_yaw", p.matcher.covariance_floor_yaw)
      .add("refine", p.refine).add("refine_feedback", p.refine_feedback)
      .add("refine_min_inlier_ratio", p.refine_min_inlier_ratio)
      .add("refine_max_correction", p.refine_max_correction)
      .add("refine_max_correction_yaw", p.refine_max_correction_yaw)
      .add("prior_min_std_xy", p.prior_min_std_xy).add("prior_min_std_yaw", p.prior_min_std_yaw)
      // triggers and health
      .add("update_min_d", p.update_min_d).add("update_min_a", p.update_min_a)
      .add("update_min_rate", p.update_min_rate).add("odom_jump_distance", p.odom_jump_distance)
      .add("odom_jump_angle", p.odom_jump_angle).add("covariance_growth_xy", p.covariance_growth_xy)
      .add("covariance_growth_yaw", p.covariance_growth_yaw);
  t.load(pnh);
  readIntList(pnh, "scan/rings", p.scan.rings);
  if (seed < 0)
    throw std::invalid_argument("localization parameter 'filter/seed' must be >= 0");
  p.filter.seed = static_cast<uint64_t>(seed);
  if (loss == "cauchy")
    p.matcher.loss = RobustLoss::kCauchy;
  else if (loss == "huber")
    p.matcher.loss = RobustLoss::kHuber;
  else
    throw std::invalid_argument("localization parameter 'matcher/loss' must be 'cauchy' or 'huber', got '" + loss +
                                "'");
  const std::string ns = "/" + s.robot + "/";
  if (s.cloud_topic.empty())
    s.cloud_topic = ns + "lidar/points";
  if (s.scan_topic.empty())
    s.scan_topic = ns + "scan";
  if (s.odom_frame.empty())
    s.odom_frame = s.robot + "/odom";
  if (s.base_frame.empty())
    s.base_frame = s.robot + "/base_link";
  s.validate();
  p.validate();
}

}  // namespace trolley_localization

#endif  // TROLLEY_LOCALIZATION_NODELET_PARAMS_H
