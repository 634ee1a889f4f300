#ifndef TROLLEY_MARKER_DETECT_MARKER_DETECTOR_H
#define TROLLEY_MARKER_DETECT_MARKER_DETECTOR_H

/// @file marker_detector.h
/// Finds the leader's retroreflective marker cylinder (centred on the leader's rotation centre)
/// in one frame of the follower's LiDAR and measures its position in follower/base_link.
///
/// Pipeline (one pass over the raw frame, then PCL on the few hundred survivors):
///  1. crop: transform each point to base_link and keep it when it lies where the leader can be:
///     ahead within +-max_bearing (the passive joints keep |phi^F| <= 45 deg), at a horizontal
///     distance l +- range_margin from the rotation centre (l = kappa(N), the rigid stack), and
///     within the marker's height band widened by z_crop_margin;
///  2. intensity threshold (retroreflective returns only);
///  3. Euclidean clustering (pcl::EuclideanClusterExtraction);
///  4. per cluster: point count, height extent and band, silhouette width seen from the LiDAR,
///     a fixed-radius circle fit in the xy plane (Gauss-Newton with Huber weights), its residual
///     and a curvature test against a straight-line fit (rejects flat signs);
///  5. the surviving candidate nearest the EKF's prediction (within prediction_gate), or without
///     a prediction the one whose range is closest to l.
/// The covariance of the centre is s^2 (J^T W J)^-1 from the fit (s^2 = weighted residual
/// variance), floored at min_position_std^2.
///
/// No ROS include; PCL is used only inside marker_detector.cpp.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

#include "trolley_marker_detect/cloud_view.h"

namespace trolley_marker_detect
{

/// Detector parameters (config/marker.yaml). Marker geometry defaults to config/assembly.yaml.
struct MarkerDetectorParams
{
  // marker (from /trolley/assembly marker/*)
  double marker_radius{ 0.05 };       ///< cylinder radius [m]
  double marker_z_min{ 1.10 };        ///< bottom above the floor (base_link z = 0) [m]
  double marker_z_max{ 1.50 };        ///< top [m]
  // crop
  double expected_range{ 1.5929 };    ///< l = kappa(N), rotation-centre distance [m]
  double range_margin{ 0.35 };        ///< accepted |rho - l| for points [m]
  double max_bearing{ 0.96 };         ///< accepted |bearing| of points in base_link [rad]
  double z_crop_margin{ 0.15 };       ///< height band widened by this for the crop [m]
  double intensity_min{ 150.0 };      ///< retroreflective threshold (Ouster reflectivity > 100) [-]
  // clustering
  double cluster_tolerance{ 0.08 };   ///< Euclidean clustering distance [m]
  int min_cluster_points{ 12 };       ///< [-]
  int max_cluster_points{ 20000 };    ///< [-]
  // candidate tests
  double min_height_extent{ 0.10 };   ///< cluster must span at least this much height [m]
  double height_tolerance{ 0.06 };    ///< cluster z range may exceed the band by this [m]
  double min_width_ratio{ 0.6 };      ///< silhouette width >= ratio * 2 R (thin decoys, heavy occlusion) [-]
  double width_tolerance{ 0.04 };     ///< silhouette width <= 2 R + this [m]
  double range_noise{ 0.025 };        ///< LiDAR range standard deviation [m] (Huber scale)
  double huber_k{ 1.5 };              ///< Huber threshold in range_noise units [-]
  double max_residual_rms{ 0.06 };    ///< accepted RMS of the fixed-radius fit [m]
  double min_curvature_score{ 3.0 };  ///< (SSE_line - SSE_circle) / s^2 must exceed this [-]
  int max_iterations{ 20 };           ///< Gauss-Newton iterations [-]
  double min_position_std{ 0.002 };   ///< covariance floor (model error) [m]
  // selection
  double prediction_gate{ 0.30 };     ///< max distance of the chosen candidate from the prediction [m]

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
};

/// Why a frame gave no detection.
enum class DetectStatus
{
  kDetected,      ///< detection filled in
  kBadCloud,      ///< malformed cloud (message says why)
  kNoPoints,      ///< no retroreflective point where the marker can be
  kNoCandidate,   ///< clusters found, none shaped like the marker
  kOutsideGate    ///< candidates found, none within prediction_gate of the prediction
};

/// Human-readable name of a status.
const char* toString(DetectStatus status);

/// One cluster and what the shape tests said about it (base_link, [m]).
struct Candidate
{
  Eigen::Vector2d centre{ Eigen::Vector2d::Zero() };  ///< fitted circle centre [m]
  Eigen::Matrix2d covariance{ Eigen::Matrix2d::Zero() };  ///< [m^2]
  int points{ 0 };
  double height_extent{ 0.0 };   ///< [m]
  double width{ 0.0 };           ///< silhouette width seen from the LiDAR [m]
  double residual_rms{ 0.0 };    ///< [m]
  double curvature_score{ 0.0 }; ///< [-]
  bool accepted{ false };
  std::string reject_reason;     ///< empty when accepted
};

/// The result of one frame.
struct DetectResult
{
  DetectStatus status{ DetectStatus::kNoPoints };
  std::string message;                       ///< why, when not detected
  Eigen::Vector2d position{ Eigen::Vector2d::Zero() };    ///< leader rotation centre in base_link [m]
  Eigen::Matrix2d covariance{ Eigen::Matrix2d::Zero() };  ///< of position [m^2]
  double residual_rms{ 0.0 };                ///< of the chosen fit [m]
  int marker_points{ 0 };                    ///< points of the chosen cluster
  std::size_t input_points{ 0 };             ///< points in the frame
  std::size_t cropped_points{ 0 };           ///< retroreflective points in the crop
  std::vector<Candidate> candidates;         ///< every cluster, accepted or not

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

  /// Fixed-radius circle fit of 2D points (exposed for tests). Returns false when it does not
  /// converge or has fewer than 3 points. `centre` holds the initial guess on entry.
  bool fitCircle(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& sensor, Eigen::Vector2d& centre,
                 Eigen::Matrix2d& covariance, double& residual_rms, double& curvature_score) const;

private:
  MarkerDetectorParams params_;
  Eigen::Isometry3d lidar_to_base_;
};

}  // namespace trolley_marker_detect

#endif  // TROLLEY_MARKER_DETECT_MARKER_DETECTOR_H
