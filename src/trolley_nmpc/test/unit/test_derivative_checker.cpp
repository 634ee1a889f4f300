// Ipopt's own derivative checker (derivative_test second-order) on the NMPC TNLP: fails on any error.
#include <gtest/gtest.h>

#include <string>

#include "trolley_nmpc/closed_loop.h"

using namespace trolley_nmpc;

namespace
{
/// Runs one solve with the derivative checker and returns Ipopt's console output.
std::string checkDerivatives(bool workspace, bool people)
{
  NmpcParams params;
  params.max_cpu_time = 5.0;
  params.horizon = 8;  // keeps the checker's n + n^2 evaluations quick
  // Forward differences of f lose digits in proportion to f: a moderate people weight, people placed so
  // that the violations are modest (< 0.3 m), keep f small enough for the checker's tolerance.
  params.w_person = 50.0;
  params.people_avoidance = true;  // off by default (config/nmpc.yaml)
  trolley::AssemblyParams assembly;
  NmpcController controller(params, assembly);
  const std::vector<Pose2> wp = trackingPath();
  controller.setPath(wp);
  if (workspace)
  {
    trolley::Grid g;
    g.width = 160;
    g.height = 160;
    g.resolution = 0.05;
    g.origin_x = -2.0;
    g.origin_y = -2.0;
    g.data.assign(static_cast<std::size_t>(g.width * g.height), 0);
    controller.setMap(g);
  }
  // A state off the path, stretched and turned, so that every term is active and nonzero.
  State x = assemblyAt(wp.front(), assembly.stackLength() + 0.03);
  x[1] += 0.05;
  x[2] += 0.2;
  x[5] -= 0.15;
  if (people)
  {
    // Two people inside the reach of several bodies (one walking across), so the people terms are active.
    PersonPrediction a, b;
    a.x = x[0] + 0.5;
    a.y = x[1] + 1.3;
    b.x = 0.5 * (x[0] + x[3]);
    b.y = 0.5 * (x[1] + x[4]) - 1.7;
    b.vy = 0.4;
    controller.setPeople({ a, b });
    EXPECT_LT(minPersonClearance(x, bodyDiscs(assembly, params.stack_discs), { a, b }), params.social_distance);
  }
  NmpcProblem problem = controller.buildProblem(x, 1.0);
  EXPECT_EQ(problem.person_slots, params.max_people);
  EXPECT_EQ(problem.people.empty(), false);
  problem.u_prev = { 0.2, 0.1, 0.25, -0.1 };
  EXPECT_EQ(problem.workspace, workspace);
  // With people and a corridor the slack's exact penalty is on (issue 19), so the checker covers it too.
  EXPECT_EQ(problem.weights.w_workspace_linear, workspace && people ? params.w_workspace_linear : 0.0);
  NmpcSolver solver(params);
  EXPECT_TRUE(solver.setOption("derivative_test", std::string("second-order")));
  EXPECT_TRUE(solver.setOption("derivative_test_tol", 1e-4));
  // Forward differences: the slacks start at 0 where w eps^2 (w = 1e4) has curvature 2e4, so the
  // default step 1e-8 alone gives an error of 1e-4; 1e-9 keeps truncation and roundoff below tol.
  EXPECT_TRUE(solver.setOption("derivative_test_perturbation", 1e-9));
  EXPECT_TRUE(solver.setOption("print_level", 5));
  EXPECT_TRUE(solver.setOption("max_iter", 1));
  // Check at the starting point itself: Ipopt's default random perturbation (radius 10) reaches
  // points where the objective is ~1e7 and forward differences lose every digit.
  EXPECT_TRUE(solver.setOption("point_perturbation_radius", 0.0));
  testing::internal::CaptureStdout();
  solver.solve(problem, 0.0);
  return testing::internal::GetCapturedStdout();
}
}  // namespace

TEST(IpoptDerivativeChecker, SecondOrderNoErrors)
{
  for (bool workspace : { false, true })
    for (bool people : { false, true })
    {
      const std::string out = checkDerivatives(workspace, people);
      ASSERT_NE(out.find("Starting derivative checker for second derivatives"), std::string::npos)
          << "derivative checker did not run:\n"
          << out.substr(0, 2000);
      EXPECT_EQ(out.find("Derivative checker detected"), std::string::npos)
          << "errors reported (workspace " << workspace << ", people " << people << "):\n"
          << out.substr(0, 6000);
      EXPECT_NE(out.find("No errors detected by derivative checker"), std::string::npos) << out.substr(0, 2000);
    }
}
