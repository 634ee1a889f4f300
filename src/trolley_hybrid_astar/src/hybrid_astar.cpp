#include "trolley_hybrid_astar/hybrid_astar.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalState.h>
#include <ompl/base/spaces/DubinsStateSpace.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/PathGeometric.h>

#include "trolley_hybrid_astar/angles.h"
#include "trolley_hybrid_astar/curvature_blend.h"
#include "trolley_hybrid_astar/path_validator.h"

namespace trolley_hybrid_astar
{

namespace ob = ompl::base;
using Clock = std::chrono::steady_clock;

namespace
{
/// Allowance on the steer limit for steers recovered from 0.25 m chords of a blended path (the
/// smoothing overshoots a curvature step by a few per cent; the validator allows the same) [rad].
constexpr double kSteerTolerance = 0.035;

double msSince(Clock::time_point t0)
{
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Pose2 compose(const Pose2& p, const Pose2& local)
{
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  return { p.x + c * local.x - s * local.y, p.y + s * local.x + c * local.y, normalizeYaw(p.theta + local.theta) };
}

Pose2 lerp(const Pose2& a, const Pose2& b, double t)
{
  return { a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), normalizeYaw(a.theta + t * normalizeYaw(b.theta - a.theta)) };
}

/// Checks (coarse to fine: every 8th sample first) and collects the n samples of a Dubins or
/// Reeds-Shepp curve, the curve computed once. Returns false at the first invalid sample.
template <typename Space, typename CurvePath>
bool checkCurve(const Space& space, const ob::SpaceInformation& si, const ob::State* from, const ob::State* to,
                int n, bool check, ob::State* scratch, std::vector<Pose2>& out)
{
  bool first = true;
  CurvePath path;
  if (check)
  {
    for (int stride : { 8, 1 })
      for (int k = 1; k <= n; k += stride)
      {
        if (stride == 1 && (k - 1) % 8 == 0)
          continue;
        space.interpolate(from, to, static_cast<double>(k) / n, first, path, scratch);
        if (!si.isValid(scratch))
          return false;
      }
  }
  for (int k = 1; k <= n; ++k)
  {
    space.interpolate(from, to, static_cast<double>(k) / n, first, path, scratch);
    out.push_back(AssemblyStateSpace::toPose(scratch));
  }
  return true;
}
}  // namespace

// ---------------------------------------------------------------------------------------------
namespace
{
bool nearMultipleOf2Pi(double x)
{
  constexpr double kMargin = 1e-5;
  const double r = std::fmod(std::fabs(x), 2.0 * M_PI);
  return r < kMargin || 2.0 * M_PI - r < kMargin;
}

bool dubinsOneWaySafe(const Pose2& a, const Pose2& b, double rho)
{
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double d = std::sqrt(dx * dx + dy * dy) / rho;
  const double th = std::atan2(dy, dx);
  // OMPL reduces these angles to [0, 2 pi) with its own mod2pi; nearMultipleOf2Pi() is
  // 2 pi-periodic, so the planner's one normalisation ([-pi, pi)) gives the same verdicts.
  const double alpha = normalizeYaw(a.theta - th), beta = normalizeYaw(b.theta - th);
  if (nearMultipleOf2Pi(alpha) || nearMultipleOf2Pi(beta))
    return false;
  const double ca = std::cos(alpha), sa = std::sin(alpha), cb = std::cos(beta), sb = std::sin(beta);
  const double cab = ca * cb + sa * sb;
  // Raw first and last segment angles of each word (the quantities OMPL reduces with mod2pi).
  auto bad = [](double t, double q) { return nearMultipleOf2Pi(t) || nearMultipleOf2Pi(q); };
  {  // LSL
    const double th_w = std::atan2(cb - ca, d + sa - sb);
    if (bad(-alpha + th_w, beta - th_w))
      return false;
  }
  {  // RSR
    const double th_w = std::atan2(ca - cb, d - sa + sb);
    if (bad(alpha - th_w, -beta + th_w))
      return false;
  }
  {  // RSL
    const double tmp = d * d - 2.0 + 2.0 * (cab - d * (sa + sb));
    if (tmp >= 0.0)
    {
      const double th_w = std::atan2(ca + cb, d - sa - sb) - std::atan2(2.0, std::sqrt(tmp));
      if (bad(alpha - th_w, beta - th_w))
        return false;
    }
  }
  {  // LSR
    const double tmp = -2.0 + d * d + 2.0 * (cab + d * (sa + sb));
    if (tmp >= 0.0)
    {
      const double th_w = std::atan2(-ca - cb, d + sa + sb) - std::atan2(-2.0, std::sqrt(tmp));
      if (bad(-alpha + th_w, -beta + th_w))
        return false;
    }
  }
  {  // RLR
    const double tmp = 0.125 * (6.0 - d * d + 2.0 * (cab + d * (sa - sb)));
    if (std::fabs(tmp) < 1.0)
    {
      const double p = std::acos(tmp);
      const double t = normalizeYaw(alpha - std::atan2(ca - cb, d - sa + sb) + 0.5 * p);
      if (bad(t, alpha - beta - t + p))
        return false;
    }
  }
  {  // LRL
    const double tmp = 0.125 * (6.0 - d * d + 2.0 * (cab - d * (sa - sb)));
    if (std::fabs(tmp) < 1.0)
    {
      const double p = std::acos(tmp);
      const double t = normalizeYaw(-alpha + std::atan2(-ca + cb, d + sa - sb) + 0.5 * p);
      if (bad(t, beta - alpha - t + p))
        return false;
    }
  }
  return true;
}
}  // namespace

bool dubinsNumericallySafe(const Pose2& a, const Pose2& b, double rho)
{
  for (double v : { a.x, a.y, a.theta, b.x, b.y, b.theta, rho })
    if (!std::isfinite(v))
      return false;
  return rho > 0.0 && dubinsOneWaySafe(a, b, rho) && dubinsOneWaySafe(b, a, rho);
}

// ---------------------------------------------------------------------------------------------
AssemblyValidityChecker::AssemblyValidityChecker(const ob::SpaceInformationPtr& si,
                                                 std::shared_ptr<const GridCollisionChecker> checker)
  : ob::StateValidityChecker(si), checker_(std::move(checker))
{
  specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::APPROXIMATE;
}

bool AssemblyValidityChecker::isValid(const ob::State* state) const
{
  const Pose2 p = AssemblyStateSpace::toPose(state);
  return checker_->isFree(p.x, p.y, p.theta);
}

double AssemblyValidityChecker::clearance(const ob::State* state) const
{
  const Pose2 p = AssemblyStateSpace::toPose(state);
  return checker_->obstacleDistance(p.x, p.y) - checker_->footprint().inscribedRadius();
}

// ---------------------------------------------------------------------------------------------
DijkstraHeuristic::DijkstraHeuristic(std::shared_ptr<const GridCollisionChecker> env, double cell_size)
  : env_(std::move(env)), cell_(cell_size)
{
  cw_ = static_cast<int>(std::ceil(env_->width() * env_->resolution() / cell_));
  ch_ = static_cast<int>(std::ceil(env_->height() * env_->resolution() / cell_));
  // A valid reference point p keeps its inscribed disk free: its distance to every obstacle cell
  // centre is >= r_insc, so the map cell holding p has a distance transform >= r_insc - half a
  // cell diagonal. A search cell is blocked when none of the map cells it overlaps reaches that.
  blocked_.assign(static_cast<std::size_t>(cw_) * ch_, 1);
  const double res = env_->resolution();
  const double threshold = env_->footprint().inscribedRadius() - res * std::sqrt(0.5);
  for (int my = 0; my < env_->height(); ++my)
    for (int mx = 0; mx < env_->width(); ++mx)
    {
      if (env_->cellDistance(mx, my) < threshold)
        continue;
      const int cx0 = static_cast<int>(mx * res / cell_), cx1 = std::min(cw_ - 1, static_cast<int>((mx + 1) * res / cell_));
      const int cy0 = static_cast<int>(my * res / cell_), cy1 = std::min(ch_ - 1, static_cast<int>((my + 1) * res / cell_));
      for (int cy = cy0; cy <= cy1; ++cy)
        for (int cx = cx0; cx <= cx1; ++cx)
          blocked_[static_cast<std::size_t>(cy) * cw_ + cx] = 0;
    }
}

int DijkstraHeuristic::cellIndex(double x, double y) const
{
  double lx, ly, lth;
  env_->toLocal(x, y, 0.0, lx, ly, lth);
  if (!(lx >= 0.0 && ly >= 0.0))
    return -1;
  const int cx = static_cast<int>(lx / cell_), cy = static_cast<int>(ly / cell_);
  if (cx >= cw_ || cy >= ch_)
    return -1;
  return cy * cw_ + cx;
}

void DijkstraHeuristic::setGoal(double x, double y)
{
  const int g = cellIndex(x, y);
  if (g == goal_cell_ && g >= 0)
    return;
  goal_cell_ = g;
  dist_.assign(blocked_.size(), std::numeric_limits<float>::infinity());
  settled_.assign(blocked_.size(), 0);
  settled_count_ = 0;
  heap_ = decltype(heap_)();
  if (g < 0)
    return;
  dist_[g] = 0.0f;
  heap_.push({ 0.0f, g });
}

double DijkstraHeuristic::cost(double x, double y)
{
  const int q = cellIndex(x, y);
  if (q < 0 || goal_cell_ < 0)
    return std::numeric_limits<double>::infinity();
  if (settled_[q])
    return dist_[q];
  static const int dx[8] = { 1, -1, 0, 0, 1, 1, -1, -1 };
  static const int dy[8] = { 0, 0, 1, -1, 1, -1, 1, -1 };
  const float step[2] = { static_cast<float>(cell_), static_cast<float>(cell_ * std::sqrt(2.0)) };
  while (!heap_.empty())
  {
    const Entry e = heap_.top();
    heap_.pop();
    if (settled_[e.second] || e.first > dist_[e.second])
      continue;
    settled_[e.second] = 1;
    ++settled_count_;
    const int cx = e.second % cw_, cy = e.second / cw_;
    for (int k = 0; k < 8; ++k)
    {
      const int nx = cx + dx[k], ny = cy + dy[k];
      if (nx < 0 || ny < 0 || nx >= cw_ || ny >= ch_)
        continue;
      const int n = ny * cw_ + nx;
      if (blocked_[n] || settled_[n])
        continue;
      const float nd = e.first + step[k < 4 ? 0 : 1];
      if (nd < dist_[n])
      {
        dist_[n] = nd;
        heap_.push({ nd, n });
      }
    }
    if (e.second == q)
      return e.first;
  }
  return std::numeric_limits<double>::infinity();
}

// ---------------------------------------------------------------------------------------------
HybridAStar::HybridAStar(const ob::SpaceInformationPtr& si, std::shared_ptr<const GridCollisionChecker> env,
                         const PlannerParams& params)
  : ob::Planner(si, "HybridAStar"), env_(std::move(env)), params_(params)
{
  params_.validate();
  if (!env_)
    throw std::invalid_argument("HybridAStar needs a GridCollisionChecker");
  specs_.approximateSolutions = false;
  specs_.directed = true;
  specs_.optimizingPaths = false;
  addPlannerProgressProperty("expansions INTEGER", [this] { return std::to_string(stats_.expansions); });
}

HybridAStar::~HybridAStar() = default;

void HybridAStar::setup()
{
  ob::Planner::setup();
  space_ = dynamic_cast<const AssemblyStateSpace*>(si_->getStateSpace().get());
  if (!space_)
    throw std::invalid_argument("HybridAStar requires an AssemblyStateSpace");
  const AssemblyKinematics& kin = space_->kinematics();
  min_radius_ = kin.minTurningRadius() * 1.0005;
  const double smooth_radius = min_radius_ * params_.smoothing_radius_factor;
  if (params_.allow_reverse)
  {
    curve_ = std::make_shared<ob::ReedsSheppStateSpace>(min_radius_);
    smooth_curve_ = std::make_shared<ob::ReedsSheppStateSpace>(smooth_radius);
  }
  else
  {
    curve_ = std::make_shared<ob::DubinsStateSpace>(min_radius_, false);
    smooth_curve_ = std::make_shared<ob::DubinsStateSpace>(smooth_radius, false);
  }
  buildPrimitives();
  cw_ = static_cast<int>(std::ceil(env_->width() * env_->resolution() / params_.xy_resolution));
  ch_ = static_cast<int>(std::ceil(env_->height() * env_->resolution() / params_.xy_resolution));
  bin_node_.assign(static_cast<std::size_t>(cw_) * ch_ * params_.heading_bins, -1);
  if (!dijkstra_)
    dijkstra_ = std::make_unique<DijkstraHeuristic>(env_, params_.xy_resolution);
}

void HybridAStar::clear()
{
  ob::Planner::clear();
  for (const auto& n : nodes_)
    if (n.bin >= 0)
      bin_node_[n.bin] = -1;
  nodes_.clear();
  stats_ = SearchStats();
}

void HybridAStar::clearHeuristicCache()
{
  if (dijkstra_)
    dijkstra_->setGoal(std::numeric_limits<double>::quiet_NaN(), 0.0);
}

void HybridAStar::buildPrimitives()
{
  primitives_.clear();
  const AssemblyKinematics& kin = space_->kinematics();
  const double m = kin.maxSteer();
  const double kappa_max = kin.curvature(m, -m);
  const double bin_width = 2.0 * M_PI / params_.heading_bins;
  const double length = std::max(params_.xy_resolution * std::sqrt(2.0), 1.05 * bin_width / kappa_max);
  const double reach = env_->footprint().circumscribedRadius();
  const int n = params_.steer_samples;
  for (int dir = 0; dir < (params_.allow_reverse ? 2 : 1); ++dir)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
      {
        Primitive p;
        p.phi_leader = -m + 2.0 * m * i / (n - 1);
        p.phi_follower = -m + 2.0 * m * j / (n - 1);
        p.reverse = dir == 1;
        p.length = length;
        const double beta = AssemblyKinematics::slipAngle(p.phi_leader, p.phi_follower);
        p.cost = length * (1.0 + params_.steer_penalty * (std::fabs(p.phi_leader) + std::fabs(p.phi_follower)) / (2.0 * m) +
                           params_.crab_penalty * std::fabs(beta) / m);
        if (p.reverse)
          p.cost *= params_.reverse_penalty;
        const double ds = p.reverse ? -length : length;
        const double dth = std::fabs(kin.curvature(p.phi_leader, p.phi_follower) * length);
        const int steps = std::max(1, static_cast<int>(std::ceil((length + reach * dth) / params_.collision_step)));
        for (int k = 1; k <= steps; ++k)
          p.samples.push_back(kin.propagate(Pose2{}, p.phi_leader, p.phi_follower, ds * k / steps));
        primitives_.push_back(std::move(p));
      }
}

int HybridAStar::binOf(const Pose2& p) const
{
  double lx, ly, lth;
  env_->toLocal(p.x, p.y, p.theta, lx, ly, lth);
  if (!(lx >= 0.0 && ly >= 0.0))
    return -1;
  const int cx = static_cast<int>(lx / params_.xy_resolution), cy = static_cast<int>(ly / params_.xy_resolution);
  if (cx >= cw_ || cy >= ch_)
    return -1;
  const double bw = 2.0 * M_PI / params_.heading_bins;
  int b = static_cast<int>(std::floor(normalizeYaw(lth) / bw + 0.5)) % params_.heading_bins;
  if (b < 0)
    b += params_.heading_bins;
  return (cy * cw_ + cx) * params_.heading_bins + b;
}

bool HybridAStar::motionValid(const Pose2& from, const Primitive& prim, ob::State* scratch) const
{
  // Check the end first: it fails most often.
  for (std::size_t k = prim.samples.size(); k-- > 0;)
  {
    AssemblyStateSpace::fromPose(compose(from, prim.samples[k]), scratch);
    if (!si_->isValid(scratch))
      return false;
  }
  return true;
}

double HybridAStar::heuristic(const Pose2& p, const ob::State* goal, ob::State* scratch)
{
  double curve;
  if (curveSafe(p, AssemblyStateSpace::toPose(goal), min_radius_))
  {
    AssemblyStateSpace::fromPose(p, scratch);
    curve = curve_->distance(scratch, goal);
  }
  else
  {
    const Pose2 g = AssemblyStateSpace::toPose(goal);
    curve = std::hypot(g.x - p.x, g.y - p.y);  // lower bound of the curve length
  }
  const double grid = dijkstra_->cost(p.x, p.y);
  return params_.heuristic_weight * std::max(curve, grid);
}

bool HybridAStar::curveSafe(const Pose2& a, const Pose2& b, double radius) const
{
  // Reeds-Shepp has no such assertions; only the Dubins space needs the guard.
  return params_.allow_reverse || dubinsNumericallySafe(a, b, radius);
}

bool HybridAStar::curveSamples(const ob::StateSpacePtr& curve, const Pose2& from, const Pose2& to, double radius,
                               std::vector<Pose2>& out, bool check) const
{
  if (!curveSafe(from, to, radius))
    return false;
  ob::State* a = si_->allocState();
  ob::State* b = si_->allocState();
  ob::State* s = si_->allocState();
  AssemblyStateSpace::fromPose(from, a);
  AssemblyStateSpace::fromPose(to, b);
  const double len = curve->distance(a, b);
  const double reach = env_->footprint().circumscribedRadius();
  const int n = std::max(1, static_cast<int>(std::ceil(len * (1.0 + reach / radius) / params_.collision_step)));
  std::vector<Pose2> samples;
  samples.reserve(n);
  bool ok;
  if (params_.allow_reverse)
    ok = checkCurve<ob::ReedsSheppStateSpace, ob::ReedsSheppStateSpace::ReedsSheppPath>(
        static_cast<const ob::ReedsSheppStateSpace&>(*curve), *si_, a, b, n, check, s, samples);
  else
    ok = checkCurve<ob::DubinsStateSpace, ob::DubinsStateSpace::DubinsPath>(
        static_cast<const ob::DubinsStateSpace&>(*curve), *si_, a, b, n, check, s, samples);
  si_->freeState(a);
  si_->freeState(b);
  si_->freeState(s);
  if (ok)
  {
    samples.back() = to;
    out.insert(out.end(), samples.begin(), samples.end());
  }
  return ok;
}

ob::PlannerStatus HybridAStar::solve(const ob::PlannerTerminationCondition& ptc)
{
  const auto t0 = Clock::now();
  checkValidity();
  pis_.restart();
  for (const auto& n : nodes_)
    if (n.bin >= 0)
      bin_node_[n.bin] = -1;
  nodes_.clear();
  stats_ = SearchStats();

  const ob::State* start = pis_.nextStart();
  if (!start)
  {
    // Say why: a state outside the space's bounds is not a collision.
    stats_.failure = SearchFailure::INVALID_START;
    stats_.message = "no valid start state";
    if (pdef_->getStartStateCount() > 0)
    {
      const std::string bounds = space_->boundsViolation(pdef_->getStartState(0));
      stats_.message = bounds.empty() ? "start state in collision" : "start state: " + bounds;
    }
    return ob::PlannerStatus::INVALID_START;
  }
  auto* goal_state = dynamic_cast<ob::GoalState*>(pdef_->getGoal().get());
  if (!goal_state)
  {
    stats_.failure = SearchFailure::UNSUPPORTED_GOAL;
    stats_.message = "HybridAStar needs an ompl::base::GoalState";
    return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
  }
  const ob::State* goal = goal_state->getState();
  const std::string goal_bounds = space_->boundsViolation(goal);
  if (!goal_bounds.empty() || !si_->isValid(goal))
  {
    stats_.failure = SearchFailure::INVALID_GOAL;
    stats_.message = goal_bounds.empty() ? "goal state in collision" : "goal state: " + goal_bounds;
    return ob::PlannerStatus::INVALID_GOAL;
  }
  const Pose2 start_pose = AssemblyStateSpace::toPose(start);
  const Pose2 goal_pose = AssemblyStateSpace::toPose(goal);
  ob::State* scratch = si_->allocState();
  ob::State* scratch2 = si_->allocState();

  dijkstra_->setGoal(goal_pose.x, goal_pose.y);
  if (!std::isfinite(dijkstra_->cost(start_pose.x, start_pose.y)))
  {
    si_->freeState(scratch);
    si_->freeState(scratch2);
    stats_.failure = SearchFailure::UNREACHABLE;
    stats_.message = "goal unreachable: no obstacle-free corridor connects start and goal";
    stats_.search_ms = msSince(t0);
    return ob::PlannerStatus::ABORT;
  }

  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const int start_bin = binOf(start_pose);
  nodes_.push_back({ start_pose, 0.0, -1, -1, start_bin, false });
  if (start_bin >= 0)
    bin_node_[start_bin] = 0;
  open.push({ heuristic(start_pose, goal, scratch), 0 });

  const double m = space_->kinematics().maxSteer();
  int goal_node = -1;
  std::vector<Pose2> tail;
  stats_.failure = SearchFailure::EXHAUSTED;
  while (!open.empty())
  {
    if (ptc())
    {
      stats_.failure = SearchFailure::TIMEOUT;
      break;
    }
    if (stats_.expansions >= params_.max_expansions)
    {
      stats_.failure = SearchFailure::EXPANSION_LIMIT;
      break;
    }
    const int idx = open.top().second;
    open.pop();
    if (nodes_[idx].closed || (nodes_[idx].bin >= 0 && bin_node_[nodes_[idx].bin] != idx))
      continue;
    nodes_[idx].closed = true;
    ++stats_.expansions;
    const Node cur = nodes_[idx];

    // Goal region reached by the search itself.
    AssemblyStateSpace::fromPose(cur.pose, scratch);
    double goal_dist = 0.0;
    if (goal_state->isSatisfied(scratch, &goal_dist))
    {
      goal_node = idx;
      break;
    }
    // Analytic expansion.
    const double shot = curveSafe(cur.pose, goal_pose, min_radius_) ? curve_->distance(scratch, goal) :
                                                                      std::numeric_limits<double>::infinity();
    if (shot <= params_.analytic_max_length)
    {
      const int interval = std::max(1, static_cast<int>(shot / 2.0));
      if (stats_.expansions % interval == 0 || idx == 0)
      {
        ++stats_.analytic_attempts;
        tail.clear();
        if (curveSamples(curve_, cur.pose, goal_pose, min_radius_, tail, true))
        {
          stats_.analytic_success = true;
          goal_node = idx;
          break;
        }
      }
    }

    for (std::size_t pi = 0; pi < primitives_.size(); ++pi)
    {
      const Primitive& prim = primitives_[pi];
      const Pose2 end = compose(cur.pose, prim.samples.back());
      const int bin = binOf(end);
      if (bin < 0 || bin == cur.bin)
        continue;
      const int existing = bin_node_[bin];
      if (existing >= 0 && nodes_[existing].closed)
        continue;
      double g = cur.g + prim.cost;
      if (cur.primitive >= 0)
      {
        const Primitive& prev = primitives_[cur.primitive];
        g += prim.length * params_.steer_change_penalty *
             (std::fabs(prim.phi_leader - prev.phi_leader) + std::fabs(prim.phi_follower - prev.phi_follower)) /
             (2.0 * m);
      }
      if (existing >= 0 && nodes_[existing].g <= g)
        continue;
      if (!motionValid(cur.pose, prim, scratch2))
        continue;
      const double h = heuristic(end, goal, scratch2);
      if (!std::isfinite(h))
        continue;
      nodes_.push_back({ end, g, idx, static_cast<int>(pi), bin, false });
      bin_node_[bin] = static_cast<int>(nodes_.size()) - 1;
      open.push({ g + h, static_cast<int>(nodes_.size()) - 1 });
    }
  }
  si_->freeState(scratch2);
  stats_.search_ms = msSince(t0);

  if (goal_node < 0)
  {
    si_->freeState(scratch);
    switch (stats_.failure)
    {
      case SearchFailure::TIMEOUT:
        stats_.message = "no path within the planning time budget (" + std::to_string(stats_.expansions) + " expansions)";
        return ob::PlannerStatus::TIMEOUT;
      case SearchFailure::EXPANSION_LIMIT:
        stats_.message = "no path within max_expansions = " + std::to_string(params_.max_expansions);
        return ob::PlannerStatus::TIMEOUT;
      default:
        stats_.message = "search exhausted after " + std::to_string(stats_.expansions) +
                         " expansions: goal unreachable for the assembly";
        return ob::PlannerStatus::ABORT;
    }
  }
  stats_.failure = SearchFailure::NONE;

  // Reconstruct the dense path.
  const auto t1 = Clock::now();
  std::vector<int> chain;
  for (int i = goal_node; i >= 0; i = nodes_[i].parent)
    chain.push_back(i);
  std::reverse(chain.begin(), chain.end());
  std::vector<Pose2>& dense = stats_.raw_path;
  dense.push_back(nodes_[chain.front()].pose);
  for (std::size_t k = 1; k < chain.size(); ++k)
  {
    const Node& n = nodes_[chain[k]];
    const Pose2& from = nodes_[n.parent].pose;
    for (const auto& s : primitives_[n.primitive].samples)
      dense.push_back(compose(from, s));
    dense.back() = n.pose;
  }
  dense.insert(dense.end(), tail.begin(), tail.end());

  // Every sample of `dense` (the search) and of its shortcut version passed the checker; the
  // published waypoints are resampled from them, with the dense samples kept on the few segments
  // whose straight chord does not pass (e.g. an arc grazing the safety margin).
  std::vector<Pose2> out;
  std::vector<Pose2> fine = dense;  // the densely sampled curve behind `out`
  if (params_.smooth && dense.size() > 2)
  {
    fine = smooth(dense);
    stats_.smoothed = true;
  }
  out = resampleVerified(fine);
  if (params_.curvature_blend > 0.0 && out.size() > 2)
  {
    // Curvature steps -> ramps; a blended path that collides or needs more steer than the limit
    // is replaced by a narrower window's (3/4, 1/2, 1/4), then by none (the path above stays).
    for (double f : { 1.0, 0.75, 0.5, 0.25 })
    {
      const double w = f * params_.curvature_blend;
      std::vector<Pose2> blended = resample(blendCurvature(fine, w));
      if (steersWithinLimit(blended) && verifyLinear(blended))
      {
        out = std::move(blended);
        stats_.blend_window = w;
        break;
      }
    }
  }
  stats_.postprocess_ms = msSince(t1);

  auto path = std::make_shared<ompl::geometric::PathGeometric>(si_);
  for (const auto& p : out)
  {
    AssemblyStateSpace::fromPose(p, scratch);
    path->append(scratch);
  }
  si_->freeState(scratch);
  pdef_->addSolutionPath(path, false, 0.0, getName());
  return ob::PlannerStatus::EXACT_SOLUTION;
}

std::vector<Pose2> HybridAStar::smooth(const std::vector<Pose2>& dense) const
{
  // Greedy shortcutting: from the current index, try the farthest later sample (within
  // smoothing_max_length of arc) that a collision-free curve of the preferred (then minimum)
  // turning radius reaches with a path no longer than the original piece.
  std::vector<double> s(dense.size(), 0.0);
  for (std::size_t k = 1; k < dense.size(); ++k)
    s[k] = s[k - 1] + std::hypot(dense[k].x - dense[k - 1].x, dense[k].y - dense[k - 1].y);
  std::vector<Pose2> out{ dense.front() };
  ob::State* a = si_->allocState();
  ob::State* b = si_->allocState();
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
          found = curveSamples(*spaces[r], dense[i], dense[j], radii[r], out, true);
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
  si_->freeState(a);
  si_->freeState(b);
  return out;
}

std::vector<Pose2> HybridAStar::resample(const std::vector<Pose2>& dense, std::vector<std::size_t>* segment) const
{
  // segment[k]: the dense segment (dense[i], dense[i + 1]] waypoint k lies on (the first: 0, the last: n - 2).
  std::vector<Pose2> out{ dense.front() };
  std::vector<std::size_t> seg{ 0 };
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
  ob::State* s = si_->allocState();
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
  si_->freeState(s);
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

void HybridAStar::getPlannerData(ob::PlannerData& data) const
{
  ob::Planner::getPlannerData(data);
  ob::State* a = si_->allocState();
  ob::State* b = si_->allocState();
  for (const auto& n : nodes_)
  {
    AssemblyStateSpace::fromPose(n.pose, b);
    if (n.parent < 0)
    {
      data.addStartVertex(ob::PlannerDataVertex(b));
      continue;
    }
    AssemblyStateSpace::fromPose(nodes_[n.parent].pose, a);
    data.addEdge(ob::PlannerDataVertex(a), ob::PlannerDataVertex(b));
  }
  si_->freeState(a);
  si_->freeState(b);
}

}  // namespace trolley_hybrid_astar
