#include "trolley_fsa/behavior_selector.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "selector_text.h"

namespace trolley_fsa
{
namespace
{
constexpr double kTwoPi = 2.0 * M_PI;

/// What a table row waits for.
enum class Condition
{
  kAtGoal,               ///< the latest goal SUCCEEDED
  kFront,                ///< exists gamma in O1 (or data missing: fail-safe)
  kSide,                 ///< exists gamma in O2 and no gamma in O1
  kClear,                ///< no gamma in O
  kStopped,              ///< both robots' speeds in a neighbourhood of 0
  kAreaClearLong,        ///< no gamma in O for clear_time
  kFrontClearLong,       ///< no gamma in O1 nor in a protective field for clear_time, something in O2
  kProtective,           ///< something in a protective field around a swept body
  kWarning,              ///< something in a warning field, nothing in O1 nor in a protective field
  kProtectiveClearLong,  ///< no gamma in O1 nor in a protective field for clear_time, something in a warning field
  kPass,                 ///< a passable person in O1, nothing else in O1 nor in a protective field
  kPassClearLong,        ///< kPass, and nothing else in O1 nor in a protective field for clear_time
  kInch,                 ///< held for inch_after by O1 alone, everything in it at least inch_distance away
};

/// Guard on top of the condition.
enum class Guard
{
  kNone,   ///< fire at once (transitions that lower the speed)
  kDwell,  ///< only after min_dwell in the current mode (transitions that raise it)
};

struct Transition
{
  int number;     ///< row number, reported in Decision::transition
  bool any_from;  ///< row applies in every mode except `to`
  Mode from;
  Condition when;
  Guard guard;
  Mode to;
};

/// The automaton as data. Rows are tried in order; the first one that matches the current mode
/// and whose condition and guard hold fires. "paper" marks the transitions of the paper's FSA
/// figure; the others close the gaps it leaves (obstacle gone before the stop, etc.); "field" rows
/// are the protective/warning fields around the whole assembly (ISO 3691-4 style, not in the paper).
/// A row of the ROI comes before the field row of the same kind, so the ROI's row is reported when
/// both hold (they lead to the same mode; the output takes the more restrictive speed).
// clang-format off
const Transition kTable[] = {
  //  #  any    from                      condition                    guard         to
  {  1, true,  Mode::kNavigation,          Condition::kAtGoal,          Guard::kNone,  Mode::kWaiting },             // paper: ends in Waiting
  {  2, false, Mode::kWaiting,             Condition::kAtGoal,          Guard::kNone,  Mode::kWaiting },             // stay at the goal
  {  3, false, Mode::kNavigation,          Condition::kFront,            Guard::kNone,  Mode::kDeceleration },        // paper
  {  4, false, Mode::kNavigation,          Condition::kSide,             Guard::kNone,  Mode::kLimitedNavigation },  // paper
  {  5, false, Mode::kLimitedNavigation,  Condition::kFront,            Guard::kNone,  Mode::kDeceleration },        // paper
  {  6, false, Mode::kLimitedNavigation,  Condition::kClear,            Guard::kDwell, Mode::kNavigation },          // paper
  {  7, false, Mode::kDeceleration,        Condition::kStopped,          Guard::kNone,  Mode::kWaiting },             // paper
  {  8, false, Mode::kDeceleration,        Condition::kClear,            Guard::kDwell, Mode::kNavigation },          // front cleared before the stop
  {  9, false, Mode::kDeceleration,        Condition::kSide,             Guard::kDwell, Mode::kLimitedNavigation },  // moved aside before the stop
  { 10, false, Mode::kWaiting,             Condition::kAreaClearLong,  Guard::kDwell, Mode::kNavigation },          // paper: resume when clear
  { 11, false, Mode::kWaiting,             Condition::kFrontClearLong, Guard::kDwell, Mode::kLimitedNavigation },  // resume slowly past a bystander
  { 12, false, Mode::kNavigation,          Condition::kProtective,       Guard::kNone,  Mode::kDeceleration },        // field: protective -> stop
  { 13, false, Mode::kLimitedNavigation,  Condition::kProtective,       Guard::kNone,  Mode::kDeceleration },        // field: protective -> stop
  { 14, false, Mode::kNavigation,          Condition::kWarning,          Guard::kNone,  Mode::kLimitedNavigation },  // field: warning -> slower
  { 15, false, Mode::kDeceleration,        Condition::kWarning,          Guard::kDwell, Mode::kLimitedNavigation },  // field: left the protective field before the stop
  { 16, false, Mode::kWaiting,             Condition::kProtectiveClearLong, Guard::kDwell, Mode::kLimitedNavigation },  // field: resume slowly, someone in the warning field
  { 17, false, Mode::kNavigation,          Condition::kPass,             Guard::kNone,  Mode::kPassing },            // pass: a passable person ahead
  { 18, false, Mode::kLimitedNavigation,  Condition::kPass,             Guard::kNone,  Mode::kPassing },            // pass
  { 19, false, Mode::kPassing,             Condition::kFront,            Guard::kNone,  Mode::kDeceleration },        // pass: no longer passable, or something else in front
  { 20, false, Mode::kPassing,             Condition::kProtective,       Guard::kNone,  Mode::kDeceleration },        // pass: protective field -> stop
  { 21, false, Mode::kPassing,             Condition::kClear,            Guard::kDwell, Mode::kNavigation },          // pass: passed, all clear
  { 22, false, Mode::kPassing,             Condition::kSide,             Guard::kDwell, Mode::kLimitedNavigation },  // pass: the person is beside now
  { 23, false, Mode::kPassing,             Condition::kWarning,          Guard::kDwell, Mode::kLimitedNavigation },  // pass: the person is in the warning field beside
  { 24, false, Mode::kDeceleration,        Condition::kPass,             Guard::kDwell, Mode::kPassing },            // pass: became passable before the stop
  { 25, false, Mode::kWaiting,             Condition::kPassClearLong,    Guard::kDwell, Mode::kPassing },            // pass: resume by passing a passable person
  { 26, false, Mode::kWaiting,             Condition::kInch,             Guard::kDwell, Mode::kLimitedNavigation },  // inch: toward people who hold the assembly
};
// clang-format on

const char* className(std::uint8_t c)
{
  switch (c)
  {
    case 1:
      return "person";
    case 2:
      return "static obstacle";
    default:
      return "obstacle";
  }
}

using detail::format;

bool finite(double v)
{
  return std::isfinite(v);
}
}  // namespace

BehaviorSelector::BehaviorSelector(const SelectorParams& params, const BodyGeometry& geometry)
{
  setParams(params);
  setGeometry(geometry);
}

void BehaviorSelector::setGeometry(const BodyGeometry& geometry)
{
  geometry.validate();
  geometry_ = geometry;
}

void BehaviorSelector::setParams(const SelectorParams& params)
{
  params.validate();
  params_ = params;
}

void BehaviorSelector::reset()
{
  mode_ = Mode::kNavigation;
  mode_since_ = 0.0;
  started_ = false;
  last_front_ = 0.0;
  last_any_ = 0.0;
  last_blocked_ = -1e9;
  decel_start_scale_ = 1.0;
  limited_scale_ = 1.0;
  passing_scale_ = 1.0;
  front_since_ = -1.0;
  front_last_ = -1e9;
  inching_ = false;
  zones_.clear();
  route_progress_ = RouteProgress();
  reversing_ = false;
  fields_.clear();
  passes_.clear();
}

Zone BehaviorSelector::classify(double rho, double delta, Zone previous) const
{
  const SelectorParams& p = params_;
  // Inside O: strict borders to enter, borders widened by the hysteresis to stay.
  const double h_rho = previous != Zone::kOutside ? p.hysteresis_rho : 0.0;
  const double h_roi = previous != Zone::kOutside ? p.hysteresis_delta : 0.0;
  const bool in_roi = rho >= p.rho_min - h_rho && rho <= p.rho_max + h_rho && delta >= p.roi_delta_min - h_roi &&
                      delta <= kTwoPi - p.roi_delta_min + h_roi;
  if (!in_roi)
    return Zone::kOutside;
  // Inside O1: same rule on the front/side borders.
  const double h_front = previous == Zone::kFront ? p.hysteresis_delta : 0.0;
  const bool in_front = delta >= p.front_delta_min - h_front && delta <= kTwoPi - p.front_delta_min + h_front;
  return in_front ? Zone::kFront : Zone::kSide;
}

Decision BehaviorSelector::update(const SelectorInput& in)
{
  const SelectorParams& p = params_;
  const double now = in.now;
  if (!started_ || now < mode_since_)  // first call, or time jumped back (simulation restarted)
  {
    reset();
    started_ = true;
    mode_since_ = now;
    last_front_ = now;
    last_any_ = now;
  }

  // ---- events of this step ------------------------------------------------------------------
  Events ev;
  ev.at_goal = in.at_goal;
  std::string state_problem;  // fail-safe reasons: data missing or stale
  InputProblem state_kind = InputProblem::kNone;
  const double state_age = now - in.state_stamp;
  if (!in.have_state)
  {
    state_kind = InputProblem::kNoState;
    state_problem = "no assembly state yet";
  }
  else if (!in.state_valid)
  {
    state_kind = InputProblem::kStateInvalid;
    state_problem = "assembly state invalid" + (in.state_status.empty() ? std::string() : ": " + in.state_status);
  }
  else if (state_age > p.state_timeout)
  {
    state_kind = InputProblem::kStateStale;
    state_problem = format("assembly state stale (%.2f s old)", state_age);
  }
  else if (!finite(in.xl) || !finite(in.yl) || !finite(in.xf) || !finite(in.yf) ||
           std::hypot(in.xl - in.xf, in.yl - in.yf) < 1e-6)
  {
    state_kind = InputProblem::kStateUnusable;
    state_problem = "assembly state has no usable leader/follower positions";
  }
  else if (!finite(in.theta_leader) || !finite(in.theta_follower) || !finite(in.v_leader) || !finite(in.omega_leader) ||
           !finite(in.v_follower) || !finite(in.omega_follower))
  {
    state_kind = InputProblem::kStateUnusable;
    state_problem = "assembly state has non-finite headings or velocities (the fields cannot be swept)";
  }
  std::string blocked;
  InputProblem blocked_kind = InputProblem::kNone;
  const double obstacle_age = now - in.obstacles_stamp;
  if (!in.have_obstacles)
  {
    blocked_kind = InputProblem::kNoObstacles;
    blocked = "no obstacle data yet";
  }
  else if (obstacle_age > p.obstacle_timeout)
  {
    blocked_kind = InputProblem::kObstaclesStale;
    blocked = format("obstacle data stale (%.2f s old)", obstacle_age);
  }
  else
  {
    blocked_kind = state_kind;
    blocked = state_problem;
  }

  const ObstacleInput* nearest_front = nullptr;
  const ObstacleInput* nearest_side = nullptr;
  const ObstacleInput* nearest_pass = nullptr;  // the nearest passable person in O1
  double rho_front = std::numeric_limits<double>::infinity(), rho_side = rho_front, rho_pass = rho_front;
  PassAssessment pass;           // of nearest_pass
  std::string front_not_passed;  // why nearest_front is not passed (a person, passing on)
  bool side_off_route = false;   // nearest_side is in O1 but off the route's corridor
  bool front_static = false;     // a static object is in front (never inched toward)
  double front_approach = 0.0;   // speed of nearest_front toward the ROI origin [m/s]
  const bool passing = p.pass_people && in.map && !in.map->empty();
  std::map<int, int> passes;
  // The ROI looks where the assembly goes: ahead of the leader, or behind the follower when reversing
  // (zones of the other direction are forgotten: their hysteresis refers to the other sector).
  const bool reverse = reversing(in);
  if (reverse != reversing_)
    zones_.clear();
  reversing_ = reverse;
  const double ox = reverse ? in.xf : in.xl, oy = reverse ? in.yf : in.yl;  // ROI origin
  const double tx = reverse ? in.xl : in.xf, ty = reverse ? in.yl : in.yf;  // delta = 0 toward it
  if (blocked.empty())
  {
    const std::vector<PathPoint> path = passing && !reverse ? pathAhead(in) : std::vector<PathPoint>();
    const std::vector<PathPoint> ahead = routeAhead(in);
    const trolley::Box& box = geometry_.robot;
    const double half_width = std::max(0.5 * (box.y_max - box.y_min), geometry_.stack_half_width);
    const double travel_speed = 0.5 * (std::fabs(in.v_leader) + std::fabs(in.v_follower));
    constexpr double kMaxArrival = 15.0;  // [s] the prediction's reach for gap acceptance
    std::map<int, Zone> zones;
    for (const ObstacleInput& o : in.obstacles)
    {
      if (!finite(o.x) || !finite(o.y) || (p.ignore_static && o.classification == 2))
        continue;
      double rho = 0.0, delta = 0.0;
      polar(ox, oy, tx, ty, o.x, o.y, rho, delta);
      rho = std::max(0.0, rho - (finite(o.radius) ? std::max(0.0, o.radius) : 0.0));
      const auto prev = zones_.find(o.id);
      const Zone previous = prev == zones_.end() ? Zone::kOutside : prev->second;
      Zone z = classify(rho, delta, previous);
      bool off_route = false;
      if (z == Zone::kFront && !ahead.empty())
      {
        // In the sector, but is it in the way? Its edge, now or over the horizon, against the corridor
        // the assembly sweeps along the route (wider by the radial hysteresis while it was in front).
        const double reach = half_width + p.front_corridor + (previous == Zone::kFront ? p.hysteresis_rho : 0.0);
        off_route = predictedClearance(ahead, o.x, o.y, o.radius, o.vx, o.vy, p.front_time_horizon) > reach;
        if (!off_route && p.gap_margin > 0.0 && o.classification == 1)
        {
          // Gap acceptance: a person crossing the corridor who has left it gap_margin before the assembly
          // gets to them is not in its way (a standing or along-walking person never leaves it).
          // They close at the assembly's speed less the person's along the route (a walker coming head-on
          // meets it sooner, one walking away later).
          const double speed = std::max(travel_speed - velocityAlong(ahead, o.x, o.y, o.vx, o.vy), p.gap_min_speed);
          const double arrival = std::min(std::max(0.0, rho - std::max(0.0, box.x_max)) / speed, kMaxArrival);
          off_route = corridorExit(ahead, o.x, o.y, o.radius, o.vx, o.vy, reach, arrival) + p.gap_margin <= arrival;
        }
        if (off_route)
          z = Zone::kSide;
      }
      zones[o.id] = z;
      PassAssessment pa;
      if (z == Zone::kFront && passing)
      {
        pa = assessObstacle(in, o, rho, path);
        if (pa.passable)
        {
          passes[o.id] = pa.side;
          if (rho < rho_pass)
          {
            rho_pass = rho;
            nearest_pass = &o;
            pass = pa;
          }
          continue;
        }
      }
      front_static = front_static || (z == Zone::kFront && o.classification == 2);
      if (z == Zone::kFront && rho < rho_front)
      {
        // Inching needs to know whether the nearest one comes toward the ROI origin (then it is waited for).
        const double cx = o.x - ox, cy = o.y - oy, dist = std::hypot(cx, cy);
        front_approach = dist > 1e-6 && finite(o.vx) && finite(o.vy) ? -(o.vx * cx + o.vy * cy) / dist : 0.0;
        rho_front = rho;
        nearest_front = &o;
        front_not_passed = pa.why_not;
      }
      else if (z == Zone::kSide && rho < rho_side)
      {
        rho_side = rho;
        nearest_side = &o;
        side_off_route = off_route;
      }
    }
    zones_.swap(zones);  // forget ids no longer reported
  }
  else
  {
    zones_.clear();
  }
  passes_.swap(passes);

  // Protective and warning fields around the swept bodies.
  const FieldLimits limits = p.fieldLimits();
  const ObstacleInput* nearest_protective = nullptr;
  const ObstacleInput* nearest_warning = nullptr;
  BodyDistance bd_protective, bd_warning;
  double nearest_body = std::numeric_limits<double>::infinity();
  bool swept_plan = false;
  if (blocked.empty())
  {
    const std::vector<AssemblySample> swept = sweep(in, swept_plan);
    std::map<int, Field> fields;
    for (const ObstacleInput& o : in.obstacles)
    {
      if (!finite(o.x) || !finite(o.y))
        continue;
      // Where it stands, and (people and moving unknowns) where its velocity takes it over the sweep;
      // whether it is behind the tail is judged where it stands.
      const BodyDistance here = distanceToSweep(geometry_, swept, o.x, o.y, o.radius);
      if (!here.valid)
        continue;
      const bool walks = o.classification != 2 && (o.vx != 0.0 || o.vy != 0.0);  // else the same sweep twice
      const BodyDistance bd = walks ? distanceToSweep(geometry_, swept, o.x, o.y, o.radius, o.vx, o.vy) : here;
      if (p.ignore_static && o.classification == 2)
      {
        // The planner plans around static objects; only an imminent contact stops the assembly.
        if (bd.distance < p.static_stop_distance && (!nearest_protective || bd.distance < bd_protective.distance))
        {
          nearest_protective = &o;
          bd_protective = bd;
        }
        continue;
      }
      nearest_body = std::min(nearest_body, here.distance);  // reported: where it stands
      if (p.ignore_behind_tail && behindTheTail(here))
        continue;  // behind the tail and not approached: the assembly drives away from it
      const auto prev = fields_.find(o.id);
      const Field f = classifyField(bd.distance, prev == fields_.end() ? Field::kNone : prev->second, limits);
      fields[o.id] = f;
      if (f == Field::kProtective && (!nearest_protective || bd.distance < bd_protective.distance))
      {
        nearest_protective = &o;
        bd_protective = bd;
      }
      else if (f == Field::kWarning && (!nearest_warning || bd.distance < bd_warning.distance))
      {
        nearest_warning = &o;
        bd_warning = bd;
      }
    }
    fields_.swap(fields);
  }
  else
  {
    fields_.clear();
  }

  // Inching toward what alone holds the assembly (selector_support.cpp, README).
  std::string not_inched;  // why a waiting assembly does not inch (yet), for the reason
  const ObstacleInput* inch_toward = inch({ nearest_front != nullptr, rho_front, front_approach, front_static },
                                          !blocked.empty(), nearest_protective != nullptr, now, not_inched)
                                         ? nearest_front
                                         : nullptr;
  if (inch_toward)
  {
    nearest_front = nullptr;  // held no longer: the front obstacle now limits the speed, as one beside
    front_not_passed.clear();
  }

  ev.front = !blocked.empty() || nearest_front != nullptr;
  ev.protective = nearest_protective != nullptr;
  const bool stop = ev.front || ev.protective;
  ev.pass = !stop && nearest_pass != nullptr;
  ev.inch = !stop && !ev.pass && inch_toward != nullptr;
  ev.side = !stop && !ev.pass && (nearest_side != nullptr || ev.inch);
  ev.warning = !stop && !ev.pass && nearest_warning != nullptr;
  ev.clear = !stop && !ev.pass && !ev.side && !ev.warning;
  // Detections and data blocks are timed apart: a person must have been out of the region for
  // clear_time, but after a blind spell (LiDAR silent, link dropped, state invalid) fresh data showing it
  // clear for data_clear_time are enough. min(a, b + clear_time - data_clear_time) >= clear_time holds
  // exactly when a >= clear_time and b >= data_clear_time.
  if (!blocked.empty())
    last_blocked_ = now;
  else
  {
    if (stop)
      last_front_ = now;
    if (!ev.clear)
      last_any_ = now;
  }
  const double data_credit = now - last_blocked_ + p.clear_time - p.data_clear_time;
  ev.clear_for = std::min(now - last_any_, data_credit);
  ev.front_clear_for = std::min(now - last_front_, data_credit);
  ev.stopped = state_problem.empty() && std::fabs(in.v_leader) < p.stop_speed &&
               std::fabs(in.v_follower) < p.stop_speed && std::fabs(in.omega_leader) < p.stop_omega &&
               std::fabs(in.omega_follower) < p.stop_omega;

  // ---- the table ----------------------------------------------------------------------------
  auto holds = [&](Condition c) {
    switch (c)
    {
      case Condition::kAtGoal:
        return ev.at_goal;
      case Condition::kFront:
        return ev.front;
      case Condition::kSide:
        return ev.side;
      case Condition::kClear:
        return ev.clear;
      case Condition::kStopped:
        return ev.stopped;
      case Condition::kAreaClearLong:
        return ev.clear && ev.clear_for >= p.clear_time;
      case Condition::kFrontClearLong:
        return ev.side && ev.front_clear_for >= p.clear_time;
      case Condition::kProtective:
        return ev.protective;
      case Condition::kWarning:
        return ev.warning;
      case Condition::kProtectiveClearLong:
        return ev.warning && ev.front_clear_for >= p.clear_time;
      case Condition::kPass:
        return ev.pass;
      case Condition::kPassClearLong:
        return ev.pass && ev.front_clear_for >= p.clear_time;
      case Condition::kInch:
        return ev.inch;
    }
    return false;
  };
  Decision d;
  const double dwell = now - mode_since_;
  for (const Transition& t : kTable)
  {
    const bool applies = t.any_from ? mode_ != t.to : mode_ == t.from;
    if (!applies || !holds(t.when) || (t.guard == Guard::kDwell && dwell < p.min_dwell))
      continue;
    d.transition = t.number;
    if (t.to != mode_)
    {
      if (t.to == Mode::kDeceleration)
        decel_start_scale_ = mode_ == Mode::kLimitedNavigation ? limited_scale_
                             : mode_ == Mode::kPassing         ? passing_scale_
                                                               : 1.0;
      mode_ = t.to;
      mode_since_ = now;
    }
    break;
  }

  // ---- output -------------------------------------------------------------------------------
  d.mode = mode_;
  switch (mode_)
  {
    case Mode::kNavigation:
      d.speed_scale = 1.0;
      d.hold = false;
      break;
    case Mode::kLimitedNavigation:
    {
      // The more restrictive of the ROI's side limit and the warning field's scale; with neither
      // (the area cleared, waiting for min_dwell) the last value holds.
      double scale = std::numeric_limits<double>::infinity();
      if (nearest_side && !stop)
        scale = p.limited_speed_scale;
      if (nearest_warning && !stop)
        scale = std::min(scale, warningSpeedScale(bd_warning.distance, limits));
      if (ev.inch)
        scale = std::min(scale, p.inch_speed_scale);
      if (std::isfinite(scale))
        limited_scale_ = scale;
      d.speed_scale = limited_scale_;
      d.hold = false;
      break;
    }
    case Mode::kDeceleration:
      d.speed_scale = p.decel_ramp_time > 0.0
                          ? decel_start_scale_ * std::max(0.0, 1.0 - (now - mode_since_) / p.decel_ramp_time)
                          : 0.0;
      d.hold = true;
      break;
    case Mode::kWaiting:
      d.speed_scale = 0.0;
      d.hold = true;
      break;
    case Mode::kPassing:
    {
      // The passing scale, lowered further by someone beside the stack or in a warning field.
      double scale = p.passing_speed_scale;
      if (nearest_side && !stop)
        scale = std::min(scale, p.limited_speed_scale);
      if (nearest_warning && !stop)
        scale = std::min(scale, warningSpeedScale(bd_warning.distance, limits));
      passing_scale_ = scale;
      d.speed_scale = scale;
      d.hold = false;
      break;
    }
  }
  if (ev.pass)
  {
    d.pass_side = pass.side;
    d.pass_room = pass.room;
  }
  d.field = nearest_protective ? Field::kProtective : (nearest_warning ? Field::kWarning : Field::kNone);
  d.body_distance = std::isfinite(nearest_body) ? nearest_body : -1.0;
  d.swept_plan = swept_plan;
  // "person 7 at 0.19 m from the follower's side (in 0.6 s): protective field"
  auto field_cause = [&](const ObstacleInput& o, const BodyDistance& bd, Field f) {
    std::string s = std::string(className(o.classification)) + " " + std::to_string(o.id) +
                    format(" at %.2f m from ", bd.distance) + bodyPartName(bd.body, bd.part);
    if (bd.t > 0.05)
      s += format(" (in %.1f s)", bd.t);
    s += std::string(": ") + fieldName(f);
    if (f == Field::kWarning)
      s += format(", speed %.2f", warningSpeedScale(bd.distance, limits));
    return s;
  };
  auto roi_cause = [&](const ObstacleInput& o, const char* where, double rho) {
    return std::string(className(o.classification)) + " " + std::to_string(o.id) + format(where, rho);
  };
  auto join = [](const std::string& a, const std::string& b) { return a.empty() ? b : (b.empty() ? a : a + "; " + b); };
  std::string cause;
  const char* side_where = side_off_route ? " beside the route at %.1f m" : " beside the stack at %.1f m";
  if (mode_ == Mode::kWaiting && ev.at_goal)
    cause = "at goal";
  else if (!blocked.empty())
  {
    cause = blocked;
    d.input_problem = blocked_kind;
  }
  else if (stop)
  {
    // Everything that asks for the stop: the ROI's front and the protective field.
    const ObstacleInput* first = nearest_front ? nearest_front : nearest_protective;
    d.obstacle_id = first->id;
    std::string front = nearest_front
                            ? roi_cause(*nearest_front,
                                        reversing_ ? " behind (reversing) at %.1f m" : " in front at %.1f m", rho_front)
                            : std::string();
    if (!front_not_passed.empty())
      front += " (not passed: " + front_not_passed + ")";
    // Why it does not inch: in Waiting, also when it will ("inching in 2.1 s"); decelerating, only why not.
    const bool inch_later = not_inched.rfind("inching in", 0) == 0;
    if (nearest_front && !not_inched.empty() &&
        (mode_ == Mode::kWaiting || (mode_ == Mode::kDeceleration && !inch_later)))
      front += " (" + not_inched + ")";
    cause = join(front, nearest_protective ? field_cause(*nearest_protective, bd_protective, Field::kProtective)
                                           : std::string());
  }
  else if (nearest_pass)
  {
    // "passing person 7 on the left at 2.1 m (room 1.35 m)": left = the assembly goes left of the person.
    d.obstacle_id = nearest_pass->id;
    const std::string how = std::string(pass.side > 0 ? "on the left" : "on the right") +
                            format(" at %.1f m (room %.2f m)", rho_pass, pass.room);
    cause = mode_ == Mode::kPassing ? "passing " + roi_cause(*nearest_pass, "", 0.0) + " " + how
                                    : roi_cause(*nearest_pass, " in front, passable ", 0.0) + how;
    cause = join(cause,
                 join(nearest_side ? roi_cause(*nearest_side, side_where, rho_side) : std::string(),
                      nearest_warning ? field_cause(*nearest_warning, bd_warning, Field::kWarning) : std::string()));
  }
  else if (inch_toward || nearest_side || nearest_warning)
  {
    const ObstacleInput* first = inch_toward ? inch_toward : (nearest_side ? nearest_side : nearest_warning);
    d.obstacle_id = first->id;
    // "inching toward person 2 behind (reversing) at 2.3 m (held 4.0 s)"
    const std::string inch = inch_toward
                                 ? "inching toward " +
                                       roi_cause(*inch_toward,
                                                 reversing_ ? " behind (reversing) at %.1f m" : " in front at %.1f m",
                                                 rho_front) +
                                       format(" (held %.1f s), speed %.2f", now - front_since_, p.inch_speed_scale)
                                 : std::string();
    cause = join(inch,
                 join(nearest_side ? roi_cause(*nearest_side, side_where, rho_side) : std::string(),
                      nearest_warning ? field_cause(*nearest_warning, bd_warning, Field::kWarning) : std::string()));
  }
  else if (mode_ == Mode::kWaiting || mode_ == Mode::kDeceleration)
    cause = format("region clear for %.1f s (resume after %.1f s)", ev.clear_for,
                   mode_ == Mode::kWaiting ? p.clear_time : p.min_dwell);
  else
    cause = "region of interest and fields clear";
  d.reason = std::string(modeName(mode_)) + ": " + cause;
  return d;
}

}  // namespace trolley_fsa
