#include "trolley_localization/scan_matcher.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <stdexcept>
#include <string>

namespace trolley
{
namespace localization
{

const char* toString(MatchStatus s)
{
  switch (s)
  {
    case MatchStatus::kConverged:
      return "converged";
    case MatchStatus::kMaxIterations:
      return "max iterations";
    case MatchStatus::kTooFewPoints:
      return "too few points";
    case MatchStatus::kInvalidInput:
      return "invalid input";
  }
  return "?";
}

void ScanMatcherParams::validate() const
{
  auto positive = [](const char* key, double v) {
    if (!std::isfinite(v) || v <= 0.0)
      throw std::invalid_argument(std::string("scan matcher parameter '") + key + "' must be > 0, got " +
                                  std::to_string(v));
  };
  positive("loss_scale", loss_scale);
  positive("min_step_translation", min_step_translation);
  positive("min_step_rotation", min_step_rotation);
  positive("inlier_distance", inlier_distance);
  if (max_iterations < 1)
    throw std::invalid_argument("scan matcher parameter 'max_iterations' must be >= 1, got " +
                                std::to_string(max_iterations));
  if (min_points < 3)
    throw std::invalid_argument("scan matcher parameter 'min_points' must be >= 3, got " + std::to_string(min_points));
  if (!std::isfinite(covariance_floor_xy) || covariance_floor_xy < 0.0)
    throw std::invalid_argument("scan matcher parameter 'covariance_floor_xy' must be >= 0");
  if (!std::isfinite(covariance_floor_yaw) || covariance_floor_yaw < 0.0)
    throw std::invalid_argument("scan matcher parameter 'covariance_floor_yaw' must be >= 0");
}

ScanMatcher::ScanMatcher(const ScanMatcherParams& params) : params_(params)
{
  params_.validate();
}

void ScanMatcher::robust(double r, double& rho, double& w) const
{
  const double c = params_.loss_scale;
  if (params_.loss == RobustLoss::kHuber)
  {
    const double a = std::fabs(r);
    if (a <= c)
    {
      rho = 0.5 * r * r;
      w = 1.0;
    }
    else
    {
      rho = c * a - 0.5 * c * c;
      w = c / a;
    }
  }
  else
  {
    const double u = (r / c) * (r / c);
    rho = 0.5 * c * c * std::log1p(u);
    w = 1.0 / (1.0 + u);
  }
}

namespace
{
/// Normal equations and cost of the data term at a pose.
struct Linearisation
{
  Eigen::Matrix3d H{ Eigen::Matrix3d::Zero() };
  Eigen::Vector3d g{ Eigen::Vector3d::Zero() };
  double cost{ 0.0 };
  double wrr{ 0.0 };   ///< sum w r^2
  double wsum{ 0.0 };  ///< sum w over points with a gradient
  int active{ 0 };     ///< points inside the field's range
};

Eigen::Vector3d poseDelta(const Pose2& a, const Pose2& b)
{
  return { a.x - b.x, a.y - b.y, wrapAngle(a.yaw - b.yaw) };
}
}  // namespace

double ScanMatcher::evaluate(const DistanceField& field, const Scan2D& scan, const Pose2& pose, MatchResult& out) const
{
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double inv2c2 = 1.0 / (2.0 * params_.loss_scale * params_.loss_scale);
  double cost = 0.0, score = 0.0;
  int n = 0, inliers = 0;
  for (std::size_t i = 0; i < scan.size(); ++i)
  {
    if (!scan.valid[i])
      continue;
    const double px = scan.points[i].x, py = scan.points[i].y;
    const double r = field.signedDistance(pose.x + c * px - s * py, pose.y + s * px + c * py);
    double rho, w;
    robust(r, rho, w);
    cost += rho;
    score += std::exp(-r * r * inv2c2);
    inliers += std::fabs(r) < params_.inlier_distance ? 1 : 0;
    ++n;
  }
  out.points = n;
  out.score = n > 0 ? score / n : 0.0;
  out.inlier_ratio = n > 0 ? static_cast<double>(inliers) / n : 0.0;
  return cost;
}

MatchResult ScanMatcher::match(const DistanceField& field, const Scan2D& scan, const Pose2& initial,
                               const Eigen::Matrix3d* prior_information) const
{
  MatchResult res;
  res.pose = initial;
  if (field.empty() || !initial.finite() || (prior_information && !prior_information->allFinite()) ||
      scan.valid.size() != scan.points.size())
  {
    res.status = MatchStatus::kInvalidInput;
    return res;
  }
  const Eigen::Matrix3d L0 = prior_information ? *prior_information : Eigen::Matrix3d::Zero();
  const double maxd = field.maxDistance();

  auto linearise = [&](const Pose2& T, bool with_jacobian) {
    Linearisation lin;
    const double c = std::cos(T.yaw), s = std::sin(T.yaw);
    for (std::size_t i = 0; i < scan.size(); ++i)
    {
      if (!scan.valid[i])
        continue;
      const double px = scan.points[i].x, py = scan.points[i].y;
      const double dx = c * px - s * py, dy = s * px + c * py;
      double gx, gy;
      const double r = field.signedDistance(T.x + dx, T.y + dy, gx, gy);
      double rho, w;
      robust(r, rho, w);
      lin.cost += rho;
      if (std::fabs(r) >= maxd)
        continue;  // clamped: no information
      ++lin.active;
      lin.wrr += w * r * r;
      lin.wsum += w;
      if (!with_jacobian)
        continue;
      const Eigen::Vector3d J(gx, gy, -gx * dy + gy * dx);
      lin.H.noalias() += w * J * J.transpose();
      lin.g.noalias() += (w * r) * J;
    }
    const Eigen::Vector3d e = poseDelta(T, initial);
    lin.cost += 0.5 * e.dot(L0 * e);
    return lin;
  };

  Pose2 T = initial;
  Linearisation lin = linearise(T, true);
  if (lin.active < params_.min_points || static_cast<int>(scan.validCount()) < params_.min_points)
  {
    res.status = MatchStatus::kTooFewPoints;
    evaluate(field, scan, T, res);
    return res;
  }
  double lambda = 1e-3;
  res.status = MatchStatus::kMaxIterations;
  int it = 0;
  while (it < params_.max_iterations)
  {
    ++it;
    const Eigen::Vector3d e = poseDelta(T, initial);
    Eigen::Matrix3d A = lin.H + L0;
    A.diagonal() += lambda * (lin.H.diagonal().array() + 1e-9).matrix();
    const Eigen::Vector3d b = -(lin.g + L0 * e);
    const Eigen::Vector3d delta = A.ldlt().solve(b);
    if (!delta.allFinite())
      break;
    const Pose2 Tn{ T.x + delta.x(), T.y + delta.y(), wrapAngle(T.yaw + delta.z()) };
    const Linearisation ln = linearise(Tn, false);
    const bool small = std::hypot(delta.x(), delta.y()) < params_.min_step_translation &&
                       std::fabs(delta.z()) < params_.min_step_rotation;
    if (ln.cost <= lin.cost)
    {
      T = Tn;
      lambda = std::max(lambda / 3.0, 1e-7);
      lin = linearise(T, true);
      if (small)
      {
        res.status = MatchStatus::kConverged;
        break;
      }
    }
    else
    {
      lambda *= 4.0;
      if (small || lambda > 1e6)
      {  // no descent possible even with tiny steps: at a minimum
        res.status = MatchStatus::kConverged;
        break;
      }
    }
  }
  res.iterations = it;
  res.pose = T;
  res.hessian = lin.H;
  evaluate(field, scan, T, res);
  const double dof = std::max(1.0, lin.wsum - 3.0);
  const double sigma2 = std::max(lin.wrr / dof, 1e-8);
  res.residual_sigma = std::sqrt(sigma2);
  Eigen::Matrix3d info = lin.H / sigma2 + L0;
  info.diagonal().array() += 1e-9;
  Eigen::Matrix3d cov = info.inverse();
  if (!cov.allFinite())
    cov = Eigen::Matrix3d::Identity() * 1e3;
  cov(0, 0) += params_.covariance_floor_xy * params_.covariance_floor_xy;
  cov(1, 1) += params_.covariance_floor_xy * params_.covariance_floor_xy;
  cov(2, 2) += params_.covariance_floor_yaw * params_.covariance_floor_yaw;
  res.covariance = 0.5 * (cov + cov.transpose());
  return res;
}

}  // namespace localization
}  // namespace trolley
