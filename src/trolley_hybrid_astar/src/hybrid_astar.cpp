#include "trolley_hybrid_astar/hybrid_astar.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_set>

#include <ompl/base/PlannerData.h>
#include <ompl/base/ScopedState.h>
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

/// Poses of the backward flood from the goal (enclosedGoalPoses): a goal with fewer predecessors
/// than this is enclosed. A dead-end bay has a few dozen; the flood of an open goal stops here,
/// costing about as much as this many expansions (~10-30 ms).
constexpr int kEnclosedCap = 400;
/// The flood runs once, when the search has made this many expansions (easy plans end before).
constexpr int kFloodAfter = 300;
/// With reverse, analytic (Reeds-Shepp) shots at most every this many expansions: a short shot
/// that collides (a turn-around in a bay) would otherwise be sampled at every expansion.
constexpr int kReverseShotEvery = 3;

namespace
{
double msSince(Clock::time_point t0)
{
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Pose2 compose(const Pose2& p, const Pose2& local)
{
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  return { p.x + c * local.x - s * local.y, p.y + s * local.x + c * local.y, normalizeYaw(p.theta + local.theta) };
}
}  // namespace

// ---------------------------------------------------------------------------------------------
AssemblyValidityChecker::AssemblyValidityChecker(const ob::SpaceInformationPtr& si,
                                                 std::shared_ptr<const GridCollisionChecker> checker)
  : ob::StateValidityChecker(si)
  , checker_(std::move(checker))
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
HybridAStar::HybridAStar(const ob::SpaceInformationPtr& si, std::shared_ptr<const GridCollisionChecker> env,
                         const PlannerParams& params)
  : ob::Planner(si, "HybridAStar")
  , env_(std::move(env))
  , params_(params)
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
        p.cost = length *
                 (1.0 + params_.steer_penalty * (std::fabs(p.phi_leader) + std::fabs(p.phi_follower)) / (2.0 * m) +
                  params_.crab_penalty * std::fabs(beta) / m);
        if (p.reverse)
          p.cost *= params_.reverse_penalty;
        const double ds = p.reverse ? -length : length;
        const double dth = std::fabs(kin.curvature(p.phi_leader, p.phi_follower) * length);
        const int steps = std::max(1, static_cast<int>(std::ceil((length + reach * dth) / params_.collision_step)));
        for (int k = 1; k <= steps; ++k)
        {
          p.samples.push_back(kin.propagate(Pose2{}, p.phi_leader, p.phi_follower, ds * k / steps));
          p.back.push_back(kin.propagate(Pose2{}, p.phi_leader, p.phi_follower, -ds * k / steps));
        }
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

int HybridAStar::enclosedGoalPoses(const Pose2& goal, int start_bin, int cap, ob::State* scratch) const
{
  // Breadth first over (cell, heading bin), the same lattice as the search: a predecessor of a pose
  // is where a primitive ending at it starts (the arc driven with -ds), its motion checked.
  std::unordered_set<int> seen;
  std::vector<Pose2> queue{ goal };
  seen.insert(binOf(goal));
  if (seen.count(start_bin))
    return -1;
  for (std::size_t head = 0; head < queue.size(); ++head)
  {
    const Pose2 cur = queue[head];
    for (const Primitive& prim : primitives_)
    {
      const Pose2 prev = compose(cur, prim.back.back());
      const int bin = binOf(prev);
      if (bin < 0 || seen.count(bin))
        continue;
      bool ok = true;
      for (std::size_t k = prim.back.size(); k-- > 0 && ok;)
      {
        AssemblyStateSpace::fromPose(compose(cur, prim.back[k]), scratch);
        ok = si_->isValid(scratch);
      }
      if (!ok)
        continue;
      seen.insert(bin);
      queue.push_back(prev);
      if (bin == start_bin || static_cast<int>(queue.size()) > cap)
        return -1;
    }
  }
  return static_cast<int>(queue.size());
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
  ob::ScopedState<> scratch_owner(si_);
  ob::State* scratch = scratch_owner.get();
  ob::ScopedState<> scratch2_owner(si_);
  ob::State* scratch2 = scratch2_owner.get();

  dijkstra_->setGoal(goal_pose.x, goal_pose.y);
  if (!std::isfinite(dijkstra_->cost(start_pose.x, start_pose.y)))
  {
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
  bool flooded = false;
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
    if (stats_.expansions == kFloodAfter && !flooded)
    {
      flooded = true;
      // A goal that only a handful of lattice poses lead into (a forward-only assembly facing out of
      // a dead end it would have to back into) is unreachable: say so now, not after the budget.
      const int enclosed = enclosedGoalPoses(goal_pose, start_bin, kEnclosedCap, scratch2);
      if (enclosed >= 0)
      {
        stats_.failure = SearchFailure::UNREACHABLE;
        stats_.message = "goal unreachable: only " + std::to_string(enclosed) + " search poses lead into it" +
                         (params_.allow_reverse ? "" : " driving forward (it needs reversing; allow_reverse is false)");
        break;
      }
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
    const double shot = curveSafe(cur.pose, goal_pose, min_radius_) ? curve_->distance(scratch, goal)
                                                                    : std::numeric_limits<double>::infinity();
    if (shot <= params_.analytic_max_length)
    {
      const int interval = std::max(params_.allow_reverse ? kReverseShotEvery : 1, static_cast<int>(shot / 2.0));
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
  stats_.search_ms = msSince(t0);

  if (goal_node < 0)
  {
    switch (stats_.failure)
    {
      case SearchFailure::TIMEOUT:
        stats_.message = "no path within the planning time budget (" + std::to_string(stats_.expansions) +
                         " expansions)";
        return ob::PlannerStatus::TIMEOUT;
      case SearchFailure::EXPANSION_LIMIT:
        stats_.message = "no path within max_expansions = " + std::to_string(params_.max_expansions);
        return ob::PlannerStatus::TIMEOUT;
      case SearchFailure::UNREACHABLE:
        return ob::PlannerStatus::ABORT;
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
  pdef_->addSolutionPath(path, false, 0.0, getName());
  return ob::PlannerStatus::EXACT_SOLUTION;
}
void HybridAStar::getPlannerData(ob::PlannerData& data) const
{
  ob::Planner::getPlannerData(data);
  ob::ScopedState<> a_owner(si_);
  ob::State* a = a_owner.get();
  ob::ScopedState<> b_owner(si_);
  ob::State* b = b_owner.get();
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
}

}  // namespace trolley_hybrid_astar
