#ifndef TROLLEY_MAPPING_MAPPER_H
#define TROLLEY_MAPPING_MAPPER_H

/// @file mapper.h
/// 2D LiDAR SLAM from scans and wheel odometry (no ROS): the core of build_map and the online
/// mapping nodelet.
///
/// 1. Key scans: a scan becomes a key scan (a graph node) once the odometry has moved key_distance
///    or turned key_angle since the last one; the others are counted and dropped.
/// 2. Front end: the key scan is matched against the submap of the last submap_scans key scans
///    (their points at their current estimates, rasterized, as a signed distance field) by the
///    shared Levenberg-Marquardt matcher (trolley_localization/scan_matcher.h), starting from the
///    odometry prior (last pose * odometry increment) and holding it with the odometry's
///    information (a featureless corridor keeps the odometry's position along it). When fewer than
///    front_min_inliers of the points fit, a correlative branch-and-bound search in a small window
///    finds a new start and the matcher runs again. A match edge (covariance from the matcher's
///    Hessian) links the key scan to the previous node; when both fail, an odometry edge does.
/// 3. Loop closure: every loop_every key scans, the nearest older node (at least loop_min_gap nodes
///    and loop_min_travel metres of driving back, within loop_search_radius by the current
///    estimates) gives a submap of its neighbours; the key scan is searched in a wide window. The
///    match is accepted only when it is unambiguous: score >= loop_min_score and the best score
///    elsewhere in the window (outside loop_exclusion_radius) at most loop_max_ambiguity of it;
///    then the distance-field matcher refines it and it must fit (loop_min_inliers) with a
///    covariance within loop_max_sigma_xy / loop_max_sigma_yaw. An accepted closure adds a loop edge (Huber loss) and the graph is optimized with Ceres.
///    Intermediate closures (loop_near_radius > 0): every loop_near_every key scans without such a
///    revisit, the nearest node at least loop_near_min_travel of driving back within loop_near_radius
///    (a place seen from across the hall, long before the loop ends) is tried the same way, with the
///    key scan's points that overlap its submap and a window growing with the relative pose
///    uncertainty (loop_near_drift_per_m * the driving between them, 3 sigma); the correction must
///    stay within that window (consistency). Their edges bend the trajectory back while it drifts.
/// 4. The map: every key scan ray-cast into a log-odds grid at its optimized pose (render()).

#include <string>
#include <vector>

#include "trolley_common/grid.h"
#include "trolley_mapping/correlative_matcher.h"
#include "trolley_mapping/log_odds_grid.h"
#include "trolley_mapping/pose2.h"
#include "trolley_mapping/pose_graph.h"
#include "trolley_mapping/refine.h"

namespace trolley_mapping
{

/// Parameters. Defaults match config/mapping.yaml, which explains each one.
struct MapperParams
{
  double resolution{ 0.05 };  ///< output map cell [m] (0.05 .. 0.1)
  Pose2 initial_pose;         ///< pose of the first key scan in the map frame [m, m, rad]
  // key scans
  double key_distance{ 0.20 };   ///< odometry distance between key scans [m]
  double key_angle{ 0.17 };      ///< odometry rotation between key scans [rad]
  double scan_voxel{ 0.025 };    ///< key scans are thinned to one point per voxel [m]
  double min_scan_points{ 30 };  ///< fewer points (after thinning): the scan is empty [-]
  // matching
  double match_voxel{ 0.05 };        ///< the points searched are thinned to this voxel [m]
  double match_max_range{ 20.0 };    ///< farther points are not searched [m]
  double match_resolution{ 0.025 };  ///< likelihood grid of the submaps [m]
  double match_sigma{ 0.05 };        ///< width of the likelihood of a submap point [m]
  int submap_scans{ 15 };            ///< key scans in the front end's submap [-]
  int submap_rebuild_every{ 3 };     ///< the submap is rebuilt every this many key scans (and after a loop closure) [-]
  double front_linear_window{ 0.25 };   ///< front-end search window, half width [m]
  double front_angular_window{ 0.12 };  ///< [rad]
  double field_max_distance{ 0.5 };     ///< distance fields of the submaps are clamped here [m]
  /// Std-dev of a point's distance to its wall [m]: the matcher's cost sums unscaled squared
  /// distances, so the odometry prior's information is multiplied by point_sigma^2 to weigh it
  /// against the points.
  double point_sigma{ 0.03 };
  double front_min_inliers{ 0.5 };        ///< share of points within inlier_distance for a good match [0, 1]
  double front_min_score{ 0.35 };         ///< the fallback search's result is used at or above [0, 1]
  double match_sigma_xy{ 0.01 };          ///< added to the matcher's standard deviation of a match edge [m]
  double match_sigma_yaw{ 0.002 };        ///< [rad]
  double odom_sigma_xy_per_m{ 0.05 };     ///< std-dev of an odometry edge per metre driven [m/m]
  double odom_sigma_yaw_per_rad{ 0.05 };  ///< per radian turned [rad/rad]
  double odom_sigma_yaw_per_m{ 0.02 };    ///< per metre driven [rad/m]
  // loop closure
  int loop_every{ 3 };                  ///< try a closure every this many key scans [-]
  int loop_cooldown{ 10 };              ///< after an accepted closure, none for this many key scans [-]
  int loop_min_gap{ 40 };               ///< nodes between the key scan and its candidate, at least [-]
  double loop_min_travel{ 8.0 };        ///< driving between them, at least [m]
  double loop_search_radius{ 4.0 };     ///< candidates within this distance (current estimates) [m]
  int loop_submap_half{ 10 };           ///< the candidate's submap: nodes within this many of it [-]
  double loop_linear_window{ 1.5 };     ///< search window, half width [m]
  double loop_angular_window{ 0.35 };   ///< [rad]
  int loop_depth{ 6 };                  ///< branch-and-bound levels [-]
  double loop_min_score{ 0.50 };        ///< accept at or above [0, 1]
  double loop_max_ambiguity{ 0.85 };    ///< accept when second best / best is at most this [0, 1]
  double loop_exclusion_radius{ 0.5 };  ///< the second best lies at least this far from the best [m]
  double loop_min_inliers{ 0.6 };       ///< refined closure: share of points that fit, at least [0, 1]
  double loop_max_sigma_xy{ 0.05 };     ///< refined closure: position std-dev (largest axis) at most [m]
  double loop_max_sigma_yaw{ 0.02 };    ///< refined closure: heading std-dev at most [rad]
  double loop_sigma_xy{ 0.02 };         ///< added to the matcher's standard deviation of a loop edge [m]
  double loop_sigma_yaw{ 0.005 };       ///< [rad]
  // intermediate loop closures (against older submaps seen from afar, window from the uncertainty)
  double loop_near_radius{ 25.0 };              ///< candidates within this distance (0: no intermediate closures) [m]
  double loop_near_min_travel{ 30.0 };          ///< driving between the key scan and its candidate, at least [m]
  int loop_near_every{ 15 };                    ///< tried every this many key scans [-]
  int loop_near_submap_half{ 20 };              ///< the candidate's submap: nodes within this many of it [-]
  double loop_near_drift_per_m{ 0.001 };        ///< relative position std-dev per metre driven between them [m/m]
  double loop_near_drift_yaw_per_m{ 0.0002 };   ///< relative heading std-dev per metre [rad/m]
  double loop_near_min_window{ 0.15 };          ///< linear window (3 sigma), at least [m] (at most loop_linear_window)
  double loop_near_min_angular_window{ 0.03 };  ///< [rad] (at most loop_angular_window)
  double loop_near_min_overlap{ 0.3 };  ///< share of the key scan's points near the candidate's submap, at least [0, 1]
  trolley::localization::ScanMatcherParams matcher;  ///< the shared distance-field matcher
  PoseGraphParams graph;
  LogOddsParams grid;

  /// Throws std::invalid_argument naming the first bad parameter (its key in config/mapping.yaml).
  void validate() const;
};

/// What addScan() did with a scan.
enum class ScanOutcome
{
  kFirstKeyScan,     ///< the first key scan: the map frame's anchor
  kKeyScanMatched,   ///< a key scan, placed by the front end's match
  kKeyScanOdometry,  ///< a key scan placed by odometry alone (the match failed)
  kNotKey,           ///< the robot has not moved enough since the last key scan
  kEmpty,            ///< too few points
  kBadOdometry       ///< the odometry pose is not finite
};

const char* toString(ScanOutcome o);

/// One key scan (graph node).
struct KeyScan
{
  double time{ 0.0 };              ///< [s]
  Pose2 odom;                      ///< odometry pose of the robot at the scan [m, m, rad]
  Points2 points;                  ///< returns in the robot frame, thinned [m]
  Points2 match_points;            ///< the subset searched [m]
  Eigen::Vector2d sensor{ 0, 0 };  ///< LiDAR position in the robot frame (beams start there) [m]
  double travelled{ 0.0 };         ///< odometry path length from the first key scan [m]
};

/// Counters and the latest optimization.
struct MapperStats
{
  long scans{ 0 };  ///< addScan() calls
  long key_scans{ 0 };
  long empty_scans{ 0 };
  long bad_odometry{ 0 };
  long match_failures{ 0 };   ///< key scans placed by odometry
  long front_fallbacks{ 0 };  ///< key scans that needed the correlative search
  long loop_attempts{ 0 };
  long loop_closures{ 0 };       ///< accepted
  long loop_low_score{ 0 };      ///< rejected: score below loop_min_score
  long loop_ambiguous{ 0 };      ///< rejected: second best too close to the best
  long loop_uncertain{ 0 };      ///< rejected: the refined match fits badly or its covariance is too large
  long loop_near_attempts{ 0 };  ///< intermediate attempts (counted in loop_attempts too)
  long loop_near_closures{ 0 };  ///< ... accepted (counted in loop_closures too)
  long loop_low_overlap{ 0 };    ///< intermediate attempts skipped: too few points overlap the candidate's submap
  long optimizations{ 0 };
  OptimizationSummary last_optimization;
};

/// A loop closure attempt, for logs and tests.
struct LoopAttempt
{
  int from{ -1 };                                             ///< the older node
  int to{ -1 };                                               ///< the new key scan
  CorrelativeResult result;                                   ///< the search's best: `to` in `from`'s frame
  Pose2 refined;                                              ///< after the distance-field matcher
  Eigen::Matrix3d covariance{ Eigen::Matrix3d::Identity() };  ///< of `refined` [m^2, rad^2]
  double inlier_ratio{ 0.0 };
  bool accepted{ false };
  bool intermediate{ false };  ///< an intermediate closure (loop_near_*), not a revisit
};

class Mapper
{
public:
  /// Throws std::invalid_argument when a parameter is bad.
  explicit Mapper(const MapperParams& params);

  const MapperParams& params() const { return params_; }

  /// Adds a scan: `odom` the robot's odometry pose at the scan's time, `points` the returns in the
  /// robot frame [m] (non-finite points are dropped), `sensor` the LiDAR's position in that frame.
  ScanOutcome addScan(double time, const Pose2& odom, const Points2& points,
                      const Eigen::Vector2d& sensor = Eigen::Vector2d::Zero());

  /// False when addScan(time, odom, ...) would return kNotKey (the robot has not moved enough since
  /// the last key scan): a caller may skip converting that scan.
  bool wouldBeKey(const Pose2& odom) const;

  /// Optimizes the graph once more (at the end of a run).
  OptimizationSummary optimize();

  /// The occupancy grid of every key scan at its current estimate (trinary 100 / 0 / -1).
  trolley::Grid render() const;

  const std::vector<KeyScan>& keyScans() const { return keys_; }
  const PoseGraph& graph() const { return graph_; }
  const MapperStats& stats() const { return stats_; }
  const std::vector<LoopAttempt>& loopAttempts() const { return loops_; }
  /// Latest key scan's pose in the map frame, and the robot's at `odom` (latest key * odometry since).
  Pose2 pose(const Pose2& odom) const;

  /// The poses the odometry alone would give the key scans (initial_pose * odometry increments).
  std::vector<Pose2> odometryTrajectory() const;

private:
  Points2 thin(const Points2& points, double voxel, double max_range) const;
  void tryLoopClosure(int node);
  /// Matches key scan `node` against the submap of node `best`; adds the loop edge when accepted.
  void closeLoop(int node, int best, bool intermediate);
  Eigen::Matrix3d odometryInformation(const Pose2& delta) const;
  /// Front end: the key scan's pose from the prior, or false (match failed).
  bool matchToSubmap(const KeyScan& key, int prev, const Pose2& prior, const Eigen::Matrix3d& prior_info,
                     Pose2& estimate, Eigen::Matrix3d& covariance);

  MapperParams params_;
  PoseGraph graph_;
  trolley::localization::ScanMatcher matcher_;
  Points2 front_points_;               ///< the front end's submap points (map frame)
  Submap front_submap_;                ///< ... and their distance field
  int front_built_at_{ -1 };           ///< node the submap was built after (-1: rebuild)
  int last_closure_{ -1000000 };       ///< node of the last accepted loop closure
  int last_near_attempt_{ -1000000 };  ///< node of the last intermediate attempt
  std::vector<KeyScan> keys_;
  std::vector<LoopAttempt> loops_;
  MapperStats stats_;
};

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_MAPPER_H
