#ifndef TROLLEY_LOCALIZATION_LOCALIZER_H
#define TROLLEY_LOCALIZATION_LOCALIZER_H

/// @file localizer.h
/// One robot's localization (no ROS): the particle filter (particle_filter.h) with the scan-to-map
/// refinement (scan_matcher.h) on top, update triggers, and the health rules the nodelet reports.
///
/// Per scan (odometry pose `odom` of the base at the scan's stamp):
/// 1. Odometry: the step since the last scan moves the particles (motion model). A step longer
///    than odom_jump_distance or turning more than odom_jump_angle is an odometry jump: it is not
///    applied (the particles stay), kOdometryJump is reported, the next step counts from there.
/// 2. Trigger: an update runs when the base moved update_min_d or turned update_min_a since the
///    last update, or 1 / update_min_rate passed (a robot standing still is still corrected).
/// 3. Update: the particle filter weighs and maybe resamples; when its cluster has converged and
///    `refine` is set, the scan matcher refines the cluster mean with the cluster covariance as
///    prior (std-devs floored at prior_min_std_*). The refinement is accepted when it is usable, has
///    inlier ratio >= refine_min_inlier_ratio and moves less than refine_max_correction[_yaw];
///    then it is the output (its covariance) and, with refine_feedback, the particle cloud is
///    shifted by the correction. Otherwise the output is the cluster mean and covariance. After the
///    match collapsed (augmented MCL injecting), the refinement stays off until the particles have
///    re-converged into one mode: its feedback would otherwise hold them on the old pose.
/// 4. Between updates, and after an update that could not run (bad scan, no map), the output is
///    the last good pose carried by odometry, its covariance grown by covariance_growth_xy^2 and
///    covariance_growth_yaw^2 per second since the last good update (the pose is never dropped,
///    its uncertainty honestly grows).
/// 5. Candidate searches (global localization, kidnap recovery: particle_filter.h) run a bounded
///    share per scan (filter.search_budget), so no scan waits for a whole search: while a global
///    search runs, the particles and the last good pose are carried by odometry (outcome
///    kSearchInProgress); an injection search runs beside the normal updates. The output names the
///    running search and its progress.

#include <Eigen/Core>
#include <memory>

#include "trolley_localization/distance_field.h"
#include "trolley_localization/particle_filter.h"
#include "trolley_localization/scan_matcher.h"

namespace trolley
{
namespace localization
{

/// The localizer's scan filter defaults (config/localization.yaml): the walls of the simulator
/// are 2 m high, the cap keeps the refinement's cost bounded.
inline ScanFilterParams localizerScanDefaults()
{
  ScanFilterParams s;
  s.z_max = 1.95;
  s.max_points = 1500;
  return s;
}

struct LocalizerParams
{
  DistanceFieldParams field;
  ParticleFilterParams filter;
  ScanMatcherParams matcher;
  ScanFilterParams scan{
    localizerScanDefaults()
  };                              ///< how the nodelet / bench build the scan (not used by the core itself)
  double update_min_d{ 0.05 };    ///< [m]
  double update_min_a{ 0.05 };    ///< [rad]
  double update_min_rate{ 2.0 };  ///< updates per second while still; 0: motion only [Hz]
  bool refine{ true };
  bool refine_feedback{ true };
  double refine_min_inlier_ratio{ 0.4 };    ///< [-]
  double refine_max_correction{ 0.5 };      ///< [m]
  double refine_max_correction_yaw{ 0.2 };  ///< [rad]
  double prior_min_std_xy{ 0.02 };          ///< [m]
  double prior_min_std_yaw{ 0.01 };         ///< [rad]
  double odom_jump_distance{ 1.0 };         ///< per scan [m]
  double odom_jump_angle{ 1.0 };            ///< per scan [rad]
  double covariance_growth_xy{ 0.1 };       ///< std-dev growth without a good update [m/sqrt(s)]
  double covariance_growth_yaw{ 0.05 };     ///< [rad/sqrt(s)]
  double initial_std_xy{ 0.25 };            ///< spread of an initial pose without covariance [m]
  double initial_std_yaw{ 0.1 };            ///< [rad]

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
};

enum class LocalizerState
{
  kNoMap,          ///< no map yet
  kUninitialised,  ///< a map, no pose (no initial pose, no global localization)
  kSearching,      ///< global localization or recovery: the particles have not converged
  kTracking        ///< converged
};

enum class UpdateOutcome
{
  kUpdated,  ///< the filter (and maybe the refinement) ran
  kSkipped,  ///< no trigger: the pose was carried by odometry
  kNoMap,
  kNotInitialised,
  kOdometryJump,     ///< the odometry step was rejected
  kBadInput,         ///< empty scan or non-finite odometry
  kSearchInProgress  ///< a global search is running: the pose was carried by odometry
};

const char* toString(LocalizerState s);
const char* toString(UpdateOutcome o);

struct LocalizerOutput
{
  UpdateOutcome outcome{ UpdateOutcome::kNotInitialised };
  LocalizerState state{ LocalizerState::kNoMap };
  bool has_pose{ false };                                     ///< pose/covariance below are meaningful
  Pose2 pose;                                                 ///< base in the map frame [m, m, rad]
  Eigen::Matrix3d covariance{ Eigen::Matrix3d::Identity() };  ///< [m^2, rad^2]
  Pose2 map_to_odom;                                          ///< the odometry frame in the map frame
  bool refined{ false };                                      ///< the pose is the refinement's
  MatchResult match;      ///< the refinement of this update (status kInvalidInput when none ran)
  ParticleUpdate filter;  ///< the particle update of this update
  int particles{ 0 };
  double since_good{ 0.0 };                ///< time since the last good update [s]
  SearchKind search{ SearchKind::kNone };  ///< the candidate search still running after this scan
  double search_progress{ 0.0 };           ///< its share done [0, 1]
  long search_work{ 0 };                   ///< search work done during this scan [distance-field lookups]
};

class Localizer
{
public:
  /// Throws std::invalid_argument naming the first bad parameter.
  explicit Localizer(const LocalizerParams& params = LocalizerParams());

  const LocalizerParams& params() const { return p_; }

  /// (Re)builds the distance field; throws std::invalid_argument on a bad grid (the old map stays).
  /// The pose is kept (a changed map is usually a corrected one).
  void setMap(const Grid& grid);
  bool hasMap() const { return field_ != nullptr; }
  const DistanceField* field() const { return field_.get(); }

  /// An initial pose (rviz "2D Pose Estimate", the parameter): particles around it. Applied to
  /// the next scan; `cov` non-finite or not positive: initial_std_*.
  void setPose(const Pose2& pose, const Eigen::Matrix3d& cov);
  /// Global localization from the next scan. Returns false without a map.
  bool startGlobal();

  /// One scan (base frame) with the odometry pose at its stamp [s].
  LocalizerOutput process(double stamp, const Pose2& odom, const Scan2D& scan);
  /// No usable scan at `stamp`: the last pose carried by `odom` (nullptr: odometry unavailable,
  /// the last map->odom kept), its covariance grown.
  LocalizerOutput carry(double stamp, const Pose2* odom, UpdateOutcome why);

  LocalizerState state() const { return state_; }
  const ParticleFilter& filter() const { return filter_; }

private:
  LocalizerOutput carried(double stamp, UpdateOutcome why) const;
  void applyPending(const Pose2& odom);

  LocalizerParams p_;
  std::unique_ptr<DistanceField> field_;
  ParticleFilter filter_;
  ScanMatcher matcher_;
  LocalizerState state_{ LocalizerState::kNoMap };
  bool has_odom_{ false };
  Pose2 last_odom_;    ///< odometry at the last processed scan
  Pose2 update_odom_;  ///< odometry at the last update
  double update_stamp_{ -1e300 };
  bool has_pose_{ false };
  bool use_reference_{ false };
  bool recovering_{
    false
  };  ///< a collapse was seen: refinement off until MCL re-converges  ///< the last good pose may pick among ambiguous clusters
  Pose2 map_to_odom_;  ///< from the last good update
  Pose2 good_odom_;    ///< odometry of the last good update
  Eigen::Matrix3d good_cov_{ Eigen::Matrix3d::Identity() };
  double good_stamp_{ 0.0 };
  enum class Pending
  {
    kNone,
    kPose,
    kGlobal
  } pending_{ Pending::kNone };
  Pose2 pending_pose_;
  Eigen::Matrix3d pending_cov_{ Eigen::Matrix3d::Identity() };
};

}  // namespace localization
}  // namespace trolley

#endif  // TROLLEY_LOCALIZATION_LOCALIZER_H
