// Every hand-derived derivative of the NMPC TNLP against central finite differences at random points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "trolley_nmpc/nmpc_tnlp.h"
#include "trolley_nmpc/people.h"

using trolley_nmpc::NmpcProblem;
using trolley_nmpc::NmpcTnlp;

namespace
{
constexpr double kStep = 1e-6;    // central-difference step
constexpr double kRelTol = 1e-5;  // relative tolerance on each derivative entry
constexpr double kAbsTol = 1e-5;  // absolute floor

NmpcProblem randomProblem(std::mt19937& rng, int horizon, bool workspace, bool people)
{
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  NmpcProblem p;
  p.horizon = horizon;
  p.dt = 0.1;
  p.l = 1.5929;
  const double th = u(rng) * M_PI;
  p.x0 = { 0.8 * std::cos(th),  0.8 * std::sin(th),  th + 0.3 * u(rng),
           -0.8 * std::cos(th), -0.8 * std::sin(th), th + 0.3 * u(rng) };
  p.u_prev = { 0.3 * u(rng), 0.5 * u(rng), 0.3 * u(rng), 0.5 * u(rng) };
  p.v_max_leader.assign(horizon, 0.6);
  p.v_max_follower.assign(horizon, 0.7);
  p.du_first = { 0.02, 0.07, 0.02, 0.07 };
  p.du = { 0.06, 0.2, 0.06, 0.2 };
  p.weights = { 20.0 + u(rng), 15.0, 20.0, 18.0, 20.0, 0.2 + 0.1 * u(rng), 0.05, 0.02, 1e4, 1e4 };
  // Soft limit inside the random points' bearing range (+-0.5 rad): stages on both sides of it.
  p.weights.w_bearing = 800.0 + 100.0 * u(rng);
  p.weights.bearing_soft_limit = 0.25;
  p.weights.w_bearing_hard = 2000.0;  // the stiff wall, active on part of the stages too
  p.weights.bearing_hard_limit = 0.35;
  // Turning-in-place term active on part of the random inputs (|omega| <= 0.5, v in +-0.5).
  p.weights.w_turn = 50.0;
  p.weights.turn_rate_static = 0.1;
  p.weights.turn_per_speed = 0.8;
  p.refs.resize(horizon);
  for (auto& r : p.refs)
    r = { 0.8 + u(rng), u(rng), -0.8 + u(rng), u(rng) };
  p.workspace = workspace;
  if (workspace)
  {
    // The exact penalty w_l s_k on the slack (on while people are in the problem, issue 19): in f and grad f.
    p.weights.w_workspace_linear = 300.0;
    p.halfplanes.resize(horizon);
    for (auto& hs : p.halfplanes)
      for (auto& h : hs)
      {
        const double a = u(rng) * M_PI;
        h = { std::cos(a), std::sin(a), 1.0 + u(rng) };
      }
  }
  if (people)
  {
    // 4 slots, the last inactive; people scattered over the random points' area with reaches that make
    // part of the (body, person, stage) terms active and part inactive.
    // A moderate weight: the objective stays small enough for the central differences of f (roundoff).
    p.weights.w_person = 100.0 + 10.0 * u(rng);
    p.bodies = trolley_nmpc::bodyDiscs(trolley::AssemblyParams{}, 3);
    p.person_slots = 4;
    p.people.resize(static_cast<std::size_t>(horizon * p.person_slots));
    for (int k = 1; k <= horizon; ++k)
      for (int j = 0; j < p.person_slots; ++j)
      {
        trolley_nmpc::PersonStage& s = p.people[static_cast<std::size_t>((k - 1) * p.person_slots + j)];
        s = { 1.5 * u(rng), 1.5 * u(rng), j == 3 ? -1.0 : 0.8 + 0.4 * u(rng) };
      }
  }
  return p;
}

std::vector<double> randomPoint(std::mt19937& rng, const NmpcProblem& p)
{
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> z(static_cast<std::size_t>(p.numVariables()));
  for (int k = 1; k <= p.horizon; ++k)
  {
    const double th = u(rng) * M_PI;
    const double r = p.l * (1.0 + 0.1 * u(rng));
    const double cx = u(rng), cy = u(rng);
    z[p.ix(k, 0)] = cx + 0.5 * r * std::cos(th);
    z[p.ix(k, 1)] = cy + 0.5 * r * std::sin(th);
    z[p.ix(k, 2)] = th + 0.5 * u(rng);
    z[p.ix(k, 3)] = cx - 0.5 * r * std::cos(th);
    z[p.ix(k, 4)] = cy - 0.5 * r * std::sin(th);
    z[p.ix(k, 5)] = th + 0.5 * u(rng);  // |phi^F| < pi/2: away from the atan2 branch cut
    z[p.ie(k, 0)] = 0.1 * std::abs(u(rng));
    z[p.ie(k, 1)] = 0.1 * std::abs(u(rng));
    if (p.workspace)
      z[p.is(k)] = 0.1 * std::abs(u(rng));
  }
  for (int k = 0; k < p.horizon; ++k)
    for (int j = 0; j < 4; ++j)
      z[p.iu(k, j)] = 0.5 * u(rng);
  return z;
}

void expectNear(double analytic, double numeric, const std::string& what)
{
  EXPECT_NEAR(analytic, numeric, kAbsTol + kRelTol * std::abs(numeric)) << what;
}

/// (workspace constraints, people terms)
class Derivatives : public ::testing::TestWithParam<std::tuple<bool, bool>>
{};

/// Number of active (body, person, stage) terms at z: a people test that checks no term is vacuous.
int activePeopleTerms(const NmpcProblem& p, const std::vector<double>& z)
{
  int active = 0;
  for (int k = 1; k <= p.horizon; ++k)
  {
    const double* x = z.data() + p.ix(k, 0);
    for (int j = 0; j < p.person_slots; ++j)
      for (const trolley_nmpc::BodyDisc& b : p.bodies)
      {
        const trolley_nmpc::PersonStage& s = p.person(k, j);
        const double cx = x[3] + b.t * (x[0] - x[3]), cy = x[4] + b.t * (x[1] - x[4]);
        active += s.reach >= 0.0 && std::hypot(cx - s.x, cy - s.y) < b.radius + s.reach ? 1 : 0;
      }
  }
  return active;
}
}  // namespace

TEST_P(Derivatives, MatchFiniteDifferences)
{
  std::mt19937 rng(42);
  for (int trial = 0; trial < 5; ++trial)
  {
    const bool people = std::get<1>(GetParam());
    NmpcProblem p = randomProblem(rng, 6, std::get<0>(GetParam()), people);
    ASSERT_TRUE(p.consistent());
    Ipopt::SmartPtr<NmpcTnlp> tnlp = new NmpcTnlp(p);
    Ipopt::Index n = 0, m = 0, nj = 0, nh = 0;
    Ipopt::TNLP::IndexStyleEnum style;
    ASSERT_TRUE(tnlp->get_nlp_info(n, m, nj, nh, style));
    ASSERT_EQ(n, p.numVariables());
    ASSERT_EQ(m, p.numConstraints());
    std::vector<double> z = randomPoint(rng, p);
    if (people)
    {
      const int active = activePeopleTerms(p, z);
      EXPECT_GT(active, 10) << "too few active people terms to test them";
      EXPECT_LT(active, p.horizon * 3 * 5) << "every people term active: the inactive branch is not tested";
    }

    // Gradient.
    std::vector<double> grad(n);
    ASSERT_TRUE(tnlp->eval_grad_f(n, z.data(), true, grad.data()));
    for (int i = 0; i < n; ++i)
    {
      std::vector<double> zp = z, zm = z;
      zp[i] += kStep;
      zm[i] -= kStep;
      double fp = 0.0, fm = 0.0;
      ASSERT_TRUE(tnlp->eval_f(n, zp.data(), true, fp));
      ASSERT_TRUE(tnlp->eval_f(n, zm.data(), true, fm));
      expectNear(grad[i], (fp - fm) / (2 * kStep), "grad_f[" + std::to_string(i) + "]");
    }

    // Jacobian: structure unique, values against differences of g.
    std::vector<Ipopt::Index> jr(nj), jc(nj);
    std::vector<double> jv(nj);
    ASSERT_TRUE(tnlp->eval_jac_g(n, nullptr, true, m, nj, jr.data(), jc.data(), nullptr));
    ASSERT_TRUE(tnlp->eval_jac_g(n, z.data(), true, m, nj, nullptr, nullptr, jv.data()));
    std::vector<double> dense(static_cast<std::size_t>(n) * m, 0.0);
    std::set<std::pair<int, int>> seen;
    for (int e = 0; e < nj; ++e)
    {
      ASSERT_TRUE(seen.insert({ jr[e], jc[e] }).second) << "duplicate Jacobian entry " << jr[e] << "," << jc[e];
      ASSERT_GE(jr[e], 0);
      ASSERT_LT(jr[e], m);
      ASSERT_GE(jc[e], 0);
      ASSERT_LT(jc[e], n);
      dense[static_cast<std::size_t>(jr[e]) * n + jc[e]] = jv[e];
    }
    for (int i = 0; i < n; ++i)
    {
      std::vector<double> zp = z, zm = z, gp(m), gm(m);
      zp[i] += kStep;
      zm[i] -= kStep;
      ASSERT_TRUE(tnlp->eval_g(n, zp.data(), true, m, gp.data()));
      ASSERT_TRUE(tnlp->eval_g(n, zm.data(), true, m, gm.data()));
      for (int c = 0; c < m; ++c)
        expectNear(dense[static_cast<std::size_t>(c) * n + i], (gp[c] - gm[c]) / (2 * kStep),
                   "jac[" + std::to_string(c) + "," + std::to_string(i) + "]");
    }

    // Hessian of the Lagrangian: lower triangle, unique, against differences of the Lagrangian gradient.
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> lambda(m);
    for (double& l : lambda)
      l = u(rng);
    const double sigma = 0.7;
    std::vector<Ipopt::Index> hr(nh), hc(nh);
    std::vector<double> hv(nh);
    ASSERT_TRUE(tnlp->eval_h(n, nullptr, true, sigma, m, nullptr, true, nh, hr.data(), hc.data(), nullptr));
    ASSERT_TRUE(tnlp->eval_h(n, z.data(), true, sigma, m, lambda.data(), true, nh, nullptr, nullptr, hv.data()));
    std::vector<double> hd(static_cast<std::size_t>(n) * n, 0.0);
    seen.clear();
    for (int e = 0; e < nh; ++e)
    {
      ASSERT_GE(hr[e], hc[e]) << "Hessian entry above the diagonal";
      ASSERT_TRUE(seen.insert({ hr[e], hc[e] }).second) << "duplicate Hessian entry";
      hd[static_cast<std::size_t>(hr[e]) * n + hc[e]] = hv[e];
      hd[static_cast<std::size_t>(hc[e]) * n + hr[e]] = hv[e];
    }
    auto lagrangianGradient = [&](const std::vector<double>& zz) {
      std::vector<double> gl(n), jvals(nj);
      tnlp->eval_grad_f(n, zz.data(), true, gl.data());
      for (double& v : gl)
        v *= sigma;
      tnlp->eval_jac_g(n, zz.data(), true, m, nj, nullptr, nullptr, jvals.data());
      for (int e = 0; e < nj; ++e)
        gl[jc[e]] += lambda[jr[e]] * jvals[e];
      return gl;
    };
    for (int i = 0; i < n; ++i)
    {
      std::vector<double> zp = z, zm = z;
      zp[i] += kStep;
      zm[i] -= kStep;
      const std::vector<double> gp = lagrangianGradient(zp), gm = lagrangianGradient(zm);
      for (int j = 0; j < n; ++j)
        expectNear(hd[static_cast<std::size_t>(j) * n + i], (gp[j] - gm[j]) / (2 * kStep),
                   "hess[" + std::to_string(j) + "," + std::to_string(i) + "]");
    }
  }
}

INSTANTIATE_TEST_SUITE_P(WorkspaceAndPeople, Derivatives, ::testing::Combine(::testing::Bool(), ::testing::Bool()));

TEST(LeaderBearing, MatchesDefinition)
{
  const double x[6] = { 1.0, 2.0, 0.7, -0.2, 1.1, -0.3 };
  const double expected = 0.7 - std::atan2(2.0 - 1.1, 1.0 + 0.2);
  EXPECT_NEAR(trolley_nmpc::leaderBearing(x), expected, 1e-12);
}

TEST(FollowerBearing, MatchesDefinition)
{
  // phi^F = thF - atan2(yL - yF, xL - xF), wrapped.
  const double x[6] = { 1.0, 2.0, 0.3, -0.5, 1.0, 0.9 };
  const double expected = std::remainder(0.9 - std::atan2(1.0, 1.5), 2.0 * M_PI);
  EXPECT_NEAR(trolley_nmpc::followerBearing(x), expected, 1e-12);
}
