// The mapper end to end on a synthetic office: two laps with drifting odometry, a person in the
// way; loop closures are found, the trajectory and the map match the truth.
#include <gtest/gtest.h>

#include <random>

#include "synthetic_world.h"
#include "trolley_mapping/mapper.h"

using namespace trolley_mapping;

using test::cellValue;

TEST(Mapper, TwoLapsWithDriftCloseTheLoop)
{
  test::SyntheticWorld w = test::officeWorld();
  std::mt19937 rng(7);
  const std::vector<Pose2> truth = test::loopRoute(2.5, 5.5, 18.0, 9.8, 0.05, 2);
  const std::vector<Pose2> odom = test::driftingOdometry(truth, 0.015, 0.01, 0.001, rng);
  MapperParams p;
  p.initial_pose = truth.front();
  Mapper m(p);
  std::vector<std::size_t> key_index;
  for (std::size_t i = 0; i < truth.size(); ++i)
  {
    // A person walks across the room during the first lap.
    w.discs.clear();
    if (i < 400)
      w.discs.push_back({ 10.0, 2.0 + 0.01 * static_cast<double>(i), 0.25 });
    const ScanOutcome o = m.addScan(0.1 * static_cast<double>(i), odom[i], w.scan(truth[i], 720, 0.01, rng));
    if (o == ScanOutcome::kFirstKeyScan || o == ScanOutcome::kKeyScanMatched || o == ScanOutcome::kKeyScanOdometry)
      key_index.push_back(i);
  }
  m.optimize();
  const MapperStats& s = m.stats();
  EXPECT_GE(s.loop_closures, 2);
  EXPECT_EQ(s.match_failures, 0);
  ASSERT_EQ(key_index.size(), m.keyScans().size());
  double err_max = 0.0, odom_max = 0.0;
  const std::vector<Pose2> odom_traj = m.odometryTrajectory();
  for (std::size_t k = 0; k < key_index.size(); ++k)
  {
    err_max = std::max(err_max, distance(m.graph().node(static_cast<int>(k)), truth[key_index[k]]));
    odom_max = std::max(odom_max, distance(odom_traj[k], truth[key_index[k]]));
  }
  EXPECT_LT(err_max, 0.08);
  EXPECT_GT(odom_max, 1.0) << "the odometry alone drifts";
  const trolley::Grid g = m.render();
  EXPECT_EQ(cellValue(g, 20.01, 7.0), 100);
  EXPECT_EQ(cellValue(g, 11.0, 7.99), 100);
  EXPECT_EQ(cellValue(g, 12.0, 6.0), 0);
  int ghosts = 0;
  for (double y = 2.5; y < 5.0; y += 0.05)
    ghosts += cellValue(g, 10.0, y) == 100;
  EXPECT_EQ(ghosts, 0) << "the walking person left occupied cells";
}

TEST(Mapper, BadScansAndOdometryAreCountedNotUsed)
{
  MapperParams p;
  Mapper m(p);
  EXPECT_EQ(m.addScan(0.0, Pose2{ NAN, 0.0, 0.0 }, { { 1.0, 0.0 } }), ScanOutcome::kBadOdometry);
  EXPECT_EQ(m.addScan(0.1, Pose2(), {}), ScanOutcome::kEmpty);
  EXPECT_EQ(m.addScan(0.2, Pose2(), { { NAN, 1.0 } }), ScanOutcome::kEmpty);
  EXPECT_EQ(m.stats().bad_odometry, 1);
  EXPECT_EQ(m.stats().empty_scans, 2);
  EXPECT_EQ(m.keyScans().size(), 0u);
  EXPECT_TRUE(m.render().empty());
}

TEST(Mapper, ValidateNamesTheParameter)
{
  MapperParams p;
  p.resolution = 0.5;
  EXPECT_THROW(Mapper{ p }, std::invalid_argument);
  p = MapperParams();
  p.loop_max_ambiguity = 2.0;
  try
  {
    p.validate();
    FAIL();
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("loop_max_ambiguity"), std::string::npos);
  }
}
