// Unit tests of the protective-field geometry (protective_fields.h): distance of a disc to the
// assembly's bodies (both chassis and the stack), the swept area from a plan and from velocities,
// field membership with hysteresis and the warning field's speed scale.
#include <gtest/gtest.h>

#include <cmath>

#include "trolley_fsa/protective_fields.h"

using trolley_fsa::AssemblySample;
using trolley_fsa::Body;
using trolley_fsa::BodyDistance;
using trolley_fsa::BodyGeometry;
using trolley_fsa::Field;
using trolley_fsa::FieldLimits;
using trolley_fsa::Part;
using trolley_fsa::Pose2;

namespace
{
constexpr double kTol = 1e-9;
constexpr double kSampleTol = 0.03;  // densified sweeps are exact to about half a 5 cm step [m]

/// Default geometry (config/assembly.yaml): chassis 0.6 x 0.5 m, stack 0.56 m wide, 0.1 m overhang.
const BodyGeometry kGeometry = BodyGeometry::fromAssembly(trolley::AssemblyParams());

/// The assembly standing on the x axis: leader at the origin, follower 1.6 m behind, both heading +x.
AssemblySample straight()
{
  return { 0.0, { 0.0, 0.0, 0.0 }, { -1.6, 0.0, 0.0 } };
}

/// Map coordinates of the point (lx, ly) given in the frame of `pose`.
void toMap(const Pose2& pose, double lx, double ly, double& x, double& y)
{
  x = pose.x + std::cos(pose.theta) * lx - std::sin(pose.theta) * ly;
  y = pose.y + std::sin(pose.theta) * lx + std::cos(pose.theta) * ly;
}
}  // namespace

TEST(Geometry, FromAssemblyTakesTheSharedDimensions)
{
  EXPECT_DOUBLE_EQ(kGeometry.robot.x_max, 0.30);
  EXPECT_DOUBLE_EQ(kGeometry.robot.y_min, -0.25);
  EXPECT_DOUBLE_EQ(kGeometry.stack_half_width, 0.28);
  EXPECT_DOUBLE_EQ(kGeometry.stack_overhang, 0.10);
  EXPECT_NO_THROW(kGeometry.validate());
  BodyGeometry bad = kGeometry;
  bad.stack_half_width = std::nan("");
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = kGeometry;
  bad.robot.x_max = bad.robot.x_min;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(BoxDistance, EdgesCornersAndInside)
{
  const trolley::Box box{ -0.3, 0.3, -0.25, 0.25 };
  Part part = Part::kFront;
  EXPECT_NEAR(trolley_fsa::boxDistance(box, { 0.0, 0.0, 0.0 }, 1.0, 0.0, part), 0.7, kTol);
  EXPECT_EQ(part, Part::kFront);
  EXPECT_NEAR(trolley_fsa::boxDistance(box, { 0.0, 0.0, 0.0 }, -1.0, 0.1, part), 0.7, kTol);
  EXPECT_EQ(part, Part::kRear);
  EXPECT_NEAR(trolley_fsa::boxDistance(box, { 0.0, 0.0, 0.0 }, 0.1, -0.75, part), 0.5, kTol);
  EXPECT_EQ(part, Part::kSide);
  EXPECT_NEAR(trolley_fsa::boxDistance(box, { 0.0, 0.0, 0.0 }, 0.6, 0.65, part), 0.5, kTol);  // corner (0.3, 0.4)
  EXPECT_EQ(part, Part::kSide);
  EXPECT_DOUBLE_EQ(trolley_fsa::boxDistance(box, { 0.0, 0.0, 0.0 }, 0.25, 0.0, part), 0.0);  // inside, near the front
  EXPECT_EQ(part, Part::kFront);
  // Rotated by 90 deg about (1, 1): its front faces +y.
  EXPECT_NEAR(trolley_fsa::boxDistance(box, { 1.0, 1.0, M_PI / 2.0 }, 1.0, 2.0, part), 0.7, kTol);
  EXPECT_EQ(part, Part::kFront);
}

TEST(BodyNames, NameBodyAndPart)
{
  EXPECT_EQ(trolley_fsa::bodyPartName(Body::kFollower, Part::kSide), "the follower's side");
  EXPECT_EQ(trolley_fsa::bodyPartName(Body::kLeader, Part::kFront), "the leader's front");
  EXPECT_EQ(trolley_fsa::bodyPartName(Body::kStack, Part::kSide), "the stack's side");
  EXPECT_EQ(trolley_fsa::bodyPartName(Body::kStack, Part::kRear), "the stack's follower end");
}

TEST(DistanceToSweep, NearestBodyOfTheCurrentFootprint)
{
  const std::vector<AssemblySample> now{ straight() };
  // Beside the follower: 0.19 m from its side edge (edge at y = -0.25) for a person of radius 0.25,
  // near its rear (beside its middle the 0.56 m wide stack would be 0.03 m nearer).
  BodyDistance d = trolley_fsa::distanceToSweep(kGeometry, now, -1.89, -0.25 - 0.19 - 0.25, 0.25);
  ASSERT_TRUE(d.valid);
  EXPECT_NEAR(d.distance, 0.19, kTol);
  EXPECT_EQ(d.body, Body::kFollower);
  EXPECT_EQ(d.part, Part::kSide);
  EXPECT_DOUBLE_EQ(d.t, 0.0);
  // Beside the stack's middle (its side at y = 0.28): the stack is nearer than either chassis.
  d = trolley_fsa::distanceToSweep(kGeometry, now, -0.8, 0.28 + 0.5, 0.0);
  EXPECT_NEAR(d.distance, 0.5, kTol);
  EXPECT_EQ(d.body, Body::kStack);
  EXPECT_EQ(d.part, Part::kSide);
  // Ahead of the leader.
  d = trolley_fsa::distanceToSweep(kGeometry, now, 2.0, 0.0, 0.2);
  EXPECT_NEAR(d.distance, 1.5, kTol);
  EXPECT_EQ(d.body, Body::kLeader);
  EXPECT_EQ(d.part, Part::kFront);
  // Overlapping: 0; negative or NaN radius taken as 0; a NaN position is not measured.
  EXPECT_DOUBLE_EQ(trolley_fsa::distanceToSweep(kGeometry, now, -0.8, 0.0, 0.3).distance, 0.0);
  EXPECT_NEAR(trolley_fsa::distanceToSweep(kGeometry, now, 2.0, 0.0, -1.0).distance, 1.7, kTol);
  EXPECT_NEAR(trolley_fsa::distanceToSweep(kGeometry, now, 2.0, 0.0, std::nan("")).distance, 1.7, kTol);
  EXPECT_FALSE(trolley_fsa::distanceToSweep(kGeometry, now, std::nan(""), 0.0, 0.0).valid);
  EXPECT_FALSE(trolley_fsa::distanceToSweep(kGeometry, {}, 0.0, 0.0, 0.0).valid);
}

TEST(DistanceToSweep, StackFollowsTheRotationCentresInABend)
{
  // In a bend the stack is the segment between the centres whatever the chassis headings are.
  const AssemblySample bend{ 0.0, { 0.0, 0.0, 0.8 }, { -1.2, -1.0, 0.2 } };
  const double heading = std::atan2(1.0, 1.2);
  const Pose2 mid{ -0.6, -0.5, heading };
  double x = 0.0, y = 0.0;
  toMap(mid, 0.0, -(0.28 + 0.3), x, y);  // 0.3 m right of the stack's middle
  const BodyDistance d = trolley_fsa::distanceToSweep(kGeometry, { bend }, x, y, 0.0);
  EXPECT_NEAR(d.distance, 0.3, kTol);
  EXPECT_EQ(d.body, Body::kStack);
}

TEST(Sweep, FromVelocityIsAnExactUnicycleArcWithBoundedGaps)
{
  const double v = 0.5, w = 0.5, horizon = 1.0;
  const std::vector<AssemblySample> s = trolley_fsa::sweepFromVelocity(straight(), v, w, v, w, horizon, 0.05, 0.1);
  ASSERT_GE(s.size(), 11u);
  EXPECT_DOUBLE_EQ(s.front().t, 0.0);
  EXPECT_NEAR(s.back().t, horizon, kTol);
  EXPECT_NEAR(s.back().leader.x, v / w * std::sin(w * horizon), kTol);
  EXPECT_NEAR(s.back().leader.y, v / w * (1.0 - std::cos(w * horizon)), kTol);
  EXPECT_NEAR(s.back().leader.theta, w * horizon, kTol);
  for (std::size_t i = 1; i < s.size(); ++i)
  {
    EXPECT_LE(std::hypot(s[i].leader.x - s[i - 1].leader.x, s[i].leader.y - s[i - 1].leader.y), 0.05 + kTol);
    EXPECT_GE(s[i].t, s[i - 1].t);
  }
  // Zero horizon: only the current footprint.
  EXPECT_EQ(trolley_fsa::sweepFromVelocity(straight(), 0.5, 0.0, 0.5, 0.0, 0.0, 0.05, 0.1).size(), 1u);
}

TEST(Sweep, FromPlanTakesTheWindowAfterThePlansAge)
{
  // A plan along +x at 1 m/s, stamped 0.35 s ago, 21 poses 0.1 s apart (2 s, like the NMPC's T = 20).
  std::vector<Pose2> lp, fp;
  std::vector<double> times;
  for (int k = 0; k <= 20; ++k)
  {
    lp.push_back({ 0.1 * k, 0.0, 0.0 });
    fp.push_back({ -1.6 + 0.1 * k, 0.0, 0.0 });
    times.push_back(0.1 * k);
  }
  AssemblySample current{ 0.0, { 0.35, 0.0, 0.0 }, { -1.25, 0.0, 0.0 } };
  const std::vector<AssemblySample> s = trolley_fsa::sweepFromPlan(current, lp, fp, times, 0.35, 1.0, 0.05, 0.1);
  ASSERT_GE(s.size(), 20u);
  EXPECT_DOUBLE_EQ(s.front().leader.x, 0.35);  // the current pose first
  EXPECT_NEAR(s.back().t, 1.0, kTol);          // the horizon after now, interpolated
  EXPECT_NEAR(s.back().leader.x, 1.35, kTol);
  EXPECT_NEAR(s.back().follower.x, -0.25, kTol);
  double max_x = -1e9, min_x = 1e9;
  for (const AssemblySample& a : s)
  {
    max_x = std::max(max_x, a.leader.x);
    min_x = std::min(min_x, a.leader.x);
    EXPECT_GE(a.t, 0.0);
    EXPECT_LE(a.t, 1.0 + kTol);
  }
  EXPECT_NEAR(min_x, 0.35, kTol);  // the part of the plan already driven is not swept again
  EXPECT_NEAR(max_x, 1.35, kTol);
  // A plan shorter than the horizon ends at its last pose.
  const std::vector<AssemblySample> s2 = trolley_fsa::sweepFromPlan(current, lp, fp, times, 0.35, 5.0, 0.05, 0.1);
  EXPECT_NEAR(s2.back().leader.x, 2.0, kTol);
  // A plan without poses leaves the current footprint.
  EXPECT_EQ(trolley_fsa::sweepFromPlan(current, {}, {}, {}, 0.0, 1.0, 0.05, 0.1).size(), 1u);
}

TEST(Sweep, DensifyTurnsAlongTheShorterArc)
{
  const AssemblySample a{ 0.0, { 0.0, 0.0, 3.1 }, { -1.6, 0.0, 3.1 } };
  const AssemblySample b{ 1.0, { 0.0, 0.0, -3.1 }, { -1.6, 0.0, -3.1 } };
  const std::vector<AssemblySample> s = trolley_fsa::densify({ a, b }, 0.05, 0.02);
  ASSERT_GT(s.size(), 2u);
  for (const AssemblySample& x : s)
    EXPECT_GT(std::fabs(x.leader.theta), 3.0) << "turned the long way through 0";
}

TEST(Sweep, CatchesWhatOnlyTheNextSecondReaches)
{
  // The follower swings out to the left in a bend: the plan moves it 0.5 m sideways within 1 s.
  std::vector<Pose2> lp, fp;
  std::vector<double> times;
  for (int k = 0; k <= 10; ++k)
  {
    lp.push_back({ 0.05 * k, 0.0, 0.0 });
    fp.push_back({ -1.6 + 0.05 * k, 0.05 * k, 0.0 });
    times.push_back(0.1 * k);
  }
  const double px = -1.35, py = 0.25 + 0.8;  // 0.8 m left of the follower's side now (0.77 m of the stack's)
  const BodyDistance now = trolley_fsa::distanceToSweep(kGeometry, { straight() }, px, py, 0.0);
  const BodyDistance swept = trolley_fsa::distanceToSweep(
      kGeometry, trolley_fsa::sweepFromPlan(straight(), lp, fp, times, 0.0, 1.0, 0.05, 0.1), px, py, 0.0);
  EXPECT_NEAR(now.distance, 1.05 - 0.28, kTol);
  EXPECT_EQ(now.body, Body::kStack);
  EXPECT_NEAR(swept.distance, 0.3, kSampleTol);
  EXPECT_EQ(swept.body, Body::kFollower);
  EXPECT_EQ(swept.part, Part::kSide);
  EXPECT_NEAR(swept.t, 1.0, 0.1);
  const FieldLimits limits;
  EXPECT_EQ(trolley_fsa::classifyField(now.distance, Field::kNone, limits), Field::kWarning);
  EXPECT_EQ(trolley_fsa::classifyField(swept.distance, Field::kNone, limits), Field::kProtective);
}

TEST(Fields, MembershipWithHysteresis)
{
  const FieldLimits f;  // protective 0.4, warning 1.0, hysteresis 0.1
  EXPECT_EQ(trolley_fsa::classifyField(0.0, Field::kNone, f), Field::kProtective);
  EXPECT_EQ(trolley_fsa::classifyField(0.39, Field::kNone, f), Field::kProtective);
  EXPECT_EQ(trolley_fsa::classifyField(0.45, Field::kNone, f), Field::kWarning);
  EXPECT_EQ(trolley_fsa::classifyField(0.45, Field::kProtective, f), Field::kProtective);  // stays 0.1 beyond
  EXPECT_EQ(trolley_fsa::classifyField(0.55, Field::kProtective, f), Field::kWarning);
  EXPECT_EQ(trolley_fsa::classifyField(1.05, Field::kNone, f), Field::kNone);
  EXPECT_EQ(trolley_fsa::classifyField(1.05, Field::kWarning, f), Field::kWarning);
  EXPECT_EQ(trolley_fsa::classifyField(1.05, Field::kProtective, f), Field::kWarning);
  EXPECT_EQ(trolley_fsa::classifyField(1.15, Field::kWarning, f), Field::kNone);
  EXPECT_EQ(trolley_fsa::classifyField(std::nan(""), Field::kProtective, f), Field::kNone);
}

TEST(Fields, WarningSpeedScaleRisesWithDistance)
{
  const FieldLimits f;  // 0.3 at 0.4 m, 1.0 at 1.0 m
  EXPECT_NEAR(trolley_fsa::warningSpeedScale(0.4, f), 0.3, kTol);
  EXPECT_NEAR(trolley_fsa::warningSpeedScale(0.7, f), 0.65, kTol);
  EXPECT_NEAR(trolley_fsa::warningSpeedScale(1.0, f), 1.0, kTol);
  EXPECT_NEAR(trolley_fsa::warningSpeedScale(1.05, f), 1.0, kTol);  // in the hysteresis band
  EXPECT_NEAR(trolley_fsa::warningSpeedScale(0.1, f), 0.3, kTol);
  double prev = 0.0;
  for (double d = 0.4; d <= 1.0; d += 0.05)
  {
    const double s = trolley_fsa::warningSpeedScale(d, f);
    EXPECT_GE(s, prev);
    prev = s;
  }
}

TEST(Fields, BehindTheTailOnlyWhenNotApproached)
{
  const std::vector<AssemblySample> now{ straight() };
  BodyDistance d = trolley_fsa::distanceToSweep(kGeometry, now, -2.1, 0.0, 0.0);  // 0.2 m behind the follower
  EXPECT_EQ(d.body, Body::kFollower);
  EXPECT_EQ(d.part, Part::kRear);
  EXPECT_TRUE(trolley_fsa::behindTheTail(d));
  d.t = 0.4;  // the sweep came nearer later: it is approached
  EXPECT_FALSE(trolley_fsa::behindTheTail(d));
  d = trolley_fsa::distanceToSweep(kGeometry, now, 0.5, 0.0, 0.0);  // ahead of the leader
  EXPECT_FALSE(trolley_fsa::behindTheTail(d));
  d = trolley_fsa::distanceToSweep(kGeometry, now, -1.6, -0.5, 0.0);  // beside the follower
  EXPECT_FALSE(trolley_fsa::behindTheTail(d));
}
