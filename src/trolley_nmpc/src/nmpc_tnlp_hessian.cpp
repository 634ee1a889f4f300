// The TNLP's Hessian of the Lagrangian (eval_h): exact second derivatives of the objective (formation and
// bearing terms, tracking, people, inputs, slacks) and of the dynamics and distance constraints. Split from
// nmpc_tnlp.cpp (the other callbacks); the structure must match NmpcTnlp::hessianNonzeros.
#include "trolley_nmpc/nmpc_tnlp.h"

#include "nmpc_tnlp_terms.h"
#include "trolley_nmpc/people.h"

#include <algorithm>
#include <cmath>

namespace trolley_nmpc
{
namespace
{
using detail::BearingCost;
using detail::bearingCost;
using detail::TripletWriter;
using detail::TurnExcess;
using detail::turnExcess;

/// Second derivatives of the formation terms of one stage over (dx, dy, thL, thF), dx = xL - xF.
struct PairHessian
{
  double xx{ 0.0 }, xy{ 0.0 }, yy{ 0.0 };     // d2/d(dx,dy)
  double xt{ 0.0 }, yt{ 0.0 }, tt{ 0.0 };     // with thF
  double xtl{ 0.0 }, ytl{ 0.0 }, ttl{ 0.0 };  // with thL
};

/// Formation terms' Hessian: lambda_r (r^2-l^2)^2 + lambda_phi phi^2 + the bearing limit, scaled by
/// obj_factor, plus the distance constraint's multiplier times the Hessian of r.
PairHessian pairHessian(const NmpcProblem& p, const double* xk, double obj_factor, double lambda_dist)
{
  const double dx = xk[0] - xk[3], dy = xk[1] - xk[4];
  const double rho2 = std::max(dx * dx + dy * dy, 1e-12);
  const double g = rho2 - p.l * p.l;
  PairHessian h;
  // lambda_r: 2 lr (grad g grad g^T + g hess g), grad g = 2 (dx, dy), hess g = 2 I.
  const double lr = obj_factor * p.weights.lambda_r;
  h.xx += 2.0 * lr * (4.0 * dx * dx + 2.0 * g);
  h.xy += 2.0 * lr * (4.0 * dx * dy);
  h.yy += 2.0 * lr * (4.0 * dy * dy + 2.0 * g);
  // A cost c(phi) of a bearing phi = th - atan2(dy, dx): c'' grad phi grad phi^T + c' hess phi, with
  // grad phi = (dy/rho2, -dx/rho2, 1) and hess phi = -hess atan2(dy, dx) = -[2 dx dy, dy^2 - dx^2; .,
  // -2 dx dy] / rho2^2 (zero in th). Follower: lambda_phi phi^2 + bearing limit; leader: bearing limit.
  const double px = dy / rho2, py = -dx / rho2;
  const double rho4 = rho2 * rho2;
  const BearingCost cf = bearingCost(p.weights, followerBearing(xk), p.weights.lambda_phi);
  const BearingCost cl = bearingCost(p.weights, leaderBearing(xk), 0.0);
  const double c1 = obj_factor * (cf.d1 + cl.d1), c2 = obj_factor * (cf.d2 + cl.d2);
  h.xx += c2 * px * px - c1 * 2.0 * dx * dy / rho4;
  h.xy += c2 * px * py - c1 * (dy * dy - dx * dx) / rho4;
  h.yy += c2 * py * py + c1 * 2.0 * dx * dy / rho4;
  h.xt += obj_factor * cf.d2 * px;
  h.yt += obj_factor * cf.d2 * py;
  h.tt += obj_factor * cf.d2;
  h.xtl += obj_factor * cl.d2 * px;
  h.ytl += obj_factor * cl.d2 * py;
  h.ttl += obj_factor * cl.d2;
  // Distance constraint: lambda hess r, hess r = (I - n n^T) / r.
  const double r = std::sqrt(rho2);
  const double nx = dx / r, ny = dy / r;
  h.xx += lambda_dist * (1.0 - nx * nx) / r;
  h.xy += lambda_dist * (-nx * ny) / r;
  h.yy += lambda_dist * (1.0 - ny * ny) / r;
  return h;
}
}  // namespace

bool NmpcTnlp::eval_h(Ipopt::Index /*n*/, const Ipopt::Number* z, bool /*new_x*/, Ipopt::Number obj_factor,
                      Ipopt::Index /*m*/, const Ipopt::Number* lambda, bool /*new_lambda*/, Ipopt::Index nele_hess,
                      Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values)
{
  const NmpcProblem& p = problem_;
  const Weights& w = p.weights;
  const int t = p.horizon;
  const bool vals = values != nullptr;
  if (vals && (z == nullptr || lambda == nullptr))
    return false;
  TripletWriter hess(iRow, jCol, values);
  const double dt = p.dt;
  for (int k = 1; k <= t; ++k)
  {
    // Dense lower triangle of the 6x6 block of x_k, variable order xL yL thL xF yF thF.
    double h[6][6] = {};
    if (vals)
    {
      const double* xk = stateAt(z, k);
      const PairHessian ph = pairHessian(p, xk, obj_factor, lambda[p.cDist(k)]);
      // Map (dx, dy, thF) to (xL, yL, xF, yF, thF): dx = xL - xF, dy = yL - yF.
      const int ix_[2] = { 0, 1 }, fx_[2] = { 3, 4 };
      const double pxx[2][2] = { { ph.xx, ph.xy }, { ph.xy, ph.yy } };
      const double pxt[2] = { ph.xt, ph.yt };
      const double pxtl[2] = { ph.xtl, ph.ytl };
      for (int a = 0; a < 2; ++a)
      {
        for (int b = 0; b < 2; ++b)
        {
          h[ix_[a]][ix_[b]] += pxx[a][b];
          h[fx_[a]][fx_[b]] += pxx[a][b];
          h[fx_[a]][ix_[b]] -= pxx[a][b];
        }
        h[5][ix_[a]] += pxt[a];
        h[5][fx_[a]] -= pxt[a];
        h[2][ix_[a]] += pxtl[a];
        h[fx_[a]][2] -= pxtl[a];
      }
      h[5][5] += ph.tt;
      h[2][2] += ph.ttl;
      const double wl = w.q_leader + (k == t ? w.p_leader : 0.0);
      const double wf = w.q_follower + (k == t ? w.p_follower : 0.0);
      addPeopleTerms(p, k, xk, obj_factor, nullptr, nullptr, h);
      h[0][0] += 2.0 * obj_factor * wl;
      h[1][1] += 2.0 * obj_factor * wl;
      h[3][3] += 2.0 * obj_factor * wf;
      h[4][4] += 2.0 * obj_factor * wf;
      if (k < t)
      {
        // Dynamics of step k (x_{k+1} - x_k - dt G(x_k) u_k): second derivatives in theta.
        const double* u = z + p.iu(k, 0);
        const double* lam = lambda + p.cDyn(k, 0);
        h[2][2] += dt * u[0] * (lam[0] * std::cos(xk[2]) + lam[1] * std::sin(xk[2]));
        h[5][5] += dt * u[2] * (lam[3] * std::cos(xk[5]) + lam[4] * std::sin(xk[5]));
      }
    }
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b <= a; ++b)
        hess.add(p.ix(k, a), p.ix(k, b), h[a][b]);
    if (k < t)
    {
      double hvl = 0.0, hvf = 0.0;
      if (vals)
      {
        const double* xk = stateAt(z, k);
        const double* lam = lambda + p.cDyn(k, 0);
        hvl = dt * (lam[0] * std::sin(xk[2]) - lam[1] * std::cos(xk[2]));
        hvf = dt * (lam[3] * std::sin(xk[5]) - lam[4] * std::cos(xk[5]));
      }
      hess.add(p.iu(k, 0), p.ix(k, 2), hvl);
      hess.add(p.iu(k, 2), p.ix(k, 5), hvf);
    }
  }
  for (int k = 0; k < t; ++k)
  {
    // R, and the turning-in-place term where active: 2 w_t [c^2, -c s; -c s, 1] over (v, omega).
    for (int r = 0; r < 2; ++r)
    {
      double act = 0.0, s = 1.0;
      if (vals)
      {
        const TurnExcess te = turnExcess(w, z[p.iu(k, 2 * r)], z[p.iu(k, 2 * r + 1)]);
        act = te.e > 0.0 ? 2.0 * obj_factor * w.w_turn : 0.0;
        s = te.sign;
      }
      const double c = w.turn_per_speed;
      hess.add(p.iu(k, 2 * r), p.iu(k, 2 * r), 2.0 * obj_factor * w.r_v + act * c * c);
      hess.add(p.iu(k, 2 * r + 1), p.iu(k, 2 * r + 1), 2.0 * obj_factor * w.r_w + act);
      hess.add(p.iu(k, 2 * r + 1), p.iu(k, 2 * r), -act * c * s);
    }
  }
  // w (a + b)^2 / 4: every second derivative in (a_k, b_k) is w / 2.
  for (int k = 1; k <= t; ++k)
  {
    hess.add(p.ie(k, 0), p.ie(k, 0), 0.5 * obj_factor * w.w_eps);
    hess.add(p.ie(k, 1), p.ie(k, 0), 0.5 * obj_factor * w.w_eps);
    hess.add(p.ie(k, 1), p.ie(k, 1), 0.5 * obj_factor * w.w_eps);
  }
  if (p.workspace)
    for (int k = 1; k <= t; ++k)
      hess.add(p.is(k), p.is(k), 2.0 * obj_factor * w.w_workspace);
  return hess.count() == nele_hess;
}

}  // namespace trolley_nmpc
