#ifndef TROLLEY_MARKER_DETECT_MARKER_DETECTOR_H
#define TROLLEY_MARKER_DETECT_MARKER_DETECTOR_H

/// @file marker_detector.h
/// Finds the leader's retroreflective marker cylinder (centred on the leader's rotation centre)
/// in one frame of the follower's LiDAR and measures its position in follower/base_link.
///
/// Pipeline (one pass over the raw frame, then PCL on the few hundred survivors):
///  0. checks (trolley::checkScan): a layout that cannot be read safely is kBadCloud, a frame
///     with too few valid returns (a blind LiDAR) kSparseCloud; neither gives a measurement;
///  1. crop: transform each point to base_link and keep it when it lies where the leader can be:
///     ahead within +-max_bearing (the passive joints keep |phi^F| <= 45 deg), at a horizontal
///     distance l +- range_margin from the rotation centre (l = kappa(N), the rigid stack), and
///     within the marker's height band widened by z_crop_margin;
///  2. intensity threshold (retroreflective returns only);
///  3. a linear-time pre-filter: connected components of an xy grid (cell = cluster_tolerance / 2)
///     whose silhouette is wider or whose height is taller than the marker (vests, signs, poles,
///     walls with tape) are dropped, so the clustering only sees a few hundred points;
///  4. Euclidean clustering of the rest (pcl::EuclideanClusterExtraction; heights compressed when
///     the beams are sparser than cluster_tolerance at the far end of the crop);
///  5. per cluster: point count, height extent (against what the rings must see at its range)
///     and band, silhouette width seen from the LiDAR,
///     a free-radius circle fit whose radius must match the marker's (rejects thick and thin
///     cylinders, flat signs), then the fixed-radius fit that gives the centre;
///  6. a cluster with an edge next to a closer return (in the neighbouring columns) may be the
///     visible part of something larger (a sign behind a person): it is accepted only near a
///     prediction; an unoccluded marker has free edges;
///  7. the surviving candidate nearest the EKF's prediction (within prediction_gate), or without
///     a prediction the one whose range is closest to l.
/// Both fits are Gauss-Newton (with backtracking) and Huber weights on the RANGE residual of each
/// point along its own ray from the LiDAR (the OS1's noise is along the ray): rho_i - rho(c, R)
/// with rho(c, R) = a - sqrt(R^2 - b^2), a = u_i.(c - s), b^2 = |c - s|^2 - a^2; rays grazing
/// or missing the current circle (sqrt(R^2 - b^2) < 0.3 R) use |p_i - c| - R. Fitting the Euclidean
/// distance |p_i - c| - R instead biases the centre toward the sensor by up to sigma^2 / 2R at
/// grazing incidence (0.6 cm for sigma = 2.5 cm, R = 5 cm). The covariance of the centre is
/// s^2 (J^T W J)^-1 (s^2 = weighted residual variance), floored at min_position_std^2.
///
/// No ROS include; PCL is used only inside marker_detector.cpp.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

#include "trolley_common/param_table.h"
#include "trolley_marker_detect/cloud_view.h"

namespace trolley_marker_detect
{

/// Detector parameters (config/marker.yaml). Marker geometry defaults to config/assembly.yaml.
struct MarkerDetectorParams
{
  // marker (from /trolley/assembly marker/*)
  double marker_radius{ 0.05 };  ///< cylinder radius [m]
  double marker_z_min{ 1.10 };   ///< bottom above the floor (base_link z = 0) [m]
  double marker_z_max{ 1.50 };   ///< top [m]
  // crop
  double expected_range{ 1.5929 };  ///< l = kappa(N), rotation-centre distance [m]
  double range_margin{ 0.35 };      ///< accepted |rho - l| for points [m]
  double max_bearing{ 0.96 };       ///< accepted |bearing| of points in base_link [rad]
  double z_crop_margin{ 0.15 };     ///< height band widened by this for the crop [m]
  double intensity_min{ 150.0 };    ///< retroreflective threshold (Ouster reflectivity > 100) [-]
  // clustering
  double cluster_tolerance{ 0.08 };  ///< Euclidean clustering distance [m]
  int min_cluster_points{ 6 };       ///< [-] (a 16-beam LiDAR sees the marker at 3 m with ~10 points)
  int max_cluster_points{ 20000 };   ///< [-]
  // candidate tests
  double min_height_extent{ 0.08 };        ///< cluster must span at least this much height (absolute floor) [m]
  double height_slack{ 0.02 };             ///< and at least the height the rings must see, minus this [m]:
                                           ///< (z_max - z_min) - 2 rho dEl, dEl = vertical_fov / (rings - 1)
  double vertical_fov{ 0.785398 };         ///< LiDAR vertical field of view (OS1: 45 deg) [rad]
  int rings{ 128 };                        ///< beams, when neither an organised cloud nor a ring field tells [-]
  double height_tolerance{ 0.06 };         ///< cluster z range may exceed the band by this [m]
  double min_width_ratio{ 0.6 };           ///< silhouette width >= ratio * 2 R (thin decoys, heavy occlusion) [-]
  double min_width_ratio_occluded{ 0.3 };  ///< the same for a cluster with an occluded edge [-]
  double width_tolerance{ 0.04 };          ///< silhouette width <= 2 R + this [m]
  double range_noise{ 0.025 };             ///< LiDAR range standard deviation [m] (Huber scale)
  double huber_k{ 1.5 };                   ///< Huber threshold in range_noise units [-]
  double max_residual_rms{ 0.06 };         ///< accepted RMS of the fixed-radius fit [m]
  double radius_tolerance{ 0.02 };   ///< accepted |R_fit - R| of the free-radius fit [m], widened up to 3x this to
                                     ///< radius_sigmas * its standard deviation when larger
  double radius_sigmas{ 3.0 };       ///< [-]
  int min_radius_test_points{ 40 };  ///< below this many points the free radius is too noisy to test [-]
  int max_iterations{ 50 };          ///< Gauss-Newton iterations [-]
  double min_position_std{ 0.002 };  ///< covariance floor (model error) [m]
  // occlusion
  double azimuth_resolution{ 0.0061359 };  ///< LiDAR column spacing [rad] (2 pi / 1024)
  double occlusion_margin{ 0.15 };         ///< a return this much closer beside a cluster's edge occludes it [m]
  // selection
  double prediction_gate{ 0.30 };  ///< max distance of the chosen candidate from the prediction [m]
  // coverage: a frame with fewer valid returns is a blind LiDAR (kSparseCloud), not a frame without the marker
  trolley::CloudCoverageParams coverage;  ///< min_valid_points, min_valid_fraction, min_return_range

  /// Throws std::invalid_argument naming the first bad parameter: markerParamTable().check() plus
  /// the cross-field rules (src/marker_params.cpp).
  void validate() const;
};

/// The table of the MarkerDetectorParams read from the private namespace (config/marker.yaml; every
/// key of cfg/MarkerDetect.cfg). The marker geometry, l and the bearing limit come from
/// /trolley/assembly: markerGeometryTable() holds the private overrides of the geometry.
const trolley::ParamTable<MarkerDetectorParams>& markerParamTable();
/// `radius`, `z_min`, `z_max`: private overrides of the assembly's marker geometry.
const trolley::ParamTable<MarkerDetectorParams>& markerGeometryTable();

/// The nodelet's own settings (config/marker.yaml).
struct NodeSettings
{
  std::string base_frame{ "follower/base_link" };  ///< frame of the published marker
  std::string lidar_frame{ "follower/lidar" };     ///< the LiDAR's frame (mount fallback)
  bool use_prediction{ true };                     ///< gate candidates with the EKF's prediction
  double prediction_timeout{ 0.5 };                ///< a state further from the cloud's stamp is ignored [s]
  int miss_warn_frames{ 3 };                       ///< WARN after this many frames without the marker [-]
  double cloud_timeout{ 1.0 };                     ///< ERROR when no cloud arrived for this long [s]
  double bearing_margin{ 0.17 };                   ///< accepted bearing = the assembly's bearing limit + this [rad]
};
const trolley::ParamTable<NodeSettings>& nodeSettingsTable();

/// Why a frame gave no detection.
enum class DetectStatus
{
  kDetected,  ///< detection filled in
  kBadCloud,  ///< malformed cloud (message says why)
  kSparseCloud,  ///< well formed, but too few valid returns: the LiDAR is blind (message: "LiDAR returned N of M points ...")
  kNoPoints,     ///< no retroreflective point where the marker can be
  kNoCandidate,  ///< clusters found, none shaped like the marker
  kOutsideGate   ///< candidates found, none within prediction_gate of the prediction
};

/// Human-readable name of a status.
const char* toString(DetectStatus status);

/// Result of a circle fit (base_link xy).
struct CircleFit
{
  Eigen::Vector2d centre{ Eigen::Vector2d::Zero() };      ///< [m]
  double radius{ 0.05 };                                  ///< [m]
  Eigen::Matrix2d covariance{ Eigen::Matrix2d::Zero() };  ///< of the centre [m^2]
  double radius_std{ 0.0 };                               ///< standard deviation of the radius (free fit) [m]
  double residual_rms{ 0.0 };                             ///< RMS range residual [m]
  int iterations{ 0 };
};

/// One cluster and what the shape tests said about it (base_link, [m]).
struct Candidate
{
  Eigen::Vector2d centre{ Eigen::Vector2d::Zero() };      ///< fitted circle centre [m]
  Eigen::Matrix2d covariance{ Eigen::Matrix2d::Zero() };  ///< [m^2]
  int points{ 0 };
  double height_extent{ 0.0 };    ///< [m]
  double required_height{ 0.0 };  ///< minimum extent at its range for this LiDAR [m]
  double width{ 0.0 };            ///< silhouette width seen from the LiDAR [m]
  double residual_rms{ 0.0 };     ///< [m]
  double fitted_radius{ 0.0 };    ///< radius of the free-radius fit [m]
  bool edge_occluded{ false };    ///< a closer return lies just beside its silhouette
  bool accepted{ false };
  std::string reject_reason;  ///< empty when accepted
};

/// The result of one frame.
struct DetectResult
{
  DetectStatus status{ DetectStatus::kNoPoints };
  std::string message;                                    ///< why, when not detected
  Eigen::Vector2d position{ Eigen::Vector2d::Zero() };    ///< leader rotation centre in base_link [m]
  Eigen::Matrix2d covariance{ Eigen::Matrix2d::Zero() };  ///< of position [m^2]
  double residual_rms{ 0.0 };                             ///< of the chosen fit [m]
  int marker_points{ 0 };                                 ///< points of the chosen cluster
  std::size_t input_points{ 0 };                          ///< points in the frame (width * height)
  std::size_t valid_returns{ 0 };     ///< finite returns beyond coverage.min_return_range (0 for a bad cloud)
  std::size_t cropped_points{ 0 };    ///< retroreflective points in the crop
  std::vector<Candidate> candidates;  ///< every cluster, accepted or not

  bool detected() const { return status == DetectStatus::kDetected; }
};

/// Stateless per frame; holds only parameters and the LiDAR mount. Thread-compatible (const detect()).
class MarkerDetector
{
public:
  /// @param lidar_to_base pose of the LiDAR frame in base_link (maps LiDAR points to base_link)
  explicit MarkerDetector(const MarkerDetectorParams& params = MarkerDetectorParams(),
                          const Eigen::Isometry3d& lidar_to_base = Eigen::Isometry3d::Identity());

  /// Validates and replaces the parameters (throws std::invalid_argument, keeping the old ones).
  void setParams(const MarkerDetectorParams& params);
  const MarkerDetectorParams& params() const { return params_; }

  void setLidarToBase(const Eigen::Isometry3d& lidar_to_base) { lidar_to_base_ = lidar_to_base; }
  const Eigen::Isometry3d& lidarToBase() const { return lidar_to_base_; }

  /// Detects the marker in one frame.
  /// @param cloud a frame in the LiDAR frame (organised or not; NaN/zero points are skipped)
  /// @param prediction the leader's predicted position in base_link [m] (e.g. from the EKF), if any
  DetectResult detect(const CloudView& cloud, const std::optional<Eigen::Vector2d>& prediction = std::nullopt) const;

  /// Circle fit in range space (see the class comment), exposed for tests.
  /// @param points xy of the cluster's returns in base_link [m]
  /// @param sensor xy of the LiDAR origin in base_link [m]
  /// @param free_radius fit the radius too (else fixed at fit.radius)
  /// @param fit on entry the initial centre and radius; on success the result
  /// @return false with fewer than 3 points, no convergence, or a centre in front of the surface
  bool fitCircle(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& sensor, bool free_radius,
                 CircleFit& fit) const;

private:
  MarkerDetectorParams params_;
  Eigen::Isometry3d lidar_to_base_;
};

}  // namespace trolley_marker_detect

#endif  // TROLLEY_MARKER_DETECT_MARKER_DETECTOR_H
