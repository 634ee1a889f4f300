// Intermediate loop closures: a U-shaped drive round a row of check-in islands never comes back
// to a place it has been (no revisit closure), but it sees the far side of the islands through
// their gaps; matching key scans against the submaps of the outbound leg straightens the drifting
// return leg long before any loop would end.
#include <gtest/gtest.h>

#include <random>

#include "synthetic_world.h"
#include "trolley_mapping/correlative_matcher.h"
#include "trolley_mapping/mapper.h"

using namespace trolley_mapping;

namespace
{
/// A 34 x 16 m hall with four islands (2 x 6 m, 5 m gaps) between its two aisles, and a few
/// asymmetric objects on the walls.
test::SyntheticWorld islandHall()
{
  test::SyntheticWorld w;
  w.box(0.0, 0.0, 34.0, 16.0);
  for (double x : { 5.0, 12.0, 19.0, 26.0 })
    w.box(x, 5.0, x + 2.0, 11.0);
  w.box(9.0, 0.0, 9.6, 0.7);
  w.box(23.0, 15.2, 24.2, 16.0);
  w.box(32.8, 7.0, 34.0, 7.8);
  w.box(0.0, 9.0, 0.8, 10.5);
  w.box(16.0, 3.6, 16.4, 4.0);
  return w;
}

/// East along y 2.5, north at x 31, west along y 13.5: 69 m, the end 11 m from the start.
std::vector<Pose2> uRoute(double step)
{
  std::vector<Pose2> out;
  const Eigen::Vector2d c[4] = { { 2.0, 2.5 }, { 31.0, 2.5 }, { 31.0, 13.5 }, { 2.0, 13.5 } };
  for (int k = 0; k < 3; ++k)
  {
    const Eigen::Vector2d d = c[k + 1] - c[k];
    const int n = static_cast<int>(std::ceil(d.norm() / step));
    for (int i = 0; i < n; ++i)
    {
      const Eigen::Vector2d p = c[k] + d * (static_cast<double>(i) / n);
      out.push_back({ p.x(), p.y(), std::atan2(d.y(), d.x()) });
    }
  }
  out.push_back({ c[3].x(), c[3].y(), M_PI });
  return out;
}

struct DriveResult
{
  MapperStats stats;
  double max_error{ 0.0 };       ///< key-scan poses vs truth [m]
  double odom_max_error{ 0.0 };  ///< the odometry alone [m]
};

/// The drive with a front end that never matches (odometry edges only: the drift is the odometry's).
DriveResult drive(double near_radius)
{
  const test::SyntheticWorld w = islandHall();
  std::mt19937 rng(11);
  const std::vector<Pose2> truth = uRoute(0.05);
  const std::vector<Pose2> odom = test::driftingOdometry(truth, 0.01, 0.002, 0.0005, rng);
  MapperParams p;
  p.initial_pose = truth.front();
  p.front_min_inliers = 1.0;     // no front-end match is good enough ...
  p.front_min_score = 1.0;       // ... nor its window search
  p.front_linear_window = 0.01;  // (which is then kept small: it only costs time)
  p.front_angular_window = 0.005;
  p.loop_near_radius = near_radius;
  p.loop_near_min_travel = 20.0;
  p.loop_near_every = 10;
  p.loop_near_drift_per_m = 0.02;  // the odometry's drift, not the front end's
  p.loop_near_drift_yaw_per_m = 0.003;
  Mapper m(p);
  std::vector<std::size_t> key_index;
  for (std::size_t i = 0; i < truth.size(); ++i)
  {
    const ScanOutcome o = m.addScan(0.1 * static_cast<double>(i), odom[i], w.scan(truth[i], 720, 0.01, rng));
    if (o == ScanOutcome::kFirstKeyScan || o == ScanOutcome::kKeyScanMatched || o == ScanOutcome::kKeyScanOdometry)
      key_index.push_back(i);
  }
  m.optimize();
  DriveResult r;
  r.stats = m.stats();
  const std::vector<Pose2> odom_traj = m.odometryTrajectory();
  for (std::size_t k = 0; k < key_index.size(); ++k)
  {
    r.max_error = std::max(r.max_error, distance(m.graph().node(static_cast<int>(k)), truth[key_index[k]]));
    r.odom_max_error = std::max(r.odom_max_error, distance(odom_traj[k], truth[key_index[k]]));
  }
  return r;
}
}  // namespace

TEST(IntermediateClosure, UDriveWithDriftIsStraightenedWithoutARevisit)
{
  const DriveResult with = drive(25.0);
  const DriveResult without = drive(0.0);
  EXPECT_EQ(without.stats.loop_closures, 0) << "the U drive revisits no place";
  EXPECT_EQ(without.stats.loop_near_attempts, 0);
  EXPECT_GT(without.max_error, 0.5) << "the odometry's drift stays in the map";
  EXPECT_GE(with.stats.loop_near_closures, 3);
  EXPECT_EQ(with.stats.loop_closures, with.stats.loop_near_closures);
  EXPECT_LT(with.max_error, 0.15) << "without: " << without.max_error << " m, odometry " << with.odom_max_error;
  EXPECT_LT(with.max_error, 0.25 * without.max_error);
}

TEST(IntermediateClosure, OverlappingPointsAreThoseNearTheSubmap)
{
  const Points2 submap = { { 0.0, 0.0 }, { 1.0, 0.0 }, { 5.0, 5.0 } };
  const Points2 scan = { { 0.0, 0.0 }, { 0.9, 0.2 }, { 3.0, 3.0 }, { 4.0, 4.8 } };
  // The scan shifted by +1 m in x: its points at (1, 0), (1.9, 0.2), (4, 3), (5, 4.8).
  const Points2 near = overlappingPoints(scan, Pose2{ 1.0, 0.0, 0.0 }, submap, 0.3);
  ASSERT_EQ(near.size(), 2u);
  EXPECT_DOUBLE_EQ(near[0].x(), 0.0);
  EXPECT_DOUBLE_EQ(near[1].x(), 4.0);
  EXPECT_TRUE(overlappingPoints(scan, Pose2{ 1.0, 0.0, 0.0 }, {}, 0.3).empty());
  EXPECT_EQ(overlappingPoints(scan, Pose2{ 0.0, 0.0, 0.0 }, submap, 0.3).size(), 2u);
}
