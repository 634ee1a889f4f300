#include <gtest/gtest.h>

#include <random>

#include "synthetic.h"
#include "trolley_localization/localizer.h"
#include "trolley_localization/motion_model.h"
#include "trolley_localization/particle_filter.h"

using namespace trolley;
using namespace trolley::localization;

namespace
{
/// An asymmetric 16 x 10 m map (rooms, boxes), so that global localization has one answer.
Grid testMap()
{
  Grid g = test::room(16.0, 10.0, 0.05);
  test::box(g, 3.0, 2.0, 3.6, 2.5);
  test::box(g, 8.0, 0.0, 8.2, 4.0);  // a wall with a door above y = 4
  test::box(g, 8.0, 6.0, 8.2, 10.0);
  test::box(g, 11.0, 7.0, 13.5, 7.4);
  test::box(g, 12.0, 2.0, 12.3, 2.3);
  test::box(g, 5.0, 7.5, 5.8, 8.6);
  return g;
}
}  // namespace

TEST(MotionModel, SampleMomentsMatchTheModel)
{
  MotionModelParams p;
  p.alpha1 = 0.02;
  p.alpha2 = 0.01;
  p.alpha3 = 0.04;
  p.alpha4 = 0.005;
  std::mt19937_64 rng(4);
  const Pose2 u0{ 1.0, 2.0, 0.3 }, u1 = compose(u0, { 1.0, 0.0, 0.2 });
  const OdometryStep st = decompose(u0, u1);
  EXPECT_NEAR(st.trans, 1.0, 1e-12);
  EXPECT_NEAR(st.rot1, 0.0, 1e-12);
  EXPECT_NEAR(st.rot2, 0.2, 1e-12);
  const int n = 20000;
  double mx = 0, my = 0, myaw = 0, vfwd = 0, vyaw = 0;
  std::vector<Pose2> s(n);
  for (int i = 0; i < n; ++i)
  {
    s[i] = between(u0, sampleMotion(u0, st, p, rng));  // in the start frame
    mx += s[i].x / n;
    my += s[i].y / n;
    myaw += s[i].yaw / n;
  }
  for (const Pose2& q : s)
  {
    vfwd += (q.x - mx) * (q.x - mx) / n;
    vyaw += (q.yaw - myaw) * (q.yaw - myaw) / n;
  }
  EXPECT_NEAR(mx, 1.0, 0.01);
  EXPECT_NEAR(my, 0.0, 0.01);
  EXPECT_NEAR(myaw, 0.2, 0.005);
  // var(trans) = a3 t^2 + a4 (r1^2 + r2^2); var(yaw) = var(rot1) + var(rot2)
  EXPECT_NEAR(vfwd, p.alpha3 + p.alpha4 * 0.04, 0.1 * (p.alpha3 + p.alpha4 * 0.04));
  const double vy = (p.alpha2) + (p.alpha1 * 0.04 + p.alpha2);
  EXPECT_NEAR(vyaw, vy, 0.1 * vy);
  // no motion, no noise
  const Pose2 still = sampleMotion(u0, decompose(u0, u0), p, rng);
  EXPECT_DOUBLE_EQ(still.x, u0.x);
  EXPECT_DOUBLE_EQ(still.yaw, u0.yaw);
}

TEST(Kld, BoundGrowsWithBinsAndMatchesTheFormula)
{
  EXPECT_EQ(kldBound(1, 0.01, 2.33), 1);
  // k = 2: (1 / 0.02) (1 - 2/9 + sqrt(2/9) 2.33)^3
  const double b = 1.0 - 2.0 / 9.0 + std::sqrt(2.0 / 9.0) * 2.33;
  EXPECT_EQ(kldBound(2, 0.01, 2.33), static_cast<int>(std::ceil(50.0 * b * b * b)));
  int last = 0;
  for (int k = 2; k < 500; k += 7)
  {
    const int n = kldBound(k, 0.01, 2.33);
    EXPECT_GT(n, last);
    last = n;
  }
  EXPECT_LT(kldBound(100, 0.05, 2.33), kldBound(100, 0.01, 2.33));
}

TEST(ParticleFilter, KldShrinksAConvergedCloud)
{
  const Grid g = testMap();
  const DistanceField field(g, DistanceFieldParams());
  ParticleFilterParams p;
  p.min_particles = 100;
  p.max_particles = 2000;
  ParticleFilter pf(p);
  pf.setMap(&field);
  Pose2 truth{ 4.0, 5.0, 0.3 };
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov.diagonal() << 0.3 * 0.3, 0.3 * 0.3, 0.2 * 0.2;
  pf.initialise(truth, cov);
  const std::size_t initial = pf.particles().size();
  std::mt19937_64 rng(3);
  int resampled = 0;
  for (int k = 0; k < 30; ++k)
  {  // drive 5 cm per update
    const Pose2 next = compose(truth, { 0.05, 0.0, 0.0 });
    pf.predict(truth, next);
    truth = next;
    resampled += pf.update(test::simulateScan(g, truth, 360, 20.0, 0.02, rng)).resampled ? 1 : 0;
  }
  EXPECT_GE(resampled, 2);
  const ParticleEstimate e = pf.estimate();
  EXPECT_TRUE(e.converged);
  EXPECT_NEAR(e.pose.x, truth.x, 0.1);
  EXPECT_NEAR(e.pose.y, truth.y, 0.1);
  // a tight cloud occupies few bins: KLD keeps about the minimum
  EXPECT_LT(pf.particles().size(), initial);
  EXPECT_LT(pf.particles().size(), 400u);
  EXPECT_GE(pf.particles().size(), 100u);
}

TEST(ParticleFilter, DeterministicWithASeed)
{
  const Grid g = testMap();
  const DistanceField field(g, DistanceFieldParams());
  std::vector<double> xs;
  for (int run = 0; run < 2; ++run)
  {
    ParticleFilter pf;
    pf.setMap(&field);
    std::mt19937_64 rng(8);
    pf.initialiseGlobal(nullptr);
    pf.update(test::simulateScan(g, { 6, 5, 1 }, 180, 20.0, 0.02, rng));
    xs.push_back(pf.estimate().pose.x);
  }
  EXPECT_DOUBLE_EQ(xs[0], xs[1]);
}

/// Drives a robot along a loop in the synthetic map through the Localizer; returns the error at the end.
struct Drive
{
  Drive(const Grid& grid, Localizer& localizer) : g(grid), loc(localizer) {}
  const Grid& g;
  Localizer& loc;
  std::mt19937_64 rng{ 17 };
  Pose2 truth{ 2.0, 5.0, 0.0 };
  Pose2 odom;
  double t{ 0.0 };
  LocalizerOutput out;

  /// Steps 0.1 s: drives in a circle of radius 2 m around (4, 5) ... with 1 % odometry scale error.
  void step()
  {
    const double v = 0.5, w = 0.25, dt = 0.1;
    truth = compose(truth, { v * dt, 0.0, w * dt });
    odom = compose(odom, { 1.01 * v * dt, 0.0, 0.99 * w * dt });
    t += dt;
    out = loc.process(t, odom, test::simulateScan(g, truth, 360, 20.0, 0.025, rng));
  }
  double error() const { return std::hypot(out.pose.x - truth.x, out.pose.y - truth.y); }
};

TEST(Localizer, TracksGloballyLocalisesAndRecoversFromAKidnap)
{
  const Grid g = testMap();
  LocalizerParams p;
  Localizer loc(p);
  loc.setMap(g);
  Drive d(g, loc);
  // global localization from nothing
  ASSERT_TRUE(loc.startGlobal());
  for (int k = 0; k < 100 && !(d.out.state == LocalizerState::kTracking && d.error() < 0.05); ++k)
    d.step();
  ASSERT_EQ(d.out.state, LocalizerState::kTracking) << "global localization did not converge in 10 s";
  EXPECT_LT(d.error(), 0.05);
  for (int k = 0; k < 50; ++k)
    d.step();
  EXPECT_LT(d.error(), 0.03);
  EXPECT_TRUE(d.out.refined);
  EXPECT_LT(std::sqrt(d.out.covariance(0, 0)), 0.05);
  // kidnap: 3 m away, the odometry does not know
  d.truth.x += 3.0;
  d.truth.y -= 0.5;
  ASSERT_GT(loc.field()->signedDistance(d.truth.x, d.truth.y), 0.5);
  int k = 0;
  for (; k < 150 && !(k > 5 && d.out.state == LocalizerState::kTracking && d.error() < 0.05); ++k)
    d.step();
  EXPECT_LT(k, 150) << "no recovery within 15 s";
  EXPECT_LT(d.error(), 0.05);
}

TEST(Localizer, BadInputKeepsThePoseWithAGrowingCovariance)
{
  const Grid g = testMap();
  Localizer loc;
  Scan2D empty;
  // no map
  EXPECT_EQ(loc.process(0.0, {}, empty).outcome, UpdateOutcome::kNoMap);
  EXPECT_THROW(loc.setMap(Grid()), std::invalid_argument);
  EXPECT_FALSE(loc.hasMap());
  loc.setMap(g);
  Drive d(g, loc);
  loc.setPose(d.truth, Eigen::Matrix3d(Eigen::Vector3d(0.01, 0.01, 0.01).asDiagonal()));
  for (int k = 0; k < 20; ++k)
    d.step();
  ASSERT_TRUE(d.out.has_pose);
  EXPECT_LT(d.error(), 0.05);
  const double std0 = std::sqrt(d.out.covariance(0, 0));
  // empty scans: pose carried, covariance grows
  LocalizerOutput o1 = loc.process(d.t + 1.0, d.odom, empty);
  LocalizerOutput o2 = loc.process(d.t + 3.0, d.odom, empty);
  EXPECT_EQ(o1.outcome, UpdateOutcome::kBadInput);
  EXPECT_TRUE(o2.has_pose);
  EXPECT_GT(o2.covariance(0, 0), o1.covariance(0, 0));
  EXPECT_GT(std::sqrt(o1.covariance(0, 0)), std0);
  EXPECT_NEAR(o2.pose.x, d.out.pose.x, 1e-9);
  // NaN odometry
  EXPECT_EQ(loc.process(d.t + 3.1, { NAN, 0, 0 }, empty).outcome, UpdateOutcome::kBadInput);
  // an odometry jump is not applied: the map pose stays
  const Pose2 jumped = compose(d.odom, { 5.0, 0.0, 0.0 });
  const LocalizerOutput oj = loc.process(d.t + 3.2, jumped, test::simulateScan(g, d.truth, 360, 20.0, 0.0, d.rng));
  EXPECT_EQ(oj.outcome, UpdateOutcome::kOdometryJump);
  EXPECT_NEAR(oj.pose.x, d.out.pose.x, 1e-6);
  EXPECT_NEAR(oj.pose.y, d.out.pose.y, 1e-6);
  // tracking goes on from the jumped odometry
  d.odom = jumped;
  d.t += 3.2;
  for (int k = 0; k < 10; ++k)
    d.step();
  EXPECT_LT(d.error(), 0.05);
  // a changed map keeps the pose
  loc.setMap(g);
  d.step();
  EXPECT_LT(d.error(), 0.05);
}

TEST(Localizer, ValidateNamesTheKey)
{
  LocalizerParams p;
  p.filter.max_particles = 10;
  p.filter.min_particles = 100;
  try
  {
    Localizer l(p);
    FAIL();
  }
  catch (const std::invalid_argument& e)
  {
    EXPECT_NE(std::string(e.what()).find("max_particles"), std::string::npos);
  }
  p = LocalizerParams();
  p.update_min_rate = -1;
  EXPECT_THROW(Localizer l(p), std::invalid_argument);
}
