#ifndef TROLLEY_LOCALIZATION_SCAN_MATCHER_H
#define TROLLEY_LOCALIZATION_SCAN_MATCHER_H

/// @file scan_matcher.h
/// Scan-to-map matching of a 2D scan on a signed distance field (no ROS): the localizer's
/// refinement and the mapper's scan-to-submap front end share it.
///
/// Model: the base pose T = (x, y, yaw) in the map frame minimises
///   E(T) = sum_i rho(d(T p_i)) + 1/2 (T - T0)^T Lambda0 (T - T0)
/// over the valid scan points p_i (base frame), where d is the interpolated signed distance to the
/// nearest wall surface (distance_field.h), rho a robust loss with scale c (Huber or Cauchy: people
/// and the trolley stack in the beams are outliers, not evidence), T0 the initial pose and Lambda0
/// an optional prior information (e.g. odometry or the particle filter's covariance, which also
/// holds the pose along a featureless corridor). Residual r_i = d(T p_i), Jacobian
///   J_i = [gx, gy, -gx (q_y - y) + gy (q_x - x)],  q = T p_i, (gx, gy) = grad d(q).
/// Levenberg-Marquardt on iteratively reweighted normal equations (weights w_i = rho'(r)/r):
///   (H + lambda diag(H) + Lambda0) delta = -(g + Lambda0 (T - T0)),  H = sum w J^T J, g = sum w J^T r,
/// a step is kept when it lowers E (lambda / 3), else lambda x 4 and retried. Converged when a kept
/// step is below min_step_translation and min_step_rotation.
///
/// Covariance: sigma^2 = sum w r^2 / (sum w - 3) (the weighted residual variance, so a poor fit
/// reports a large covariance), Sigma = (H / sigma^2 + Lambda0)^-1, plus a floor
/// (covariance_floor_xy^2, covariance_floor_yaw^2) for what the model leaves out (correlated
/// neighbouring points, map error).

#include <Eigen/Core>

#include "trolley_localization/distance_field.h"
#include "trolley_localization/pose2.h"
#include "trolley_localization/scan2d.h"

namespace trolley
{
namespace localization
{

enum class RobustLoss
{
  kHuber,  ///< rho = r^2/2 for |r| <= c, c |r| - c^2/2 beyond
  kCauchy  ///< rho = c^2/2 log(1 + (r/c)^2): far points have (almost) no influence
};

struct ScanMatcherParams
{
  RobustLoss loss{ RobustLoss::kCauchy };
  double loss_scale{ 0.05 };             ///< c: residual where the loss turns robust [m]
  int max_iterations{ 30 };              ///< linearisations (LM retries included) [-]
  double min_step_translation{ 1e-4 };   ///< convergence: step below this ... [m]
  double min_step_rotation{ 1e-4 };      ///< ... and below this [rad]
  double inlier_distance{ 0.1 };         ///< |r| below this counts as an inlier (inlier_ratio) [m]
  int min_points{ 20 };                  ///< fewer valid points than this: kTooFewPoints [-]
  double covariance_floor_xy{ 0.005 };   ///< standard deviation added to x and y [m]
  double covariance_floor_yaw{ 0.002 };  ///< standard deviation added to yaw [rad]

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
};

/// Outcome of a match.
enum class MatchStatus
{
  kConverged,      ///< the step fell below the thresholds
  kMaxIterations,  ///< stopped at max_iterations (pose still the best found)
  kTooFewPoints,   ///< fewer than min_points valid points, or none within the field's range
  kInvalidInput    ///< empty field, non-finite initial pose or prior
};

const char* toString(MatchStatus s);

struct MatchResult
{
  MatchStatus status{ MatchStatus::kInvalidInput };
  Pose2 pose;  ///< best pose (the initial pose unless a step was kept) [m, m, rad]
  Eigen::Matrix3d covariance{ Eigen::Matrix3d::Identity() };  ///< of (x, y, yaw) [m^2, rad^2]
  Eigen::Matrix3d hessian{ Eigen::Matrix3d::Zero() };         ///< H = sum w J^T J at the pose [-]
  double inlier_ratio{ 0.0 };    ///< valid points with |r| < inlier_distance / valid points [-]
  double score{ 0.0 };           ///< mean of exp(-r^2 / (2 c^2)) over valid points, in [0, 1] [-]
  double residual_sigma{ 0.0 };  ///< sigma of the covariance above [m]
  int iterations{ 0 };           ///< linearisations done [-]
  int points{ 0 };               ///< valid points used [-]

  bool converged() const { return status == MatchStatus::kConverged; }
  /// A pose was computed (converged or stopped at max_iterations).
  bool usable() const { return status == MatchStatus::kConverged || status == MatchStatus::kMaxIterations; }
};

class ScanMatcher
{
public:
  /// Throws std::invalid_argument when params are bad.
  explicit ScanMatcher(const ScanMatcherParams& params = ScanMatcherParams());

  const ScanMatcherParams& params() const { return params_; }

  /// Matches `scan` (base frame) on `field` from `initial` (base pose in the map frame).
  /// `prior_information` (may be nullptr) is Lambda0 of the file comment [1/m^2, 1/rad^2].
  MatchResult match(const DistanceField& field, const Scan2D& scan, const Pose2& initial,
                    const Eigen::Matrix3d* prior_information = nullptr) const;

  /// E(T) without the prior term, and the residual statistics, at a fixed pose (no optimisation):
  /// fills inlier_ratio, score, points of `out` and returns the robust cost.
  double evaluate(const DistanceField& field, const Scan2D& scan, const Pose2& pose, MatchResult& out) const;

private:
  /// Robust cost and IRLS weight of a residual.
  void robust(double r, double& rho, double& w) const;

  ScanMatcherParams params_;
};

}  // namespace localization
}  // namespace trolley

#endif  // TROLLEY_LOCALIZATION_SCAN_MATCHER_H
