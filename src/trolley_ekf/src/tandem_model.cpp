#include "trolley_ekf/tandem_model.h"

#include <cmath>

#include "trolley_common/assembly.h"

namespace trolley_ekf
{
namespace
{

template <int M>
UpdateOutcome kalmanUpdate(Vector6d& x, Matrix6d& P, const Eigen::Matrix<double, M, 1>& nu,
                           const Eigen::Matrix<double, M, 6>& H, const Eigen::Matrix<double, M, M>& R, double gate_chi2)
{
  UpdateOutcome out;
  out.innovation.head<M>() = nu;
  const Eigen::Matrix<double, 6, M> PHt = P * H.transpose();
  Eigen::Matrix<double, M, M> S = H * PHt + R;
  S = 0.5 * (S + S.transpose()).eval();
  const Eigen::LLT<Eigen::Matrix<double, M, M>> llt(S);
  if (llt.info() != Eigen::Success)
  {
    out.status = UpdateStatus::kSingular;
    return out;
  }
  out.mahalanobis2 = nu.dot(llt.solve(nu));
  if (!std::isfinite(out.mahalanobis2))
  {
    out.status = UpdateStatus::kNonFinite;
    return out;
  }
  if (!(out.mahalanobis2 <= gate_chi2))
  {
    out.status = UpdateStatus::kGated;
    return out;
  }
  // K = P H^T S^-1 (S symmetric: K^T = S^-1 H P).
  const Eigen::Matrix<double, 6, M> K = llt.solve(PHt.transpose()).transpose();
  const Vector6d x_new = x + K * nu;
  const Matrix6d IKH = Matrix6d::Identity() - K * H;
  Matrix6d P_new = IKH * P * IKH.transpose() + K * R * K.transpose();  // Joseph form
  P_new = 0.5 * (P_new + P_new.transpose()).eval();
  if (!x_new.allFinite() || !P_new.allFinite())
  {
    out.status = UpdateStatus::kNonFinite;
    return out;
  }
  x = x_new;
  x(2) = wrapAngle(x(2));
  x(5) = wrapAngle(x(5));
  P = P_new;
  return out;
}

}  // namespace

void predictRobot(const Eigen::Vector3d& pose, double v, double omega, double dt, bool odometry_ok,
                  const ProcessNoise& q, Eigen::Vector3d& pose_out, Eigen::Matrix3d& F, Eigen::Matrix3d& Q)
{
  if (!odometry_ok)
  {
    v = 0.0;
    omega = 0.0;
  }
  const double heading = pose(2) + 0.5 * omega * dt;
  const double c = std::cos(heading), s = std::sin(heading);
  pose_out(0) = pose(0) + v * dt * c;
  pose_out(1) = pose(1) + v * dt * s;
  pose_out(2) = wrapAngle(pose(2) + omega * dt);

  F.setIdentity();
  F(0, 2) = -v * dt * s;
  F(1, 2) = v * dt * c;

  const double qv = q.linear + q.linear_per_speed2 * v * v;
  const double qw = q.angular + q.angular_per_rate2 * omega * omega + q.angular_per_speed2 * v * v;
  // dt * (diag(q_p, q_p, q_th) + G diag(qv, qw) G^T)
  Q.setZero();
  Q(0, 0) = q.position + qv * c * c;
  Q(0, 1) = qv * c * s;
  Q(1, 0) = Q(0, 1);
  Q(1, 1) = q.position + qv * s * s;
  Q(2, 2) = q.yaw + qw;
  if (!odometry_ok)
  {
    Q(0, 0) += q.no_odometry;
    Q(1, 1) += q.no_odometry;
    Q(2, 2) += q.no_odometry;
  }
  Q *= dt;
}

void predict(Vector6d& x, Matrix6d& P, const Eigen::Vector4d& u, double dt, const bool odometry_ok[2],
             const ProcessNoise& q)
{
  if (!(dt > 0.0))
    return;
  Matrix6d F = Matrix6d::Identity();
  Matrix6d Q = Matrix6d::Zero();
  for (int i = 0; i < 2; ++i)
  {
    Eigen::Vector3d pose_out;
    Eigen::Matrix3d Fi, Qi;
    predictRobot(x.segment<3>(3 * i), u(2 * i), u(2 * i + 1), dt, odometry_ok[i], q, pose_out, Fi, Qi);
    x.segment<3>(3 * i) = pose_out;
    F.block<3, 3>(3 * i, 3 * i) = Fi;
    Q.block<3, 3>(3 * i, 3 * i) = Qi;
  }
  P = F * P * F.transpose() + Q;
  P = 0.5 * (P + P.transpose()).eval();
}

Eigen::Vector2d markerModel(const Vector6d& x, MarkerJacobian* H)
{
  const double c = std::cos(x(5)), s = std::sin(x(5));
  const double dx = x(0) - x(3), dy = x(1) - x(4);
  const Eigen::Vector2d h(c * dx + s * dy, -s * dx + c * dy);
  if (H)
  {
    H->setZero();
    (*H)(0, 0) = c;
    (*H)(0, 1) = s;
    (*H)(0, 3) = -c;
    (*H)(0, 4) = -s;
    (*H)(0, 5) = h(1);  // d/dthF (c dx + s dy) = -s dx + c dy
    (*H)(1, 0) = -s;
    (*H)(1, 1) = c;
    (*H)(1, 3) = s;
    (*H)(1, 4) = -c;
    (*H)(1, 5) = -h(0);  // d/dthF (-s dx + c dy) = -(c dx + s dy)
  }
  return h;
}

UpdateOutcome updatePose(Vector6d& x, Matrix6d& P, Robot robot, const Eigen::Vector3d& z, const Eigen::Matrix3d& R,
                         double gate_chi2)
{
  const int o = blockOffset(robot);
  Eigen::Matrix<double, 3, 6> H = Eigen::Matrix<double, 3, 6>::Zero();
  H.block<3, 3>(0, o).setIdentity();
  Eigen::Vector3d nu = z - x.segment<3>(o);
  nu(2) = wrapAngle(nu(2));
  return kalmanUpdate<3>(x, P, nu, H, R, gate_chi2);
}

UpdateOutcome updateMarker(Vector6d& x, Matrix6d& P, const Eigen::Vector2d& z, const Eigen::Matrix2d& R,
                           double gate_chi2)
{
  MarkerJacobian H;
  const Eigen::Vector2d h = markerModel(x, &H);
  const Eigen::Vector2d nu = z - h;
  return kalmanUpdate<2>(x, P, nu, H, R, gate_chi2);
}

Geometry geometry(const Vector6d& x)
{
  Geometry g;
  const double dx = x(0) - x(3), dy = x(1) - x(4);
  g.r = std::hypot(dx, dy);
  g.ref_theta = std::atan2(dy, dx);
  g.phi_leader = wrapAngle(x(2) - g.ref_theta);
  g.phi_follower = wrapAngle(x(5) - g.ref_theta);
  g.ref_x = 0.5 * (x(0) + x(3));
  g.ref_y = 0.5 * (x(1) + x(4));
  return g;
}

}  // namespace trolley_ekf
