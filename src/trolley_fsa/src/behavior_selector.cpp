#include "trolley_fsa/behavior_selector.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace trolley_fsa
{
namespace
{
constexpr double kTwoPi = 2.0 * M_PI;

/// What a table row waits for.
enum class Condition
{
  AT_GOAL,           ///< the latest goal SUCCEEDED
  FRONT,             ///< exists gamma in O1 (or data missing: fail-safe)
  SIDE,              ///< exists gamma in O2 and no gamma in O1
  CLEAR,             ///< no gamma in O
  STOPPED,           ///< both robots' speeds in a neighbourhood of 0
  AREA_CLEAR_LONG,   ///< no gamma in O for clear_time
  FRONT_CLEAR_LONG,  ///< no gamma in O1 nor in a protective field for clear_time, something in O2
  PROTECTIVE,        ///< something in a protective field around a swept body
  WARNING,           ///< something in a warning field, nothing in O1 nor in a protective field
  PROTECTIVE_CLEAR_LONG,  ///< no gamma in O1 nor in a protective field for clear_time, something in a warning field
};

/// Guard on top of the condition.
enum class Guard
{
  NONE,   ///< fire at once (transitions that lower the speed)
  DWELL,  ///< only after min_dwell in the current mode (transitions that raise it)
};

struct Transition
{
  int number;      ///< row number, reported in Decision::transition
  bool any_from;   ///< row applies in every mode except `to`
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
  {  1, true,  Mode::NAVIGATION,          Condition::AT_GOAL,          Guard::NONE,  Mode::WAITING },             // paper: ends in Waiting
  {  2, false, Mode::WAITING,             Condition::AT_GOAL,          Guard::NONE,  Mode::WAITING },             // stay at the goal
  {  3, false, Mode::NAVIGATION,          Condition::FRONT,            Guard::NONE,  Mode::DECELERATION },        // paper
  {  4, false, Mode::NAVIGATION,          Condition::SIDE,             Guard::NONE,  Mode::LIMITED_NAVIGATION },  // paper
  {  5, false, Mode::LIMITED_NAVIGATION,  Condition::FRONT,            Guard::NONE,  Mode::DECELERATION },        // paper
  {  6, false, Mode::LIMITED_NAVIGATION,  Condition::CLEAR,            Guard::DWELL, Mode::NAVIGATION },          // paper
  {  7, false, Mode::DECELERATION,        Condition::STOPPED,          Guard::NONE,  Mode::WAITING },             // paper
  {  8, false, Mode::DECELERATION,        Condition::CLEAR,            Guard::DWELL, Mode::NAVIGATION },          // front cleared before the stop
  {  9, false, Mode::DECELERATION,        Condition::SIDE,             Guard::DWELL, Mode::LIMITED_NAVIGATION },  // moved aside before the stop
  { 10, false, Mode::WAITING,             Condition::AREA_CLEAR_LONG,  Guard::DWELL, Mode::NAVIGATION },          // paper: resume when clear
  { 11, false, Mode::WAITING,             Condition::FRONT_CLEAR_LONG, Guard::DWELL, Mode::LIMITED_NAVIGATION },  // resume slowly past a bystander
  { 12, false, Mode::NAVIGATION,          Condition::PROTECTIVE,       Guard::NONE,  Mode::DECELERATION },        // field: protective -> stop
  { 13, false, Mode::LIMITED_NAVIGATION,  Condition::PROTECTIVE,       Guard::NONE,  Mode::DECELERATION },        // field: protective -> stop
  { 14, false, Mode::NAVIGATION,          Condition::WARNING,          Guard::NONE,  Mode::LIMITED_NAVIGATION },  // field: warning -> slower
  { 15, false, Mode::DECELERATION,        Condition::WARNING,          Guard::DWELL, Mode::LIMITED_NAVIGATION },  // field: left the protective field before the stop
  { 16, false, Mode::WAITING,             Condition::PROTECTIVE_CLEAR_LONG, Guard::DWELL, Mode::LIMITED_NAVIGATION },  // field: resume slowly, someone in the warning field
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

std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0)
{
  char buf[160];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c);
  return buf;
}

bool finite(double v) { return std::isfinite(v); }
}  // namespace

const char* modeName(Mode m)
{
  switch (m)
  {
    case Mode::NAVIGATION:
      return "Navigation";
    case Mode::LIMITED_NAVIGATION:
      return "Limited Navigation";
    case Mode::DECELERATION:
      return "Deceleration";
    case Mode::WAITING:
      return "Waiting";
  }
  return "?";
}

void SelectorParams::validate() const
{
  auto fail = [](const char* name, const std::string& why, double v) {
    throw std::invalid_argument(std::string("fsa parameter '") + name + "' " + why + ", got " + std::to_string(v));
  };
  auto nonneg = [&](double v, const char* name) {
    if (!finite(v) || v < 0.0)
      fail(name, "must be finite and >= 0", v);
  };
  nonneg(rho_min, "rho_min");
  if (!finite(rho_max) || rho_max <= rho_min)
    fail("rho_max", "must exceed rho_min", rho_max);
  if (!finite(roi_delta_min) || roi_delta_min < 0.0 || roi_delta_min >= M_PI)
    fail("roi_delta_min", "must be in [0, pi)", roi_delta_min);
  if (!finite(front_delta_min) || front_delta_min < roi_delta_min || front_delta_min >= M_PI)
    fail("front_delta_min", "must be in [roi_delta_min, pi)", front_delta_min);
  nonneg(hysteresis_rho, "hysteresis_rho");
  if (!finite(hysteresis_delta) || hysteresis_delta < 0.0 || hysteresis_delta > 0.5)
    fail("hysteresis_delta", "must be in [0, 0.5] rad", hysteresis_delta);
  nonneg(min_dwell, "min_dwell");
  nonneg(clear_time, "clear_time");
  if (!finite(obstacle_timeout) || obstacle_timeout <= 0.0)
    fail("obstacle_timeout", "must be > 0", obstacle_timeout);
  if (!finite(state_timeout) || state_timeout <= 0.0)
    fail("state_timeout", "must be > 0", state_timeout);
  if (!finite(limited_speed_scale) || limited_speed_scale <= 0.0 || limited_speed_scale > 1.0)
    fail("limited_speed_scale", "must be in (0, 1]", limited_speed_scale);
  nonneg(decel_ramp_time, "decel_ramp_time");
  if (!finite(stop_speed) || stop_speed <= 0.0)
    fail("stop_speed", "must be > 0", stop_speed);
  if (!finite(stop_omega) || stop_omega <= 0.0)
    fail("stop_omega", "must be > 0", stop_omega);
  nonneg(protective_distance, "protective_distance");
  if (!finite(warning_distance) || warning_distance <= protective_distance)
    fail("warning_distance", "must exceed protective_distance (" + std::to_string(protective_distance) + ")",
         warning_distance);
  if (!finite(field_hysteresis) || field_hysteresis < 0.0 ||
      protective_distance + field_hysteresis >= warning_distance)
    fail("field_hysteresis", "must be >= 0 and keep protective_distance + field_hysteresis below warning_distance",
         field_hysteresis);
  if (!finite(warning_min_speed_scale) || warning_min_speed_scale <= 0.0 || warning_min_speed_scale > 1.0)
    fail("warning_min_speed_scale", "must be in (0, 1]", warning_min_speed_scale);
  if (!finite(sweep_horizon) || sweep_horizon < 0.0 || sweep_horizon > 10.0)
    fail("sweep_horizon", "must be in [0, 10] s", sweep_horizon);
  if (!finite(plan_timeout) || plan_timeout <= 0.0)
    fail("plan_timeout", "must be > 0", plan_timeout);
  if (!finite(plan_dt) || plan_dt <= 0.0)
    fail("plan_dt", "must be > 0", plan_dt);
  if (!finite(sweep_resolution) || sweep_resolution < 0.005 || sweep_resolution > 0.5)
    fail("sweep_resolution", "must be in [0.005, 0.5] m", sweep_resolution);
}

void polar(double xl, double yl, double xf, double yf, double x, double y, double& rho, double& delta)
{
  const double back = std::atan2(yf - yl, xf - xl);  // leader -> follower: along the stack
  rho = std::hypot(x - xl, y - yl);
  delta = std::fmod(std::atan2(y - yl, x - xl) - back, kTwoPi);
  if (delta < 0.0)
    delta += kTwoPi;
}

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

std::vector<AssemblySample> BehaviorSelector::sweep(const SelectorInput& in, bool& from_plan) const
{
  const SelectorParams& p = params_;
  const AssemblySample current{ 0.0, { in.xl, in.yl, in.theta_leader }, { in.xf, in.yf, in.theta_follower } };
  // Heading step: a chassis corner (the farthest point from its rotation centre) moves by at most
  // sweep_resolution between samples.
  const trolley::Box& b = geometry_.robot;
  const double reach = std::hypot(std::max(std::fabs(b.x_min), std::fabs(b.x_max)),
                                  std::max(std::fabs(b.y_min), std::fabs(b.y_max)));
  const double max_turn = p.sweep_resolution / std::max(reach, 1e-3);
  from_plan = false;
  const std::size_t n = in.leader_plan.size();
  bool usable = in.have_plan && n >= 2 && in.follower_plan.size() == n &&
                (in.plan_times.empty() || in.plan_times.size() == n) && finite(in.plan_stamp);
  const double age = in.now - in.plan_stamp;
  usable = usable && age <= p.plan_timeout && age >= -p.plan_timeout;
  std::vector<double> times = in.plan_times;
  if (usable && times.empty())
    for (std::size_t k = 0; k < n; ++k)
      times.push_back(static_cast<double>(k) * p.plan_dt);
  for (std::size_t k = 0; usable && k < n; ++k)
  {
    const Pose2& l = in.leader_plan[k];
    const Pose2& f = in.follower_plan[k];
    usable = finite(times[k]) && (k == 0 || times[k] > times[k - 1]) && finite(l.x) && finite(l.y) &&
             finite(l.theta) && finite(f.x) && finite(f.y) && finite(f.theta);
  }
  // A plan that ends before the horizon (the NMPC's T dt is shorter) leaves the rest to its end pose.
  if (usable)
  {
    from_plan = true;
    return sweepFromPlan(current, in.leader_plan, in.follower_plan, times, std::max(0.0, age), p.sweep_horizon,
                         p.sweep_resolution, max_turn);
  }
  return sweepFromVelocity(current, in.v_leader, in.omega_leader, in.v_follower, in.omega_follower, p.sweep_horizon,
                           p.sweep_resolution, max_turn);
}

void BehaviorSelector::setParams(const SelectorParams& params)
{
  params.validate();
  params_ = params;
}

void BehaviorSelector::reset()
{
  mode_ = Mode::NAVIGATION;
  mode_since_ = 0.0;
  started_ = false;
  last_front_ = 0.0;
  last_any_ = 0.0;
  decel_start_scale_ = 1.0;
  limited_scale_ = 1.0;
  zones_.clear();
  fields_.clear();
}

Zone BehaviorSelector::classify(double rho, double delta, Zone previous) const
{
  const SelectorParams& p = params_;
  // Inside O: strict borders to enter, borders widened by the hysteresis to stay.
  const double h_rho = previous != Zone::OUTSIDE ? p.hysteresis_rho : 0.0;
  const double h_roi = previous != Zone::OUTSIDE ? p.hysteresis_delta : 0.0;
  const bool in_roi = rho >= p.rho_min - h_rho && rho <= p.rho_max + h_rho && delta >= p.roi_delta_min - h_roi &&
                      delta <= kTwoPi - p.roi_delta_min + h_roi;
  if (!in_roi)
    return Zone::OUTSIDE;
  // Inside O1: same rule on the front/side borders.
  const double h_front = previous == Zone::FRONT ? p.hysteresis_delta : 0.0;
  const bool in_front = delta >= p.front_delta_min - h_front && delta <= kTwoPi - p.front_delta_min + h_front;
  return in_front ? Zone::FRONT : Zone::SIDE;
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
  const double state_age = now - in.state_stamp;
  if (!in.have_state)
    state_problem = "no assembly state yet";
  else if (!in.state_valid)
    state_problem = "assembly state invalid" + (in.state_status.empty() ? std::string() : ": " + in.state_status);
  else if (state_age > p.state_timeout)
    state_problem = format("assembly state stale (%.2f s old)", state_age);
  else if (!finite(in.xl) || !finite(in.yl) || !finite(in.xf) || !finite(in.yf) ||
           std::hypot(in.xl - in.xf, in.yl - in.yf) < 1e-6)
    state_problem = "assembly state has no usable leader/follower positions";
  else if (!finite(in.theta_leader) || !finite(in.theta_follower) || !finite(in.v_leader) ||
           !finite(in.omega_leader) || !finite(in.v_follower) || !finite(in.omega_follower))
    state_problem = "assembly state has non-finite headings or velocities (the fields cannot be swept)";
  std::string blocked;
  const double obstacle_age = now - in.obstacles_stamp;
  if (!in.have_obstacles)
    blocked = "no obstacle data yet";
  else if (obstacle_age > p.obstacle_timeout)
    blocked = format("obstacle data stale (%.2f s old)", obstacle_age);
  else
    blocked = state_problem;

  const ObstacleInput* nearest_front = nullptr;
  const ObstacleInput* nearest_side = nullptr;
  double rho_front = std::numeric_limits<double>::infinity(), rho_side = rho_front;
  if (blocked.empty())
  {
    std::map<int, Zone> zones;
    for (const ObstacleInput& o : in.obstacles)
    {
      if (!finite(o.x) || !finite(o.y) || (p.ignore_static && o.classification == 2))
        continue;
      double rho = 0.0, delta = 0.0;
      polar(in.xl, in.yl, in.xf, in.yf, o.x, o.y, rho, delta);
      rho = std::max(0.0, rho - (finite(o.radius) ? std::max(0.0, o.radius) : 0.0));
      const auto prev = zones_.find(o.id);
      const Zone z = classify(rho, delta, prev == zones_.end() ? Zone::OUTSIDE : prev->second);
      zones[o.id] = z;
      if (z == Zone::FRONT && rho < rho_front)
      {
        rho_front = rho;
        nearest_front = &o;
      }
      else if (z == Zone::SIDE && rho < rho_side)
      {
        rho_side = rho;
        nearest_side = &o;
      }
    }
    zones_.swap(zones);  // forget ids no longer reported
  }
  else
  {
    zones_.clear();
  }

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
      if (!finite(o.x) || !finite(o.y) || (p.ignore_static && o.classification == 2))
        continue;
      const BodyDistance bd = distanceToSweep(geometry_, swept, o.x, o.y, o.radius);
      if (!bd.valid)
        continue;
      nearest_body = std::min(nearest_body, bd.distance);
      if (p.ignore_behind_tail && behindTheTail(bd))
        continue;  // behind the tail and not approached: the assembly drives away from it
      const auto prev = fields_.find(o.id);
      const Field f = classifyField(bd.distance, prev == fields_.end() ? Field::NONE : prev->second, limits);
      fields[o.id] = f;
      if (f == Field::PROTECTIVE && (!nearest_protective || bd.distance < bd_protective.distance))
      {
        nearest_protective = &o;
        bd_protective = bd;
      }
      else if (f == Field::WARNING && (!nearest_warning || bd.distance < bd_warning.distance))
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

  ev.front = !blocked.empty() || nearest_front != nullptr;
  ev.protective = nearest_protective != nullptr;
  const bool stop = ev.front || ev.protective;
  ev.side = !stop && nearest_side != nullptr;
  ev.warning = !stop && nearest_warning != nullptr;
  ev.clear = !stop && !ev.side && !ev.warning;
  if (stop)
    last_front_ = now;
  if (!ev.clear)
    last_any_ = now;
  ev.clear_for = now - last_any_;
  ev.front_clear_for = now - last_front_;
  ev.stopped = state_problem.empty() && std::fabs(in.v_leader) < p.stop_speed && std::fabs(in.v_follower) < p.stop_speed &&
               std::fabs(in.omega_leader) < p.stop_omega && std::fabs(in.omega_follower) < p.stop_omega;

  // ---- the table ----------------------------------------------------------------------------
  auto holds = [&](Condition c) {
    switch (c)
    {
      case Condition::AT_GOAL:
        return ev.at_goal;
      case Condition::FRONT:
        return ev.front;
      case Condition::SIDE:
        return ev.side;
      case Condition::CLEAR:
        return ev.clear;
      case Condition::STOPPED:
        return ev.stopped;
      case Condition::AREA_CLEAR_LONG:
        return ev.clear && ev.clear_for >= p.clear_time;
      case Condition::FRONT_CLEAR_LONG:
        return ev.side && ev.front_clear_for >= p.clear_time;
      case Condition::PROTECTIVE:
        return ev.protective;
      case Condition::WARNING:
        return ev.warning;
      case Condition::PROTECTIVE_CLEAR_LONG:
        return ev.warning && ev.front_clear_for >= p.clear_time;
    }
    return false;
  };
  Decision d;
  const double dwell = now - mode_since_;
  for (const Transition& t : kTable)
  {
    const bool applies = t.any_from ? mode_ != t.to : mode_ == t.from;
    if (!applies || !holds(t.when) || (t.guard == Guard::DWELL && dwell < p.min_dwell))
      continue;
    d.transition = t.number;
    if (t.to != mode_)
    {
      if (t.to == Mode::DECELERATION)
        decel_start_scale_ = mode_ == Mode::LIMITED_NAVIGATION ? limited_scale_ : 1.0;
      mode_ = t.to;
      mode_since_ = now;
    }
    break;
  }

  // ---- output -------------------------------------------------------------------------------
  d.mode = mode_;
  switch (mode_)
  {
    case Mode::NAVIGATION:
      d.speed_scale = 1.0;
      d.hold = false;
      break;
    case Mode::LIMITED_NAVIGATION:
    {
      // The more restrictive of the ROI's side limit and the warning field's scale; with neither
      // (the area cleared, waiting for min_dwell) the last value holds.
      double scale = std::numeric_limits<double>::infinity();
      if (nearest_side && !stop)
        scale = p.limited_speed_scale;
      if (nearest_warning && !stop)
        scale = std::min(scale, warningSpeedScale(bd_warning.distance, limits));
      if (std::isfinite(scale))
        limited_scale_ = scale;
      d.speed_scale = limited_scale_;
      d.hold = false;
      break;
    }
    case Mode::DECELERATION:
      d.speed_scale =
          p.decel_ramp_time > 0.0 ? decel_start_scale_ * std::max(0.0, 1.0 - (now - mode_since_) / p.decel_ramp_time) : 0.0;
      d.hold = true;
      break;
    case Mode::WAITING:
      d.speed_scale = 0.0;
      d.hold = true;
      break;
  }
  d.field = nearest_protective ? Field::PROTECTIVE : (nearest_warning ? Field::WARNING : Field::NONE);
  d.body_distance = std::isfinite(nearest_body) ? nearest_body : -1.0;
  d.swept_plan = swept_plan;
  // "person 7 at 0.19 m from the follower's side (in 0.6 s): protective field"
  auto field_cause = [&](const ObstacleInput& o, const BodyDistance& bd, Field f) {
    std::string s = std::string(className(o.classification)) + " " + std::to_string(o.id) +
                    format(" at %.2f m from ", bd.distance) + bodyPartName(bd.body, bd.part);
    if (bd.t > 0.05)
      s += format(" (in %.1f s)", bd.t);
    s += std::string(": ") + fieldName(f);
    if (f == Field::WARNING)
      s += format(", speed %.2f", warningSpeedScale(bd.distance, limits));
    return s;
  };
  auto roi_cause = [&](const ObstacleInput& o, const char* where, double rho) {
    return std::string(className(o.classification)) + " " + std::to_string(o.id) + format(where, rho);
  };
  auto join = [](const std::string& a, const std::string& b) { return a.empty() ? b : (b.empty() ? a : a + "; " + b); };
  std::string cause;
  if (mode_ == Mode::WAITING && ev.at_goal)
    cause = "at goal";
  else if (!blocked.empty())
    cause = blocked;
  else if (stop)
  {
    // Everything that asks for the stop: the ROI's front and the protective field.
    const ObstacleInput* first = nearest_front ? nearest_front : nearest_protective;
    d.obstacle_id = first->id;
    cause = join(nearest_front ? roi_cause(*nearest_front, " in front at %.1f m", rho_front) : std::string(),
                 nearest_protective ? field_cause(*nearest_protective, bd_protective, Field::PROTECTIVE)
                                    : std::string());
  }
  else if (nearest_side || nearest_warning)
  {
    const ObstacleInput* first = nearest_side ? nearest_side : nearest_warning;
    d.obstacle_id = first->id;
    cause = join(nearest_side ? roi_cause(*nearest_side, " beside the stack at %.1f m", rho_side) : std::string(),
                 nearest_warning ? field_cause(*nearest_warning, bd_warning, Field::WARNING) : std::string());
  }
  else if (mode_ == Mode::WAITING || mode_ == Mode::DECELERATION)
    cause = format("region clear for %.1f s (resume after %.1f s)", ev.clear_for,
                   mode_ == Mode::WAITING ? p.clear_time : p.min_dwell);
  else
    cause = "region of interest and fields clear";
  d.reason = std::string(modeName(mode_)) + ": " + cause;
  return d;
}

}  // namespace trolley_fsa
