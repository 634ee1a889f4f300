#include "trolley_mapping/pose_graph.h"

#include <array>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <ceres/ceres.h>

namespace trolley_mapping
{
namespace
{
template <typename T>
T wrap(const T& a)
{
  using std::atan2;
  using std::cos;
  using std::sin;
  return atan2(sin(a), cos(a));
}

/// The edge residual of the file comment, for Ceres' automatic differentiation.
struct EdgeCost
{
  EdgeCost(const Pose2& z, const Eigen::Matrix3d& sqrt_info) : z_(z), sqrt_info_(sqrt_info) {}

  template <typename T>
  bool operator()(const T* const a, const T* const b, T* residual) const
  {
    using std::cos;
    using std::sin;
    const T dx = b[0] - a[0], dy = b[1] - a[1];
    const T c = cos(a[2]), s = sin(a[2]);
    const T e[3] = { c * dx + s * dy - T(z_.x), -s * dx + c * dy - T(z_.y), wrap(b[2] - a[2] - T(z_.yaw)) };
    for (int r = 0; r < 3; ++r)
      residual[r] = T(sqrt_info_(r, 0)) * e[0] + T(sqrt_info_(r, 1)) * e[1] + T(sqrt_info_(r, 2)) * e[2];
    return true;
  }

  Pose2 z_;
  Eigen::Matrix3d sqrt_info_;
};
}  // namespace

const char* toString(EdgeType t)
{
  switch (t)
  {
    case EdgeType::kOdometry:
      return "odometry";
    case EdgeType::kMatch:
      return "match";
    case EdgeType::kLoop:
      return "loop";
  }
  return "?";
}

void PoseGraphParams::validate() const
{
  if (max_iterations < 1)
    throw std::invalid_argument("mapping parameter 'graph/max_iterations' must be >= 1, got " +
                                std::to_string(max_iterations));
  if (!std::isfinite(loop_loss_scale) || loop_loss_scale <= 0.0)
    throw std::invalid_argument("mapping parameter 'graph/loop_loss_scale' must be > 0, got " +
                                std::to_string(loop_loss_scale));
}

PoseGraph::PoseGraph(const PoseGraphParams& params) : params_(params)
{
  params_.validate();
}

int PoseGraph::addNode(const Pose2& estimate)
{
  if (!estimate.finite())
    throw std::invalid_argument("pose graph: node estimate is not finite");
  nodes_.push_back(estimate);
  return size() - 1;
}

void PoseGraph::addEdge(const PoseEdge& edge)
{
  if (edge.from < 0 || edge.to < 0 || edge.from >= size() || edge.to >= size() || edge.from == edge.to)
    throw std::invalid_argument("pose graph: edge " + std::to_string(edge.from) + " -> " + std::to_string(edge.to) +
                                " between unknown or equal nodes (" + std::to_string(size()) + " nodes)");
  if (!edge.measurement.finite() || !edge.information.allFinite())
    throw std::invalid_argument("pose graph: edge measurement or information is not finite");
  const Eigen::Matrix3d sym = 0.5 * (edge.information + edge.information.transpose());
  if ((sym - edge.information).norm() > 1e-6 * (1.0 + edge.information.norm()) || sym.llt().info() != Eigen::Success)
    throw std::invalid_argument("pose graph: edge information is not symmetric positive definite");
  edges_.push_back(edge);
}

OptimizationSummary PoseGraph::optimize()
{
  OptimizationSummary out;
  if (nodes_.size() < 2 || edges_.empty())
  {
    out.converged = true;
    out.message = "nothing to optimize";
    residuals(out);
    return out;
  }
  std::vector<std::array<double, 3>> x(nodes_.size());
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    x[i] = { nodes_[i].x, nodes_[i].y, nodes_[i].yaw };
  ceres::Problem problem;
  for (const PoseEdge& e : edges_)
  {
    const Eigen::Matrix3d sqrt_info = Eigen::LLT<Eigen::Matrix3d>(e.information).matrixU();
    auto* cost = new ceres::AutoDiffCostFunction<EdgeCost, 3, 3, 3>(new EdgeCost(e.measurement, sqrt_info));
    ceres::LossFunction* loss = e.type == EdgeType::kLoop && params_.robust_loop_edges
                                    ? new ceres::HuberLoss(params_.loop_loss_scale)
                                    : nullptr;
    problem.AddResidualBlock(cost, loss, x[static_cast<std::size_t>(e.from)].data(),
                             x[static_cast<std::size_t>(e.to)].data());
  }
  problem.SetParameterBlockConstant(x[0].data());
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = params_.max_iterations;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  out.converged = summary.IsSolutionUsable();
  out.iterations = static_cast<int>(summary.iterations.size());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.message = summary.BriefReport();
  if (out.converged)
    for (std::size_t i = 0; i < nodes_.size(); ++i)
      nodes_[i] = { x[i][0], x[i][1], trolley::wrapAngle(x[i][2]) };
  residuals(out);
  return out;
}

void PoseGraph::residuals(OptimizationSummary& s) const
{
  s.odometry = s.match = s.loop = EdgeResiduals();
  double t2[3] = { 0, 0, 0 }, y2[3] = { 0, 0, 0 };
  for (const PoseEdge& e : edges_)
  {
    const Pose2 err = between(e.measurement, between(node(e.from), node(e.to)));
    const int k = static_cast<int>(e.type);
    EdgeResiduals& r = k == 0 ? s.odometry : (k == 1 ? s.match : s.loop);
    ++r.count;
    t2[k] += err.x * err.x + err.y * err.y;
    y2[k] += err.yaw * err.yaw;
  }
  EdgeResiduals* all[3] = { &s.odometry, &s.match, &s.loop };
  for (int k = 0; k < 3; ++k)
    if (all[k]->count > 0)
    {
      all[k]->translation_rms = std::sqrt(t2[k] / all[k]->count);
      all[k]->yaw_rms = std::sqrt(y2[k] / all[k]->count);
    }
}

}  // namespace trolley_mapping
