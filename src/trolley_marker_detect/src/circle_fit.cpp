// The radial (Huber-weighted) circle fit of MarkerDetector: Eigen only, no PCL, so that this
// translation unit stays light (the clustering and cropping live in marker_detector.cpp).
#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <vector>

#include "trolley_marker_detect/marker_detector.h"

namespace trolley_marker_detect
{
bool MarkerDetector::fitCircle(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& sensor, bool free_radius,
                               CircleFit& fit) const
{
  const std::size_t n = pts.size();
  if (n < 3)
    return false;
  const double k = params_.huber_k * params_.range_noise;
  // Measured rays: unit direction and range of each point from the sensor.
  std::vector<Eigen::Vector2d> u(n);
  std::vector<double> rho(n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const Eigen::Vector2d d = pts[i] - sensor;
    rho[i] = d.norm();
    if (rho[i] < 1e-6)
      return false;
    u[i] = d / rho[i];
  }
  Eigen::Vector2d c = fit.centre;
  double R = fit.radius;
  const int m = free_radius ? 3 : 2;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  double wsse = 0.0, wsum = 0.0, sse = 0.0;
  bool converged = false;
  // Residual of point i and its Jacobian row w.r.t. (cx, cy, R).
  auto residual = [&](std::size_t i, Eigen::Vector3d& J) {
    const Eigen::Vector2d d = c - sensor;
    const double a = u[i].dot(d);
    const double b2 = d.squaredNorm() - a * a;
    const double h_min = 0.3 * R;
    const double h2 = R * R - b2;
    if (h2 > h_min * h_min)
    {
      const double h = std::sqrt(h2);
      J.head<2>() = -(u[i] + (d - a * u[i]) / h);  // d(rho_i - rho_hat)/dc
      J(2) = R / h;                                // d(rho_i - rho_hat)/dR
      return rho[i] - (a - h);
    }
    // Grazing ray, or a ray that misses the current circle: the range model is ill-conditioned
    // there; use the geometric distance |p_i - c| - R, which pulls the circle onto the point.
    const Eigen::Vector2d e = pts[i] - c;
    const double en = std::max(e.norm(), 1e-9);
    J.head<2>() = -e / en;
    J(2) = -1.0;
    return en - R;
  };
  // Huber cost of a hypothesis (the objective the Gauss-Newton steps decrease).
  auto cost = [&](const Eigen::Vector2d& cc, double rr) {
    const Eigen::Vector2d c_keep = c;
    const double r_keep = R;
    c = cc;
    R = rr;
    double f = 0.0;
    for (std::size_t i = 0; i < n; ++i)
    {
      Eigen::Vector3d J;
      const double r = std::fabs(residual(i, J));
      f += r <= k ? 0.5 * r * r : k * (r - 0.5 * k);
    }
    c = c_keep;
    R = r_keep;
    return f;
  };
  double f = cost(c, R);
  for (int it = 0; it < params_.max_iterations && !converged; ++it)
  {
    A.setZero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i)
    {
      Eigen::Vector3d J;
      const double r = residual(i, J);
      const double w = std::fabs(r) <= k ? 1.0 : k / std::fabs(r);  // Huber (IRLS)
      A.noalias() += w * J * J.transpose();
      g.noalias() += w * J * r;
    }
    Eigen::Vector3d step = Eigen::Vector3d::Zero();
    if (free_radius)
    {
      if (std::fabs(A.determinant()) < 1e-24)
        return false;
      step = -(A.inverse() * g);
    }
    else
    {
      const Eigen::Matrix2d A2 = A.topLeftCorner<2, 2>();
      if (std::fabs(A2.determinant()) < 1e-18)
        return false;
      step.head<2>() = -(A2.inverse() * g.head<2>());
    }
    if (!step.allFinite())
      return false;
    // Trust region: a poor initial guess must not jump to the far side of the sensor.
    const double max_step = 0.5 * params_.marker_radius;
    if (step.norm() > max_step)
      step *= max_step / step.norm();
    // Backtracking: accept the longest halved step that lowers the cost.
    bool improved = false;
    for (int half = 0; half < 12 && !improved; ++half, step *= 0.5)
    {
      const Eigen::Vector2d c_new = c + step.head<2>();
      const double r_new = std::max(1e-3, R + step(2));
      const double f_new = cost(c_new, r_new);
      if (f_new <= f)
      {
        improved = true;
        converged = step.norm() < 1e-5 || f - f_new <= 1e-12 * std::max(f, 1e-12);
        c = c_new;
        R = r_new;
        f = f_new;
      }
    }
    fit.iterations = it + 1;
    if (!improved)
      converged = true;  // no descent left along the Gauss-Newton direction: a minimum to 1e-5 m
  }
  if (!converged || !c.allFinite() || !std::isfinite(R))
    return false;

  // Statistics at the solution.
  A.setZero();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i)
  {
    Eigen::Vector3d J;
    const double r = residual(i, J);
    const double w = std::fabs(r) <= k ? 1.0 : k / std::fabs(r);
    A.noalias() += w * J * J.transpose();
    sse += r * r;
    wsse += w * r * r;
    wsum += w;
    mean += pts[i];
  }
  mean /= static_cast<double>(n);
  if ((c - sensor).norm() <= (mean - sensor).norm())
    return false;  // the centre must lie behind the surface the sensor sees
  const double dof = std::max(1.0, static_cast<double>(n) - m);
  const double s2 = std::max(wsse / std::max(wsum, 1.0) * static_cast<double>(n) / dof, 1e-12);
  Eigen::Matrix2d cov;
  fit.radius_std = 0.0;
  if (free_radius)
  {
    const Eigen::Matrix3d full = s2 * A.inverse();
    cov = full.topLeftCorner<2, 2>();
    fit.radius_std = std::sqrt(std::max(0.0, full(2, 2)));
  }
  else
    cov = s2 * A.topLeftCorner<2, 2>().inverse();
  const double floor2 = params_.min_position_std * params_.min_position_std;
  cov(0, 0) += floor2;
  cov(1, 1) += floor2;
  fit.covariance = 0.5 * (cov + cov.transpose());
  fit.centre = c;
  fit.radius = R;
  fit.residual_rms = std::sqrt(sse / static_cast<double>(n));
  return fit.covariance.allFinite();
}

}  // namespace trolley_marker_detect
