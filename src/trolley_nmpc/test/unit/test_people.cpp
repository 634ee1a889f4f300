// People as predicted soft constraints of the NMPC (issue 19, part 1): prediction, body discs, the
// constant KKT structure, and closed loops past a standing and a walking person.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "trolley_nmpc/closed_loop.h"
#include "trolley_nmpc/linear_solver_stats.h"
#include "trolley_nmpc/people.h"

using namespace trolley_nmpc;

namespace
{
constexpr double kClearanceTolerance = 0.05;  // below the social distance, from the soft constraint [m]
// |r - l|: the stack's soft distance constraint yields a little while a person's term pushes a robot [m]
constexpr double kMaxStretchNearPeople = 0.03;
double kWBearingHard = 1.0e6;                 // config/nmpc.yaml's
constexpr double kMaxStretchHeldBack = 0.05;  // |r - l| while a person on the path holds the assembly back [m]

/// Straight path along y = 0 from x = 0 to `length` (an open area: no map).
std::vector<Pose2> straightPath(double length)
{
  std::vector<Pose2> wp;
  for (int i = 0; i <= static_cast<int>(length / 0.25); ++i)
    wp.push_back({ 0.25 * i, 0.0, 0.0 });
  return wp;
}

/// The deployed solver settings (config/nmpc.yaml) on a perfect plant.
ClosedLoopConfig peopleConfig(double length)
{
  ClosedLoopConfig cfg;
  cfg.path = straightPath(length);
  cfg.params.max_cpu_time = 2.0;       // deterministic: never cut by wall time in the test
  cfg.params.people_avoidance = true;  // off by default (config/nmpc.yaml): on with passing
  cfg.params.real_time_iterations = 1;
  cfg.params.real_time_max_violation = 0.01;
  cfg.params.real_time_recovery = true;
  cfg.params.w_bearing = 3000.0;
  cfg.params.w_bearing_hard = kWBearingHard;
  cfg.params.bearing_hard_limit = 0.70;
  cfg.params.w_turn = 20.0;
  cfg.params.max_bearing_rate = 0.8;
  cfg.params.w_max_leader = cfg.params.w_max_follower = 1.0;
  cfg.max_time = 45.0;
  return cfg;
}

PersonPrediction person(double x, double y, double vx = 0.0, double vy = 0.0)
{
  PersonPrediction p;
  p.x = x;
  p.y = y;
  p.vx = vx;
  p.vy = vy;
  p.radius = 0.25;
  return p;
}
}  // namespace

TEST(BodyDiscs, CoverBothChassisAndTheStack)
{
  const trolley::AssemblyParams a;
  const std::vector<BodyDisc> discs = bodyDiscs(a, 3);
  ASSERT_EQ(discs.size(), 5u);
  EXPECT_EQ(discs[0].t, 0.0);
  EXPECT_EQ(discs[1].t, 1.0);
  // Sample the stack rectangle and both chassis (any heading) in the assembly frame (follower at -l/2).
  const double l = a.stackLength();
  auto covered = [&](double x, double y) {
    for (const BodyDisc& d : discs)
      if (std::hypot(x - (-0.5 * l + d.t * l), y) <= d.radius + 1e-9)
        return true;
    return false;
  };
  const trolley::Box stack = a.stackBox();
  for (double x = stack.x_min; x <= stack.x_max; x += 0.01)
    for (double y = stack.y_min; y <= stack.y_max; y += 0.01)
      ASSERT_TRUE(covered(x, y)) << "stack point " << x << ", " << y;
  const double chassis = std::hypot(0.5 * a.robot_length, 0.5 * a.robot_width);
  EXPECT_GE(discs[0].radius, chassis);
  EXPECT_GE(discs[1].radius, chassis);
}

TEST(PersonPrediction, ConstantVelocityAndGrowingUncertainty)
{
  NmpcProblem p;
  p.horizon = 20;
  p.dt = 0.1;
  p.x0 = { 0.8, 0.0, 0.0, -0.8, 0.0, 0.0 };
  PeopleSettings s;
  PersonPrediction walker = person(3.0, 1.0, -0.5, 0.2);
  walker.age = 0.1;
  const std::vector<BodyDisc> discs = bodyDiscs(trolley::AssemblyParams{}, 3);
  ASSERT_EQ(fillPeople(p, { walker }, discs, s, 0.05), 1);
  ASSERT_EQ(p.person_slots, s.max_people);
  ASSERT_EQ(p.people.size(), static_cast<std::size_t>(20 * s.max_people));
  for (int k = 1; k <= 20; ++k)
  {
    const double t = 0.1 + 0.05 + 0.1 * k;
    EXPECT_NEAR(p.person(k, 0).x, 3.0 - 0.5 * t, 1e-12);
    EXPECT_NEAR(p.person(k, 0).y, 1.0 + 0.2 * t, 1e-12);
    for (int j = 1; j < s.max_people; ++j)
      EXPECT_LT(p.person(k, j).reach, 0.0) << "unused slot active";
    if (k > 1)
    {
      EXPECT_GE(p.person(k, 0).reach, p.person(k - 1, 0).reach);
    }
  }
  // Unknown covariance: sigma 0.1 m at t = 0, and capped.
  EXPECT_NEAR(uncertaintyInflation(walker, s, 0.0), 0.1, 1e-12);
  EXPECT_NEAR(p.person(1, 0).reach, 0.25 + 0.8 + uncertaintyInflation(walker, s, 0.25), 1e-12);
  EXPECT_NEAR(uncertaintyInflation(walker, s, 100.0), s.max_inflation, 1e-12);
  // A known, anisotropic covariance: its largest eigenvalue.
  PersonPrediction known = walker;
  known.position_covariance = { 0.09, 0.0, 0.0, 0.01 };
  known.velocity_covariance = { 0.0, 0.0, 0.0, 0.04 };
  s.process_noise = 0.0;
  EXPECT_NEAR(uncertaintyInflation(known, s, 0.0), 0.3, 1e-12);
  EXPECT_NEAR(uncertaintyInflation(known, s, 2.0), std::sqrt(0.01 + 4.0 * 0.04), 1e-12);
}

TEST(PersonPrediction, NearestPeopleFillTheSlotsAndBadTracksAreDropped)
{
  NmpcProblem p;
  p.horizon = 5;
  p.dt = 0.1;
  p.x0 = { 0.8, 0.0, 0.0, -0.8, 0.0, 0.0 };
  PeopleSettings s;
  s.max_people = 2;
  PersonPrediction nan = person(0.5, 0.5);
  nan.vx = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(personProblem(nan), "velocity not finite");
  PersonPrediction negative = person(0.5, 0.5);
  negative.position_covariance = { -0.1, 0.0, 0.0, 0.1 };
  EXPECT_EQ(personProblem(negative), "negative variance");
  const std::vector<PersonPrediction> people = { person(5.0, 0.0), nan, person(2.0, 1.0), negative, person(3.0, 0.0),
                                                 person(20.0, 0.0) };
  ASSERT_EQ(fillPeople(p, people, bodyDiscs(trolley::AssemblyParams{}, 3), s, 0.0), 2);
  EXPECT_DOUBLE_EQ(p.person(1, 0).x, 2.0);  // nearest first
  EXPECT_DOUBLE_EQ(p.person(1, 1).x, 3.0);
  EXPECT_TRUE(p.consistent() || p.refs.empty());  // refs are not part of this test
  // Clearance at the state: the nearest usable person, minus both radii.
  const double c = minPersonClearance(p.x0, bodyDiscs(trolley::AssemblyParams{}, 3), people);
  EXPECT_NEAR(c, std::hypot(2.0 - 0.8, 1.0) - bodyDiscs(trolley::AssemblyParams{}, 3)[1].radius - 0.25, 1e-9);
  EXPECT_EQ(minPersonClearance(p.x0, {}, people), std::numeric_limits<double>::infinity());
}

TEST(PeopleTerms, KeepTheKktStructureWhateverTheNumberOfPeople)
{
  // The solver keeps reoptimizing (same structure) and MUMPS reuses its symbolic analysis while people
  // come and go: no analysis after the first solve.
  ClosedLoopConfig cfg = peopleConfig(6.0);
  NmpcController controller(cfg.params, cfg.assembly);
  controller.setPath(cfg.path);
  State x = assemblyAt(cfg.path.front(), cfg.assembly.stackLength());
  const NmpcProblem none = controller.buildProblem(x, 1.0);
  controller.setPeople({ person(2.0, 1.5), person(3.0, -1.6, -0.3, 0.0) });
  const NmpcProblem two = controller.buildProblem(x, 1.0);
  EXPECT_EQ(none.numVariables(), two.numVariables());
  EXPECT_EQ(none.numConstraints(), two.numConstraints());
  EXPECT_EQ(two.person_slots, cfg.params.max_people);
  LinearSolverCounters after_first{};
  for (int i = 0; i < 60; ++i)
  {
    if (i == 1)
      after_first = linearSolverCounters();
    controller.setPeople(i % 20 < 10 ? std::vector<PersonPrediction>{}
                                     : std::vector<PersonPrediction>{ person(2.0, 1.5), person(3.0, -1.6, -0.3, 0.0) });
    const CycleOutput out = controller.step(x, BehaviorRequest{});
    ASSERT_TRUE(out.solved) << out.message;
    EXPECT_EQ(out.people, i % 20 < 10 ? 0 : 2);
    x = integrateUnicycles(x, out.command, cfg.params.control_period);
  }
  const LinearSolverCounters end = linearSolverCounters();
  EXPECT_EQ(end.analyses - after_first.analyses, 0) << "a symbolic analysis was redone";
  EXPECT_GT(end.analyses_reused - after_first.analyses_reused, 0);
}

TEST(PeopleClosedLoop, NoPeopleLeavesTheClosedLoopUnchanged)
{
  ClosedLoopConfig on = peopleConfig(5.0);
  on.max_time = 6.0;
  ClosedLoopConfig off = on;
  off.params.people_avoidance = false;
  const State start = assemblyAt(on.path.front(), on.assembly.stackLength());
  const ClosedLoopResult a = runClosedLoop(on, start), b = runClosedLoop(off, start);
  ASSERT_EQ(a.commands.size(), b.commands.size());
  for (std::size_t i = 0; i < a.commands.size(); ++i)
    for (int j = 0; j < 4; ++j)  // to rounding: SCOTCH's random state is process-wide (test_linear_solver)
      ASSERT_NEAR(a.commands[i][j], b.commands[i][j], 1e-9) << "cycle " << i;
  EXPECT_EQ(a.min_person_clearance, std::numeric_limits<double>::infinity());
}

/// Runs the straight path past `people(t)`, with and without people avoidance.
void expectPassesAtTheSocialDistance(const std::function<std::vector<PersonPrediction>(double)>& people, double length)
{
  ClosedLoopConfig cfg = peopleConfig(length);
  cfg.people = people;
  const State start = assemblyAt(cfg.path.front(), cfg.assembly.stackLength());
  const ClosedLoopResult r = runClosedLoop(cfg, start);
  EXPECT_TRUE(r.reached) << "final distance " << r.final_goal_distance;
  EXPECT_EQ(r.bound_violations, 0) << r.first_violation;
  EXPECT_GE(r.min_person_clearance, cfg.params.social_distance - kClearanceTolerance);
  for (double e : r.e_p)
    ASSERT_LE(std::abs(e), kMaxStretchNearPeople);
  ClosedLoopConfig blind = cfg;
  blind.params.people_avoidance = false;
  const ClosedLoopResult b = runClosedLoop(blind, start);
  EXPECT_TRUE(b.reached);
  EXPECT_LT(b.min_person_clearance, cfg.params.social_distance - 0.1) << "the scenario does not test the avoidance";
  std::printf("[ people ] min clearance %.3f m with avoidance (time to goal %.2f s, %d failures, %d fallbacks, last: "
              "%s), %.3f m without (%.2f s)\n",
              r.min_person_clearance, r.time_to_goal, r.failures, r.fallbacks,
              r.outputs.empty() ? "" : r.outputs.back().message.c_str(), b.min_person_clearance, b.time_to_goal);
}

TEST(PeopleClosedLoop, PassesAStandingPersonBesideThePathAtTheSocialDistance)
{
  const std::vector<PersonPrediction> standing = { person(5.0, 1.0) };
  expectPassesAtTheSocialDistance([standing](double) { return standing; }, 10.0);
}

TEST(PeopleClosedLoop, PassesAPersonWalkingTowardItAtTheSocialDistance)
{
  // Head-on along the path, 1.3 m to its side, 0.5 m/s.
  expectPassesAtTheSocialDistance(
      [](double t) { return std::vector<PersonPrediction>{ person(11.0 - 0.5 * t, -1.3, -0.5, 0.0) }; }, 10.0);
}

TEST(PeopleClosedLoop, APersonStandingOnThePathIsNotApproachedBeyondTheSocialDistance)
{
  // Passing would need a swerve of more than a metre: the NMPC (a local method) stops short instead,
  // keeping the distance; going around is the planner's and the behavior selector's decision.
  ClosedLoopConfig cfg = peopleConfig(10.0);
  cfg.max_time = 25.0;
  const std::vector<PersonPrediction> standing = { person(5.0, 0.3) };
  cfg.people = [standing](double) { return standing; };
  const State start = assemblyAt(cfg.path.front(), cfg.assembly.stackLength());
  const ClosedLoopResult r = runClosedLoop(cfg, start);
  EXPECT_EQ(r.bound_violations, 0) << r.first_violation;
  EXPECT_GE(r.min_person_clearance, cfg.params.social_distance - kClearanceTolerance);
  EXPECT_GT(r.final_state[0], 2.0) << "it did drive toward the person";
  // Held back by the person while the references run ahead, the soft stack-length constraint gives
  // (2-3 cm measured): the behavior selector holds the assembly in this situation (a known limitation).
  for (double e : r.e_p)
    ASSERT_LE(std::abs(e), kMaxStretchHeldBack);
  cfg.params.people_avoidance = false;
  EXPECT_LT(runClosedLoop(cfg, start).min_person_clearance, 0.0);
}

namespace
{
/// The closed loop past `people(t)` on a straight path of `length` [rad].
ClosedLoopResult runPast(const std::function<std::vector<PersonPrediction>(double)>& people, double length,
                         double max_time)
{
  ClosedLoopConfig cfg = peopleConfig(length);
  cfg.max_time = max_time;
  cfg.people = people;
  return runClosedLoop(cfg, assemblyAt(cfg.path.front(), cfg.assembly.stackLength()));
}
}  // namespace

TEST(PeopleClosedLoop, APersonWalkingIntoTheAssemblyNeverPushesABearingToTheJointLimit)
{
  // Head-on at 0.8 m/s, 0.6 m beside the path: the people terms push the leader aside. Without the stiff
  // bearing wall (w_bearing_hard) they pushed a bearing to 0.787 rad, past the 45 deg joint limit (the
  // follower's 45.2 deg and the detachment in populated_hall_crowd); with it the plan gives way instead.
  // The gap to a person who walks into the assembly is the behavior selector's (it stops and yields).
  constexpr double kJointLimit = 0.7854;
  const auto walker = [](double t) { return std::vector<PersonPrediction>{ person(9.0 - 0.8 * t, 0.6, -0.8, 0.0) }; };
  for (double y : { 0.3, 0.6 })
  {
    const auto at_y = [y](double t) { return std::vector<PersonPrediction>{ person(9.0 - 0.8 * t, y, -0.8, 0.0) }; };
    const ClosedLoopResult r = runPast(at_y, 10.0, 15.0);
    EXPECT_LT(r.max_bearing, kJointLimit - 0.06) << "person at y " << y;
    EXPECT_EQ(r.bound_violations, 0) << r.first_violation;
    EXPECT_GT(r.final_state[0], 5.0) << "it goes on once the person has passed";
  }
  const double deployed = kWBearingHard;
  kWBearingHard = 0.0;
  const ClosedLoopResult off = runPast(walker, 10.0, 15.0);
  kWBearingHard = deployed;
  EXPECT_GT(off.max_bearing, kJointLimit - 0.01) << "the scenario does not test the wall";
}
