// Private to trolley_nmpc_core: helpers shared by the TNLP's callbacks (nmpc_tnlp.cpp: objective, gradient,
// constraints, Jacobian) and its Hessian (nmpc_tnlp_hessian.cpp). Not installed.
#ifndef TROLLEY_NMPC_NMPC_TNLP_TERMS_H
#define TROLLEY_NMPC_NMPC_TNLP_TERMS_H

#include "trolley_nmpc/nmpc_problem.h"

#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>

namespace trolley_nmpc
{
namespace detail
{
/// Writes (row, col, value) triplets in a fixed order; structure pass when values == nullptr.
class TripletWriter
{
public:
  TripletWriter(Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values)
    : rows_(rows)
    , cols_(cols)
    , values_(values)
  {
  }
  void add(int row, int col, double value)
  {
    if (values_ != nullptr)
      values_[count_] = value;
    else if (rows_ != nullptr)
    {
      rows_[count_] = row;
      cols_[count_] = col;
    }
    ++count_;
  }
  int count() const { return count_; }

private:
  Ipopt::Index* rows_;
  Ipopt::Index* cols_;
  Ipopt::Number* values_;
  int count_{ 0 };
};

/// Turning-in-place excess of one robot's input: e = max(0, |omega| - omega_0 - c v), sign of omega.
struct TurnExcess
{
  double e{ 0.0 }, sign{ 1.0 };
};
inline TurnExcess turnExcess(const Weights& w, double v, double omega)
{
  return { std::max(0.0, std::abs(omega) - w.turn_rate_static - w.turn_per_speed * v), omega < 0.0 ? -1.0 : 1.0 };
}

/// Part of a bearing beyond the soft limit: phi - clamp(phi, -phi_s, phi_s) [rad].
inline double bearingExcess(double phi, double soft_limit)
{
  return phi - std::clamp(phi, -soft_limit, soft_limit);
}

/// One stage's bearing limit in a bearing: w_b d(phi)^2 + w_h d_h(phi)^2 (soft and hard walls).
inline double bearingLimitCost(const Weights& w, double phi)
{
  const double e = bearingExcess(phi, w.bearing_soft_limit), eh = bearingExcess(phi, w.bearing_hard_limit);
  return w.w_bearing * e * e + w.w_bearing_hard * eh * eh;
}

/// First and second derivative of one stage's cost in a bearing: lambda phi^2 + the bearing limit.
struct BearingCost
{
  double d1{ 0.0 }, d2{ 0.0 };
};
inline BearingCost bearingCost(const Weights& w, double phi, double lambda)
{
  const double e = bearingExcess(phi, w.bearing_soft_limit), eh = bearingExcess(phi, w.bearing_hard_limit);
  return { 2.0 * lambda * phi + 2.0 * w.w_bearing * e + 2.0 * w.w_bearing_hard * eh,
           2.0 * lambda + (e != 0.0 ? 2.0 * w.w_bearing : 0.0) + (eh != 0.0 ? 2.0 * w.w_bearing_hard : 0.0) };
}
}  // namespace detail
}  // namespace trolley_nmpc

#endif  // TROLLEY_NMPC_NMPC_TNLP_TERMS_H
