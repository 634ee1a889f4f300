// Unit tests: OMPL sanity checks on the assembly state space, and the propagation against
// DESIGN.md's extended bicycle equations.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>

#include "trolley_hybrid_astar/angles.h"
#include "trolley_hybrid_astar/assembly_state_space.h"

using trolley_hybrid_astar::AssemblyKinematics;
using trolley_hybrid_astar::AssemblyStateSpace;
using trolley_hybrid_astar::Pose2;

namespace
{
constexpr double kL = 1.9795;  // kappa(5) [m]
constexpr double kSteer = 0.6981;
constexpr double kTol = 1e-6;
}  // namespace

TEST(AssemblyStateSpace, OmplSanityChecksPass)
{
  auto space = std::make_shared<AssemblyStateSpace>(AssemblyKinematics(kL, kSteer));
  ompl::base::RealVectorBounds b(2);
  b.setLow(-10.0);
  b.setHigh(10.0);
  space->setBounds(b);
  space->setup();
  EXPECT_NO_THROW(space->sanityChecks());
}

TEST(AssemblyStateSpace, PropagateWritesState)
{
  auto space = std::make_shared<AssemblyStateSpace>(AssemblyKinematics(kL, kSteer));
  ompl::base::RealVectorBounds b(2);
  b.setLow(-10.0);
  b.setHigh(10.0);
  space->setBounds(b);
  ompl::base::ScopedState<> a(space), c(space);
  AssemblyStateSpace::fromPose({ 1.0, 2.0, 0.3 }, a.get());
  space->propagate(a.get(), 0.0, 0.0, 1.5, c.get());
  const Pose2 p = AssemblyStateSpace::toPose(c.get());
  EXPECT_NEAR(p.x, 1.0 + 1.5 * std::cos(0.3), kTol);
  EXPECT_NEAR(p.y, 2.0 + 1.5 * std::sin(0.3), kTol);
  EXPECT_NEAR(p.theta, 0.3, kTol);
}

TEST(AssemblyKinematics, EulerStepIsDesignEquation)
{
  const AssemblyKinematics k(kL, kSteer);
  const double pl = 0.3, pf = -0.1, v = 0.5, dt = 0.1;
  const Pose2 q{ 1.0, -2.0, 0.7 };
  const double beta = std::atan((std::tan(pl) + std::tan(pf)) / 2.0);
  const Pose2 r = k.eulerStep(q, pl, pf, v, dt);
  EXPECT_NEAR(r.x, q.x + v * dt * std::cos(q.theta + beta), 1e-12);
  EXPECT_NEAR(r.y, q.y + v * dt * std::sin(q.theta + beta), 1e-12);
  EXPECT_NEAR(r.theta, q.theta + v * std::cos(beta) / kL * dt * (std::tan(pl) - std::tan(pf)), 1e-12);
}

TEST(AssemblyKinematics, PropagateIsLimitOfEulerSteps)
{
  const AssemblyKinematics k(kL, kSteer);
  const double steers[][2] = { { 0.5, -0.5 }, { 0.6, 0.6 }, { -0.4, 0.0 }, { 0.2, -0.6 }, { 0.0, 0.0 } };
  for (const auto& s : steers)
  {
    Pose2 e{ 0.5, 0.2, -1.0 };
    const int n = 20000;
    const double length = 2.0, v = 0.5, dt = length / v / n;
    for (int i = 0; i < n; ++i)
      e = k.eulerStep(e, s[0], s[1], v, dt);
    const Pose2 p = k.propagate({ 0.5, 0.2, -1.0 }, s[0], s[1], length);
    EXPECT_NEAR(p.x, e.x, 1e-3) << s[0] << " " << s[1];
    EXPECT_NEAR(p.y, e.y, 1e-3);
    EXPECT_NEAR(trolley_hybrid_astar::normalizeYaw(p.theta - e.theta), 0.0, 1e-3);
  }
}

TEST(AssemblyKinematics, CrabKeepsHeadingAndMovesSideways)
{
  const AssemblyKinematics k(kL, kSteer);
  const Pose2 p = k.propagate({ 0.0, 0.0, 0.0 }, 0.5, 0.5, 1.0);
  EXPECT_NEAR(p.theta, 0.0, 1e-12);
  EXPECT_NEAR(std::atan2(p.y, p.x), 0.5, 1e-9);  // beta = phi when both steers are equal
  EXPECT_NEAR(std::hypot(p.x, p.y), 1.0, 1e-9);
}

TEST(AssemblyKinematics, OppositeFullSteerGivesMinimumRadius)
{
  const AssemblyKinematics k(kL, kSteer);
  EXPECT_NEAR(k.minTurningRadius(), kL / (2.0 * std::tan(kSteer)), 1e-12);
  EXPECT_NEAR(1.0 / k.curvature(kSteer, -kSteer), k.minTurningRadius(), 1e-12);
  // Half a circle at full opposite steer ends 2 R to the left, heading reversed.
  const double r = k.minTurningRadius();
  const Pose2 p = k.propagate({ 0.0, 0.0, 0.0 }, kSteer, -kSteer, M_PI * r);
  EXPECT_NEAR(p.x, 0.0, 1e-9);
  EXPECT_NEAR(p.y, 2.0 * r, 1e-9);
  EXPECT_NEAR(std::fabs(p.theta), M_PI, 1e-9);
}

TEST(AssemblyKinematics, ReverseUndoesForward)
{
  const AssemblyKinematics k(kL, kSteer);
  const Pose2 a{ 3.0, 1.0, 2.0 };
  const Pose2 b = k.propagate(k.propagate(a, 0.4, -0.2, 1.3), 0.4, -0.2, -1.3);
  EXPECT_NEAR(b.x, a.x, 1e-9);
  EXPECT_NEAR(b.y, a.y, 1e-9);
  EXPECT_NEAR(trolley_hybrid_astar::normalizeYaw(b.theta - a.theta), 0.0, 1e-9);
}

TEST(AssemblyKinematics, RejectsBadParameters)
{
  EXPECT_THROW(AssemblyKinematics(0.0, kSteer), std::invalid_argument);
  EXPECT_THROW(AssemblyKinematics(NAN, kSteer), std::invalid_argument);
  EXPECT_THROW(AssemblyKinematics(kL, 1.6), std::invalid_argument);
}

// OMPL 1.5's Dubins space aborts (assert) on rare inputs; the guard must flag them.
#include <random>

#include <ompl/base/spaces/DubinsStateSpace.h>

#include "trolley_hybrid_astar/hybrid_astar.h"

TEST(DubinsGuard, FlagsKnownAbortingPairAndKeepsOmplAlive)
{
  using trolley_hybrid_astar::dubinsNumericallySafe;
  const double rho = 1.18;
  // This pair trips OMPL 1.5.2's dubinsLSR assertion (found by fuzzing).
  EXPECT_FALSE(dubinsNumericallySafe({ 14.93352703392687, 45.103890684906602, 1.5702873733578881 },
                                     { 17.181011625662258, 88.493914707731065, -2.05361614414588 }, rho));
  EXPECT_FALSE(dubinsNumericallySafe({ NAN, 0.0, 0.0 }, { 1.0, 0.0, 0.0 }, rho));

  auto space = std::make_shared<ompl::base::DubinsStateSpace>(rho, false);
  ompl::base::ScopedState<> a(space), b(space);
  // Around the aborting pair: perturbed headings either are flagged or evaluate cleanly.
  for (int k = -2000; k <= 2000; ++k)
  {
    const Pose2 p{ 14.93352703392687, 45.103890684906602, 1.5702873733578881 + k * 1e-8 };
    const Pose2 q{ 17.181011625662258, 88.493914707731065, -2.05361614414588 };
    if (!dubinsNumericallySafe(p, q, rho))
      continue;
    AssemblyStateSpace::fromPose(p, a.get());
    AssemblyStateSpace::fromPose(q, b.get());
    ASSERT_TRUE(std::isfinite(space->distance(a.get(), b.get())));
  }
  // Random pairs at map scale (8e6 of this sequence, which contains the pair above, were run
  // once by hand; 1e6 keep the test short).
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 160.0), ang(-M_PI, M_PI), near(-3.0, 3.0);
  long unsafe = 0;
  const long n = 1000000;
  for (long k = 0; k < n; ++k)
  {
    Pose2 p{ u(rng), u(rng), ang(rng) }, q;
    if (k % 2)
    {
      q.x = p.x + near(rng);
      q.y = p.y + near(rng);
    }
    else
    {
      q.x = u(rng);
      q.y = u(rng);
    }
    q.theta = ang(rng);
    if (k % 7 == 0)
      q.theta = p.theta;
    if (k % 11 == 0)
      q.theta = p.theta + 1e-9;
    if (!dubinsNumericallySafe(p, q, rho))
    {
      ++unsafe;
      continue;
    }
    AssemblyStateSpace::fromPose(p, a.get());
    AssemblyStateSpace::fromPose(q, b.get());
    ASSERT_TRUE(std::isfinite(space->distance(a.get(), b.get())));
  }
  EXPECT_LT(unsafe, n / 1000);
}
