// PlannerNodelet: adapts the Hybrid A* core (PlannerCore) to ROS. It only converts messages,
// parameters and time; the algorithm is in the core library.
//
// Subscribes  map (nav_msgs/OccupancyGrid, latched), trolley/state (trolley_msgs/AssemblyState:
//             start = reference pose; speeds for "stopped"), trolley/goal (geometry_msgs/PoseStamped,
//             forwarded to the action server through an internal action client).
// Action      trolley/transport (trolley_msgs/TransportAction).
// Publishes   trolley/global_path (nav_msgs/Path, latched; empty = stop), /diagnostics.

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/simple_action_server.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/utils.h>

#include "trolley_common/ros_conversions.h"
#include "trolley_hybrid_astar/planner_core.h"
#include "trolley_msgs/AssemblyState.h"
#include "trolley_msgs/TransportAction.h"

namespace trolley_hybrid_astar
{

namespace
{
using Result = trolley_msgs::TransportResult;

/// Node-level parameters (the planner's own are in PlannerParams).
struct NodeParams
{
  double position_tolerance{ 0.3 };  ///< default goal tolerance of the reference point [m]
  double stop_speed{ 0.02 };         ///< both |v| below this = stopped [m/s]
  double state_timeout{ 0.5 };       ///< /trolley/state older than this is stale [s]
  double monitor_rate{ 5.0 };        ///< feedback, goal and blocked-path checks [Hz]
  std::string frame_id{ "map" };     ///< planning frame

  void validate() const
  {
    if (!(position_tolerance > 0.0) || !(stop_speed > 0.0) || !(state_timeout > 0.0) || !(monitor_rate > 0.0))
      throw std::invalid_argument(
          "planner parameters 'position_tolerance', 'stop_speed', 'state_timeout' and 'monitor_rate' must be > 0");
    if (frame_id.empty())
      throw std::invalid_argument("planner parameter 'frame_id' must not be empty");
  }
};

PlannerParams loadPlannerParams(const ros::NodeHandle& pnh)
{
  PlannerParams p;
  double max_steer_deg = p.max_steer * 180.0 / M_PI;
  pnh.param("xy_resolution", p.xy_resolution, p.xy_resolution);
  pnh.param("heading_bins", p.heading_bins, p.heading_bins);
  pnh.param("max_steer_deg", max_steer_deg, max_steer_deg);
  p.max_steer = max_steer_deg * M_PI / 180.0;
  pnh.param("steer_samples", p.steer_samples, p.steer_samples);
  pnh.param("allow_reverse", p.allow_reverse, p.allow_reverse);
  pnh.param("steer_penalty", p.steer_penalty, p.steer_penalty);
  pnh.param("steer_change_penalty", p.steer_change_penalty, p.steer_change_penalty);
  pnh.param("crab_penalty", p.crab_penalty, p.crab_penalty);
  pnh.param("reverse_penalty", p.reverse_penalty, p.reverse_penalty);
  pnh.param("heuristic_weight", p.heuristic_weight, p.heuristic_weight);
  pnh.param("analytic_max_length", p.analytic_max_length, p.analytic_max_length);
  pnh.param("collision_step", p.collision_step, p.collision_step);
  pnh.param("waypoint_spacing", p.waypoint_spacing, p.waypoint_spacing);
  pnh.param("smooth", p.smooth, p.smooth);
  pnh.param("smoothing_radius_factor", p.smoothing_radius_factor, p.smoothing_radius_factor);
  pnh.param("smoothing_max_length", p.smoothing_max_length, p.smoothing_max_length);
  pnh.param("curvature_blend", p.curvature_blend, p.curvature_blend);
  pnh.param("max_expansions", p.max_expansions, p.max_expansions);
  pnh.param("time_budget", p.time_budget, p.time_budget);
  pnh.param("occupied_threshold", p.occupied_threshold, p.occupied_threshold);
  pnh.param("unknown_is_occupied", p.unknown_is_occupied, p.unknown_is_occupied);
  p.validate();
  return p;
}

NodeParams loadNodeParams(const ros::NodeHandle& pnh)
{
  NodeParams n;
  pnh.param("position_tolerance", n.position_tolerance, n.position_tolerance);
  pnh.param("stop_speed", n.stop_speed, n.stop_speed);
  pnh.param("state_timeout", n.state_timeout, n.state_timeout);
  pnh.param("monitor_rate", n.monitor_rate, n.monitor_rate);
  pnh.param("frame_id", n.frame_id, n.frame_id);
  n.validate();
  return n;
}

uint8_t toResultCode(PlanCode c)
{
  switch (c)
  {
    case PlanCode::SUCCEEDED:
      return Result::SUCCEEDED;
    case PlanCode::GOAL_IN_COLLISION:
      return Result::GOAL_IN_COLLISION;
    case PlanCode::GOAL_OUTSIDE_MAP:
      return Result::GOAL_OUTSIDE_MAP;
    case PlanCode::START_IN_COLLISION:
      return Result::START_IN_COLLISION;
    case PlanCode::NO_PATH:
      return Result::NO_PATH;
    case PlanCode::TIMEOUT:
      return Result::TIMEOUT;
    case PlanCode::NO_MAP:
      return Result::NO_MAP;
    case PlanCode::INVALID_INPUT:
      return Result::INVALID_GOAL;
  }
  return Result::NO_PATH;
}

nav_msgs::Path toPathMsg(const std::vector<Pose2>& path, const std::string& frame, const ros::Time& stamp)
{
  nav_msgs::Path msg;
  msg.header.frame_id = frame;
  msg.header.stamp = stamp;
  msg.poses.reserve(path.size());
  for (const auto& p : path)
  {
    geometry_msgs::PoseStamped ps;
    ps.header = msg.header;
    ps.pose.position.x = p.x;
    ps.pose.position.y = p.y;
    tf2::Quaternion q;
    q.setRPY(0.0, 0.0, p.theta);
    ps.pose.orientation.x = q.x();
    ps.pose.orientation.y = q.y();
    ps.pose.orientation.z = q.z();
    ps.pose.orientation.w = q.w();
    msg.poses.push_back(ps);
  }
  return msg;
}
}  // namespace

class PlannerNodelet : public nodelet::Nodelet
{
public:
  ~PlannerNodelet() override
  {
    if (server_)
      server_->shutdown();
  }

private:
  using Server = actionlib::SimpleActionServer<trolley_msgs::TransportAction>;
  using Client = actionlib::SimpleActionClient<trolley_msgs::TransportAction>;

  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try
    {
      node_ = loadNodeParams(pnh);
      core_ = std::make_unique<PlannerCore>(trolley::loadAssembly(), loadPlannerParams(pnh));
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("trolley planner: invalid configuration, not starting: %s", e.what());
      return;
    }
    // Callbacks may run as soon as a subscription exists: create everything they use first.
    std::lock_guard<std::mutex> lock(mutex_);
    path_pub_ = nh.advertise<nav_msgs::Path>("trolley/global_path", 1, true);
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    updater_->setHardwareID("trolley_hybrid_astar");
    updater_->add("global planner", this, &PlannerNodelet::diagnose);
    server_ = std::make_unique<Server>(nh, "trolley/transport", false);
    server_->registerGoalCallback([this] { goalCallback(); });
    server_->registerPreemptCallback([this] { preemptCallback(); });
    server_->start();
    map_sub_ = nh.subscribe("map", 1, &PlannerNodelet::mapCallback, this);
    state_sub_ = nh.subscribe("trolley/state", 10, &PlannerNodelet::stateCallback, this);
    goal_sub_ = nh.subscribe("trolley/goal", 1, &PlannerNodelet::goalTopicCallback, this);
    timer_ = nh.createTimer(ros::Duration(1.0 / node_.monitor_rate), &PlannerNodelet::monitor, this);
    NODELET_INFO("trolley planner: N = %d trolleys, l = %.3f m, max steer %.1f deg, min turning radius %.2f m",
                 core_->assembly().trolley_count, core_->assembly().stackLength(),
                 core_->params().max_steer * 180.0 / M_PI, core_->kinematics().minTurningRadius());
  }

  // ---- inputs -------------------------------------------------------------------------------
  void mapCallback(const nav_msgs::OccupancyGrid::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      if (!msg->header.frame_id.empty() && msg->header.frame_id != node_.frame_id)
        throw std::invalid_argument("map frame '" + msg->header.frame_id + "' is not '" + node_.frame_id + "'");
      core_->setMap(trolley::fromMsg(*msg));
    }
    catch (const std::exception& e)
    {
      NODELET_ERROR("trolley planner: rejected /map (%s); keeping the previous map", e.what());
      return;
    }
    NODELET_INFO("trolley planner: map %u x %u cells at %.3f m", msg->info.width, msg->info.height,
                 msg->info.resolution);
    if (server_->isActive())
      map_changed_ = true;
  }

  void stateCallback(const trolley_msgs::AssemblyState::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto& r = msg->reference;
    if (!std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.theta) || !std::isfinite(msg->v_leader) ||
        !std::isfinite(msg->v_follower))
    {
      NODELET_WARN_THROTTLE(5.0, "trolley planner: ignoring /trolley/state with non-finite values");
      return;
    }
    state_ = *msg;
    state_received_ = ros::Time::now();
    have_state_ = true;
  }

  void goalTopicCallback(const geometry_msgs::PoseStamped::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    trolley_msgs::TransportGoal goal;
    goal.goal = *msg;
    pending_topic_goal_ = std::make_unique<trolley_msgs::TransportGoal>(goal);
    forwardPendingGoal();
  }

  /// Sends a goal from trolley/goal through the internal action client once it is connected.
  /// The client is created in the (ROS-time) monitor timer: an action client blocks until ROS
  /// time is valid, which must not happen inside onInit() (sim time: /clock may not run yet).
  void forwardPendingGoal()
  {
    if (!pending_topic_goal_ || !client_ || !client_->isServerConnected())
    {
      if (pending_topic_goal_)
        NODELET_INFO_THROTTLE(2.0, "trolley planner: goal from trolley/goal waits for the internal action client");
      return;
    }
    NODELET_INFO("trolley planner: goal from trolley/goal forwarded to trolley/transport");
    client_->sendGoal(*pending_topic_goal_);
    pending_topic_goal_.reset();
  }

  // ---- action ---------------------------------------------------------------------------------
  void goalCallback()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto goal = server_->acceptNewGoal();
    goal_start_ = ros::Time::now();
    active_path_.clear();
    progress_ = 0;
    map_changed_ = false;
    const auto& p = goal->goal.pose;
    const double qn = std::sqrt(p.orientation.x * p.orientation.x + p.orientation.y * p.orientation.y +
                                p.orientation.z * p.orientation.z + p.orientation.w * p.orientation.w);
    if (!std::isfinite(p.position.x) || !std::isfinite(p.position.y) || !std::isfinite(qn) || qn < 1e-6)
      return abort(Result::INVALID_GOAL, "goal pose is not finite or its quaternion is zero");
    std::string frame = goal->goal.header.frame_id;
    if (!frame.empty() && frame.front() == '/')
      frame.erase(0, 1);  // tf2 frame ids carry no leading slash; accept the old style
    if (!frame.empty() && frame != node_.frame_id)
      return abort(Result::INVALID_GOAL,
                   "goal frame '" + goal->goal.header.frame_id + "' is not the planning frame '" + node_.frame_id + "'");
    if (!std::isfinite(goal->position_tolerance) || goal->position_tolerance < 0.0)
      return abort(Result::INVALID_GOAL, "position_tolerance must be >= 0");
    tf2::Quaternion q(p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w);
    goal_ = { p.position.x, p.position.y, tf2::getYaw(q.normalized()) };
    tolerance_ = goal->position_tolerance > 0.0 ? goal->position_tolerance : node_.position_tolerance;
    plan("new goal", true);
  }

  void preemptCallback()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Result r;
    r.result_code = Result::PREEMPTED;
    r.message = "preempted";
    r.path_length = core_ ? pathLength(active_path_) : 0.0;
    r.elapsed = (ros::Time::now() - goal_start_).toSec();
    active_path_.clear();
    publishPath();
    NODELET_INFO("trolley planner: goal preempted");
    server_->setPreempted(r, r.message);
  }

  /// Plans from the current state to goal_ and publishes the path. On failure aborts the goal
  /// with the planner's code, except that a failed replan (`first` false) that found no path or
  /// ran out of time aborts with BLOCKED.
  void plan(const char* why, bool first)
  {
    if (!core_->hasMap())
      return abort(Result::NO_MAP, "no map received on /map");
    if (!stateFresh())
      return abort(Result::NO_STATE, have_state_ ? "/trolley/state is stale or not valid: " + state_.status
                                                 : "no /trolley/state received");
    const Pose2 start{ state_.reference.x, state_.reference.y, state_.reference.theta };
    const PlanResult r = core_->plan(start, goal_);
    last_plan_ms_ = r.plan_ms;
    last_message_ = r.message;
    if (r.code != PlanCode::SUCCEEDED)
    {
      const uint8_t code = (!first && (r.code == PlanCode::NO_PATH || r.code == PlanCode::TIMEOUT)) ?
                               static_cast<uint8_t>(Result::BLOCKED) :
                               toResultCode(r.code);
      return abort(code, std::string(why) + ": " + toString(r.code) + ": " + r.message);
    }
    active_path_ = r.path;
    progress_ = 0;
    cumulative_.assign(active_path_.size(), 0.0);
    for (std::size_t k = 1; k < active_path_.size(); ++k)
      cumulative_[k] = cumulative_[k - 1] + std::hypot(active_path_[k].x - active_path_[k - 1].x,
                                                       active_path_[k].y - active_path_[k - 1].y);
    publishPath();
    NODELET_INFO("trolley planner: %s: %s (%.1f ms)", why, r.message.c_str(), r.plan_ms);
    trolley_msgs::TransportFeedback fb;
    fb.phase = trolley_msgs::TransportFeedback::EXECUTING;
    fb.distance_remaining = r.length_m;
    server_->publishFeedback(fb);
  }

  void abort(uint8_t code, const std::string& message)
  {
    Result r;
    r.result_code = code;
    r.message = message;
    r.path_length = pathLength(active_path_);
    r.elapsed = (ros::Time::now() - goal_start_).toSec();
    active_path_.clear();
    publishPath();
    last_message_ = message;
    NODELET_ERROR("trolley planner: goal aborted (code %u): %s", code, message.c_str());
    if (server_->isActive())
      server_->setAborted(r, message);
  }

  bool stateFresh() const
  {
    return have_state_ && state_.valid && (ros::Time::now() - state_received_).toSec() <= node_.state_timeout;
  }

  void publishPath()
  {
    path_pub_.publish(toPathMsg(active_path_, node_.frame_id, ros::Time::now()));
  }

  // ---- monitor ------------------------------------------------------------------------------
  void monitor(const ros::TimerEvent&)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    updater_->update();
    if (!client_)
      client_ = std::make_unique<Client>(getNodeHandle(), "trolley/transport", false);
    forwardPendingGoal();
    if (!server_->isActive() || active_path_.empty())
      return;
    if (!stateFresh())
    {
      NODELET_WARN_THROTTLE(5.0, "trolley planner: /trolley/state stale; cannot monitor progress");
      return;
    }
    const Pose2 ref{ state_.reference.x, state_.reference.y, state_.reference.theta };
    // Progress: nearest waypoint in a window ahead of the last one (paths may pass a place twice).
    const std::size_t window = 40;
    double best = std::numeric_limits<double>::infinity();
    std::size_t best_k = progress_;
    for (std::size_t k = progress_; k < active_path_.size() && k < progress_ + window; ++k)
    {
      const double d = std::hypot(active_path_[k].x - ref.x, active_path_[k].y - ref.y);
      if (d < best)
      {
        best = d;
        best_k = k;
      }
    }
    progress_ = best_k;
    trolley_msgs::TransportFeedback fb;
    fb.phase = trolley_msgs::TransportFeedback::EXECUTING;
    fb.distance_remaining = cumulative_.back() - cumulative_[progress_] + best;
    server_->publishFeedback(fb);

    const double to_goal = std::hypot(goal_.x - ref.x, goal_.y - ref.y);
    if (to_goal <= tolerance_ && std::fabs(state_.v_leader) < node_.stop_speed &&
        std::fabs(state_.v_follower) < node_.stop_speed)
    {
      Result r;
      r.result_code = Result::SUCCEEDED;
      r.message = "reached the goal within " + std::to_string(to_goal) + " m";
      r.path_length = cumulative_.back();
      r.elapsed = (ros::Time::now() - goal_start_).toSec();
      NODELET_INFO("trolley planner: %s", r.message.c_str());
      server_->setSucceeded(r, r.message);
      return;
    }
    if (map_changed_)
    {
      map_changed_ = false;
      return plan("replanning after a map change", false);
    }
    const int blocked = core_->firstBlocked(active_path_, progress_);
    if (blocked >= 0)
    {
      NODELET_WARN("trolley planner: path blocked at waypoint %d (%.2f, %.2f); replanning", blocked,
                   active_path_[blocked].x, active_path_[blocked].y);
      plan("replanning around a blocked path", false);
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
  {
    if (!core_->hasMap())
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no map");
    else if (!stateFresh())
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no fresh /trolley/state");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, server_->isActive() ? "executing" : "idle");
    stat.add("last planning time [ms]", last_plan_ms_);
    stat.add("last message", last_message_);
    stat.add("active path waypoints", active_path_.size());
  }

  std::mutex mutex_;
  NodeParams node_;
  std::unique_ptr<PlannerCore> core_;
  ros::Publisher path_pub_;
  ros::Subscriber map_sub_, state_sub_, goal_sub_;
  ros::Timer timer_;
  std::unique_ptr<Server> server_;
  std::unique_ptr<Client> client_;
  std::unique_ptr<trolley_msgs::TransportGoal> pending_topic_goal_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;

  trolley_msgs::AssemblyState state_;
  ros::Time state_received_;
  bool have_state_{ false };
  Pose2 goal_;
  double tolerance_{ 0.3 };
  ros::Time goal_start_;
  std::vector<Pose2> active_path_;
  std::vector<double> cumulative_;
  std::size_t progress_{ 0 };
  bool map_changed_{ false };
  double last_plan_ms_{ 0.0 };
  std::string last_message_;
};

}  // namespace trolley_hybrid_astar

PLUGINLIB_EXPORT_CLASS(trolley_hybrid_astar::PlannerNodelet, nodelet::Nodelet)
