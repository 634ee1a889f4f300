/// NmpcNodelet: adapts the core NmpcController to ROS. Parameters (config/nmpc.yaml, private
/// namespace) and dynamic_reconfigure -> NmpcParams; /trolley/state, /trolley/global_path,
/// /trolley/behavior, /map -> controller inputs; a timer at `rate` on ROS time runs one cycle and
/// publishes both robots' cmd_vel, the predicted plans, trolley_msgs/NmpcStatus and diagnostics.

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>
#include <trolley_common/ros_conversions.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/Behavior.h>
#include <trolley_msgs/NmpcStatus.h>
#include <trolley_nmpc/NmpcConfig.h>

#include <boost/thread/recursive_mutex.hpp>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "trolley_common/legacy_param_list.h"
#include "trolley_nmpc/cycle_supervisor.h"
#include "trolley_nmpc/nmpc_controller.h"

namespace trolley_nmpc
{

/// ROS-side settings that are not part of the core.
struct NodeSettings
{
  double rate{ 30.0 };             ///< control rate [Hz]
  std::string frame_id{ "map" };   ///< frame of the state, path and plans
  std::string leader_driver{ "/leader_base_driver" };      ///< namespace of the leader driver's parameters
  std::string follower_driver{ "/follower_base_driver" };  ///< namespace of the follower driver's parameters
};

/// Both clocks now: ROS time (sim time in simulation) and the steady wall clock (staleness.h).
ClockReading clocksNow()
{
  return ClockReading{ ros::Time::now().toSec(), ros::SteadyTime::now().toSec() };
}

class NmpcNodelet : public nodelet::Nodelet
{
public:
  void onInit() override;

private:
  NmpcParams loadParams(ros::NodeHandle& pnh) const;
  DriveLimits loadDriveLimits(const std::string& ns) const;
  void reconfigure(NmpcConfig& config, uint32_t level);
  void stateCallback(const trolley_msgs::AssemblyState::ConstPtr& msg);
  void pathCallback(const nav_msgs::Path::ConstPtr& msg);
  void behaviorCallback(const trolley_msgs::Behavior::ConstPtr& msg);
  void mapCallback(const nav_msgs::OccupancyGrid::ConstPtr& msg);
  void onTimer(const ros::TimerEvent& event);
  /// Commands, plans and status; `stamp`: the state's time, `cycle_time`: when this cycle was due.
  void publish(const CycleOutput& out, const ros::Time& stamp, const ros::Time& cycle_time);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  std::mutex mutex_;
  NodeSettings settings_;
  std::unique_ptr<NmpcController> controller_;
  std::unique_ptr<CycleSupervisor> supervisor_;
  CycleOutput last_;

  ros::Subscriber state_sub_, path_sub_, behavior_sub_, map_sub_;
  ros::Publisher leader_cmd_pub_, follower_cmd_pub_, leader_plan_pub_, follower_plan_pub_, status_pub_;
  ros::Timer timer_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<NmpcConfig>> reconfigure_server_;
};

NmpcParams NmpcNodelet::loadParams(ros::NodeHandle& pnh) const
{
  NmpcParams p;
  p.control_period = 1.0 / settings_.rate;
  trolley::LegacyParamList()
      .add("horizon", p.horizon)
      .add("dt", p.dt)
      .add("v_max_leader", p.v_max_leader)
      .add("v_max_follower", p.v_max_follower)
      .add("max_reverse_speed", p.max_reverse_speed)
      .add("w_max_leader", p.w_max_leader)
      .add("w_max_follower", p.w_max_follower)
      .add("a_max_leader", p.a_max_leader)
      .add("a_max_follower", p.a_max_follower)
      .add("alpha_max_leader", p.alpha_max_leader)
      .add("alpha_max_follower", p.alpha_max_follower)
      .add("p_leader", p.p_leader)
      .add("p_follower", p.p_follower)
      .add("q_leader", p.q_leader)
      .add("q_follower", p.q_follower)
      .add("lambda_r", p.lambda_r)
      .add("lambda_phi", p.lambda_phi)
      .add("r_v", p.r_v)
      .add("r_w", p.r_w)
      .add("w_eps", p.w_eps)
      .add("w_workspace", p.w_workspace)
      .add("w_bearing", p.w_bearing)
      .add("bearing_soft_limit", p.bearing_soft_limit)
      .add("w_turn", p.w_turn)
      .add("turn_rate_static", p.turn_rate_static)
      .add("turn_per_speed", p.turn_per_speed)
      .add("reference_accel", p.reference_accel)
      .add("speed_margin", p.speed_margin)
      .add("max_bearing_rate", p.max_bearing_rate)
      .add("curvature_window", p.curvature_window)
      .add("bearing_guard", p.bearing_guard)
      .add("latency_compensation", p.latency_compensation)
      .add("goal_tolerance", p.goal_tolerance)
      .add("projection_window", p.projection_window)
      .add("workspace_enabled", p.workspace_enabled)
      .add("corridor_search", p.corridor_search)
      .add("clearance_margin", p.clearance_margin)
      .add("max_consecutive_failures", p.max_consecutive_failures)
      .add("max_stretch", p.max_stretch)
      .add("tol", p.tol)
      .add("acceptable_tol", p.acceptable_tol)
      .add("acceptable_iter", p.acceptable_iter)
      .add("acceptable_constr_viol_tol", p.acceptable_constr_viol_tol)
      .add("max_iter", p.max_iter)
      .add("real_time_iterations", p.real_time_iterations)
      .add("real_time_max_violation", p.real_time_max_violation)
      .add("real_time_recovery", p.real_time_recovery)
      .add("max_cpu_time", p.max_cpu_time)
      .add("cold_start_time", p.cold_start_time)
      .add("mu_strategy", p.mu_strategy)
      .add("warm_start", p.warm_start)
      .add("warm_start_mu_init", p.warm_start_mu_init)
      .load(pnh);
  p.leader_driver = loadDriveLimits(settings_.leader_driver);
  p.follower_driver = loadDriveLimits(settings_.follower_driver);
  return p;
}

DriveLimits NmpcNodelet::loadDriveLimits(const std::string& ns) const
{
  DriveLimits d;
  if (ns.empty())
    return d;
  const int found = trolley::LegacyParamList()
                        .add("linear/max_acceleration", d.max_acceleration)
                        .add("linear/max_deceleration", d.max_deceleration)
                        .add("angular/max_acceleration", d.max_angular_acceleration)
                        .add("angular/max_deceleration", d.max_angular_deceleration)
                        .load(ros::NodeHandle(ns));
  if (found == 0)
    NODELET_WARN("trolley_nmpc: no base driver limits under '%s' (driver not launched yet, or direct actuation): "
                 "the coordinated stop is bounded by a_max / alpha_max only",
                 ns.c_str());
  else if (found < 4)
    NODELET_WARN("trolley_nmpc: only %d of the 4 base driver limits under '%s'; the others are taken as unbounded",
                 found, ns.c_str());
  return d;
}

void NmpcNodelet::onInit()
{
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  SupervisorSettings supervision;
  try
  {
    trolley::LegacyParamList()
        .add("rate", settings_.rate)
        .add("frame_id", settings_.frame_id)
        .add("leader_driver", settings_.leader_driver)
        .add("follower_driver", settings_.follower_driver)
        .add("state_timeout", supervision.state_timeout)
        .add("behavior_timeout", supervision.behavior_timeout)
        .add("require_behavior", supervision.require_behavior)
        .add("stale_on_both_clocks", supervision.stale_on_both_clocks)
        .load(pnh);
    if (!(std::isfinite(settings_.rate) && settings_.rate > 0.0))
      throw std::invalid_argument("nmpc parameter 'rate' must be > 0, got " + std::to_string(settings_.rate));
    if (settings_.frame_id.empty())
      throw std::invalid_argument("nmpc parameter 'frame_id' must not be empty");
    supervision.validate();
    controller_ = std::make_unique<NmpcController>(loadParams(pnh), trolley::loadAssembly());
    supervisor_ = std::make_unique<CycleSupervisor>(supervision, *controller_);
  }
  catch (const std::exception& e)
  {
    NODELET_FATAL("trolley_nmpc: invalid configuration, NMPC not started: %s", e.what());
    throw;
  }
  NODELET_INFO("trolley_nmpc: l = %.4f m, T = %d, dt = %.3f s, rate %.1f Hz", controller_->stackLength(),
               controller_->params().horizon, controller_->params().dt, settings_.rate);

  leader_cmd_pub_ = nh.advertise<geometry_msgs::Twist>("leader/cmd_vel", 1);
  follower_cmd_pub_ = nh.advertise<geometry_msgs::Twist>("follower/cmd_vel", 1);
  leader_plan_pub_ = nh.advertise<nav_msgs::Path>("trolley/nmpc/leader_plan", 1);
  follower_plan_pub_ = nh.advertise<nav_msgs::Path>("trolley/nmpc/follower_plan", 1);
  status_pub_ = nh.advertise<trolley_msgs::NmpcStatus>("trolley/nmpc/status", 10);

  updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh);
  updater_->setHardwareID("trolley_nmpc");
  updater_->add("NMPC", this, &NmpcNodelet::diagnose);

  reconfigure_server_ = std::make_unique<dynamic_reconfigure::Server<NmpcConfig>>(reconfigure_mutex_, pnh);
  reconfigure_server_->setCallback(
      [this](NmpcConfig& config, uint32_t level) { reconfigure(config, level); });

  state_sub_ = nh.subscribe("trolley/state", 5, &NmpcNodelet::stateCallback, this);
  path_sub_ = nh.subscribe("trolley/global_path", 1, &NmpcNodelet::pathCallback, this);
  behavior_sub_ = nh.subscribe("trolley/behavior", 5, &NmpcNodelet::behaviorCallback, this);
  map_sub_ = nh.subscribe("map", 1, &NmpcNodelet::mapCallback, this);
  timer_ = nh.createTimer(ros::Duration(1.0 / settings_.rate), &NmpcNodelet::onTimer, this);
}

void NmpcNodelet::reconfigure(NmpcConfig& config, uint32_t /*level*/)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!controller_)
    return;
  NmpcParams p = controller_->params();
  p.v_max_leader = config.v_max_leader;
  p.v_max_follower = config.v_max_follower;
  p.w_max_leader = config.w_max_leader;
  p.w_max_follower = config.w_max_follower;
  p.a_max_leader = config.a_max_leader;
  p.a_max_follower = config.a_max_follower;
  p.alpha_max_leader = config.alpha_max_leader;
  p.alpha_max_follower = config.alpha_max_follower;
  p.p_leader = config.p_leader;
  p.p_follower = config.p_follower;
  p.q_leader = config.q_leader;
  p.q_follower = config.q_follower;
  p.lambda_r = config.lambda_r;
  p.lambda_phi = config.lambda_phi;
  p.r_v = config.r_v;
  p.r_w = config.r_w;
  p.w_eps = config.w_eps;
  p.w_workspace = config.w_workspace;
  p.w_bearing = config.w_bearing;
  p.bearing_soft_limit = config.bearing_soft_limit;
  p.w_turn = config.w_turn;
  p.turn_rate_static = config.turn_rate_static;
  p.turn_per_speed = config.turn_per_speed;
  p.max_bearing_rate = config.max_bearing_rate;
  p.curvature_window = config.curvature_window;
  p.bearing_guard = config.bearing_guard;
  p.real_time_recovery = config.real_time_recovery;
  p.reference_accel = config.reference_accel;
  p.speed_margin = config.speed_margin;
  p.goal_tolerance = config.goal_tolerance;
  p.workspace_enabled = config.workspace_enabled;
  p.clearance_margin = config.clearance_margin;
  p.max_iter = config.max_iter;
  p.max_cpu_time = config.max_cpu_time;
  p.max_consecutive_failures = config.max_consecutive_failures;
  try
  {
    controller_->setParams(p);  // validates first; keeps the old parameters on error
  }
  catch (const std::invalid_argument& e)
  {
    NODELET_ERROR("trolley_nmpc: reconfigure rejected: %s", e.what());
    const NmpcParams& q = controller_->params();
    config.v_max_leader = q.v_max_leader;
    config.v_max_follower = q.v_max_follower;
    config.w_max_leader = q.w_max_leader;
    config.w_max_follower = q.w_max_follower;
    config.a_max_leader = q.a_max_leader;
    config.a_max_follower = q.a_max_follower;
    config.alpha_max_leader = q.alpha_max_leader;
    config.alpha_max_follower = q.alpha_max_follower;
    config.p_leader = q.p_leader;
    config.p_follower = q.p_follower;
    config.q_leader = q.q_leader;
    config.q_follower = q.q_follower;
    config.lambda_r = q.lambda_r;
    config.lambda_phi = q.lambda_phi;
    config.r_v = q.r_v;
    config.r_w = q.r_w;
    config.w_eps = q.w_eps;
    config.w_workspace = q.w_workspace;
    config.w_bearing = q.w_bearing;
    config.bearing_soft_limit = q.bearing_soft_limit;
    config.w_turn = q.w_turn;
    config.turn_rate_static = q.turn_rate_static;
    config.turn_per_speed = q.turn_per_speed;
    config.max_bearing_rate = q.max_bearing_rate;
    config.curvature_window = q.curvature_window;
    config.bearing_guard = q.bearing_guard;
    config.real_time_recovery = q.real_time_recovery;
    config.reference_accel = q.reference_accel;
    config.speed_margin = q.speed_margin;
    config.goal_tolerance = q.goal_tolerance;
    config.workspace_enabled = q.workspace_enabled;
    config.clearance_margin = q.clearance_margin;
    config.max_iter = q.max_iter;
    config.max_cpu_time = q.max_cpu_time;
    config.max_consecutive_failures = q.max_consecutive_failures;
  }
}

void NmpcNodelet::stateCallback(const trolley_msgs::AssemblyState::ConstPtr& msg)
{
  StateInput in;
  in.x = { msg->leader.x, msg->leader.y, msg->leader.theta, msg->follower.x, msg->follower.y, msg->follower.theta };
  in.valid = msg->valid;
  in.status = msg->status;
  in.arrival.at = clocksNow();
  in.arrival.stamp = msg->header.stamp.isZero() ? in.arrival.at.ros : msg->header.stamp.toSec();
  std::lock_guard<std::mutex> lock(mutex_);
  if (supervisor_)
    supervisor_->setState(in);
}

void NmpcNodelet::pathCallback(const nav_msgs::Path::ConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!controller_)
    return;
  if (!msg->poses.empty() && !msg->header.frame_id.empty() && msg->header.frame_id != settings_.frame_id)
  {
    NODELET_ERROR("trolley_nmpc: path in frame '%s' ignored (expected '%s')", msg->header.frame_id.c_str(),
                  settings_.frame_id.c_str());
    return;
  }
  std::vector<Pose2> waypoints;
  waypoints.reserve(msg->poses.size());
  for (const geometry_msgs::PoseStamped& p : msg->poses)
  {
    const geometry_msgs::Quaternion& q = p.pose.orientation;
    const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    const double yaw = norm > 1e-9 && std::isfinite(norm) ? tf2::getYaw(p.pose.orientation) : std::nan("");
    waypoints.push_back({ p.pose.position.x, p.pose.position.y, yaw });
  }
  try
  {
    controller_->setPath(waypoints);
    NODELET_INFO("trolley_nmpc: new path with %zu poses, %.2f m", waypoints.size(), controller_->path().length());
  }
  catch (const std::invalid_argument& e)
  {
    NODELET_ERROR("trolley_nmpc: path rejected (%s); keeping the previous one", e.what());
  }
}

void NmpcNodelet::behaviorCallback(const trolley_msgs::Behavior::ConstPtr& msg)
{
  BehaviorInput in;
  in.request.speed_scale = msg->speed_scale;
  // Deceleration and Waiting both mean "coordinated stop and stay", whatever the hold flag says.
  in.request.hold = msg->hold || msg->mode == trolley_msgs::Behavior::DECELERATION ||
                    msg->mode == trolley_msgs::Behavior::WAITING;
  in.arrival.at = clocksNow();
  in.stamped = !msg->header.stamp.isZero();
  in.arrival.stamp = in.stamped ? msg->header.stamp.toSec() : in.arrival.at.ros;
  std::lock_guard<std::mutex> lock(mutex_);
  if (supervisor_)
    supervisor_->setBehavior(in);
}

void NmpcNodelet::mapCallback(const nav_msgs::OccupancyGrid::ConstPtr& msg)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!controller_)
    return;
  if (msg->info.width == 0 || msg->info.height == 0 || msg->data.size() != msg->info.width * msg->info.height ||
      !(msg->info.resolution > 0.0f))
  {
    NODELET_ERROR("trolley_nmpc: malformed /map (%ux%u, %zu cells) ignored; workspace corridor disabled",
                  msg->info.width, msg->info.height, msg->data.size());
    controller_->setMap(trolley::Grid{});
    return;
  }
  controller_->setMap(trolley::fromMsg(*msg));
}

void NmpcNodelet::onTimer(const ros::TimerEvent& event)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!supervisor_)
    return;
  const SupervisedCycle c = supervisor_->cycle(clocksNow());
  const StopCause cause = c.out.stop_cause;
  if (cause == StopCause::StateUnavailable || cause == StopCause::BehaviorStale)
    NODELET_WARN_THROTTLE(2.0, "trolley_nmpc: %s -> coordinated stop (factor %.2f)", c.out.message.c_str(),
                          c.out.stop_factor);
  else if (!c.out.message.empty() && cause != StopCause::Hold && cause != StopCause::AtGoal)
    NODELET_WARN_THROTTLE(2.0, "trolley_nmpc: %s", c.out.message.c_str());
  publish(c.out, ros::Time(c.state_stamp), event.current_expected);
}

void NmpcNodelet::publish(const CycleOutput& out, const ros::Time& stamp, const ros::Time& cycle_time)
{
  geometry_msgs::Twist leader, follower;
  leader.linear.x = out.command[0];
  leader.angular.z = out.command[1];
  follower.linear.x = out.command[2];
  follower.angular.z = out.command[3];
  leader_cmd_pub_.publish(leader);
  follower_cmd_pub_.publish(follower);

  nav_msgs::Path lp, fp;
  lp.header.stamp = fp.header.stamp = stamp;
  lp.header.frame_id = fp.header.frame_id = settings_.frame_id;
  for (const State& s : out.plan)
  {
    geometry_msgs::PoseStamped ps;
    ps.header = lp.header;
    tf2::Quaternion q;
    ps.pose.position.x = s[0];
    ps.pose.position.y = s[1];
    q.setRPY(0.0, 0.0, s[2]);
    ps.pose.orientation = tf2::toMsg(q);
    lp.poses.push_back(ps);
    ps.pose.position.x = s[3];
    ps.pose.position.y = s[4];
    q.setRPY(0.0, 0.0, s[5]);
    ps.pose.orientation = tf2::toMsg(q);
    fp.poses.push_back(ps);
  }
  leader_plan_pub_.publish(lp);
  follower_plan_pub_.publish(fp);

  trolley_msgs::NmpcStatus st;
  st.header.stamp = stamp;
  st.header.frame_id = settings_.frame_id;
  st.cycle_time = cycle_time;
  st.period = 1.0 / settings_.rate;
  st.solve_ms = out.solve_ms;
  st.iterations = out.iterations;
  st.ipopt_status = out.ipopt_status;
  st.ipopt_status_text = out.ipopt_status_text;
  st.cost = out.cost;
  st.max_slack = out.max_slack;
  st.fallback = out.fallback;
  st.consecutive_failures = static_cast<uint32_t>(std::max(0, out.consecutive_failures));
  st.stopping = out.stopping;
  st.tracking_error = std::isfinite(out.tracking_error) ? out.tracking_error : -1.0;
  st.e_p = std::isfinite(out.e_p) ? out.e_p : 0.0;
  st.speed_scale = out.speed_scale;
  st.message = out.message;
  status_pub_.publish(st);
  last_ = out;
  last_.plan.clear();
  updater_->update();
}

void NmpcNodelet::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  // Called from updater_->update() inside publish(), i.e. with mutex_ held.
  const CycleOutput& o = last_;
  if (!controller_)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "not configured");
  else if (o.consecutive_failures >= controller_->params().max_consecutive_failures)
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, o.message);
  else if (o.fallback || (!o.message.empty() && o.stop_cause != StopCause::AtGoal && o.stop_cause != StopCause::Hold))
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, o.message);
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, o.at_goal ? "at goal" : (o.stopping ? "holding" : "tracking"));
  stat.add("solve_ms", o.solve_ms);
  stat.add("iterations", o.iterations);
  stat.add("ipopt_status", o.ipopt_status_text);
  stat.add("cost", o.cost);
  stat.add("max_slack", o.max_slack);
  stat.add("fallback", o.fallback);
  stat.add("consecutive_failures", o.consecutive_failures);
  stat.add("tracking_error", o.tracking_error);
  stat.add("e_p", o.e_p);
  stat.add("speed_scale", o.speed_scale);
  stat.add("stop_cause", stopCauseName(o.stop_cause));
  stat.add("stop_factor", o.stop_factor);
}

}  // namespace trolley_nmpc

PLUGINLIB_EXPORT_CLASS(trolley_nmpc::NmpcNodelet, nodelet::Nodelet)
