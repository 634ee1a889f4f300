#include "trolley_nmpc/nmpc_tnlp.h"

#include "nmpc_tnlp_terms.h"
#include "trolley_nmpc/people.h"

#include <algorithm>
#include <cmath>

namespace trolley_nmpc
{
namespace
{
constexpr double kInf = 2.0e19;  // beyond Ipopt's nlp_{lower,upper}_bound_inf (1e19)

using detail::bearingCost;
using detail::bearingLimitCost;
using detail::TripletWriter;
using detail::TurnExcess;
using detail::turnExcess;

/// Bearing of a robot with heading x6[theta_index] to the stack axis (follower -> leader), as atan2 of
/// the axis rotated into the robot frame: theta - atan2(dy, dx), smooth for |bearing| < pi [rad].
double bearing(const double* x6, int theta_index)
{
  const double dx = x6[0] - x6[3], dy = x6[1] - x6[4];
  const double c = std::cos(x6[theta_index]), s = std::sin(x6[theta_index]);
  return std::atan2(s * dx - c * dy, c * dx + s * dy);
}
}  // namespace

double followerBearing(const double* x6)
{
  return bearing(x6, 5);
}

double leaderBearing(const double* x6)
{
  return bearing(x6, 2);
}

bool NmpcProblem::consistent() const
{
  const std::size_t t = static_cast<std::size_t>(horizon);
  if (horizon < 1 || refs.size() != t || v_max_leader.size() != t || v_max_follower.size() != t ||
      (workspace && halfplanes.size() != t))
    return false;
  auto finite = [](double v) { return std::isfinite(v); };
  if (!std::all_of(x0.begin(), x0.end(), finite) || !std::all_of(u_prev.begin(), u_prev.end(), finite) ||
      !std::isfinite(dt) || !std::isfinite(l) || !(l > 0.0) || !(dt > 0.0))
    return false;
  // Bounds that cannot be met (lower > upper in get_bounds_info) are inconsistent, not a hard problem.
  auto nonneg = [](double v) { return v >= 0.0; };
  if (!(w_max_leader >= 0.0) || !(w_max_follower >= 0.0) || !(max_reverse_speed >= 0.0) ||
      !std::all_of(du_first.begin(), du_first.end(), nonneg) || !std::all_of(du.begin(), du.end(), nonneg) ||
      !std::all_of(v_max_leader.begin(), v_max_leader.end(), nonneg) ||
      !std::all_of(v_max_follower.begin(), v_max_follower.end(), nonneg))
    return false;
  for (std::size_t k = 0; k < t; ++k)
  {
    if (!finite(refs[k].xL) || !finite(refs[k].yL) || !finite(refs[k].xF) || !finite(refs[k].yF) ||
        !finite(v_max_leader[k]) || !finite(v_max_follower[k]))
      return false;
    if (workspace)
      for (const HalfPlane& h : halfplanes[k])
        if (!finite(h.ax) || !finite(h.ay) || !finite(h.b))
          return false;
  }
  if (person_slots < 0 || people.size() != t * static_cast<std::size_t>(person_slots) ||
      !std::isfinite(weights.w_person))
    return false;
  for (const PersonStage& s : people)
    if (!finite(s.x) || !finite(s.y) || !finite(s.reach))
      return false;
  for (const BodyDisc& b : bodies)
    if (!(b.t >= 0.0 && b.t <= 1.0) || !(b.radius >= 0.0) || !finite(b.radius))
      return false;
  return true;
}

void NmpcTnlp::setStart(std::vector<double> x, std::vector<double> z_l, std::vector<double> z_u,
                        std::vector<double> lambda, bool with_multipliers)
{
  start_x_ = std::move(x);
  start_zl_ = std::move(z_l);
  start_zu_ = std::move(z_u);
  start_lambda_ = std::move(lambda);
  start_multipliers_ = with_multipliers;
}

int NmpcTnlp::jacobianNonzeros() const
{
  const int t = problem_.horizon;
  // dynamics: 12 (k = 0) + 22 per later stage; distance 6 per stage (4 positions, a_k, b_k); rate 8 per
  // stage k >= 1; workspace 2 * (3 + 3 + 5) per stage.
  return 12 + 22 * (t - 1) + 6 * t + 8 * (t - 1) + (problem_.workspace ? 22 * t : 0);
}

int NmpcTnlp::hessianNonzeros() const
{
  const int t = problem_.horizon;
  // x_k blocks 21, (v, theta) couplings 2, u diagonal 4 + (v, omega) couplings 2, (a_k, b_k) block 3, s_k 1.
  return 21 * t + 2 * (t - 1) + 6 * t + 3 * t + (problem_.workspace ? t : 0);
}

bool NmpcTnlp::get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                            IndexStyleEnum& index_style)
{
  n = problem_.numVariables();
  m = problem_.numConstraints();
  nnz_jac_g = jacobianNonzeros();
  nnz_h_lag = hessianNonzeros();
  index_style = C_STYLE;
  return true;
}

bool NmpcTnlp::get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m,
                               Ipopt::Number* g_l, Ipopt::Number* g_u)
{
  const NmpcProblem& p = problem_;
  const int t = p.horizon;
  if (n != p.numVariables() || m != p.numConstraints())
    return false;
  std::fill(x_l, x_l + n, -kInf);
  std::fill(x_u, x_u + n, kInf);
  for (int k = 0; k < t; ++k)
  {
    const double bounds[4] = { p.v_max_leader[k], p.w_max_leader, p.v_max_follower[k], p.w_max_follower };
    for (int j = 0; j < 4; ++j)
    {
      const double lo = (j == 0 || j == 2) ? -std::min(bounds[j], p.max_reverse_speed) : -bounds[j];
      const double hi = bounds[j];
      x_l[p.iu(k, j)] = lo;
      x_u[p.iu(k, j)] = hi;
      if (k == 0)
      {
        // First step from the last applied command (eq. 5f): a box on u_0, merged with the velocity bound.
        x_l[p.iu(0, j)] = std::max(lo, p.u_prev[j] - p.du_first[j]);
        x_u[p.iu(0, j)] = std::min(hi, p.u_prev[j] + p.du_first[j]);
        // The two boxes may not meet: the limit dropped below the last command by more than one step
        // (reverse no longer allowed at a cusp, a lower speed limit). The velocity limit wins: u_0 is its
        // end nearest the last command (the rate bound is exceeded once). Ipopt 3.11 must never see
        // lower > upper: its TNLPAdapter then crashes in FinalizeSolution (soak, 2026-12-25).
        if (x_l[p.iu(0, j)] > x_u[p.iu(0, j)])
          x_l[p.iu(0, j)] = x_u[p.iu(0, j)] = p.u_prev[j] < lo ? lo : hi;
      }
    }
  }
  for (int k = 1; k <= t; ++k)
  {
    x_l[p.ie(k, 0)] = 0.0;  // a_k >= 0, b_k >= 0: |r_k - l| <= eps_k and eps_k >= 0
    x_l[p.ie(k, 1)] = 0.0;
    if (p.workspace)
      x_l[p.is(k)] = 0.0;
  }
  for (int k = 0; k < t; ++k)
    for (int j = 0; j < 6; ++j)
      g_l[p.cDyn(k, j)] = g_u[p.cDyn(k, j)] = 0.0;
  for (int k = 1; k <= t; ++k)
    g_l[p.cDist(k)] = g_u[p.cDist(k)] = p.l;
  for (int k = 1; k < t; ++k)
    for (int j = 0; j < 4; ++j)
    {
      g_l[p.cRate(k, j)] = -p.du[j];
      g_u[p.cRate(k, j)] = p.du[j];
    }
  if (p.workspace)
    for (int k = 1; k <= t; ++k)
      for (int j = 0; j < 6; ++j)
      {
        g_l[p.cWork(k, j)] = -kInf;
        g_u[p.cWork(k, j)] = p.halfplanes[k - 1][j].b;
      }
  return true;
}

bool NmpcTnlp::get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number* z_L,
                                  Ipopt::Number* z_U, Ipopt::Index m, bool init_lambda, Ipopt::Number* lambda)
{
  const std::size_t sn = static_cast<std::size_t>(n), sm = static_cast<std::size_t>(m);
  if (init_x)
  {
    if (start_x_.size() != sn)
      return false;
    std::copy(start_x_.begin(), start_x_.end(), x);
  }
  if (init_z || init_lambda)
  {
    if (!start_multipliers_ || start_zl_.size() != sn || start_zu_.size() != sn || start_lambda_.size() != sm)
      return false;
    if (init_z)
    {
      std::copy(start_zl_.begin(), start_zl_.end(), z_L);
      std::copy(start_zu_.begin(), start_zu_.end(), z_U);
    }
    if (init_lambda)
      std::copy(start_lambda_.begin(), start_lambda_.end(), lambda);
  }
  return true;
}

bool NmpcTnlp::eval_f(Ipopt::Index /*n*/, const Ipopt::Number* z, bool /*new_x*/, Ipopt::Number& obj_value)
{
  const NmpcProblem& p = problem_;
  const Weights& w = p.weights;
  const int t = p.horizon;
  double f = 0.0;
  for (int k = 0; k < t; ++k)
  {
    const double* u = z + p.iu(k, 0);
    f += w.r_v * (u[0] * u[0] + u[2] * u[2]) + w.r_w * (u[1] * u[1] + u[3] * u[3]);
    const double el = turnExcess(w, u[0], u[1]).e, ef = turnExcess(w, u[2], u[3]).e;
    f += w.w_turn * (el * el + ef * ef);
  }
  for (int k = 1; k <= t; ++k)
  {
    const double* xk = stateAt(z, k);
    const StageReference& ref = p.refs[k - 1];
    const double wl = w.q_leader + (k == t ? w.p_leader : 0.0);
    const double wf = w.q_follower + (k == t ? w.p_follower : 0.0);
    const double exl = xk[0] - ref.xL, eyl = xk[1] - ref.yL, exf = xk[3] - ref.xF, eyf = xk[4] - ref.yF;
    f += wl * (exl * exl + eyl * eyl) + wf * (exf * exf + eyf * eyf);
    const double dx = xk[0] - xk[3], dy = xk[1] - xk[4];
    const double g = dx * dx + dy * dy - p.l * p.l;
    const double phi = followerBearing(xk);
    const double eps = p.eps(z, k);
    f += w.lambda_r * g * g + w.lambda_phi * phi * phi + w.w_eps * eps * eps + bearingLimitCost(w, leaderBearing(xk)) +
         bearingLimitCost(w, phi);
    if (p.workspace)
      f += (w.w_workspace * z[p.is(k)] + w.w_workspace_linear) * z[p.is(k)];
    addPeopleTerms(p, k, xk, 1.0, &f, nullptr, nullptr);
  }
  obj_value = f;
  return std::isfinite(f);
}

bool NmpcTnlp::eval_grad_f(Ipopt::Index n, const Ipopt::Number* z, bool /*new_x*/, Ipopt::Number* grad)
{
  const NmpcProblem& p = problem_;
  const Weights& w = p.weights;
  const int t = p.horizon;
  std::fill(grad, grad + n, 0.0);
  for (int k = 0; k < t; ++k)
  {
    const double* u = z + p.iu(k, 0);
    grad[p.iu(k, 0)] = 2.0 * w.r_v * u[0];
    grad[p.iu(k, 1)] = 2.0 * w.r_w * u[1];
    grad[p.iu(k, 2)] = 2.0 * w.r_v * u[2];
    grad[p.iu(k, 3)] = 2.0 * w.r_w * u[3];
    for (int r = 0; r < 2; ++r)
    {
      const TurnExcess te = turnExcess(w, u[2 * r], u[2 * r + 1]);
      grad[p.iu(k, 2 * r)] -= 2.0 * w.w_turn * te.e * w.turn_per_speed;
      grad[p.iu(k, 2 * r + 1)] += 2.0 * w.w_turn * te.e * te.sign;
    }
  }
  for (int k = 1; k <= t; ++k)
  {
    const double* xk = stateAt(z, k);
    const StageReference& ref = p.refs[k - 1];
    const double wl = w.q_leader + (k == t ? w.p_leader : 0.0);
    const double wf = w.q_follower + (k == t ? w.p_follower : 0.0);
    const double dx = xk[0] - xk[3], dy = xk[1] - xk[4];
    const double rho2 = std::max(dx * dx + dy * dy, 1e-12);
    const double g = rho2 - p.l * p.l;
    // d/dphi of lambda_phi (phi^F)^2 + the bearing limit; d phi / d(dx, dy, th) = (dy/rho2, -dx/rho2, 1).
    const double cf = bearingCost(w, followerBearing(xk), w.lambda_phi).d1;
    const double cl = bearingCost(w, leaderBearing(xk), 0.0).d1;
    // d/d(dx), d/d(dy) of lambda_r g^2 and the bearing terms.
    const double gdx = 4.0 * w.lambda_r * g * dx + (cf + cl) * dy / rho2;
    const double gdy = 4.0 * w.lambda_r * g * dy - (cf + cl) * dx / rho2;
    grad[p.ix(k, 0)] = 2.0 * wl * (xk[0] - ref.xL) + gdx;
    grad[p.ix(k, 1)] = 2.0 * wl * (xk[1] - ref.yL) + gdy;
    grad[p.ix(k, 2)] = cl;
    grad[p.ix(k, 3)] = 2.0 * wf * (xk[3] - ref.xF) - gdx;
    grad[p.ix(k, 4)] = 2.0 * wf * (xk[4] - ref.yF) - gdy;
    grad[p.ix(k, 5)] = cf;
    addPeopleTerms(p, k, xk, 1.0, nullptr, grad + p.ix(k, 0), nullptr);
    // w eps^2 with eps = (a + b) / 2: d/da = d/db = w eps.
    grad[p.ie(k, 0)] = grad[p.ie(k, 1)] = w.w_eps * p.eps(z, k);
    if (p.workspace)
      grad[p.is(k)] = 2.0 * w.w_workspace * z[p.is(k)] + w.w_workspace_linear;
  }
  return true;
}

bool NmpcTnlp::eval_g(Ipopt::Index /*n*/, const Ipopt::Number* z, bool /*new_x*/, Ipopt::Index /*m*/, Ipopt::Number* g)
{
  const NmpcProblem& p = problem_;
  const int t = p.horizon;
  for (int k = 0; k < t; ++k)
  {
    const double* xk = stateAt(z, k);
    const double* xn = z + p.ix(k + 1, 0);
    const double* u = z + p.iu(k, 0);
    g[p.cDyn(k, 0)] = xn[0] - xk[0] - p.dt * u[0] * std::cos(xk[2]);
    g[p.cDyn(k, 1)] = xn[1] - xk[1] - p.dt * u[0] * std::sin(xk[2]);
    g[p.cDyn(k, 2)] = xn[2] - xk[2] - p.dt * u[1];
    g[p.cDyn(k, 3)] = xn[3] - xk[3] - p.dt * u[2] * std::cos(xk[5]);
    g[p.cDyn(k, 4)] = xn[4] - xk[4] - p.dt * u[2] * std::sin(xk[5]);
    g[p.cDyn(k, 5)] = xn[5] - xk[5] - p.dt * u[3];
    if (k >= 1)
      for (int j = 0; j < 4; ++j)
        g[p.cRate(k, j)] = u[j] - z[p.iu(k - 1, j)];
  }
  for (int k = 1; k <= t; ++k)
  {
    const double* xk = stateAt(z, k);
    const double r = std::hypot(xk[0] - xk[3], xk[1] - xk[4]);
    g[p.cDist(k)] = r + 0.5 * (z[p.ie(k, 0)] - z[p.ie(k, 1)]);
    if (p.workspace)
    {
      const double s = z[p.is(k)];
      const double pts[3][2] = { { xk[0], xk[1] }, { xk[3], xk[4] }, { 0.5 * (xk[0] + xk[3]), 0.5 * (xk[1] + xk[4]) } };
      for (int j = 0; j < 6; ++j)
      {
        const HalfPlane& h = p.halfplanes[k - 1][j];
        g[p.cWork(k, j)] = h.ax * pts[j / 2][0] + h.ay * pts[j / 2][1] - s;
      }
    }
  }
  return true;
}

bool NmpcTnlp::eval_jac_g(Ipopt::Index /*n*/, const Ipopt::Number* z, bool /*new_x*/, Ipopt::Index /*m*/,
                          Ipopt::Index nele_jac, Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values)
{
  const NmpcProblem& p = problem_;
  const int t = p.horizon;
  if (values != nullptr && z == nullptr)
    return false;
  TripletWriter jac(iRow, jCol, values);
  const bool vals = values != nullptr;
  const double dt = p.dt;
  for (int k = 0; k < t; ++k)
  {
    const double* xk = vals ? stateAt(z, k) : nullptr;
    const double* u = vals ? z + p.iu(k, 0) : nullptr;
    const double cl = vals ? std::cos(xk[2]) : 0.0, sl = vals ? std::sin(xk[2]) : 0.0;
    const double cf = vals ? std::cos(xk[5]) : 0.0, sf = vals ? std::sin(xk[5]) : 0.0;
    const double vl = vals ? u[0] : 0.0, vf = vals ? u[2] : 0.0;
    for (int j = 0; j < 6; ++j)
    {
      const int row = p.cDyn(k, j);
      jac.add(row, p.ix(k + 1, j), 1.0);
      if (k >= 1)
        jac.add(row, p.ix(k, j), -1.0);
      switch (j)
      {
        case 0:
          if (k >= 1)
            jac.add(row, p.ix(k, 2), dt * vl * sl);
          jac.add(row, p.iu(k, 0), -dt * cl);
          break;
        case 1:
          if (k >= 1)
            jac.add(row, p.ix(k, 2), -dt * vl * cl);
          jac.add(row, p.iu(k, 0), -dt * sl);
          break;
        case 2:
          jac.add(row, p.iu(k, 1), -dt);
          break;
        case 3:
          if (k >= 1)
            jac.add(row, p.ix(k, 5), dt * vf * sf);
          jac.add(row, p.iu(k, 2), -dt * cf);
          break;
        case 4:
          if (k >= 1)
            jac.add(row, p.ix(k, 5), -dt * vf * cf);
          jac.add(row, p.iu(k, 2), -dt * sf);
          break;
        default:
          jac.add(row, p.iu(k, 3), -dt);
          break;
      }
    }
  }
  for (int k = 1; k <= t; ++k)
  {
    double nx = 0.0, ny = 0.0;
    if (vals)
    {
      const double* xk = stateAt(z, k);
      const double dx = xk[0] - xk[3], dy = xk[1] - xk[4];
      const double r = std::max(std::hypot(dx, dy), 1e-9);
      nx = dx / r;
      ny = dy / r;
    }
    const int row = p.cDist(k);
    jac.add(row, p.ix(k, 0), nx);
    jac.add(row, p.ix(k, 1), ny);
    jac.add(row, p.ix(k, 3), -nx);
    jac.add(row, p.ix(k, 4), -ny);
    jac.add(row, p.ie(k, 0), 0.5);
    jac.add(row, p.ie(k, 1), -0.5);
  }
  for (int k = 1; k < t; ++k)
    for (int j = 0; j < 4; ++j)
    {
      jac.add(p.cRate(k, j), p.iu(k, j), 1.0);
      jac.add(p.cRate(k, j), p.iu(k - 1, j), -1.0);
    }
  if (p.workspace)
    for (int k = 1; k <= t; ++k)
      for (int j = 0; j < 6; ++j)
      {
        const HalfPlane& h = p.halfplanes[k - 1][j];
        const int row = p.cWork(k, j);
        const int point = j / 2;
        if (point == 0 || point == 2)
        {
          const double f = point == 2 ? 0.5 : 1.0;
          jac.add(row, p.ix(k, 0), f * h.ax);
          jac.add(row, p.ix(k, 1), f * h.ay);
        }
        if (point == 1 || point == 2)
        {
          const double f = point == 2 ? 0.5 : 1.0;
          jac.add(row, p.ix(k, 3), f * h.ax);
          jac.add(row, p.ix(k, 4), f * h.ay);
        }
        jac.add(row, p.is(k), -1.0);
      }
  return jac.count() == nele_jac;
}

void NmpcTnlp::startClock(double budget_s)
{
  deadline_ = std::chrono::steady_clock::now() +
              std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(budget_s));
  timed_out_ = false;
}

bool NmpcTnlp::intermediate_callback(Ipopt::AlgorithmMode /*mode*/, Ipopt::Index /*iter*/, Ipopt::Number /*obj_value*/,
                                     Ipopt::Number /*inf_pr*/, Ipopt::Number /*inf_du*/, Ipopt::Number /*mu*/,
                                     Ipopt::Number /*d_norm*/, Ipopt::Number /*regularization_size*/,
                                     Ipopt::Number /*alpha_du*/, Ipopt::Number /*alpha_pr*/, Ipopt::Index /*ls_trials*/,
                                     const Ipopt::IpoptData* /*ip_data*/, Ipopt::IpoptCalculatedQuantities* /*ip_cq*/)
{
  if (std::chrono::steady_clock::now() > deadline_)
  {
    timed_out_ = true;
    return false;  // Ipopt returns User_Requested_Stop
  }
  return true;
}

void NmpcTnlp::finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                                 const Ipopt::Number* z_L, const Ipopt::Number* z_U, Ipopt::Index m,
                                 const Ipopt::Number* /*g*/, const Ipopt::Number* lambda, Ipopt::Number obj_value,
                                 const Ipopt::IpoptData* /*ip_data*/, Ipopt::IpoptCalculatedQuantities* /*ip_cq*/)
{
  solution_.available = x != nullptr;
  solution_.status = static_cast<int>(status);
  solution_.objective = obj_value;
  if (x == nullptr)
    return;
  solution_.x.assign(x, x + n);
  solution_.z_l.assign(z_L, z_L + n);
  solution_.z_u.assign(z_U, z_U + n);
  solution_.lambda.assign(lambda, lambda + m);
}

}  // namespace trolley_nmpc
