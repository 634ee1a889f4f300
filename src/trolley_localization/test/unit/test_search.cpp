/// The incremental candidate search (issue 15): global localization and kidnap recovery spread
/// over scans, each scan doing at most search_budget + one work item (counted in distance-field
/// lookups, not wall time), while odometry keeps carrying the pose; the search still converges.
#include <gtest/gtest.h>

#include <random>

#include "drive.h"
#include "trolley_localization/localizer.h"

using namespace trolley;
using namespace trolley::localization;

namespace
{
/// A 60 x 30 m hall with pillars and a few desks (a search over it costs many budgets).
Grid hall()
{
  Grid g = test::pillarHall(60.0, 30.0);
  test::box(g, 24.0, 14.5, 27.0, 15.5);
  test::box(g, 10.0, 8.5, 10.8, 10.5);
  test::box(g, 44.0, 21.0, 44.6, 24.0);
  return g;
}

LocalizerParams withBudget(int budget)
{
  LocalizerParams p;
  p.filter.search_budget = budget;
  return p;
}

/// A robot driving in a square-ish loop (0.05 rad/s).
test::Drive drive(const Grid& g, Localizer& loc, const Pose2& start)
{
  return test::Drive(g, loc, start, 0.05, 7);
}

Scan2D scanAt(const Grid& g, const Pose2& p)
{
  std::mt19937_64 rng(3);
  return test::simulateScan(g, p, 360, 20.0, 0.025, rng);
}
}  // namespace

TEST(Search, InChunksGivesTheSameParticlesAsAtOnce)
{
  const Grid g = hall();
  const DistanceField field(g, DistanceFieldParams());
  const Scan2D scan = scanAt(g, { 31.3, 11.2, 0.4 });
  ParticleFilter at_once, chunked;
  at_once.setMap(&field);
  chunked.setMap(&field);
  ASSERT_TRUE(at_once.initialiseGlobal(&scan));
  ASSERT_TRUE(chunked.startGlobalSearch(scan));
  const long budget = 20000, margin = chunked.searchItemCost();
  int calls = 0;
  double progress = 0.0;
  for (; chunked.searching() == SearchKind::kGlobal && calls < 100000; ++calls)
  {
    const SearchStep st = chunked.advanceSearch(budget);
    EXPECT_LE(st.work, budget + margin);
    EXPECT_GE(st.progress + 1e-9, progress) << "progress went back";
    progress = st.progress;
    if (!st.finished)
    {
      EXPECT_GE(st.work, budget) << "a call stopped early without finishing";
    }
  }
  EXPECT_GT(calls, 10) << "the search was not spread over calls";
  ASSERT_EQ(at_once.particles().size(), chunked.particles().size());
  for (std::size_t i = 0; i < at_once.particles().size(); ++i)
  {
    EXPECT_DOUBLE_EQ(at_once.particles()[i].pose.x, chunked.particles()[i].pose.x);
    EXPECT_DOUBLE_EQ(at_once.particles()[i].pose.yaw, chunked.particles()[i].pose.yaw);
  }
}

TEST(Search, CandidatesAreMovedByTheOdometryDuringTheSearch)
{
  const Grid g = hall();
  const DistanceField field(g, DistanceFieldParams());
  const Pose2 start{ 31.3, 11.2, 0.4 };
  ParticleFilterParams fp;
  fp.motion.alpha1 = fp.motion.alpha2 = fp.motion.alpha3 = fp.motion.alpha4 = 1e-6;  // odometry exact
  ParticleFilter pf(fp);
  pf.setMap(&field);
  ASSERT_TRUE(pf.startGlobalSearch(scanAt(g, start)));
  Pose2 odom, truth = start;
  while (pf.searching() != SearchKind::kNone)
  {
    const Pose2 next = compose(odom, { 0.05, 0.0, 0.02 });
    pf.predict(odom, next);
    odom = next;
    truth = compose(truth, { 0.05, 0.0, 0.02 });
    pf.advanceSearch(20000);
  }
  ASSERT_GT(std::hypot(truth.x - start.x, truth.y - start.y), 1.0) << "the robot did not move during the search";
  // the drawn particles are around the (moved) modes: some mode is at the present pose
  int near = 0;
  for (const Particle& q : pf.particles())
    near += std::hypot(q.pose.x - truth.x, q.pose.y - truth.y) < 0.3 &&
            std::fabs(wrapAngle(q.pose.yaw - truth.yaw)) < 0.1;
  EXPECT_GT(near, 10) << "no candidate at the present pose";
}

TEST(Search, GlobalLocalizationNeverStallsAScanAndConverges)
{
  const Grid g = hall();
  const LocalizerParams p = withBudget(40000);
  Localizer loc(p);
  loc.setMap(g);
  const long bound = p.filter.search_budget + loc.filter().searchItemCost();
  test::Drive d = drive(g, loc, { 31.3, 11.2, 0.4 });
  // tracked first: the pose and map->odom must keep coming during the search
  loc.setPose(d.truth, Eigen::Matrix3d::Identity() * 1e-3);
  for (int k = 0; k < 10; ++k)
    d.step();
  ASSERT_TRUE(d.good()) << "no tracking from the initial pose, error " << d.error();
  ASSERT_TRUE(loc.startGlobal());
  int k = 0, good_for = 0, in_search = 0;
  long total = 0;
  for (; k < 300 && good_for < 10; ++k)
  {
    d.step();
    EXPECT_LE(d.out.search_work, bound) << "scan " << k;
    total += d.out.search_work;
    if (d.out.search == SearchKind::kGlobal)
    {
      ++in_search;
      EXPECT_EQ(d.out.outcome, UpdateOutcome::kSearchInProgress);
      EXPECT_TRUE(d.out.has_pose) << "the pose (map->odom) was dropped during the search";
      EXPECT_LT(d.error(), 0.2) << "the carried pose drifted";
    }
    good_for = d.good() ? good_for + 1 : 0;
  }
  EXPECT_GT(in_search, 5) << "the search did not run over several scans (total work " << total << ")";
  EXPECT_LT(k, 300) << "global localization did not converge within 30 s; error " << d.error();
  EXPECT_LT(d.error(), 0.05);
}

TEST(Search, KidnapRecoveryNeverStallsAScan)
{
  const Grid g = hall();
  const LocalizerParams p = withBudget(40000);
  Localizer loc(p);
  loc.setMap(g);
  const long bound = p.filter.search_budget + loc.filter().searchItemCost();
  test::Drive d = drive(g, loc, { 31.3, 11.2, 0.4 });
  loc.setPose(d.truth, Eigen::Matrix3d::Identity() * 1e-3);
  for (int k = 0; k < 30; ++k)
    d.step();
  ASSERT_TRUE(d.good()) << "no tracking from the initial pose, error " << d.error();
  d.truth = compose(d.truth, { 2.0, 0.5, 0.2 });  // kidnap: the odometry does not know
  ASSERT_GT(loc.field()->signedDistance(d.truth.x, d.truth.y), 0.5);
  int k = 0, good_for = 0, in_search = 0;
  for (; k < 200 && good_for < 10; ++k)
  {
    d.step();
    EXPECT_LE(d.out.search_work, bound) << "scan " << k;
    EXPECT_TRUE(d.out.has_pose) << "scan " << k;
    in_search += d.out.search == SearchKind::kInjection ? 1 : 0;
    good_for = d.good() ? good_for + 1 : 0;
  }
  EXPECT_GT(in_search, 1) << "the recovery search did not run over several scans";
  EXPECT_LT(k, 150) << "no recovery within 15 s; error " << d.error();
  EXPECT_LT(d.error(), 0.05);
}

TEST(Search, ABudgetOfZeroSearchesAtOnce)
{
  const Grid g = hall();
  Localizer loc(withBudget(0));
  loc.setMap(g);
  test::Drive d = drive(g, loc, { 31.3, 11.2, 0.4 });
  ASSERT_TRUE(loc.startGlobal());
  d.step();
  EXPECT_EQ(d.out.search, SearchKind::kNone);
  EXPECT_EQ(d.out.outcome, UpdateOutcome::kUpdated);
  EXPECT_GT(d.out.search_work, 100000) << "the whole search in the first scan";
}

TEST(Search, BadInputAndInterruptions)
{
  const Grid g = hall();
  const DistanceField field(g, DistanceFieldParams());
  ParticleFilter pf;
  Scan2D few;
  few.push(1.0f, 0.0f);
  few.push(0.0f, 1.0f);
  EXPECT_FALSE(pf.startGlobalSearch(scanAt(g, { 31.3, 11.2, 0.4 })));  // no map
  pf.setMap(&field);
  EXPECT_FALSE(pf.startGlobalSearch(few));  // two beams
  EXPECT_EQ(pf.searching(), SearchKind::kNone);
  EXPECT_FALSE(pf.advanceSearch(1000).finished);
  ASSERT_TRUE(pf.startGlobalSearch(scanAt(g, { 31.3, 11.2, 0.4 })));
  pf.advanceSearch(1000);
  pf.setMap(&field);  // a new map drops the search
  EXPECT_EQ(pf.searching(), SearchKind::kNone);
  ASSERT_TRUE(pf.startGlobalSearch(scanAt(g, { 31.3, 11.2, 0.4 })));
  pf.initialise({ 31.3, 11.2, 0.4 }, Eigen::Matrix3d::Identity() * 1e-2);  // a given pose overrides it
  EXPECT_EQ(pf.searching(), SearchKind::kNone);
  ParticleFilterParams bad;
  bad.search_budget = -1;
  EXPECT_THROW(ParticleFilter{ bad }, std::invalid_argument);
}
