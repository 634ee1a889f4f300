/// Scenario tests of the asynchronous EKF on a simulated tandem drive (issue 5): Monte-Carlo NEES,
/// outlier gating, a 0.5 m localization jump and a 2 s marker outage.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>

#include <cmath>
#include <vector>

#include "tandem_sim.h"
#include "trolley_ekf/async_filter.h"

using trolley_ekf::AsyncFilter;
using trolley_ekf::EkfParams;
using trolley_ekf::Outcome;
using trolley_ekf::Robot;
using trolley_ekf::Sensor;
using trolley_ekf::Vector6d;
namespace sim = trolley_ekf::test;

namespace
{
constexpr int kMonteCarloRuns = 50;
constexpr double kZ975 = 1.959964;              ///< standard-normal 97.5% quantile
constexpr double kMinInsideFraction = 0.9;      ///< of the time steps inside the 95% band (expect 0.95)
constexpr double kTrackedPositionError = 0.08;  ///< max over a run after convergence (~4 sigma) [m]
constexpr double kRecoveryTime = 1.0;           ///< after a jump [s]

double positionError(const Vector6d& truth, const Vector6d& est)
{
  return std::max(std::hypot(truth(0) - est(0), truth(1) - est(1)), std::hypot(truth(3) - est(3), truth(4) - est(4)));
}

/// Relative-position covariance of pL - pF (2x2).
Eigen::Matrix2d relativeCovariance(const trolley_ekf::Matrix6d& P)
{
  return P.block<2, 2>(0, 0) + P.block<2, 2>(3, 3) - P.block<2, 2>(0, 3) - P.block<2, 2>(3, 0);
}
}  // namespace

TEST(Scenarios, MonteCarloNeesWithinChiSquareBounds)
{
  sim::SimConfig cfg;
  cfg.duration = 20.0;
  std::vector<double> nees_sum;
  for (int run = 0; run < kMonteCarloRuns; ++run)
  {
    const auto events = sim::simulate(cfg, 1000u + static_cast<unsigned>(run));
    AsyncFilter f;
    std::size_t k = 0;
    for (const auto& e : events)
    {
      sim::feed(f, e);
      if (e.kind != sim::SimEvent::Marker)
        continue;  // evaluate after each marker update (10 Hz)
      const auto est = f.estimate(e.stamp);
      ASSERT_TRUE(est.initialized);
      const Vector6d err = sim::stateError(e.truth, est.x);
      const double nees = err.dot(Eigen::LLT<trolley_ekf::Matrix6d>(est.P).solve(err));
      if (nees_sum.size() <= k)
        nees_sum.push_back(0.0);
      nees_sum[k++] += nees;
    }
  }
  const double dof = 6.0 * kMonteCarloRuns;
  const double lo = sim::chi2Quantile(-kZ975, dof) / kMonteCarloRuns;
  const double hi = sim::chi2Quantile(kZ975, dof) / kMonteCarloRuns;
  int inside = 0;
  double total = 0.0;
  for (double s : nees_sum)
  {
    const double avg = s / kMonteCarloRuns;
    inside += (avg >= lo && avg <= hi) ? 1 : 0;
    total += avg;
  }
  const double fraction = static_cast<double>(inside) / nees_sum.size();
  const double mean = total / nees_sum.size();
  const double dof_all = dof * nees_sum.size();
  const double mean_lo = sim::chi2Quantile(-kZ975, dof_all) / (kMonteCarloRuns * nees_sum.size());
  const double mean_hi = sim::chi2Quantile(kZ975, dof_all) / (kMonteCarloRuns * nees_sum.size());
  RecordProperty("nees_mean", std::to_string(mean));
  RecordProperty("nees_inside_fraction", std::to_string(fraction));
  EXPECT_GE(fraction, kMinInsideFraction) << "band [" << lo << ", " << hi << "], mean " << mean;
  EXPECT_GE(mean, mean_lo * 0.97) << "time-averaged NEES " << mean << " (95% band " << mean_lo << ".." << mean_hi
                                  << ")";
  EXPECT_LE(mean, mean_hi * 1.03) << "time-averaged NEES " << mean << " (95% band " << mean_lo << ".." << mean_hi
                                  << ")";
}

TEST(Scenarios, GateRejectsOutliersAndKeepsTracking)
{
  sim::SimConfig cfg;
  cfg.duration = 30.0;
  cfg.outlier_probability = 0.05;
  cfg.outlier_distance = 1.0;
  const auto events = sim::simulate(cfg, 42u);
  AsyncFilter f;
  int outliers = 0, outliers_rejected = 0, inliers = 0, inliers_rejected = 0;
  double max_err = 0.0;
  for (const auto& e : events)
  {
    const auto r = sim::feed(f, e);
    if (e.kind == sim::SimEvent::Odom)
      continue;
    const bool rejected = r.outcome == Outcome::kRejectedGate;
    if (e.outlier)
    {
      ++outliers;
      outliers_rejected += rejected ? 1 : 0;
    }
    else
    {
      ++inliers;
      inliers_rejected += rejected ? 1 : 0;
    }
    EXPECT_NE(r.outcome, Outcome::kReset) << "isolated outliers must not look like a jump, t = " << e.stamp;
    if (e.stamp > 1.0)
      max_err = std::max(max_err, positionError(e.truth, f.estimate(e.stamp).x));
  }
  ASSERT_GT(outliers, 20);
  EXPECT_EQ(outliers_rejected, outliers);
  EXPECT_LE(inliers_rejected, inliers / 100);
  EXPECT_LT(max_err, kTrackedPositionError * 2.0);
  EXPECT_EQ(f.stats(Sensor::kLeaderPose).rejected_gate + f.stats(Sensor::kFollowerPose).rejected_gate +
                f.stats(Sensor::kMarker).rejected_gate,
            static_cast<std::uint64_t>(outliers_rejected + inliers_rejected));
}

TEST(Scenarios, LocalizationJumpOfHalfAMetreRecovers)
{
  // Both robots' localization is off by 0.5 m until it corrects itself at t = 8 s
  // (a relocalisation); the marker is consistent throughout.
  sim::SimConfig cfg;
  cfg.duration = 16.0;
  cfg.jump = Eigen::Vector2d(0.5, 0.0);
  cfg.jump_to = 8.0;
  const double jump_time = cfg.jump_to;
  const auto events = sim::simulate(cfg, 5u);
  AsyncFilter f;
  auto shifted = [](Vector6d x) {
    x(0) += 0.5;
    x(3) += 0.5;
    return x;
  };
  double max_err_after = 0.0, max_err_before = 0.0, max_sd = 0.0;
  for (const auto& e : events)
  {
    sim::feed(f, e);
    const auto est = f.estimate(e.stamp);
    ASSERT_TRUE(est.x.allFinite() && est.P.allFinite()) << "t = " << e.stamp;
    if (!est.initialized)
      continue;
    max_sd = std::max(max_sd, std::sqrt(est.P.diagonal().maxCoeff()));
    if (e.stamp > 1.0 && e.stamp < jump_time)
      max_err_before = std::max(max_err_before, positionError(shifted(e.truth), est.x));
    if (e.stamp > jump_time + kRecoveryTime)
      max_err_after = std::max(max_err_after, positionError(e.truth, est.x));
  }
  EXPECT_LT(max_err_before, kTrackedPositionError);
  EXPECT_LT(max_err_after, kTrackedPositionError);
  EXPECT_LT(max_sd, 0.5);
  EXPECT_GE(f.resetCount(Robot::kLeader) + f.resetCount(Robot::kFollower), 1);
  EXPECT_NEAR(f.lastReset().distance, 0.5, 0.2);
  EXPECT_GT(f.lastReset().stamp, jump_time);
  EXPECT_LT(f.lastReset().stamp, jump_time + kRecoveryTime);
  EXPECT_TRUE(f.health(events.back().stamp).valid) << f.health(events.back().stamp).status;
}

TEST(Scenarios, JumpOfOneRobotIsResetAndTheContradictingMarkerReported)
{
  // Only the leader's localization is off by 0.5 m until it corrects itself at t = 8 s. Before,
  // the marker contradicts the localization and is gated (reported in the status); the
  // correction is a jump: the leader is reset, the marker agrees again. Nothing diverges.
  sim::SimConfig cfg;
  cfg.duration = 12.0;
  cfg.jump = Eigen::Vector2d(0.5, 0.0);
  cfg.jump_to = 8.0;
  cfg.jump_follower = false;
  const double jump_time = cfg.jump_to;
  const auto events = sim::simulate(cfg, 6u);
  AsyncFilter f;
  double max_err_after = 0.0;
  int gated_reported = 0, gated_after = 0;
  for (const auto& e : events)
  {
    sim::feed(f, e);
    const auto est = f.estimate(e.stamp);
    ASSERT_TRUE(est.x.allFinite() && est.P.allFinite()) << "t = " << e.stamp;
    const auto h = f.health(e.stamp);
    const bool gated = h.status.find("marker gated") != std::string::npos;
    if (e.stamp > 2.0 && e.stamp < jump_time)
      gated_reported += gated ? 1 : 0;
    if (e.stamp > jump_time + kRecoveryTime)
    {
      gated_after += gated ? 1 : 0;
      max_err_after = std::max(max_err_after, positionError(e.truth, est.x));
    }
    if (est.initialized && e.stamp > 1.0)
    {
      EXPECT_TRUE(h.valid) << "t = " << e.stamp << ": " << h.status;  // marker optional by default
    }
  }
  EXPECT_GT(gated_reported, 100);
  EXPECT_EQ(gated_after, 0);
  EXPECT_EQ(f.resetCount(Robot::kLeader), 1);
  EXPECT_EQ(f.resetCount(Robot::kFollower), 0);
  EXPECT_LT(max_err_after, kTrackedPositionError);
}

TEST(Scenarios, SingleRobotJumpContradictedByMarkerIsRejected)
{
  // The follower's localization alone jumps by (0.4, -0.3) m for 2 s (the airport scenario's
  // fault) while the leader's pose and the marker agree with the estimate: the jumped poses are
  // rejected, nothing is reset and the estimate (above all the relative pose) stays on the truth.
  sim::SimConfig cfg;
  cfg.duration = 14.0;
  cfg.jump = Eigen::Vector2d(0.4, -0.3);
  cfg.jump_from = 8.0;
  cfg.jump_to = 10.0;
  cfg.jump_leader = false;
  const auto events = sim::simulate(cfg, 8u);
  AsyncFilter f;
  double max_err = 0.0, max_rel_err = 0.0;
  int reported = 0;
  for (const auto& e : events)
  {
    sim::feed(f, e);
    if (e.stamp < 1.0)
      continue;
    const auto est = f.estimate(e.stamp);
    max_err = std::max(max_err, positionError(e.truth, est.x));
    const Eigen::Vector2d rel_t = e.truth.head<2>() - e.truth.segment<2>(3);
    const Eigen::Vector2d rel_e = est.x.head<2>() - est.x.segment<2>(3);
    max_rel_err = std::max(max_rel_err, (rel_t - rel_e).norm());
    const auto h = f.health(e.stamp);
    EXPECT_TRUE(h.valid) << "t = " << e.stamp << ": " << h.status;
    reported += h.status.find("follower pose gated") != std::string::npos ? 1 : 0;
  }
  EXPECT_EQ(f.resetCount(Robot::kLeader) + f.resetCount(Robot::kFollower), 0);
  EXPECT_LT(max_err, kTrackedPositionError);
  EXPECT_LT(max_rel_err, kTrackedPositionError);
  EXPECT_GT(reported, 50);
  EXPECT_EQ(f.stats(Sensor::kFollowerPose).rejected_gate, 20u);
}

TEST(Scenarios, MarkerLostForTwoSecondsGrowsCovarianceAndStaysBounded)
{
  sim::SimConfig cfg;
  cfg.duration = 16.0;
  cfg.marker_off_from = 8.0;
  cfg.marker_off_to = 10.0;
  const auto events = sim::simulate(cfg, 9u);
  AsyncFilter f;
  double trace_before = 0.0, trace_end_outage = 0.0, trace_after = 0.0, max_err = 0.0, max_rel_err = 0.0;
  double prev_trace = 0.0;
  bool monotone = true;
  for (const auto& e : events)
  {
    sim::feed(f, e);
    const auto est = f.estimate(e.stamp);
    const double tr = relativeCovariance(est.P).trace();
    if (e.stamp > 7.5 && e.stamp < 8.0)
      trace_before = std::max(trace_before, tr);
    if (e.stamp >= 8.0 && e.stamp < 10.0)
    {
      // Pose updates shrink it now and then, but over a pose period it grows: compare at 0.5 s.
      if (e.kind == sim::SimEvent::Odom && e.robot == Robot::kLeader && std::fmod(e.stamp - 8.0 + 1e-9, 0.5) < 0.01)
      {
        if (tr + 1e-12 < prev_trace)
          monotone = false;
        prev_trace = tr;
      }
      trace_end_outage = tr;
      max_err = std::max(max_err, positionError(e.truth, est.x));
      const Eigen::Vector2d rel_t = e.truth.head<2>() - e.truth.segment<2>(3);
      const Eigen::Vector2d rel_e = est.x.head<2>() - est.x.segment<2>(3);
      max_rel_err = std::max(max_rel_err, (rel_t - rel_e).norm());
      const auto h = f.health(e.stamp);
      EXPECT_TRUE(h.valid) << h.status;  // the marker is optional
      if (e.stamp > 8.6)
      {
        EXPECT_NE(h.status.find("marker stale"), std::string::npos) << h.status;
      }
    }
    if (e.stamp > 11.0 && e.stamp < 11.5)
      trace_after = std::max(trace_after, tr);
  }
  EXPECT_GT(trace_end_outage, 3.0 * trace_before) << "relative covariance did not grow";
  EXPECT_TRUE(monotone);
  EXPECT_LT(trace_after, 0.5 * trace_end_outage) << "did not shrink again with the marker back";
  EXPECT_LT(max_err, 0.15);
  EXPECT_LT(max_rel_err, 0.15);
}
