// The Ceres pose graph: a loop with drifting odometry is closed, a wrong loop edge is discounted
// by the robust loss, bad edges are refused.
#include <gtest/gtest.h>

#include <iostream>
#include <random>

#include "synthetic_world.h"
#include "trolley_mapping/pose_graph.h"

using namespace trolley_mapping;

namespace
{
Eigen::Matrix3d info(double sxy, double syaw)
{
  return Eigen::Vector3d(1 / (sxy * sxy), 1 / (sxy * sxy), 1 / (syaw * syaw)).asDiagonal();
}
double maxError(const PoseGraph& g, const std::vector<Pose2>& truth)
{
  double e = 0.0;
  for (int i = 0; i < g.size(); ++i)
    e = std::max(e, distance(g.node(i), truth[static_cast<std::size_t>(i)]));
  return e;
}
}  // namespace

TEST(PoseGraph, LoopClosureRemovesTheDrift)
{
  std::mt19937 rng(6);
  const std::vector<Pose2> truth = test::loopRoute(0.0, 0.0, 10.0, 6.0, 0.25);
  const std::vector<Pose2> odom = test::driftingOdometry(truth, 0.02, 0.01, 0.002, rng);
  PoseGraph g;
  for (const Pose2& p : odom)
    g.addNode(p);
  for (int i = 1; i < g.size(); ++i)
    g.addEdge({ i - 1, i, between(odom[i - 1], odom[i]), info(0.01, 0.005), EdgeType::kMatch });
  const double before = maxError(g, truth);
  EXPECT_GT(before, 0.3) << "the drift to correct";
  // The end is back at the start: the loop edge measures the true relative pose.
  const int last = g.size() - 1;
  g.addEdge({ 0, last, between(truth[0], truth.back()), info(0.01, 0.005), EdgeType::kLoop });
  g.addEdge({ 2, last - 2, between(truth[2], truth[static_cast<std::size_t>(last - 2)]), info(0.01, 0.005),
              EdgeType::kLoop });
  const OptimizationSummary s = g.optimize();
  ASSERT_TRUE(s.converged) << s.message;
  EXPECT_LT(s.final_cost, s.initial_cost);
  EXPECT_LT(maxError(g, truth), 0.35 * before);
  EXPECT_LT(distance(g.node(last), truth.back()), 0.03);
  EXPECT_EQ(s.loop.count, 2);
  EXPECT_EQ(s.match.count, last);
}

TEST(PoseGraph, RobustLossLimitsAWrongLoopEdge)
{
  const std::vector<Pose2> truth = test::loopRoute(0.0, 0.0, 10.0, 6.0, 0.25);
  double error[2];
  for (int robust = 0; robust < 2; ++robust)
  {
    PoseGraphParams p;
    p.robust_loop_edges = robust == 1;
    PoseGraph g(p);
    for (const Pose2& q : truth)
      g.addNode(q);
    for (int i = 1; i < g.size(); ++i)
      g.addEdge({ i - 1, i, between(truth[i - 1], truth[i]), info(0.01, 0.005), EdgeType::kMatch });
    const int last = g.size() - 1;
    g.addEdge({ 0, last, between(truth[0], truth.back()), info(0.01, 0.005), EdgeType::kLoop });
    // A closure 2 m off (a wrong match that got through).
    g.addEdge({ 10, 40, between(truth[10], truth[40]) * Pose2{ 2.0, 0.0, 0.0 }, info(0.03, 0.01), EdgeType::kLoop });
    ASSERT_TRUE(g.optimize().converged);
    error[robust] = maxError(g, truth);
  }
  EXPECT_LT(error[1], 0.5 * error[0]) << "Huber " << error[1] << " m, least squares " << error[0] << " m";
}

TEST(PoseGraph, RefusesBadEdges)
{
  PoseGraph g;
  g.addNode({});
  g.addNode({ 1.0, 0.0, 0.0 });
  EXPECT_THROW(g.addEdge({ 0, 5, Pose2(), info(0.1, 0.1), EdgeType::kMatch }), std::invalid_argument);
  EXPECT_THROW(g.addEdge({ 0, 1, Pose2{ NAN, 0, 0 }, info(0.1, 0.1), EdgeType::kMatch }), std::invalid_argument);
  Eigen::Matrix3d bad = Eigen::Matrix3d::Zero();
  EXPECT_THROW(g.addEdge({ 0, 1, Pose2(), bad, EdgeType::kMatch }), std::invalid_argument);
  EXPECT_THROW(g.addNode({ 0.0, INFINITY, 0.0 }), std::invalid_argument);
  PoseGraphParams p;
  p.max_iterations = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}
