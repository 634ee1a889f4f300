#include "trolley_nmpc/nmpc_controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "trolley_nmpc/corridor.h"

namespace trolley_nmpc
{
namespace
{
/// Cusps (reverse manoeuvres): the reference point within this of the cusp [m] and both robots'
/// |v| below kCuspStopSpeed [m/s] = at rest at the cusp; the next direction segment begins.
constexpr double kCuspReach = 0.10;
constexpr double kCuspStopSpeed = 0.02;

bool finiteState(const State& x)
{
  return std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); });
}
}  // namespace

const char* stopCauseName(StopCause c)
{
  switch (c)
  {
    case StopCause::kNone:
      return "none";
    case StopCause::kNoPath:
      return "no path";
    case StopCause::kHold:
      return "hold requested";
    case StopCause::kBehaviorStale:
      return "behavior stale";
    case StopCause::kAtGoal:
      return "at goal";
    case StopCause::kStateUnavailable:
      return "state unavailable";
    case StopCause::kStateNotFinite:
      return "state not finite";
    case StopCause::kStateInconsistent:
      return "state inconsistent";
    case StopCause::kSolverFailures:
      return "solver failures";
  }
  return "unknown";
}

NmpcController::NmpcController(const NmpcParams& params, const trolley::AssemblyParams& assembly)
  : params_(params)
  , assembly_(assembly)
{
  params_.validate();
  assembly_.validate();
  l_ = assembly_.stackLength();
  solver_ = std::make_unique<NmpcSolver>(params_);
}

void NmpcController::setParams(const NmpcParams& params)
{
  params.validate();
  const bool structure_change = params.horizon != params_.horizon || params.dt != params_.dt;
  params_ = params;
  solver_->configure(params_);
  if (structure_change)
    solver_->reset();
}

void NmpcController::setPath(const std::vector<Pose2>& waypoints)
{
  ReferencePath path(waypoints);  // throws on bad waypoints, leaving the old path
  if (!path.cusps().empty() && !(params_.max_reverse_speed > 0.0))
    throw std::invalid_argument("path with " + std::to_string(path.cusps().size()) +
                                " direction changes (reverse segments) but nmpc parameter 'max_reverse_speed' is 0 "
                                "(forward only)");
  path_ = std::move(path);
  progress_ = 0.0;
  if (!path_.empty())
  {
    // Start from the global projection; later cycles search a window around the progress.
    progress_ = -1.0;
  }
  at_goal_ = false;
  failures_ = 0;
  if (stopping_ && stop_factor_ <= 0.0)
    stopping_ = false;
}

void NmpcController::setMap(const trolley::Grid& grid)
{
  map_ = grid;
}

void NmpcController::resetCommand()
{
  last_command_ = {};
  plan_inputs_.clear();
  stopping_ = false;
  stop_factor_ = 0.0;
  solver_->reset();
}

void NmpcController::beginStop()
{
  if (stopping_)
    return;
  stopping_ = true;
  stop_started_ = true;
  blind_stop_ = false;
  stop_base_ = last_command_;
  stop_factor_ = 1.0;
  solver_->reset();
}

Input NmpcController::stopStep(double elapsed)
{
  // Per input: a stop with a state (hold, goal, failures, ...) ramps at the NMPC's a_max / alpha_max
  // (validate() keeps them within the drivers' limits; the min keeps the stop inside them anyway).
  // A blind stop (no usable state) ramps at the drivers' max_deceleration: the fastest ramp neither
  // driver clips, and the very ramp a driver's own cmd_vel watchdog applies, so a follower whose
  // process falls behind (and whose watchdog fires) decelerates like the leader. Unknown driver
  // limits: a_max / alpha_max.
  // The command of a stop cycle is where the ramp will be one control period later (the drivers ramp to
  // it within their limits meanwhile), so the first cycle of a stop always steps one period; a later
  // cycle steps by the time since the previous one (a stop cycle run out of the timer, on an event,
  // is followed by a shorter step), never more than one period.
  const double tc = stop_started_ || !(elapsed >= 0.0) ? params_.control_period
                                                       : std::min(elapsed, params_.control_period);
  stop_started_ = false;
  const DriveLimits& dl = params_.leader_driver;
  const DriveLimits& df = params_.follower_driver;
  const double amax[4] = { params_.a_max_leader, params_.alpha_max_leader, params_.a_max_follower,
                           params_.alpha_max_follower };
  const double decel[4] = { dl.max_deceleration, dl.max_angular_deceleration, df.max_deceleration,
                            df.max_angular_deceleration };
  double lim[4];
  for (int j = 0; j < 4; ++j)
    lim[j] = blind_stop_ && std::isfinite(decel[j]) ? decel[j] : std::min(amax[j], decel[j]);
  // One common decrement of the factor: the input that needs the longest ramp sets it, so every
  // input stays within its limit and all reach zero in the same cycle.
  double delta = 1.0;
  for (int j = 0; j < 4; ++j)
    if (std::abs(stop_base_[j]) > 1e-9)
      delta = std::min(delta, lim[j] * tc / std::abs(stop_base_[j]));
  stop_factor_ = std::max(0.0, stop_factor_ - delta);
  Input u{};
  for (int j = 0; j < 4; ++j)
    u[j] = stop_factor_ * stop_base_[j];
  return u;
}

Input NmpcController::sanitizeStop(const Input& u) const
{
  // The ramp respects its own rate limits by construction; only finiteness and the velocity bounds.
  const double vmax[4] = { params_.v_max_leader, params_.w_max_leader, params_.v_max_follower, params_.w_max_follower };
  Input out{};
  for (int j = 0; j < 4; ++j)
    out[j] = std::clamp(std::isfinite(u[j]) ? u[j] : 0.0, -vmax[j], vmax[j]);
  return out;
}

CycleOutput NmpcController::stopCycle(StopCause cause, const std::string& reason, const State* x, double elapsed)
{
  CycleOutput out;
  beginStop();
  if (cause == StopCause::kStateUnavailable)
    blind_stop_ = true;
  out.command = sanitizeStop(stopStep(elapsed));
  last_command_ = out.command;
  out.stopping = true;
  out.stop_cause = cause;
  out.stop_factor = stop_factor_;
  out.at_goal = at_goal_;
  out.consecutive_failures = failures_;
  out.message = reason;
  out.progress = progress_;
  if (x != nullptr)
    out.plan = rollout(*x, std::vector<Input>(static_cast<std::size_t>(params_.horizon), out.command), 0);
  return out;
}

CycleOutput NmpcController::stop(StopCause cause, const std::string& reason, double elapsed)
{
  return stopCycle(cause, reason, nullptr, elapsed);
}

Input guardBearings(const State& x, Input u, double g, double tc)
{
  if (!(g > 0.0))
    return u;
  const State x1 = predict(x, u, tc);
  const double now[2] = { leaderBearing(x.data()), followerBearing(x.data()) };
  const double next[2] = { leaderBearing(x1.data()), followerBearing(x1.data()) };
  for (int i = 0; i < 2; ++i)
    if (std::abs(next[i]) > g && std::abs(next[i]) > std::abs(now[i]))
    {
      // omega enters the bearing with gain 1: hold it at max(|now|, guard) on the side it is heading.
      const double target = std::copysign(std::max(std::abs(now[i]), g), next[i]);
      u[2 * i + 1] -= (next[i] - target) / tc;
    }
  return u;
}

Input NmpcController::sanitize(const Input& u) const
{
  const double tc = params_.control_period;
  const double vmax[4] = { params_.v_max_leader, params_.w_max_leader, params_.v_max_follower, params_.w_max_follower };
  const double amax[4] = { params_.a_max_leader, params_.alpha_max_leader, params_.a_max_follower,
                           params_.alpha_max_follower };
  Input out{};
  for (int j = 0; j < 4; ++j)
  {
    double v = std::isfinite(u[j]) ? u[j] : 0.0;
    v = std::clamp(v, last_command_[j] - amax[j] * tc, last_command_[j] + amax[j] * tc);
    out[j] = std::clamp(v, -vmax[j], vmax[j]);
  }
  return out;
}

double NmpcController::referenceSpeedLimit(double s, double scale) const
{
  const double h = params_.curvature_window;
  const double k_back = path_.sample(s - h).kappa, k_here = path_.sample(s).kappa, k_ahead = path_.sample(s + h).kappa;
  const double kappa = std::max({ std::abs(k_back), std::abs(k_here), std::abs(k_ahead) });
  const double f = 1.0 + std::pow(0.5 * kappa * l_, 2);
  double v = params_.speed_margin * std::min(params_.v_max_leader, params_.v_max_follower) / std::sqrt(f);
  // Bearing rate of following the curvature change (see NmpcParams::max_bearing_rate).
  const double dkappa = std::max(std::abs(k_ahead - k_here), std::abs(k_here - k_back)) / h;
  // Not below a quarter of the kinematic limit: the assembly slows into a curvature step but does
  // not come to rest in it (from rest the references would stop advancing).
  if (params_.max_bearing_rate > 0.0 && dkappa > 1e-9)
    v = std::max(0.25 * v, std::min(v, params_.max_bearing_rate * f / (0.5 * l_ * dkappa)));
  // Reverse segments (cusps): at most max_reverse_speed.
  if (path_.directionAt(s) < 0)
    v = std::min(v, params_.speed_margin * params_.max_reverse_speed);
  return scale * v;
}

NmpcProblem NmpcController::buildProblem(const State& x, double speed_scale)
{
  const NmpcParams& prm = params_;
  const int t = prm.horizon;
  const double tc = prm.control_period, dt = prm.dt;
  NmpcProblem p;
  p.horizon = t;
  p.dt = dt;
  p.l = l_;
  p.x0 = x;
  // Last applied command, clamped to the hard limits (they may have been reconfigured lower).
  p.u_prev = last_command_;
  p.max_reverse_speed = prm.max_reverse_speed;
  p.u_prev[0] = std::clamp(p.u_prev[0], -std::min(prm.v_max_leader, prm.max_reverse_speed), prm.v_max_leader);
  p.u_prev[1] = std::clamp(p.u_prev[1], -prm.w_max_leader, prm.w_max_leader);
  p.u_prev[2] = std::clamp(p.u_prev[2], -std::min(prm.v_max_follower, prm.max_reverse_speed), prm.v_max_follower);
  p.u_prev[3] = std::clamp(p.u_prev[3], -prm.w_max_follower, prm.w_max_follower);
  p.w_max_leader = prm.w_max_leader;
  p.w_max_follower = prm.w_max_follower;
  p.du_first = { prm.a_max_leader * tc, prm.alpha_max_leader * tc, prm.a_max_follower * tc,
                 prm.alpha_max_follower * tc };
  p.du = { prm.a_max_leader * dt, prm.alpha_max_leader * dt, prm.a_max_follower * dt, prm.alpha_max_follower * dt };
  // Scaled speed limits; above the current speed they ramp down at the acceleration bound so the
  // problem stays feasible when the behavior lowers the scale.
  p.v_max_leader.resize(static_cast<std::size_t>(t));
  p.v_max_follower.resize(static_cast<std::size_t>(t));
  for (int k = 0; k < t; ++k)
  {
    const double elapsed = tc + k * dt;
    p.v_max_leader[k] = std::min(
        prm.v_max_leader, std::max(speed_scale * prm.v_max_leader, std::abs(p.u_prev[0]) - prm.a_max_leader * elapsed));
    p.v_max_follower[k] = std::min(prm.v_max_follower, std::max(speed_scale * prm.v_max_follower,
                                                                std::abs(p.u_prev[2]) - prm.a_max_follower * elapsed));
  }
  p.weights = { prm.p_leader,
                prm.p_follower,
                prm.q_leader,
                prm.q_follower,
                prm.lambda_r,
                prm.lambda_phi,
                prm.r_v,
                prm.r_w,
                prm.w_eps,
                prm.w_workspace,
                prm.w_bearing,
                prm.bearing_soft_limit,
                prm.w_turn,
                prm.turn_rate_static,
                prm.turn_per_speed,
                prm.w_person,
                prm.w_bearing_hard,
                prm.bearing_hard_limit };
  people_used_ = prm.people_avoidance ? fillPeople(p, people_, bodyDiscs(assembly_, prm.stack_discs),
                                                   peopleSettings(prm), prm.latency_compensation)
                                      : 0;

  // Reference along the path.
  const double mx = 0.5 * (x[0] + x[3]), my = 0.5 * (x[1] + x[4]);
  // --- cusps (reverse manoeuvres) ---------------------------------------------------------------
  // The projection stays inside the current direction segment (at a cusp the path folds back on
  // itself, and the other side is as near). The references stop at the next cusp; only when the
  // reference point is there and both robots stand still does the progress move onto the cusp,
  // and the next segment (the other direction) begins.
  const double seg_begin = progress_ < 0.0 ? 0.0 : path_.previousStop(progress_);
  const double seg_end = path_.nextStop(std::max(0.0, progress_) + 1e-6);
  if (progress_ < 0.0)
    progress_ = path_.project(mx, my, 0.0, seg_end);
  else
    progress_ = path_.project(mx, my, std::max(seg_begin, progress_ - 0.25),
                              std::min(seg_end, progress_ + prm.projection_window));
  if (seg_end < path_.length() && progress_ >= seg_end - kCuspReach &&
      std::max(std::abs(last_command_[0]), std::abs(last_command_[2])) < kCuspStopSpeed)
    progress_ = seg_end;
  if (path_.directionAt(progress_) < 0)
    p.weights.turn_per_speed = -p.weights.turn_per_speed;  // the allowed turn rate grows with |v| (v < 0)
  else
    p.max_reverse_speed = 0.0;  // forward segments: v >= 0 as on a forward-only path
  // -------------------------------------------------------------------------------------------------
  const double beta = std::atan2(x[1] - x[4], x[0] - x[3]);
  double v = std::abs(0.5 * (p.u_prev[0] * std::cos(x[2] - beta) + p.u_prev[2] * std::cos(x[5] - beta)));
  double s = progress_;
  const double s_stop = path_.nextStop(progress_ + 1e-6);
  p.refs.resize(static_cast<std::size_t>(t));
  p.workspace = prm.workspace_enabled && !map_.empty();
  // People in the problem (issue 19): the corridor is bounded where the map was searched, the people's reach
  // is capped to its room and its slack also costs w_l s_k, so that swerving never buys person clearance
  // with wall clearance (people.h, capPeopleToCorridor; nmpc_problem.h).
  const bool with_people = p.workspace && people_used_ > 0;
  if (with_people)
    p.weights.w_workspace_linear = prm.w_workspace_linear;
  if (p.workspace)
    p.halfplanes.resize(static_cast<std::size_t>(t));
  const double c_end = std::max(std::hypot(0.5 * assembly_.robot_length, 0.5 * assembly_.robot_width),
                                0.5 * assembly_.trolley_width) +
                       prm.clearance_margin;
  const double c_mid = 0.5 * assembly_.trolley_width + prm.clearance_margin;
  for (int k = 1; k <= t; ++k)
  {
    const double v_stop = std::sqrt(2.0 * prm.reference_accel * std::max(0.0, s_stop - s));
    v = std::min({ v + prm.reference_accel * dt, referenceSpeedLimit(s, speed_scale), v_stop });
    s = std::min(s + v * dt, s_stop);
    const PathSample q = path_.sample(s);
    const double c = std::cos(q.theta), sn = std::sin(q.theta);
    StageReference& ref = p.refs[k - 1];
    ref.xL = q.x + 0.5 * l_ * c;
    ref.yL = q.y + 0.5 * l_ * sn;
    ref.xF = q.x - 0.5 * l_ * c;
    ref.yF = q.y - 0.5 * l_ * sn;
    if (p.workspace)
    {
      auto& hp = p.halfplanes[k - 1];
      corridorHalfPlanes(map_, ref.xL, ref.yL, q.theta, c_end, prm.corridor_search, &hp[0], with_people);
      corridorHalfPlanes(map_, ref.xF, ref.yF, q.theta, c_end, prm.corridor_search, &hp[2], with_people);
      corridorHalfPlanes(map_, q.x, q.y, q.theta, c_mid, prm.corridor_search, &hp[4], with_people);
    }
  }
  if (with_people)
    capPeopleToCorridor(p);
  return p;
}

std::vector<State> NmpcController::rollout(const State& x, const std::vector<Input>& inputs, std::size_t first) const
{
  std::vector<State> out{ x };
  for (std::size_t k = first; k < inputs.size(); ++k)
    out.push_back(predict(out.back(), inputs[k], params_.dt));
  return out;
}

CycleOutput NmpcController::step(const State& x, const BehaviorRequest& behavior)
{
  CycleOutput out;
  const double scale = std::isfinite(behavior.speed_scale) ? std::clamp(behavior.speed_scale, 0.0, 1.0) : 0.0;
  out.speed_scale = scale;
  if (path_.empty())
  {
    // Never had a path: the last command is zero and so is the stop. Path withdrawn while moving:
    // the same coordinated ramp as every other stop.
    out = stopCycle(StopCause::kNoPath, "no path", nullptr, params_.control_period);
    out.speed_scale = scale;
    return out;
  }
  const bool finite = finiteState(x);
  if (finite)
  {
    const double r = std::hypot(x[0] - x[3], x[1] - x[4]);
    out.e_p = r - l_;
    out.tracking_error = path_.distance(0.5 * (x[0] + x[3]), 0.5 * (x[1] + x[4]));
  }
  else
  {
    out.e_p = std::numeric_limits<double>::quiet_NaN();
    out.tracking_error = std::numeric_limits<double>::quiet_NaN();
  }

  const double clearance = finite ? minPersonClearance(x, bodyDiscs(assembly_, params_.stack_discs), people_)
                                  : std::numeric_limits<double>::infinity();
  std::string stop_reason;
  StopCause cause = StopCause::kNone;
  if (!finite)
  {
    cause = StopCause::kStateNotFinite;
    stop_reason = "state not finite";
  }
  else if (std::abs(out.e_p) > params_.max_stretch)
  {
    cause = StopCause::kStateInconsistent;
    stop_reason = "state inconsistent: |r - l| = " + std::to_string(std::abs(out.e_p)) + " m > max_stretch";
  }
  else if (behavior.hold || !std::isfinite(behavior.speed_scale))
  {
    cause = StopCause::kHold;
    stop_reason = behavior.hold ? "hold requested" : "speed scale not finite";
  }
  else
  {
    const Pose2 goal = path_.goal();
    const double mx = 0.5 * (x[0] + x[3]), my = 0.5 * (x[1] + x[4]);
    if (at_goal_ || (std::hypot(mx - goal.x, my - goal.y) < params_.goal_tolerance &&
                     progress_ >= path_.length() - 2.0 * params_.goal_tolerance))
    {
      at_goal_ = true;
      cause = StopCause::kAtGoal;
      stop_reason = "at goal";
    }
  }
  if (cause != StopCause::kNone)
  {
    if (cause == StopCause::kStateNotFinite || cause == StopCause::kStateInconsistent)
      ++failures_;
    const double e_p = out.e_p, tracking_error = out.tracking_error;
    out = stopCycle(cause, stop_reason, finite ? &x : nullptr, params_.control_period);
    out.speed_scale = scale;
    out.e_p = e_p;
    out.tracking_error = tracking_error;
    out.min_person_clearance = clearance;
    return out;
  }

  // The command computed now acts after the actuation latency: solve from where the assembly will be
  // by then under the command it is executing (NmpcParams::latency_compensation).
  const State x0 = params_.latency_compensation > 0.0 ? predict(x, last_command_, params_.latency_compensation) : x;
  NmpcProblem problem = buildProblem(x0, scale);
  out.progress = progress_;
  out.people = people_used_;
  out.min_person_clearance = clearance;
  const SolveResult res = solver_->solve(problem, params_.control_period / params_.dt);
  out.ipopt_status = res.status;
  out.ipopt_status_text = res.status_text;
  out.iterations = res.iterations;
  out.solve_ms = res.solve_ms;
  out.cpu_ms = res.cpu_ms;
  if (res.success)
  {
    failures_ = 0;
    stopping_ = false;
    plan_inputs_ = res.inputs;
    plan_age_ = 0;
    out.solved = true;
    out.cost = res.cost;
    out.max_slack = res.max_slack;
    out.command = sanitize(guardBearings(x0, res.inputs.front(), params_.bearing_guard, params_.control_period));
    out.plan = res.states;
  }
  else
  {
    ++failures_;
    out.message = "solver failed: " + res.status_text;
    // Next step of the previous plan: the stage that covers the time elapsed since it was computed.
    ++plan_age_;
    const std::size_t stage = static_cast<std::size_t>(
        std::floor(plan_age_ * params_.control_period / params_.dt + 1e-9));
    if (failures_ >= params_.max_consecutive_failures || stopping_ || stage >= plan_inputs_.size())
    {
      beginStop();
      out.command = sanitizeStop(stopStep(params_.control_period));
      out.stopping = true;
      out.stop_cause = StopCause::kSolverFailures;
      out.stop_factor = stop_factor_;
      out.message += failures_ >= params_.max_consecutive_failures
                         ? "; coordinated stop after " + std::to_string(failures_) + " failures"
                         : "; coordinated stop (no plan left)";
      out.plan = rollout(x0, std::vector<Input>(static_cast<std::size_t>(params_.horizon), out.command), 0);
    }
    else
    {
      out.fallback = true;
      out.command = sanitize(guardBearings(x0, plan_inputs_[stage], params_.bearing_guard, params_.control_period));
      out.plan = rollout(x0, plan_inputs_, stage);
    }
  }
  out.consecutive_failures = failures_;
  last_command_ = out.command;
  return out;
}

}  // namespace trolley_nmpc
