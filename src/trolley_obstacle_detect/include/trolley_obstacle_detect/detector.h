#ifndef TROLLEY_OBSTACLE_DETECT_DETECTOR_H
#define TROLLEY_OBSTACLE_DETECT_DETECTOR_H

/// @file detector.h
/// LiDAR dynamic-obstacle detector (PCL, no ROS). Per frame:
///  1. every point of each cloud (leader's, follower's) is moved to the map frame and dropped if
///     it is out of range, ground (z below ground_z_max: the floor is the map plane z = 0), above
///     max_z, explained by the static map (within map_tolerance of an occupied cell), or on the
///     assembly (robot and stack boxes grown by assembly_margin);
///  2. the rest is binned into ground-plane cells (cell_size); the cell centroids are clustered with
///     PCL's Euclidean cluster extraction (cluster_tolerance);
///  3. each cluster becomes a detection (centroid, radius, person-like by footprint and height),
///     and the Tracker (constant-velocity Kalman filters) keeps ids and velocities.

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

#include "trolley_common/cloud_layout.h"
#include "trolley_common/param_table.h"
#include "trolley_obstacle_detect/background.h"
#include "trolley_obstacle_detect/tracker.h"

namespace trolley_obstacle_detect
{

/// Detector parameters (SI units). One validate() for start-up and reconfigure.
struct DetectorParams
{
  double min_range{ 0.4 };      ///< drop returns closer to the sensor (own marker, mount) [m]
  double max_range{ 12.0 };     ///< drop returns farther away [m]
  double ground_z_max{ 0.15 };  ///< points below this height above the floor are ground [m]
  double max_z{ 2.3 };          ///< points above this height are ignored (ceiling, signs) [m]
  double map_tolerance{ 0.2 };  ///< points within this of an occupied map cell are background [m]
  /// Growth of map_tolerance per metre of the point's range: a heading error of the localisation
  /// moves a wall at range r by r * error (1 deg: 0.017 m/m) [m/m]; 0: a constant tolerance
  double map_tolerance_per_m{ 0.0 };
  bool unknown_is_background{ true };  ///< unknown map cells / outside the map count as background
  double assembly_margin{ 0.15 };      ///< growth of the robot and stack boxes [m]
  double cell_size{ 0.1 };             ///< ground-plane bin of the foreground [m]
  int min_cell_points{ 2 };            ///< cells with fewer points are noise [-]
  double cluster_tolerance{ 0.3 };     ///< Euclidean clustering distance between cell centroids [m]
  int min_cluster_points{ 10 };        ///< clusters with fewer points are dropped [-]
  /// Clusters whose half largest extent (+ half a cell) is larger are not reported (unmapped
  /// structure); the reported radius is the one around the centroid [m]
  double max_obstacle_radius{ 1.2 };
  double person_min_radius{ 0.08 };  ///< person-like footprint radius range [m]
  double person_max_radius{ 0.6 };   ///< [m]
  double person_min_top{ 0.9 };      ///< a person-like cluster reaches at least this high [m]
  double person_max_top{ 2.3 };      ///< [m]
  /// A person-like cluster spans at least this height (z_max - z_min); a thinner one is a horizontal
  /// surface seen from above (a cart's top: its ring arcs make clusters of their own) [m]
  double person_min_span{ 0.2 };
  /// A cloud with fewer valid returns is a blind LiDAR: its scan gives no ObstacleArray (the FSA
  /// stops on stale obstacles), never "0 obstacles" (min_valid_points, min_valid_fraction, min_return_range).
  trolley::CloudCoverageParams coverage;

  /// Throws std::invalid_argument naming the first bad parameter: detectorParamTable().check() plus
  /// the cross-field rules (src/detector_params.cpp).
  void validate() const;
};

/// The table of DetectorParams (config/obstacles.yaml top level; cfg/Detector.cfg's filters,
/// clustering and classification keys).
const trolley::ParamTable<DetectorParams>& detectorParamTable();

/// The nodelet's frame pairing, state and tf timing (config/obstacles.yaml; cfg/Detector.cfg's timing).
struct NodeSettings
{
  std::string map_frame{ "map" };   ///< frame of /map, the obstacles and the tf lookups
  bool use_follower{ true };        ///< also use /follower/lidar/points
  double pair_tolerance{ 0.02 };    ///< leader and follower clouds this close in time are paired at once [s]
  double follower_max_age{ 0.15 };  ///< a waiting leader cloud takes a follower cloud up to this far apart [s]
  double primary_timeout{ 0.5 };    ///< no leader cloud for this long: follower clouds alone [s]
  double state_timeout{ 0.3 };      ///< /trolley/state must be this close to the cloud's stamp [s]
  double tf_wait{ 0.05 };           ///< wait this long (ROS time) for tf map->lidar at the cloud's stamp [s]
  double tf_tolerance{ 0.1 };       ///< then accept the latest tf this close to the cloud's stamp [s]
};
const trolley::ParamTable<NodeSettings>& nodeSettingsTable();

/// Counters of one frame (diagnostics and tests).
struct FrameStats
{
  std::size_t points{ 0 };          ///< points received
  std::size_t invalid{ 0 };         ///< non-finite or out of range
  std::size_t ground{ 0 };          ///< below ground_z_max or above max_z
  std::size_t map{ 0 };             ///< explained by the static map
  std::size_t assembly{ 0 };        ///< on the assembly
  std::size_t foreground{ 0 };      ///< left for clustering
  std::size_t clusters{ 0 };        ///< accepted clusters (detections)
  std::size_t large_clusters{ 0 };  ///< clusters dropped as too large
};

/// One cluster before tracking (exposed for tests).
struct Cluster
{
  Detection detection;
  double z_min{ 0.0 }, z_max{ 0.0 };  ///< [m]
  std::size_t points{ 0 };
};

class Detector
{
public:
  Detector(const DetectorParams& params = DetectorParams(), const TrackerParams& tracker = TrackerParams());

  /// Both validated; throw std::invalid_argument and keep the previous values.
  void setParams(const DetectorParams& params);
  void setTrackerParams(const TrackerParams& params);
  const DetectorParams& params() const { return params_; }

  /// The static map (rebuilds the background mask). Throws std::invalid_argument on a bad grid.
  void setMap(const trolley::Grid& grid);
  bool hasMap() const { return background_.ready(); }
  void setAssembly(const trolley::AssemblyParams& assembly);
  /// Rotation-centre poses of both robots in the map frame for the current frame.
  void setAssemblyPose(const Pose2& leader, const Pose2& follower);

  /// Starts a frame (clears the foreground).
  void beginFrame();
  /// Adds one cloud given in its sensor frame; map_T_sensor moves sensor points to the map frame.
  void addCloud(const pcl::PointCloud<pcl::PointXYZI>& cloud, const Eigen::Isometry3d& map_T_sensor);
  /// Clusters the frame's foreground, updates the tracker at `stamp` [s] and returns the tracks to report.
  std::vector<Track> endFrame(double stamp);

  const FrameStats& stats() const { return stats_; }
  const std::vector<Cluster>& clusters() const { return clusters_; }
  void resetTracks() { tracker_.reset(); }

private:
  struct Cell
  {
    float sx{ 0.0f }, sy{ 0.0f };
    float z_min{ 1e9f }, z_max{ -1e9f };
    std::uint32_t n{ 0 };
  };
  void cluster();
  void sizeWindow();
  /// Largest per-point map tolerance: at max_range [m].
  double maxMapTolerance() const { return params_.map_tolerance + params_.map_tolerance_per_m * params_.max_range; }

  DetectorParams params_;
  StaticBackground background_;
  trolley::Grid map_;
  bool have_map_grid_{ false };
  trolley::AssemblyParams assembly_;
  AssemblyFootprint footprint_;
  Tracker tracker_;
  FrameStats stats_;
  // Foreground bins: a dense window of cells centred on the assembly (reach max_range from either
  // sensor), cleared through the list of touched cells.
  std::vector<Cell> cells_;
  std::vector<std::uint32_t> touched_;
  int window_dim_{ 0 };
  double window_x0_{ 0.0 }, window_y0_{ 0.0 };
  double centre_x_{ 0.0 }, centre_y_{ 0.0 };
  std::vector<Cluster> clusters_;
};

}  // namespace trolley_obstacle_detect

#endif  // TROLLEY_OBSTACLE_DETECT_DETECTOR_H
