// The MUMPS shim (linear_solver_stats.h): it is the dmumps_c libipopt calls, it keeps the symbolic
// analysis across ReOptimizeTNLP, and a kept analysis gives the same solves as a fresh one (to
// rounding: two fresh SCOTCH analyses of the same matrix already differ in the last bits, SCOTCH's
// random state being process-wide, so bit equality is not the criterion).
#include <gtest/gtest.h>

#include <IpUtils.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "trolley_nmpc/closed_loop.h"
#include "trolley_nmpc/linear_solver_stats.h"

using namespace trolley_nmpc;

namespace
{
/// Problems of the tracking experiment's first cycles, as the controller builds them.
std::vector<NmpcProblem> trackingProblems(const NmpcParams& params, int count)
{
  trolley::AssemblyParams assembly;
  NmpcController controller(params, assembly);
  const std::vector<Pose2> wp = trackingPath();
  controller.setPath(wp);
  State x = assemblyAt(wp.front(), assembly.stackLength());
  std::vector<NmpcProblem> out;
  Input u{};
  for (int i = 0; i < count; ++i)
  {
    NmpcProblem p = controller.buildProblem(x, 1.0);
    p.u_prev = u;
    out.push_back(p);
    // Move the state along as a plant would (a small forward step of both robots).
    u = { 0.05 * (i + 1), 0.0, 0.05 * (i + 1), 0.0 };
    x = integrateUnicycles(x, u, params.control_period);
  }
  return out;
}

NmpcParams testParams()
{
  NmpcParams params;
  params.max_cpu_time = 5.0;  // no time budget can change the result on a loaded machine
  params.cold_start_time = 5.0;
  return params;
}
}  // namespace

TEST(MumpsShim, InterceptsIpoptsCallsAndKeepsTheAnalysis)
{
  setAnalysisCache(true);
  const NmpcParams params = testParams();
  const std::vector<NmpcProblem> problems = trackingProblems(params, 6);
  NmpcSolver solver(params);
  const LinearSolverCounters c0 = linearSolverCounters();
  SolveResult first = solver.solve(problems[0], 0.0);
  ASSERT_TRUE(first.success) << first.status_text;
  const LinearSolverCounters c1 = linearSolverCounters();
  EXPECT_GT(c1.calls, c0.calls) << "libipopt's dmumps_c did not bind to trolley_nmpc_core's";
  EXPECT_EQ(c1.analyses - c0.analyses, 1);
  EXPECT_EQ(first.symbolic_analyses, 1);
  EXPECT_GE(first.kkt_factorizations, first.iterations);
  for (std::size_t i = 1; i < problems.size(); ++i)
  {
    const SolveResult r = solver.solve(problems[i], params.control_period / params.dt);
    ASSERT_TRUE(r.success) << i << ": " << r.status_text;
    EXPECT_TRUE(r.warm_start);
    EXPECT_EQ(r.symbolic_analyses, 0) << "solve " << i << " analysed the unchanged KKT structure again";
    EXPECT_GE(r.kkt_factorizations, 1);
  }
  const LinearSolverCounters c2 = linearSolverCounters();
  EXPECT_EQ(c2.analyses, c1.analyses);
  EXPECT_EQ(c2.analyses_reused - c1.analyses_reused, static_cast<std::int64_t>(problems.size() - 1));
}

TEST(MumpsShim, KeptAnalysisSolvesLikeAFreshOne)
{
  const NmpcParams params = testParams();
  const std::vector<NmpcProblem> problems = trackingProblems(params, 8);
  NmpcSolver kept(params), fresh(params);
  const double shift = params.control_period / params.dt;
  for (std::size_t i = 0; i < problems.size(); ++i)
  {
    setAnalysisCache(true);
    const SolveResult a = kept.solve(problems[i], i == 0 ? 0.0 : shift);
    setAnalysisCache(false);
    const SolveResult b = fresh.solve(problems[i], i == 0 ? 0.0 : shift);
    setAnalysisCache(true);
    ASSERT_TRUE(a.success && b.success) << i << ": " << a.status_text << " / " << b.status_text;
    EXPECT_EQ(b.symbolic_analyses, 1);
    EXPECT_EQ(a.iterations, b.iterations) << i;
    ASSERT_EQ(a.inputs.size(), b.inputs.size());
    for (std::size_t k = 0; k < a.inputs.size(); ++k)
      for (int j = 0; j < 4; ++j)
        EXPECT_NEAR(a.inputs[k][j], b.inputs[k][j], 1e-9) << "solve " << i << " stage " << k << " input " << j;
    EXPECT_NEAR(a.cost, b.cost, 1e-9 * std::max(1.0, std::abs(b.cost))) << i;
  }
}

TEST(MumpsShim, ADifferentStructureIsAnalysedAnew)
{
  setAnalysisCache(true);
  NmpcParams params = testParams();
  const std::vector<NmpcProblem> first_horizon = trackingProblems(params, 2);
  params.horizon = 12;
  const std::vector<NmpcProblem> other_horizon = trackingProblems(params, 2);
  NmpcSolver solver(params);
  ASSERT_TRUE(solver.solve(first_horizon[0], 0.0).success);
  const SolveResult r = solver.solve(other_horizon[0], 0.0);
  ASSERT_TRUE(r.success) << r.status_text;
  EXPECT_EQ(r.symbolic_analyses, 1);
}

TEST(IpoptClock, CpuTimeIsTheSteadyClockUnlessAsked)
{
  // Ipopt::CpuTime() is trolley_nmpc_core's (a monotone clock, no getrusage); with
  // setIpoptCpuClock(true) it is libipopt's again (process CPU time, also monotone).
  const double a = Ipopt::CpuTime();
  const double b = Ipopt::CpuTime();
  EXPECT_GE(b, a);
  EXPECT_EQ(Ipopt::SysTime(), 0.0);
  setIpoptCpuClock(true);
  EXPECT_GE(Ipopt::CpuTime(), 0.0);
  EXPECT_GE(Ipopt::SysTime(), 0.0);
  setIpoptCpuClock(false);
  EXPECT_EQ(Ipopt::SysTime(), 0.0);
}
