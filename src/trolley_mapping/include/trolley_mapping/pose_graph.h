#ifndef TROLLEY_MAPPING_POSE_GRAPH_H
#define TROLLEY_MAPPING_POSE_GRAPH_H

/// @file pose_graph.h
/// A 2D pose graph optimized with Ceres (Levenberg-Marquardt, sparse Cholesky). Nodes are key-scan
/// poses in the map frame; an edge i -> j measures z_ij = pose_i^-1 * pose_j with information
/// Omega_ij (3 x 3, order x, y, yaw). The residual of an edge is
///   r_ij = Omega_ij^(1/2) [ R(th_i)^T (t_j - t_i) - t_z ;  wrap(th_j - th_i - th_z) ],
/// squared and summed (Grisetti et al., "A tutorial on graph-based SLAM", 2010). Loop-closure
/// edges go through a Huber loss (quadratic up to loop_loss_scale of the whitened residual, linear
/// beyond: a true closure far from the drifted estimate still pulls, where a Cauchy loss would
/// give up on it), so one
/// wrong closure that got past the matcher's checks bends the map little instead of tearing it.
/// The first node is held fixed (the map frame's gauge).

#include <string>
#include <vector>

#include <Eigen/Core>

#include "trolley_mapping/pose2.h"

namespace trolley_mapping
{

/// Where an edge comes from.
enum class EdgeType
{
  kOdometry,  ///< wheel odometry only (the scan match failed)
  kMatch,     ///< scan-to-submap match of consecutive key scans
  kLoop       ///< loop closure against an older submap
};

/// "odometry", "match", "loop".
const char* toString(EdgeType t);

struct PoseEdge
{
  int from{ 0 };
  int to{ 0 };
  Pose2 measurement;                                           ///< pose of `to` in `from`'s frame
  Eigen::Matrix3d information{ Eigen::Matrix3d::Identity() };  ///< [1/m^2, 1/(m rad), 1/rad^2]
  EdgeType type{ EdgeType::kMatch };
};

struct PoseGraphParams
{
  int max_iterations{ 50 };        ///< Levenberg-Marquardt iterations per optimization [-]
  double loop_loss_scale{ 1.0 };   ///< Huber scale of loop edges on the whitened residual [-]
  bool robust_loop_edges{ true };  ///< false: loop edges are plain least squares (for comparison)

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const;
};

/// Residuals per edge type after an optimization: RMS of the unwhitened translation and heading errors.
struct EdgeResiduals
{
  int count{ 0 };
  double translation_rms{ 0.0 };  ///< [m]
  double yaw_rms{ 0.0 };          ///< [rad]
};

struct OptimizationSummary
{
  bool converged{ false };  ///< Ceres reported a usable solution
  int iterations{ 0 };
  double initial_cost{ 0.0 };  ///< 0.5 sum of squared (robustified) residuals [-]
  double final_cost{ 0.0 };
  std::string message;  ///< Ceres' brief report
  EdgeResiduals odometry, match, loop;
};

class PoseGraph
{
public:
  explicit PoseGraph(const PoseGraphParams& params = PoseGraphParams());

  /// Adds a node with its initial estimate; returns its index.
  int addNode(const Pose2& estimate);
  /// Adds an edge. Throws std::invalid_argument on an unknown node, a non-finite measurement or an
  /// information matrix that is not symmetric positive definite.
  void addEdge(const PoseEdge& edge);

  int size() const { return static_cast<int>(nodes_.size()); }
  const Pose2& node(int i) const { return nodes_[static_cast<std::size_t>(i)]; }
  void setNode(int i, const Pose2& p) { nodes_[static_cast<std::size_t>(i)] = p; }
  const std::vector<Pose2>& nodes() const { return nodes_; }
  const std::vector<PoseEdge>& edges() const { return edges_; }

  /// Optimizes every node but the first; the node estimates are updated in place.
  OptimizationSummary optimize();

  /// Residuals of the current estimates per edge type.
  void residuals(OptimizationSummary& summary) const;

private:
  PoseGraphParams params_;
  std::vector<Pose2> nodes_;
  std::vector<PoseEdge> edges_;
};

}  // namespace trolley_mapping

#endif  // TROLLEY_MAPPING_POSE_GRAPH_H
