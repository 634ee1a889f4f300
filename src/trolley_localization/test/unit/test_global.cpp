/// Global localization and kidnap recovery of the Localizer (defaults of config/localization.yaml)
/// in synthetic maps built to defeat the easy cases: a point-symmetric room (the true pose and its
/// mirror image explain every scan equally well) and a large hall with a periodic pillar grid.
#include <gtest/gtest.h>

#include <random>

#include "drive.h"
#include "trolley_localization/localizer.h"

using namespace trolley;
using namespace trolley::localization;

namespace
{
/// A 20 x 10 m room, exactly symmetric under the 180-degree rotation about (10, 5).
Grid symmetricRoom()
{
  Grid g = test::room(20.0, 10.0, 0.05);
  const double boxes[][4] = { { 3.0, 2.0, 4.0, 3.5 }, { 8.0, 7.0, 8.5, 10.0 }, { 6.0, 4.0, 6.4, 4.4 } };
  for (const auto& b : boxes)
  {
    test::box(g, b[0], b[1], b[2], b[3]);
    test::box(g, 20.0 - b[2], 10.0 - b[3], 20.0 - b[0], 10.0 - b[1]);  // its image
  }
  return g;
}

/// A 100 x 40 m hall with pillars (a periodic grid) and two desks.
Grid pillarHall()
{
  Grid g = test::pillarHall(100.0, 40.0);
  test::box(g, 44.0, 20.5, 47.0, 21.5);
  test::box(g, 14.0, 8.5, 14.8, 10.5);
  return g;
}

/// A robot driving straight.
test::Drive straight(const Grid& g, Localizer& loc, const Pose2& start)
{
  return test::Drive(g, loc, start, 0.0, 5);
}
}  // namespace

TEST(Kidnap, RecoversToTheTruePoseNotItsMirrorAfterAWideInitialPose)
{
  const Grid g = symmetricRoom();
  Localizer loc;
  loc.setMap(g);
  test::Drive d = straight(g, loc, { 4.5, 5.3, 0.05 });
  // a wide initial pose: the likelihood averages start far below a tracked pose's
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov.diagonal() << 0.3 * 0.3, 0.3 * 0.3, 0.1 * 0.1;
  loc.setPose({ 4.7, 5.1, 0.0 }, cov);
  for (int k = 0; k < 30; ++k)
    d.step();
  ASSERT_TRUE(d.good()) << "no tracking from the initial pose, error " << d.error();
  // kidnap: 2.5 m ahead and 0.2 rad turned, the odometry does not know
  d.truth = compose(d.truth, { 2.5, -0.3, 0.2 });
  ASSERT_GT(loc.field()->signedDistance(d.truth.x, d.truth.y), 0.5);
  int k = 0, good_for = 0;
  for (; k < 100 && good_for < 10; ++k)
  {
    d.step();
    good_for = d.good() ? good_for + 1 : 0;
  }
  EXPECT_LT(k, 60) << "no recovery within 6 s; error " << d.error() << " (the mirror image is at " << 20.0 - d.truth.x
                   << ", " << 10.0 - d.truth.y << ")";
  EXPECT_LT(d.error(), 0.05);
}

TEST(Global, ConvergesInALargeHallWithAPeriodicPillarGrid)
{
  const Grid g = pillarHall();
  Localizer loc;
  loc.setMap(g);
  test::Drive d = straight(g, loc, { 51.3, 14.2, 0.3 });
  ASSERT_TRUE(loc.startGlobal());
  int k = 0, good_for = 0;
  for (; k < 100 && good_for < 10; ++k)
  {
    d.step();
    good_for = d.good() ? good_for + 1 : 0;
  }
  EXPECT_LT(k, 100) << "global localization did not converge within 10 s of driving; error " << d.error();
  EXPECT_LT(d.error(), 0.05);
}

TEST(Global, DoesNotClaimAPoseInAnExactlySymmetricRoomWithoutContinuity)
{
  // From a uniform prior the true pose and its mirror image fit equally: the filter must not
  // report a converged pose with both modes alive (it may once one of them has died out).
  const Grid g = symmetricRoom();
  Localizer loc;
  loc.setMap(g);
  test::Drive d = straight(g, loc, { 4.5, 5.3, 0.05 });
  ASSERT_TRUE(loc.startGlobal());
  for (int k = 0; k < 5; ++k)
  {
    d.step();
    const Pose2 mirror{ 20.0 - d.truth.x, 10.0 - d.truth.y, wrapAngle(d.truth.yaw + M_PI) };
    if (d.out.state == LocalizerState::kTracking)
    {
      const double e_true = d.error(), e_mirror = std::hypot(d.out.pose.x - mirror.x, d.out.pose.y - mirror.y);
      EXPECT_LT(std::min(e_true, e_mirror), 0.1) << "converged on neither the pose nor its image";
    }
  }
}
