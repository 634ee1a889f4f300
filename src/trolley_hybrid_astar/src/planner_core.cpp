#include "trolley_hybrid_astar/planner_core.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/util/Console.h>

#include "trolley_hybrid_astar/angles.h"

namespace trolley_hybrid_astar
{

namespace ob = ompl::base;

namespace
{
/// Goal region of the search around the exact goal (the analytic expansion usually hits it
/// exactly; this only catches nodes that land on it) [SE2 distance].
constexpr double kGoalThreshold = 0.05;

std::string fmt(const char* f, double a, double b, double c = 0.0, double d = 0.0)
{
  char buf[256];
  std::snprintf(buf, sizeof(buf), f, a, b, c, d);
  return buf;
}
}  // namespace

const char* toString(PlanCode code)
{
  switch (code)
  {
    case PlanCode::SUCCEEDED:
      return "SUCCEEDED";
    case PlanCode::GOAL_IN_COLLISION:
      return "GOAL_IN_COLLISION";
    case PlanCode::GOAL_OUTSIDE_MAP:
      return "GOAL_OUTSIDE_MAP";
    case PlanCode::START_IN_COLLISION:
      return "START_IN_COLLISION";
    case PlanCode::NO_PATH:
      return "NO_PATH";
    case PlanCode::TIMEOUT:
      return "TIMEOUT";
    case PlanCode::NO_MAP:
      return "NO_MAP";
    case PlanCode::INVALID_INPUT:
      return "INVALID_INPUT";
  }
  return "UNKNOWN";
}

double pathLength(const std::vector<Pose2>& path)
{
  double len = 0.0;
  for (std::size_t k = 1; k < path.size(); ++k)
    len += std::hypot(path[k].x - path[k - 1].x, path[k].y - path[k - 1].y);
  return len;
}

PlannerCore::PlannerCore(const trolley::AssemblyParams& assembly, const PlannerParams& params)
  : assembly_(assembly)
  , params_(params)
  , kinematics_(assembly.stackLength(), params.max_steer)
  , footprint_(assembly, assembly.safety_margin)
{
  params_.validate();
  if (params_.max_steer > assembly_.bearing_limit)
    throw std::invalid_argument(
        "planner parameter 'max_steer_deg' (" + std::to_string(params_.max_steer * 180.0 / M_PI) +
        ") exceeds the assembly's bearing_limit (" + std::to_string(assembly_.bearing_limit * 180.0 / M_PI) + " deg)");
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
}

void PlannerCore::setMap(const trolley::Grid& grid)
{
  auto checker = std::make_shared<GridCollisionChecker>(grid, footprint_, params_.occupied_threshold,
                                                        params_.unknown_is_occupied, params_.heading_bins);
  auto space = std::make_shared<AssemblyStateSpace>(kinematics_);
  ob::RealVectorBounds bounds(2);
  double xmin = 1e18, xmax = -1e18, ymin = 1e18, ymax = -1e18;
  for (double lx : { 0.0, grid.width * grid.resolution })
    for (double ly : { 0.0, grid.height * grid.resolution })
    {
      double x, y, th;
      checker->toMap(lx, ly, 0.0, x, y, th);
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
      ymin = std::min(ymin, y);
      ymax = std::max(ymax, y);
    }
  bounds.setLow(0, xmin);
  bounds.setHigh(0, xmax);
  bounds.setLow(1, ymin);
  bounds.setHigh(1, ymax);
  space->setBounds(bounds);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<AssemblyValidityChecker>(si, checker));
  si->setStateValidityCheckingResolution(0.01);
  si->setup();
  auto planner = std::make_shared<HybridAStar>(si, checker, params_);
  planner->setProblemDefinition(std::make_shared<ob::ProblemDefinition>(si));
  planner->setup();
  checker_ = checker;
  si_ = si;
  planner_ = planner;
}

std::string PlannerCore::describeCollision(const char* what, const Pose2& p) const
{
  const CollisionInfo c = checker_->firstCollision(p.x, p.y, p.theta);
  std::string s = std::string(what) + fmt(" (%.2f, %.2f, %.1f deg): ", p.x, p.y, p.theta * 180.0 / M_PI);
  if (!c.collides)
    return s + "footprint free";
  s += "footprint part '" + c.part + "' ";
  s += c.outside_map ? "leaves the map at cell " : "hits occupied cell ";
  s += fmt("(%.0f, %.0f)", c.cell_x, c.cell_y);
  return s;
}

PoseCheck PlannerCore::checkPose(const char* what, const Pose2& p) const
{
  PoseCheck c;
  c.pose = { p.x, p.y, normalizeYaw(p.theta) };
  if (!hasMap())
  {
    c.message = "no map yet";
    return c;
  }
  const char* names[3] = { "x", "y", "yaw" };
  const double values[3] = { p.x, p.y, p.theta };
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(values[i]))
    {
      c.code = PlanCode::INVALID_INPUT;
      c.message = std::string(what) + " " + names[i] + " is " + (std::isnan(values[i]) ? "NaN" : "infinite") +
                  ", not a finite number";
      return c;
    }
  c.code = PlanCode::SUCCEEDED;
  return c;
}

std::string PlannerCore::boundsViolation(const Pose2& p) const
{
  ob::ScopedState<> s(si_);
  AssemblyStateSpace::fromPose(p, s.get());
  return si_->getStateSpace()->as<AssemblyStateSpace>()->boundsViolation(s.get());
}

PoseCheck PlannerCore::checkGoal(const Pose2& goal) const
{
  PoseCheck c = checkPose("goal", goal);
  if (!c.ok())
    return c;
  const Pose2& g = c.pose;
  auto fail = [&c](PlanCode code, const std::string& msg) {
    c.code = code;
    c.message = msg;
    return c;
  };
  const std::string bounds = boundsViolation(g);
  if (!checker_->insideMap(g.x, g.y))
    return fail(PlanCode::GOAL_OUTSIDE_MAP,
                fmt("goal (%.2f, %.2f) is outside the map", g.x, g.y) + (bounds.empty() ? "" : ": " + bounds));
  if (!bounds.empty())
    return fail(PlanCode::INVALID_INPUT, "goal " + bounds);
  if (!checker_->isFree(g.x, g.y, g.theta))
    return fail(PlanCode::GOAL_IN_COLLISION, describeCollision("goal", g));
  return c;
}

PoseCheck PlannerCore::checkStart(const Pose2& start) const
{
  PoseCheck c = checkPose("start", start);
  if (!c.ok())
    return c;
  const Pose2& s = c.pose;
  auto fail = [&c](PlanCode code, const std::string& msg) {
    c.code = code;
    c.message = msg;
    return c;
  };
  const std::string bounds = boundsViolation(s);
  if (!bounds.empty())
    return fail(PlanCode::INVALID_INPUT, "start " + bounds);
  if (!checker_->insideMap(s.x, s.y))
    return fail(PlanCode::START_IN_COLLISION, fmt("start (%.2f, %.2f) is outside the map", s.x, s.y));
  if (!checker_->isFree(s.x, s.y, s.theta))
    return fail(PlanCode::START_IN_COLLISION, describeCollision("start", s));
  return c;
}

PlanResult PlannerCore::plan(const Pose2& start_in, const Pose2& goal_in)
{
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r;
  auto finish = [&](PlanCode code, const std::string& msg) {
    r.code = code;
    r.message = msg;
    r.plan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  const PoseCheck goal_check = checkGoal(goal_in);
  if (!goal_check.ok())
  {
    r.input = goal_check.code == PlanCode::NO_MAP ? PlanInput::NONE : PlanInput::GOAL;
    return finish(goal_check.code, goal_check.message);
  }
  const PoseCheck start_check = checkStart(start_in);
  if (!start_check.ok())
  {
    r.input = PlanInput::START;
    return finish(start_check.code, start_check.message);
  }
  // Headings normalised to OMPL's SO2 range [-pi, pi) (fromPose does it again for every state).
  const Pose2& start = start_check.pose;
  const Pose2& goal = goal_check.pose;

  auto pdef = std::make_shared<ob::ProblemDefinition>(si_);
  ob::ScopedState<> s(si_), g(si_);
  AssemblyStateSpace::fromPose(start, s.get());
  AssemblyStateSpace::fromPose(goal, g.get());
  pdef->setStartAndGoalStates(s, g, kGoalThreshold);
  planner_->setProblemDefinition(pdef);
  const ob::PlannerStatus status = planner_->solve(ob::timedPlannerTerminationCondition(params_.time_budget));
  const SearchStats& st = planner_->lastStats();
  r.expansions = st.expansions;
  if (status == ob::PlannerStatus::EXACT_SOLUTION && pdef->hasSolution())
  {
    auto path = pdef->getSolutionPath()->as<ompl::geometric::PathGeometric>();
    for (std::size_t k = 0; k < path->getStateCount(); ++k)
      r.path.push_back(AssemblyStateSpace::toPose(path->getState(k)));
    r.length_m = pathLength(r.path);
    std::string msg = fmt("path of %.2f m, %.0f waypoints", r.length_m, r.path.size()) +
                      fmt(", %.0f expansions", st.expansions, 0.0) + (st.smoothed ? ", smoothed" : "");
    if (st.refined_segments > 0)
      msg += fmt(", %.0f chords kept dense", st.refined_segments, 0.0);
    if (st.blend_window > 0.0)
      msg += fmt(", curvature blended over %.2f m", st.blend_window, 0.0);
    return finish(PlanCode::SUCCEEDED, msg);
  }
  switch (static_cast<ompl::base::PlannerStatus::StatusType>(status))
  {
    case ob::PlannerStatus::TIMEOUT:
      return finish(PlanCode::TIMEOUT, st.message);
    // Not reached after checkGoal/checkStart; a state outside the bounds is still INVALID_INPUT.
    case ob::PlannerStatus::INVALID_START:
      r.input = PlanInput::START;
      if (!boundsViolation(start).empty())
        return finish(PlanCode::INVALID_INPUT, "start " + boundsViolation(start));
      return finish(PlanCode::START_IN_COLLISION, describeCollision("start", start));
    case ob::PlannerStatus::INVALID_GOAL:
      r.input = PlanInput::GOAL;
      if (!boundsViolation(goal).empty())
        return finish(PlanCode::INVALID_INPUT, "goal " + boundsViolation(goal));
      return finish(PlanCode::GOAL_IN_COLLISION, describeCollision("goal", goal));
    default:
      return finish(PlanCode::NO_PATH, st.message.empty() ? "no path" : st.message);
  }
}

int PlannerCore::firstBlocked(const std::vector<Pose2>& path, std::size_t from) const
{
  if (!hasMap())
    return -1;
  const double reach = footprint_.circumscribedRadius();
  for (std::size_t k = from; k < path.size(); ++k)
  {
    if (!checker_->isFree(path[k].x, path[k].y, path[k].theta))
      return static_cast<int>(k);
    if (k + 1 < path.size())
    {
      const Pose2& a = path[k];
      const Pose2& b = path[k + 1];
      const double dth = normalizeYaw(b.theta - a.theta);
      const double move = std::hypot(b.x - a.x, b.y - a.y) + reach * std::fabs(dth);
      const int n = std::max(1, static_cast<int>(std::ceil(move / params_.collision_step)));
      for (int i = 1; i < n; ++i)
      {
        const double t = static_cast<double>(i) / n;
        if (!checker_->isFree(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.theta + t * dth))
          return static_cast<int>(k);
      }
    }
  }
  return -1;
}

}  // namespace trolley_hybrid_astar
