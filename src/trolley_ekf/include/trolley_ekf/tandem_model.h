#ifndef TROLLEY_EKF_TANDEM_MODEL_H
#define TROLLEY_EKF_TANDEM_MODEL_H

/// @file tandem_model.h
/// The EKF model of the two-robot assembly (no ROS, Eigen only).
///
/// State x = [xL yL thL xF yF thF] (both rotation centres in `map`), input u = [vL wL vF wF]
/// (odometry). Process (paper eq. "concatenated_dyn", two unicycles, x_{k+1} = x_k + G(x_k) u_k dt
/// + v_k) discretised with the mid-point heading, which is exact for constant (v, w) up to O(dt^3):
///   x' = x + v dt cos(th + w dt / 2),  y' = y + v dt sin(th + w dt / 2),  th' = th + w dt.
/// Process noise per robot (continuous-time densities, so the result does not depend on how a
/// prediction interval is split):
///   Q = dt (diag(q_p, q_p, q_th) + G diag(q_v(v), q_w(v, w)) G^T),  G = [cos 0; sin 0; 0 1],
///   q_v = q_v0 + k_vv v^2,  q_w = q_w0 + k_ww w^2 + k_wv v^2   (grows with speed: wheel slip).
/// Measurements:
///   leader pose   z = [xL yL thL]            (H_L = [I 0]),
///   follower pose z = [xF yF thF]            (H_F = [0 I]),
///   marker        z = R(thF)^T (pL - pF)     (leader rotation centre in follower/base_link; the
///                 paper's linear H_D = [I -I] replaced by this nonlinear model and its Jacobian).

#include <Eigen/Core>
#include <Eigen/Cholesky>

#include "trolley_common/angles.h"

namespace trolley_ekf
{

using trolley::wrapAngle;  // trolley_common/angles.h: [-pi, pi)

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using MarkerJacobian = Eigen::Matrix<double, 2, 6>;

/// Which robot a measurement or input belongs to; also the index of its 3-state block.
enum class Robot : int
{
  kLeader = 0,
  kFollower = 1
};

/// Index of a robot's first state in x.
inline int blockOffset(Robot r)
{
  return 3 * static_cast<int>(r);
}

/// Process-noise densities (see the file comment for the model).
struct ProcessNoise
{
  double position{ 1e-5 };            ///< q_p: x/y diffusion at rest [m^2/s]
  double yaw{ 1e-5 };                 ///< q_th: yaw diffusion at rest [rad^2/s]
  double linear{ 1e-5 };              ///< q_v0: along-track density at rest [m^2/s]
  double linear_per_speed2{ 4e-3 };   ///< k_vv: along-track density per (m/s)^2 [s]
  double angular{ 1e-5 };             ///< q_w0: yaw-rate density at rest [rad^2/s]
  double angular_per_rate2{ 1e-2 };   ///< k_ww: per (rad/s)^2 [s]
  double angular_per_speed2{ 4e-3 };  ///< k_wv: per (m/s)^2 [rad^2 s/m^2]
  double no_odometry{ 0.1 };          ///< added to x, y [m^2/s] and yaw [rad^2/s] while odometry is stale
};

/// Result of one Kalman update.
enum class UpdateStatus
{
  kAccepted,  ///< applied
  kGated,     ///< Mahalanobis distance beyond the gate: not applied
  kSingular,  ///< innovation covariance not positive definite: not applied
  kNonFinite  ///< the update would produce NaN/inf: not applied
};

/// A Kalman update's outcome and its Mahalanobis distance squared d2 = nu^T S^-1 nu [-].
struct UpdateOutcome
{
  UpdateStatus status{ UpdateStatus::kAccepted };
  double mahalanobis2{ 0.0 };
  Eigen::Vector3d innovation{ Eigen::Vector3d::Zero() };  ///< nu (marker: first 2 entries)
};

/// Mid-point unicycle step of one robot's block with its Jacobian F (3x3) and process noise Q.
/// @param odometry_ok false when the robot's odometry is stale: input is zero and q no_odometry added.
void predictRobot(const Eigen::Vector3d& pose, double v, double omega, double dt, bool odometry_ok,
                  const ProcessNoise& q, Eigen::Vector3d& pose_out, Eigen::Matrix3d& F, Eigen::Matrix3d& Q);

/// One prediction step of the whole state and covariance over dt [s] with inputs u = [vL wL vF wF]
/// ([m/s], [rad/s]). Covariance stays symmetric; angles wrapped to (-pi, pi].
void predict(Vector6d& x, Matrix6d& P, const Eigen::Vector4d& u, double dt, const bool odometry_ok[2],
             const ProcessNoise& q);

/// Marker model h(x) = R(thF)^T (pL - pF) [m]; writes dh/dx into H when non-null.
Eigen::Vector2d markerModel(const Vector6d& x, MarkerJacobian* H);

/// Pose update of one robot with z = [x y yaw] ([m], [rad]) and covariance R; gate on d2 <= gate_chi2.
/// Joseph form; yaw innovation wrapped.
UpdateOutcome updatePose(Vector6d& x, Matrix6d& P, Robot robot, const Eigen::Vector3d& z, const Eigen::Matrix3d& R,
                         double gate_chi2);

/// Marker update with z = leader position in follower/base_link [m] and covariance R (2x2).
UpdateOutcome updateMarker(Vector6d& x, Matrix6d& P, const Eigen::Vector2d& z, const Eigen::Matrix2d& R,
                           double gate_chi2);

/// Derived assembly quantities for the planners (DESIGN.md: r = |pL - pF|,
/// phi^i = th^i - atan2(yL - yF, xL - xF)).
struct Geometry
{
  double r{ 0.0 };             ///< [m]
  double phi_leader{ 0.0 };    ///< [rad], wrapped
  double phi_follower{ 0.0 };  ///< [rad], wrapped
  double ref_x{ 0.0 };         ///< midpoint of the rotation centres [m]
  double ref_y{ 0.0 };         ///< [m]
  double ref_theta{ 0.0 };     ///< atan2(yL - yF, xL - xF) [rad]
};

Geometry geometry(const Vector6d& x);

}  // namespace trolley_ekf

#endif  // TROLLEY_EKF_TANDEM_MODEL_H
