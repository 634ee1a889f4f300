// Branch-and-bound correlative search: finds the true pose (as an exhaustive search), and reports
// ambiguous matches (a featureless corridor) through the second best.
#include <gtest/gtest.h>

#include <random>

#include "synthetic_world.h"
#include "trolley_mapping/correlative_matcher.h"

using namespace trolley_mapping;

namespace
{
LikelihoodGrid mapOf(const test::SyntheticWorld& w, const std::vector<Pose2>& poses, std::mt19937& rng)
{
  Points2 pts;
  for (const Pose2& p : poses)
  {
    const Points2 s = transformPoints(p, w.scan(p, 1440, 0.0, rng));
    pts.insert(pts.end(), s.begin(), s.end());
  }
  return LikelihoodGrid::fromPoints(pts, 0.05, 0.05, 2.0);
}
}  // namespace

TEST(CorrelativeMatcher, FindsTheTruePoseInTheWindow)
{
  const test::SyntheticWorld w = test::officeWorld();
  std::mt19937 rng(3);
  const CorrelativeMatcher m(mapOf(w, { { 6.0, 6.0, 0.0 }, { 12.0, 5.0, 1.0 } }, rng), 6);
  const Pose2 truth{ 8.0, 5.0, 0.3 };
  const Points2 scan = w.scan(truth, 360, 0.01, rng);
  CorrelativeSearch s;
  s.linear_window = 1.5;
  s.angular_window = 0.4;
  const CorrelativeResult r = m.match(scan, { 8.9, 4.2, 0.05 }, s);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.pose.x, truth.x, 0.06);
  EXPECT_NEAR(r.pose.y, truth.y, 0.06);
  EXPECT_NEAR(r.pose.yaw, truth.yaw, 0.01);
  EXPECT_GT(r.score, 0.6);
  EXPECT_LT(r.ambiguity(), 0.8) << "a furnished room has one match";
  EXPECT_LT(r.leaves, r.candidates / 20) << "branch and bound scored most candidates exactly";
}

TEST(CorrelativeMatcher, SameResultAsExhaustiveSearch)
{
  const test::SyntheticWorld w = test::officeWorld();
  std::mt19937 rng(4);
  const CorrelativeMatcher bnb(mapOf(w, { { 6.0, 6.0, 0.0 } }, rng), 5);
  const CorrelativeMatcher flat(bnb.grid(), 1);
  const Points2 scan = w.scan({ 6.3, 5.8, 0.1 }, 180, 0.02, rng);
  CorrelativeSearch s;
  s.linear_window = 0.5;
  s.angular_window = 0.15;
  s.find_second = false;
  const CorrelativeResult a = bnb.match(scan, { 6.0, 6.0, 0.0 }, s), b = flat.match(scan, { 6.0, 6.0, 0.0 }, s);
  EXPECT_NEAR(a.score, b.score, 1e-6);
  EXPECT_NEAR(a.pose.x, b.pose.x, 1e-9);
  EXPECT_NEAR(a.pose.y, b.pose.y, 1e-9);
  EXPECT_NEAR(a.pose.yaw, b.pose.yaw, 1e-9);
  EXPECT_EQ(b.leaves, b.candidates);
}

TEST(CorrelativeMatcher, CorridorIsAmbiguousAlongItsAxis)
{
  test::SyntheticWorld w;  // a 60 m corridor, 3 m wide: every shift along x fits as well
  w.walls.push_back({ { -30.0, 0.0 }, { 30.0, 0.0 } });
  w.walls.push_back({ { -30.0, 3.0 }, { 30.0, 3.0 } });
  std::mt19937 rng(5);
  const CorrelativeMatcher m(mapOf(w, { { -5.0, 1.5, 0.0 }, { 0.0, 1.5, 0.0 }, { 5.0, 1.5, 0.0 } }, rng), 6);
  const Points2 scan = w.scan({ 0.4, 1.5, 0.0 }, 360, 0.01, rng, 8.0);
  CorrelativeSearch s;
  s.linear_window = 1.5;
  s.angular_window = 0.2;
  s.exclusion_radius = 0.5;
  const CorrelativeResult r = m.match(scan, { 0.0, 1.5, 0.0 }, s);
  ASSERT_TRUE(r.found);
  EXPECT_NEAR(r.pose.y, 1.5, 0.06);
  EXPECT_GT(r.ambiguity(), 0.95) << "score " << r.score << ", second " << r.second_score;
}

TEST(CorrelativeMatcher, EmptyInputsFindNothing)
{
  const CorrelativeMatcher m(LikelihoodGrid::fromPoints({}, 0.05, 0.05, 1.0), 4);
  EXPECT_FALSE(m.match({ { 1.0, 0.0 } }, Pose2(), CorrelativeSearch()).found);
  const CorrelativeMatcher m2(LikelihoodGrid::fromPoints({ { 1.0, 0.0 } }, 0.05, 0.05, 1.0), 4);
  EXPECT_FALSE(m2.match({}, Pose2(), CorrelativeSearch()).found);
}
