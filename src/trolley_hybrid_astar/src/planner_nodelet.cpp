// PlannerNodelet: adapts the Hybrid A* core (PlannerCore) to ROS. It only converts messages,
// parameters and time; the algorithm is in the core library.
//
// Subscribes  map (nav_msgs/OccupancyGrid, latched), trolley/state (trolley_msgs/AssemblyState:
//             start = reference pose; speeds for "stopped"), trolley/goal (geometry_msgs/PoseStamped,
//             forwarded to the action server through an internal action client), /trolley/obstacles
//             (trolley_msgs/ObstacleArray: CLASS_STATIC objects enter the local layer, issue 19;
//             blocked path -> replan, or stop before it and wait, BLOCKED after the patience:
//             ReplanSupervisor, replan_supervisor.h).
// Action      trolley/transport (trolley_msgs/TransportAction), an actionlib::ActionServer with
//             explicit goal handles: a new goal is validated (validateGoal) BEFORE it is accepted;
//             an invalid one is REJECTED with its code and the active transport goes on untouched;
//             a valid one preempts the active goal and is planned.
// Publishes   trolley/global_path (nav_msgs/Path, latched; empty = stop), /diagnostics.

#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/action_server.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <tf2/LinearMath/Quaternion.h>

#include "trolley_common/ros_conversions.h"
#include "trolley_common/ros_param_table.h"
#include "trolley_hybrid_astar/param_table.h"
#include "trolley_hybrid_astar/planner_core.h"
#include "trolley_hybrid_astar/replan_supervisor.h"
#include "trolley_hybrid_astar/transport_goal.h"
#include "trolley_hybrid_astar/state_outage.h"
#include "trolley_hybrid_astar/transport_monitor.h"
#include "trolley_msgs/AssemblyState.h"
#include "trolley_msgs/ObstacleArray.h"
#include "trolley_msgs/TransportAction.h"

#include "ros_planner.h"

namespace trolley_hybrid_astar
{

class PlannerNodelet : public nodelet::Nodelet
{
public:
  ~PlannerNodelet() override
  {
    // Stop every callback source before the members they use go away.
    timer_.stop();
    map_sub_.shutdown();
    state_sub_.shutdown();
    goal_sub_.shutdown();
    obstacles_sub_.shutdown();
    client_.reset();
    server_.reset();
  }

private:
  using Server = actionlib::ActionServer<trolley_msgs::TransportAction>;
  using GoalHandle = Server::GoalHandle;
  using Client = actionlib::SimpleActionClient<trolley_msgs::TransportAction>;

  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    try
    {
      config_ = loadConfig(pnh);
      core_ = std::make_unique<PlannerCore>(trolley::loadAssembly(), config_.planner);
      const ros::NodeHandle rnh(pnh, "replanning");
      const ReplanParams replan = trolley::loadParams(rnh, replanParamTable());
      replan.validate();
      replan_ = std::make_unique<ReplanSupervisor>(*core_, monitor_, replan);
      outage_ = StateOutage(config_.server.link_patience);
    }
    catch (const std::exception& e)
    {
      // The nodelet loader catches this: load_nodelet fails and the spawner exits non-zero.
      NODELET_FATAL("trolley planner: invalid configuration, not starting: %s", e.what());
      throw std::runtime_error(std::string("trolley planner: invalid configuration: ") + e.what());
    }
    // Callbacks may run as soon as a subscription exists: create everything they use first.
    std::lock_guard<std::mutex> lock(mutex_);
    path_pub_ = nh.advertise<nav_msgs::Path>("trolley/global_path", 1, true);
    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
    updater_->setHardwareID("trolley_hybrid_astar");
    updater_->add("global planner", this, &PlannerNodelet::diagnose);
    server_ = std::make_unique<Server>(
        nh, "trolley/transport", [this](GoalHandle gh) { goalCallback(gh); },
        [this](GoalHandle gh) { cancelCallback(gh); }, false);
    server_->start();
    map_sub_ = nh.subscribe("map", 1, &PlannerNodelet::mapCallback, this);
    state_sub_ = nh.subscribe("trolley/state", 10, &PlannerNodelet::stateCallback, this);
    goal_sub_ = nh.subscribe("trolley/goal", 1, &PlannerNodelet::goalTopicCallback, this);
    if (replan_->params().enabled)
      obstacles_sub_ = nh.subscribe("/trolley/obstacles", 5, &PlannerNodelet::obstaclesCallback, this);
    timer_ = nh.createTimer(ros::Duration(1.0 / config_.server.monitor_rate), &PlannerNodelet::monitor, this);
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
      if (!msg->header.frame_id.empty() && msg->header.frame_id != config_.server.frame_id)
        throw std::invalid_argument("map frame '" + msg->header.frame_id + "' is not '" + config_.server.frame_id +
                                    "'");
      replan_->setStaticMap(trolley::fromMsg(*msg));  // the planner's map: /map + the local layer
    }
    catch (const std::exception& e)
    {
      map_error_ = e.what();
      NODELET_ERROR("trolley planner: rejected /map (%s); %s", e.what(),
                    core_->hasMap() ? "keeping the previous map" : "no map to plan on");
      return;
    }
    map_error_.clear();
    NODELET_INFO("trolley planner: map %u x %u cells at %.3f m", msg->info.width, msg->info.height,
                 msg->info.resolution);
    if (active_)
      monitor_.mapChanged();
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

  /// CLASS_STATIC objects enter (or refresh) the local layer; the monitor applies it.
  void obstaclesCallback(const trolley_msgs::ObstacleArray::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!msg->header.frame_id.empty() && msg->header.frame_id != config_.server.frame_id)
    {
      NODELET_WARN_THROTTLE(5.0, "trolley planner: /trolley/obstacles in frame '%s', not '%s'; ignored",
                            msg->header.frame_id.c_str(), config_.server.frame_id.c_str());
      return;
    }
    std::vector<ObservedObstacle> obs;
    obs.reserve(msg->obstacles.size());
    for (const trolley_msgs::Obstacle& o : msg->obstacles)
      obs.push_back(
          { o.id, o.classification == trolley_msgs::Obstacle::CLASS_STATIC, o.position.x, o.position.y, o.radius });
    replan_->observe(obs, (msg->header.stamp.isZero() ? ros::Time::now() : msg->header.stamp).toSec());
  }

  void goalTopicCallback(const geometry_msgs::PoseStamped::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    trolley_msgs::TransportGoal goal;
    goal.goal = *msg;
    pending_topic_goal_ = std::make_unique<trolley_msgs::TransportGoal>(goal);
    forwardPendingGoal();
  }

  /// Sends a goal from trolley/goal through the internal action client once it is connected; the
  /// server validates it like any other goal (an invalid one is rejected, the active one goes on).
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
  /// A new goal: validated first; rejected (the active goal untouched) or accepted, preempting
  /// the active goal, and planned.
  void goalCallback(GoalHandle gh)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const GoalVerdict v = validateGoal(*core_, toRequest(*gh.getGoal()), config_.server);
    if (!v.accepted())
    {
      Result r;
      r.result_code = toResultCode(v.code);
      r.message = std::string("goal rejected: ") + toString(v.code) + ": " + v.message;
      if (v.code == PlanCode::NO_MAP && !map_error_.empty())
        r.message += " (the last /map was rejected: " + map_error_ + ")";
      last_message_ = r.message;
      NODELET_ERROR("trolley planner: %s (code %u)%s", r.message.c_str(), r.result_code,
                    active_ ? "; the active transport goes on" : "");
      gh.setRejected(r, r.message);
      return;
    }
    if (active_)
    {
      NODELET_INFO("trolley planner: active goal preempted by a new goal");
      current_.setCanceled(endResult(Result::PREEMPTED, "preempted by a new goal"), "preempted by a new goal");
      active_ = false;  // its path stays published until the new goal's plan replaces or clears it
    }
    gh.setAccepted("goal accepted");
    current_ = gh;
    active_ = true;
    goal_start_ = ros::Time::now();
    replan_->reset();
    outage_.reset();
    status_.clear();
    monitor_.start(v.goal, v.tolerance);
    plan("new goal", true);
  }

  void cancelCallback(GoalHandle gh)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!active_ || !(gh == current_))
      return;  // not ours to end: already terminal (every goal is accepted or rejected at once)
    const Result r = endResult(Result::PREEMPTED, "preempted");
    active_ = false;
    replan_->reset();
    monitor_.clearPath();
    publishPath();
    NODELET_INFO("trolley planner: goal preempted");
    current_.setCanceled(r, r.message);
  }

  /// Result of the active goal, path length and elapsed time filled in.
  Result endResult(uint8_t code, const std::string& message) const
  {
    Result r;
    r.result_code = code;
    r.message = message;
    r.path_length = pathLength(monitor_.path());
    r.elapsed = (ros::Time::now() - goal_start_).toSec();
    return r;
  }

  /// Plans from the current state to the monitor's goal and publishes the path. On failure aborts the goal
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
    const PlanResult r = core_->plan(start, monitor_.goal());
    last_plan_ms_ = r.plan_ms;
    last_message_ = r.message;
    if (r.code != PlanCode::SUCCEEDED)
    {
      uint8_t code = toResultCode(r.code);
      if (!first && (r.code == PlanCode::NO_PATH || r.code == PlanCode::TIMEOUT))
        code = Result::BLOCKED;
      else if (r.code == PlanCode::INVALID_INPUT && r.input == PlanInput::START)
        code = Result::NO_STATE;  // the start (the state estimate) is not a state of the planning space
      return abort(code, std::string(why) + ": " + toString(r.code) + ": " + r.message);
    }
    monitor_.setPath(r.path);
    replan_->resolved();
    publishPath();
    NODELET_INFO("trolley planner: %s: %s (%.1f ms)", why, r.message.c_str(), r.plan_ms);
    publishFeedback(trolley_msgs::TransportFeedback::EXECUTING, r.length_m);
  }

  void publishFeedback(uint8_t phase, double distance_remaining)
  {
    trolley_msgs::TransportFeedback fb;
    fb.phase = phase;
    fb.distance_remaining = distance_remaining;
    fb.replans = replan_->replans();
    fb.status = status_;
    current_.publishFeedback(fb);
  }

  /// A ReplanSupervisor verdict: publish the new (or truncated) path, say so, or end with BLOCKED.
  void apply(const ReplanSupervisor::Result& r)
  {
    using Outcome = ReplanSupervisor::Outcome;
    if (!r.status.empty())
      status_ = r.status;
    if (r.plan.plan_ms > 0.0)
      last_plan_ms_ = r.plan.plan_ms;
    switch (r.outcome)
    {
      case Outcome::kBlocked:
        return abort(Result::BLOCKED, r.status);
      case Outcome::kReplanned:
      case Outcome::kWaiting:
      {
        publishPath();
        last_message_ = r.status;
        if (r.outcome == Outcome::kReplanned)
          NODELET_WARN("trolley planner: %s (replan %u)", r.status.c_str(), replan_->replans());
        else
          NODELET_WARN("trolley planner: %s", r.status.c_str());
        publishFeedback(r.outcome == Outcome::kReplanned ? trolley_msgs::TransportFeedback::EXECUTING
                                                         : trolley_msgs::TransportFeedback::BLOCKED_WAITING,
                        monitor_.pathLength());
        return;
      }
      case Outcome::kNone:
        if (!r.status.empty())
          NODELET_INFO_THROTTLE(5.0, "trolley planner: %s", r.status.c_str());
        return;
    }
  }

  /// Ends the active goal with `code` (ABORTED) and clears the path.
  void abort(uint8_t code, const std::string& message)
  {
    const Result r = endResult(code, message);
    monitor_.clearPath();
    publishPath();
    last_message_ = message;
    NODELET_ERROR("trolley planner: goal aborted (code %u): %s", code, message.c_str());
    if (active_)
      current_.setAborted(r, message);
    active_ = false;
    replan_->reset();  // no longer waiting for a way around
  }

  bool stateFresh() const
  {
    return have_state_ && state_.valid && (ros::Time::now() - state_received_).toSec() <= config_.server.state_timeout;
  }

  void publishPath() { path_pub_.publish(toPathMsg(monitor_.path(), config_.server.frame_id, ros::Time::now())); }

  // ---- monitor ------------------------------------------------------------------------------
  void monitor(const ros::TimerEvent&)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    updater_->update();
    if (!client_)
      client_ = std::make_unique<Client>(getNodeHandle(), "trolley/transport", false);
    forwardPendingGoal();
    const ros::Time now = ros::Time::now();
    if (replan_->sync(now.toSec()))
      NODELET_INFO("trolley planner: local layer now %zu static objects", replan_->layer().obstacles().size());
    if (!active_ || (monitor_.path().empty() && !replan_->waiting()))
      return;
    // The robots' link down (or the follower rebooting): the NMPC and the follower's watchdog have
    // stopped both robots; waited for up to link_patience, then the transport ends (state_outage.h).
    const bool fresh = stateFresh();
    if (outage_.update(now.toSec(), fresh, have_state_ && !state_.valid ? state_.status : std::string()))
      return abort(Result::NO_STATE, outage_.message(now.toSec()));
    if (!fresh)
    {
      NODELET_WARN_THROTTLE(5.0,
                            "trolley planner: /trolley/state stale or invalid for %.1f s (%s); cannot monitor "
                            "progress (patience %.1f s)",
                            outage_.duration(now.toSec()), state_.status.c_str(), outage_.patience());
      return;
    }
    const Pose2 ref{ state_.reference.x, state_.reference.y, state_.reference.theta };
    const double vl = state_.v_leader, vf = state_.v_follower, stop = config_.server.stop_speed;
    const TransportMonitor::Check c = monitor_.check(
        ref, vl, vf, stop,
        [this](const std::vector<Pose2>& path, std::size_t from) { return core_->firstBlocked(path, from); });
    if (replan_->waiting() && c.verdict != TransportMonitor::Verdict::kReplanBlocked &&
        c.verdict != TransportMonitor::Verdict::kReached)
    {
      apply(replan_->whileWaiting(ref, vl, vf, stop, now.toSec()));
      if (active_ && replan_->waiting())
        publishFeedback(trolley_msgs::TransportFeedback::BLOCKED_WAITING, c.distance_remaining);
      return;
    }
    publishFeedback(trolley_msgs::TransportFeedback::EXECUTING, c.distance_remaining);
    switch (c.verdict)
    {
      case TransportMonitor::Verdict::kReached:
      {
        Result r = endResult(Result::SUCCEEDED, "reached the goal within " + std::to_string(c.to_goal) + " m");
        r.path_length = monitor_.pathLength();
        NODELET_INFO("trolley planner: %s", r.message.c_str());
        active_ = false;
        current_.setSucceeded(r, r.message);
        return;
      }
      case TransportMonitor::Verdict::kReplanMapped:
        return plan("replanning after a map change", false);
      case TransportMonitor::Verdict::kReplanBlocked:
        NODELET_WARN("trolley planner: path blocked at waypoint %d (%.2f, %.2f); replanning", c.blocked,
                     monitor_.path()[c.blocked].x, monitor_.path()[c.blocked].y);
        publishFeedback(trolley_msgs::TransportFeedback::REPLANNING, c.distance_remaining);
        return apply(replan_->onBlocked(c, ref, vl, vf, stop, now.toSec()));
      case TransportMonitor::Verdict::kIdle:
      case TransportMonitor::Verdict::kOnTrack:
        return;
    }
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
  {
    if (!core_->hasMap())
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no map");
    else if (!stateFresh())
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no fresh /trolley/state");
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, active_ ? "executing" : "idle");
    stat.add("last planning time [ms]", last_plan_ms_);
    stat.add("last message", last_message_);
    stat.add("active path waypoints", monitor_.path().size());
    stat.add("local layer static objects", replan_->layer().obstacles().size());
    stat.add("replans (this goal)", replan_->replans());
    stat.add("blocked, waiting", replan_->waiting());
  }

  std::mutex mutex_;
  PlannerConfig config_;
  std::unique_ptr<PlannerCore> core_;
  ros::Publisher path_pub_;
  ros::Subscriber map_sub_, state_sub_, goal_sub_, obstacles_sub_;
  ros::Timer timer_;
  std::unique_ptr<Server> server_;
  GoalHandle current_;  ///< the accepted goal being executed (valid while active_)
  bool active_{ false };
  std::unique_ptr<Client> client_;
  std::unique_ptr<trolley_msgs::TransportGoal> pending_topic_goal_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;

  trolley_msgs::AssemblyState state_;
  ros::Time state_received_;
  bool have_state_{ false };
  ros::Time goal_start_;
  TransportMonitor monitor_;                  ///< goal, active path, progress, replan triggers (transport_monitor.h)
  StateOutage outage_;                        ///< patience with a lost state (the robots' link), state_outage.h
  std::unique_ptr<ReplanSupervisor> replan_;  ///< static map + local layer, blocked-path replans, patience
  std::string status_;                        ///< feedback status of the last replan event (empty: none this goal)
  double last_plan_ms_{ 0.0 };
  std::string last_message_;
  std::string map_error_;  ///< why the last /map was rejected (empty: accepted)
};

}  // namespace trolley_hybrid_astar

PLUGINLIB_EXPORT_CLASS(trolley_hybrid_astar::PlannerNodelet, nodelet::Nodelet)
