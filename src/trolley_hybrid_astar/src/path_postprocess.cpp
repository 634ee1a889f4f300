/// @file path_postprocess.cpp
/// HybridAStar's post-processing of a search result: curve sampling (analytic expansion and
/// shortcuts), greedy shortcutting (smoothing), resampling every waypoint_spacing, re-verification
/// of the chords, and the steer-limit check of a curvature-blended path.

#include <algorithm>
#include <cmath>

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include "trolley_hybrid_astar/angles.h"
#include "trolley_hybrid_astar/hybrid_astar.h"
#include "trolley_hybrid_astar/path_validator.h"

namespace trolley_hybrid_astar
{

namespace ob = ompl::base;

namespace
{
/// Allowance on the steer limit for steers recovered from 0.25 m chords of a blended path (the
/// smoothing overshoots a curvature step by a few per cent; the validator allows the same) [rad].
constexpr double kSteerTolerance = 0.035;

Pose2 lerp(const Pose2& a, const Pose2& b, double t)
{
  return { a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), normalizeYaw(a.theta + t * normalizeYaw(b.theta - a.theta)) };
}

/// Curve parameters t in (0, 1] of n uniform samples, merged with `extra` (sorted, in (0, 1)).
std::vector<double> sampleFractions(int n, const std::vector<double>& extra)
{
  std::vector<double> ts;
  ts.reserve(static_cast<std::size_t>(n) + extra.size());
  std::size_t e = 0;
  for (int k = 1; k <= n; ++k)
  {
    const double t = static_cast<double>(k) / n;
    for (; e < extra.size() && extra[e] <= t; ++e)
      if (std::fabs(extra[e] - t) * n > 1e-6 && (ts.empty() || std::fabs(extra[e] - ts.back()) * n > 1e-6))
        ts.push_back(extra[e]);
    ts.push_back(t);
  }
  return ts;
}

/// Fractions of the curve length at which a Reeds-Shepp path changes its direction (cusps).
std::vector<double> cuspFractions(const ob::ReedsSheppStateSpace::ReedsSheppPath& path)
{
  std::vector<double> out;
  const double total = path.length();
  if (!(total > 0.0))
    return out;
  double acc = 0.0;
  int last_sign = 0;
  for (double len : path.length_)
  {
    if (std::fabs(len) < 1e-9)
      continue;
    const int sign = len > 0.0 ? 1 : -1;
    if (last_sign != 0 && sign != last_sign)
      out.push_back(acc / total);
    last_sign = sign;
    acc += std::fabs(len);
  }
  return out;
}

/// Checks (coarse to fine: every 8th sample first) and collects the samples at the curve
/// parameters `ts` of a Dubins or Reeds-Shepp curve whose path is `path` (computed once). Returns
/// false at the first invalid sample.
template <typename Space, typename CurvePath>
bool checkCurve(const Space& space, const ob::SpaceInformation& si, const ob::State* from, const ob::State* to,
                const std::vector<double>& ts, bool check, CurvePath& path, ob::State* scratch, std::vector<Pose2>& out)
{
  bool first = false;
  if (check)
  {
    for (int stride : { 8, 1 })
      for (std::size_t k = 0; k < ts.size(); k += stride)
      {
        if (stride == 1 && k % 8 == 0)
          continue;
        space.interpolate(from, to, ts[k], first, path, scratch);
        if (!si.isValid(scratch))
          return false;
      }
  }
  for (double t : ts)
  {
    space.interpolate(from, to, t, first, path, scratch);
    out.push_back(AssemblyStateSpace::toPose(scratch));
  }
  return true;
}
}  // namespace

bool HybridAStar::curveSamples(const ob::StateSpacePtr& curve, const Pose2& from, const Pose2& to, double radius,
                               std::vector<Pose2>& out, bool check, int max_cusps) const
{
  if (!curveSafe(from, to, radius))
    return false;
  ob::ScopedState<> a_owner(si_);
  ob::State* a = a_owner.get();
  ob::ScopedState<> b_owner(si_);
  ob::State* b = b_owner.get();
  ob::ScopedState<> s_owner(si_);
  ob::State* s = s_owner.get();
  AssemblyStateSpace::fromPose(from, a);
  AssemblyStateSpace::fromPose(to, b);
  const double len = curve->distance(a, b);
  const double reach = env_->footprint().circumscribedRadius();
  const int n = std::max(1, static_cast<int>(std::ceil(len * (1.0 + reach / radius) / params_.collision_step)));
  std::vector<Pose2> samples;
  bool ok;
  if (params_.allow_reverse)
  {
    // The cusps of the curve are samples of their own: the resampling and the steer recovery
    // must never take a chord across a direction change.
    const auto& rs = static_cast<const ob::ReedsSheppStateSpace&>(*curve);
    ob::ReedsSheppStateSpace::ReedsSheppPath path = rs.reedsShepp(a, b);
    const std::vector<double> cusps = cuspFractions(path);
    if (max_cusps >= 0 && static_cast<int>(cusps.size()) > max_cusps)
      return false;
    ok = checkCurve(rs, *si_, a, b, sampleFractions(n, cusps), check, path, s, samples);
  }
  else
  {
    const auto& dubins = static_cast<const ob::DubinsStateSpace&>(*curve);
    ob::DubinsStateSpace::DubinsPath path = dubins.dubins(a, b);
    ok = checkCurve(dubins, *si_, a, b, sampleFractions(n, {}), check, path, s, samples);
  }
  if (ok)
  {
    samples.back() = to;
    out.insert(out.end(), samples.begin(), samples.end());
  }
  return ok;
}

std::vector<Pose2> HybridAStar::smooth(const std::vector<Pose2>& dense) const
{
  // Greedy shortcutting: from the current index, try the farthest later sample (within
  // smoothing_max_length of arc) that a collision-free curve of the preferred (then minimum)
  // turning radius reaches with a path no longer than the original piece.
  std::vector<double> s(dense.size(), 0.0);
  for (std::size_t k = 1; k < dense.size(); ++k)
    s[k] = s[k - 1] + std::hypot(dense[k].x - dense[k - 1].x, dense[k].y - dense[k - 1].y);
  // A shortcut never adds direction changes: it may have at most the cusps of the piece it replaces
  // (a Reeds-Shepp curve a little shorter than a forward piece often backs up on the way).
  const std::vector<std::size_t> cusps = cuspIndices(dense);
  auto cuspsWithin = [&](std::size_t i, std::size_t j) {
    return static_cast<int>(std::count_if(cusps.begin(), cusps.end(), [&](std::size_t c) { return c > i && c < j; }));
  };
  std::vector<Pose2> out{ dense.front() };
  ob::ScopedState<> a_owner(si_);
  ob::State* a = a_owner.get();
  ob::ScopedState<> b_owner(si_);
  ob::State* b = b_owner.get();
  std::size_t i = 0;
  const std::size_t last = dense.size() - 1;
  while (i < last)
  {
    bool found = false;
    std::size_t j = i;
    while (j < last && s[j + 1] - s[i] <= params_.smoothing_max_length)
      ++j;
    for (int attempt = 0; attempt < 6 && j > i + 1 && !found; ++attempt)
    {
      AssemblyStateSpace::fromPose(dense[i], a);
      AssemblyStateSpace::fromPose(dense[j], b);
      const double original = s[j] - s[i];
      const double radii[2] = { min_radius_ * params_.smoothing_radius_factor, min_radius_ };
      const ob::StateSpacePtr* spaces[2] = { &smooth_curve_, &curve_ };
      for (int r = 0; r < 2 && !found; ++r)
      {
        if (curveSafe(dense[i], dense[j], radii[r]) && (*spaces[r])->distance(a, b) <= original + 1e-6)
          found = curveSamples(*spaces[r], dense[i], dense[j], radii[r], out, true, cuspsWithin(i, j));
      }
      if (!found)
      {
        // Step back about a metre (or halve a short piece).
        const double target = s[j] - std::max(1.0, 0.25 * (s[j] - s[i]));
        while (j > i + 1 && s[j] > target)
          --j;
      }
    }
    if (found)
    {
      i = j;
      continue;
    }
    // Keep the original piece for about half a metre.
    const double target = s[i] + 0.5;
    while (i < last && s[i] < target)
      out.push_back(dense[++i]);
  }
  return out;
}

std::vector<Pose2> HybridAStar::resample(const std::vector<Pose2>& dense, std::vector<std::size_t>* segment) const
{
  // segment[k]: the dense segment (dense[i], dense[i + 1]] waypoint k lies on (the first: 0, the last: n - 2).
  // Every direction change (cusp) of `dense` is a waypoint of its own, and the spacing restarts
  // there: no chord spans a cusp (the steers recovered from it would be meaningless).
  std::vector<Pose2> out{ dense.front() };
  std::vector<std::size_t> seg{ 0 };
  const std::vector<std::size_t> cusps = cuspIndices(dense);
  std::size_t next_cusp = 0;
  double carried = 0.0;  // arc length since the last emitted waypoint
  for (std::size_t k = 1; k < dense.size(); ++k)
  {
    const Pose2& a = dense[k - 1];
    const Pose2& b = dense[k];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    double pos = params_.waypoint_spacing - carried;
    while (pos < len - 1e-9)
    {
      out.push_back(lerp(a, b, pos / len));
      seg.push_back(k - 1);
      pos += params_.waypoint_spacing;
    }
    carried = len - (pos - params_.waypoint_spacing);
    if (carried < 0.0)
      carried = 0.0;
    if (next_cusp < cusps.size() && cusps[next_cusp] == k)
    {
      ++next_cusp;
      if (std::hypot(out.back().x - b.x, out.back().y - b.y) < 1e-6)
        out.back() = b;
      else
      {
        out.push_back(b);
        seg.push_back(k - 1);
      }
      carried = 0.0;
    }
  }
  // End exactly at the goal.
  const std::size_t last = dense.size() >= 2 ? dense.size() - 2 : 0;
  if (out.size() > 1 && std::hypot(out.back().x - dense.back().x, out.back().y - dense.back().y) < 1e-3)
  {
    out.back() = dense.back();
    seg.back() = last;
  }
  else
  {
    out.push_back(dense.back());
    seg.push_back(last);
  }
  if (segment)
    *segment = std::move(seg);
  return out;
}

std::vector<Pose2> HybridAStar::resampleVerified(const std::vector<Pose2>& dense)
{
  std::vector<std::size_t> seg;
  const std::vector<Pose2> coarse = resample(dense, &seg);
  std::vector<Pose2> out{ coarse.front() };
  for (std::size_t k = 1; k < coarse.size(); ++k)
  {
    if (!verifyLinear({ out.back(), coarse[k] }))
    {
      // Keep the search's own samples between the two waypoints.
      out.insert(out.end(), dense.begin() + static_cast<std::ptrdiff_t>(seg[k - 1] + 1),
                 dense.begin() + static_cast<std::ptrdiff_t>(seg[k] + 1));
      ++stats_.refined_segments;
    }
    out.push_back(coarse[k]);
  }
  return out;
}

bool HybridAStar::verifyLinear(const std::vector<Pose2>& path) const
{
  ob::ScopedState<> s_owner(si_);
  ob::State* s = s_owner.get();
  const double reach = env_->footprint().circumscribedRadius();
  bool ok = true;
  for (std::size_t k = 1; k < path.size() && ok; ++k)
  {
    const Pose2& a = path[k - 1];
    const Pose2& b = path[k];
    const double move = std::hypot(b.x - a.x, b.y - a.y) + reach * std::fabs(normalizeYaw(b.theta - a.theta));
    const int n = std::max(1, static_cast<int>(std::ceil(move / params_.collision_step)));
    for (int i = (k == 1 ? 0 : 1); i <= n && ok; ++i)
    {
      AssemblyStateSpace::fromPose(lerp(a, b, static_cast<double>(i) / n), s);
      ok = si_->isValid(s);
    }
  }
  return ok;
}

bool HybridAStar::steersWithinLimit(const std::vector<Pose2>& path) const
{
  const AssemblyKinematics& kin = space_->kinematics();
  for (std::size_t k = 1; k < path.size(); ++k)
  {
    double pl = 0.0, pf = 0.0;
    if (!recoverSteers(path[k - 1], path[k], kin.stackLength(), params_.allow_reverse, pl, pf) ||
        std::max(std::fabs(pl), std::fabs(pf)) > kin.maxSteer() + kSteerTolerance)
      return false;
  }
  return true;
}

}  // namespace trolley_hybrid_astar
