#ifndef TROLLEY_EKF_TEST_TANDEM_SIM_H
#define TROLLEY_EKF_TEST_TANDEM_SIM_H

/// @file tandem_sim.h
/// A simulated tandem drive for the EKF tests and benchmark: the leader drives a slalom, the
/// follower pursues the point l behind it; the truth evolves with exactly the filter's process
/// model and noise, and the sensors add noise drawn from their reported covariances.

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "trolley_common/assembly.h"
#include "trolley_ekf/tandem_model.h"

namespace trolley_ekf
{
namespace test
{

/// One sensor event as the filter receives it.
struct SimEvent
{
  enum Kind
  {
    Odom,
    Pose,
    Marker
  };
  Kind kind{ Odom };
  double stamp{ 0.0 };  ///< [s]
  Robot robot{ Robot::kLeader };
  Eigen::Vector3d z{ Eigen::Vector3d::Zero() };  ///< odom (v, w, 0); pose (x, y, yaw); marker (x, y, 0)
  Eigen::Matrix3d R{ Eigen::Matrix3d::Zero() };  ///< covariance (marker: top-left 2x2)
  bool outlier{ false };                         ///< injected outlier
  Vector6d truth{ Vector6d::Zero() };            ///< true state at `stamp`
};

struct SimConfig
{
  double duration{ 20.0 };        ///< [s]
  double dt{ 0.02 };              ///< odometry period [s]
  double l{ 1.5929 };             ///< stack length [m]
  double pose_sigma_xy{ 0.05 };   ///< [m]
  double pose_sigma_yaw{ 0.03 };  ///< [rad]
  double marker_sigma{ 0.01 };    ///< [m]
  double outlier_probability{ 0.0 };
  double outlier_distance{ 1.0 };  ///< pose outlier offset [m] (marker: 0.3 of it)
  double marker_off_from{ 1e9 };   ///< marker not published in [from, to) [s]
  double marker_off_to{ 1e9 };
  Eigen::Vector2d jump{ 0.0, 0.0 };  ///< localization error in [jump_from, jump_to) [m]; 0 outside
  double jump_from{ 0.0 };           ///< [s]
  double jump_to{ -1.0 };            ///< [s]
  bool jump_leader{ true };          ///< the leader's localization has the error
  bool jump_follower{ true };        ///< the follower's localization has the error
  ProcessNoise noise;                ///< truth process noise (same model as the filter)
};

inline Eigen::Vector3d sampleGaussian(const Eigen::Matrix3d& cov, std::mt19937& rng)
{
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Matrix3d L = Eigen::LLT<Eigen::Matrix3d>(cov).matrixL();
  return L * Eigen::Vector3d(n(rng), n(rng), n(rng));
}

/// Generates the time-ordered sensor events of one run.
inline std::vector<SimEvent> simulate(const SimConfig& cfg, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> n01(0.0, 1.0);
  Vector6d x;
  x << cfg.l, 0.0, 0.0, 0.0, 0.0, 0.0;
  std::vector<SimEvent> events;
  const int steps = static_cast<int>(std::lround(cfg.duration / cfg.dt));
  const Eigen::Matrix3d Rp = Eigen::Vector3d(cfg.pose_sigma_xy * cfg.pose_sigma_xy,
                                             cfg.pose_sigma_xy * cfg.pose_sigma_xy,
                                             cfg.pose_sigma_yaw * cfg.pose_sigma_yaw)
                                 .asDiagonal();
  Eigen::Matrix3d Rm = Eigen::Matrix3d::Zero();
  Rm(0, 0) = Rm(1, 1) = cfg.marker_sigma * cfg.marker_sigma;
  Rm(2, 2) = 1.0;  // unused third axis, keeps the sampler positive definite
  for (int k = 0; k <= steps; ++k)
  {
    const double t = k * cfg.dt;
    // Controls: leader slalom, follower pursuit of the point l behind the leader.
    const double vL = 0.5, wL = 0.35 * std::sin(0.4 * t);
    const double dx = x(0) - x(3), dy = x(1) - x(4);
    const double bearing = std::atan2(dy, dx), r = std::hypot(dx, dy);
    const double vF = std::clamp(vL * std::cos(x(2) - bearing) + 1.5 * (r - cfg.l), -0.8, 0.8);
    const double wF = std::clamp(2.0 * wrapAngle(bearing - x(5)), -1.0, 1.0);
    const Eigen::Vector4d u(vL, wL, vF, wF);

    // Sensors at t (odometry 50 Hz; poses and marker 10 Hz with phase offsets).
    for (int i = 0; i < 2; ++i)
    {
      SimEvent e;
      e.kind = SimEvent::Odom;
      e.stamp = t;
      e.robot = i == 0 ? Robot::kLeader : Robot::kFollower;
      e.z = Eigen::Vector3d(u(2 * i), u(2 * i + 1), 0.0);
      e.truth = x;
      events.push_back(e);
    }
    const int phase = k % 5;
    const bool jumped = t >= cfg.jump_from && t < cfg.jump_to;
    if (phase == 0 || phase == 2)
    {
      const int i = phase == 0 ? 0 : 1;
      SimEvent e;
      e.kind = SimEvent::Pose;
      e.stamp = t;
      e.robot = i == 0 ? Robot::kLeader : Robot::kFollower;
      e.R = Rp;
      e.z = x.segment<3>(3 * i) + sampleGaussian(Rp, rng);
      if (jumped && (i == 0 ? cfg.jump_leader : cfg.jump_follower))
        e.z.head<2>() += cfg.jump;
      if (uni(rng) < cfg.outlier_probability)
      {
        const double a = 2.0 * M_PI * uni(rng);
        e.z(0) += cfg.outlier_distance * std::cos(a);
        e.z(1) += cfg.outlier_distance * std::sin(a);
        e.outlier = true;
      }
      e.z(2) = wrapAngle(e.z(2));
      e.truth = x;
      events.push_back(e);
    }
    if (phase == 3 && !(t >= cfg.marker_off_from && t < cfg.marker_off_to))
    {
      SimEvent e;
      e.kind = SimEvent::Marker;
      e.stamp = t;
      e.R = Rm;
      e.z.head<2>() = markerModel(x, nullptr) + sampleGaussian(Rm, rng).head<2>();
      e.z(2) = 0.0;
      if (uni(rng) < cfg.outlier_probability)
      {
        e.z(0) += 0.3 * cfg.outlier_distance;
        e.outlier = true;
      }
      e.truth = x;
      events.push_back(e);
    }

    // Truth: the filter's process model plus its own process noise.
    for (int i = 0; i < 2; ++i)
    {
      Eigen::Vector3d next;
      Eigen::Matrix3d F, Q;
      predictRobot(x.segment<3>(3 * i), u(2 * i), u(2 * i + 1), cfg.dt, true, cfg.noise, next, F, Q);
      next += sampleGaussian(Q, rng);
      next(2) = wrapAngle(next(2));
      x.segment<3>(3 * i) = next;
    }
  }
  return events;
}

/// Hands one event to the filter.
template <class Filter>
auto feed(Filter& f, const SimEvent& e)
{
  switch (e.kind)
  {
    case SimEvent::Odom:
      return f.addOdometry(e.stamp, e.robot, e.z(0), e.z(1));
    case SimEvent::Pose:
      return f.addPose(e.stamp, e.robot, e.z, e.R);
    case SimEvent::Marker:
    default:
      return f.addMarker(e.stamp, e.z.head<2>(), e.R.topLeftCorner<2, 2>());
  }
}

/// Estimation error truth - estimate with wrapped angles.
inline Vector6d stateError(const Vector6d& truth, const Vector6d& est)
{
  Vector6d e = truth - est;
  e(2) = wrapAngle(e(2));
  e(5) = wrapAngle(e(5));
  return e;
}

/// Wilson-Hilferty approximation of the chi-square quantile with k dof at standard-normal z.
inline double chi2Quantile(double z, double k)
{
  const double a = 2.0 / (9.0 * k);
  return k * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

}  // namespace test
}  // namespace trolley_ekf

#endif  // TROLLEY_EKF_TEST_TANDEM_SIM_H
