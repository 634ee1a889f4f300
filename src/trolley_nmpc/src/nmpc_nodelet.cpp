/// NmpcNodelet: adapts the core NmpcController to ROS. Parameters (config/nmpc.yaml, private
/// namespace) and dynamic_reconfigure -> NmpcParams; /trolley/state, /trolley/global_path,
/// /trolley/behavior, /map, /trolley/obstacles (people) -> controller inputs; a timer at `rate` on ROS time runs one cycle and
/// publishes both robots' cmd_vel, the predicted plans, trolley_msgs/NmpcStatus and diagnostics; an invalid state
/// runs a stop cycle at once; a second timer at `cmd_repeat_rate` re-publishes the last cycle's cmd_vel.

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <trolley_common/ros_conversions.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/Behavior.h>
#include <trolley_msgs/NmpcStatus.h>
#include <trolley_msgs/ObstacleArray.h>
#include <trolley_nmpc/NmpcConfig.h>

#include <boost/thread/recursive_mutex.hpp>
#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "trolley_common/ros_param_table.h"
#include "trolley_nmpc/cycle_supervisor.h"
#include "trolley_nmpc/nmpc_controller.h"
#include "trolley_nmpc/nmpc_param_table.h"

namespace trolley_nmpc
{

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
  void obstaclesCallback(const trolley_msgs::ObstacleArray::ConstPtr& msg);
  /// Gives the controller the people of the last /trolley/obstacles with their age at `now`, or none
  /// when that message is older than people_timeout.
  void updatePeople(double now);
  void onTimer(const ros::TimerEvent& event);
  /// Re-publishes the last cycle's cmd_vel (cmd_repeat_rate; CycleSupervisor::repeatCommand()).
  void onRepeat(const ros::TimerEvent& event);
  void publishCommand(const Input& u);
  /// Commands, plans and status; `stamp`: the state's time, `cycle_time`: when this cycle was due.
  void publish(const CycleOutput& out, const ros::Time& stamp, const ros::Time& cycle_time);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  std::mutex mutex_;
  NodeSettings settings_;
  std::unique_ptr<NmpcController> controller_;
  std::unique_ptr<CycleSupervisor> supervisor_;
  CycleOutput last_;
  ros::Time last_cycle_time_;  ///< the last timer cycle's expected time (NmpcStatus::cycle_time of event cycles)
  std::vector<PersonPrediction> people_;  ///< person tracks of the last /trolley/obstacles (age 0)
  double people_stamp_{ -1.0 };           ///< its stamp (ROS time) [s]; < 0: none received

  ros::Subscriber state_sub_, path_sub_, behavior_sub_, map_sub_, obstacles_sub_;
  ros::Publisher leader_cmd_pub_, follower_cmd_pub_, leader_plan_pub_, follower_plan_pub_, status_pub_;
  ros::Timer timer_, repeat_timer_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<NmpcConfig>> reconfigure_server_;
};

NmpcParams NmpcNodelet::loadParams(ros::NodeHandle& pnh) const
{
  NmpcParams p;
  p.control_period = 1.0 / settings_.rate;
  trolley::loadParams(pnh, nmpcParamTable(), p);
  p.leader_driver = loadDriveLimits(settings_.leader_driver);
  p.follower_driver = loadDriveLimits(settings_.follower_driver);
  return p;
}

DriveLimits NmpcNodelet::loadDriveLimits(const std::string& ns) const
{
  DriveLimits d;
  if (ns.empty())
    return d;
  const int found = trolley::loadParams(ros::NodeHandle(ns), driveLimitsTable(), d);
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
  try
  {
    settings_ = trolley::loadParams(pnh, nodeSettingsTable());
    settings_.validate();
    controller_ = std::make_unique<NmpcController>(loadParams(pnh), trolley::loadAssembly());
    supervisor_ = std::make_unique<CycleSupervisor>(settings_.supervision, *controller_);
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
  reconfigure_server_->setCallback([this](NmpcConfig& config, uint32_t level) { reconfigure(config, level); });

  state_sub_ = nh.subscribe("trolley/state", 5, &NmpcNodelet::stateCallback, this);
  path_sub_ = nh.subscribe("trolley/global_path", 1, &NmpcNodelet::pathCallback, this);
  behavior_sub_ = nh.subscribe("trolley/behavior", 5, &NmpcNodelet::behaviorCallback, this);
  map_sub_ = nh.subscribe("map", 1, &NmpcNodelet::mapCallback, this);
  obstacles_sub_ = nh.subscribe("trolley/obstacles", 2, &NmpcNodelet::obstaclesCallback, this);
  timer_ = nh.createTimer(ros::Duration(1.0 / settings_.rate), &NmpcNodelet::onTimer, this);
  if (settings_.cmd_repeat_rate > 0.0)  // validate(): above rate
    repeat_timer_ = nh.createTimer(ros::Duration(1.0 / settings_.cmd_repeat_rate), &NmpcNodelet::onRepeat, this);
}

/// Every key of cfg/Nmpc.cfg is an entry of nmpcParamTable(): the changed ones are applied, each checked
/// as at start-up, then NmpcParams::validate(); a refused key keeps its value (WARN, reported back).
void NmpcNodelet::reconfigure(NmpcConfig& config, uint32_t /*level*/)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!controller_)
    return;
  NmpcParams p = controller_->params();
  const trolley::ReconfigureResult r = trolley::reconfigure(
      nmpcParamTable(), config, p, [](const NmpcParams& q) { q.validate(); }, "trolley_nmpc");
  if (!r.applied.empty())
    controller_->setParams(p);  // validated above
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
  if (!supervisor_)
    return;
  // An invalid state stops both robots at once, not at the next timer cycle (cycle_supervisor.h). Its
  // status carries the last timer cycle's cycle_time: the simulator's lock-step counts timer cycles only.
  const std::optional<SupervisedCycle> c = supervisor_->onState(in, in.arrival.at);
  if (!c)
    return;
  NODELET_WARN_THROTTLE(2.0, "trolley_nmpc: %s -> coordinated stop at once (factor %.2f)", c->out.message.c_str(),
                        c->out.stop_factor);
  publish(c->out, ros::Time(c->state_stamp), last_cycle_time_);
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
    // NaN for a zero or non-finite quaternion: setPath() rejects the path.
    waypoints.push_back({ p.pose.position.x, p.pose.position.y, trolley::quaternionToYaw(p.pose.orientation) });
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
  in.request = behaviorRequest(msg->mode, msg->hold, msg->speed_scale);  // the hold rule (cycle_supervisor.h)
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

void NmpcNodelet::obstaclesCallback(const trolley_msgs::ObstacleArray::ConstPtr& msg)
{
  if (!msg->header.frame_id.empty() && msg->header.frame_id != settings_.frame_id)
  {
    NODELET_ERROR_THROTTLE(5.0, "trolley_nmpc: /trolley/obstacles in frame '%s' ignored (expected '%s')",
                           msg->header.frame_id.c_str(), settings_.frame_id.c_str());
    return;
  }
  std::vector<PersonPrediction> people;
  for (const trolley_msgs::Obstacle& o : msg->obstacles)
  {
    if (o.classification == trolley_msgs::Obstacle::CLASS_STATIC)
      continue;  // the planner's and the corridor's
    PersonPrediction p;
    p.x = o.position.x;
    p.y = o.position.y;
    p.vx = o.velocity.x;
    p.vy = o.velocity.y;
    std::copy(o.position_covariance.begin(), o.position_covariance.end(), p.position_covariance.begin());
    std::copy(o.velocity_covariance.begin(), o.velocity_covariance.end(), p.velocity_covariance.begin());
    p.radius = o.radius;
    const std::string problem = personProblem(p);
    if (!problem.empty())
    {
      NODELET_WARN_THROTTLE(2.0, "trolley_nmpc: track %u dropped from the people constraints: %s", o.id,
                            problem.c_str());
      continue;
    }
    if (!isPersonTrack(o.classification, p.vx, p.vy, settings_.unknown_moving_speed))
      continue;
    people.push_back(p);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  people_ = std::move(people);
  people_stamp_ = msg->header.stamp.isZero() ? ros::Time::now().toSec() : msg->header.stamp.toSec();
}

void NmpcNodelet::updatePeople(double now)
{
  if (people_stamp_ < 0.0)
    return;  // never received: no people
  const double age = now - people_stamp_;
  if (age > settings_.people_timeout)
  {
    NODELET_WARN_THROTTLE(5.0,
                          "trolley_nmpc: /trolley/obstacles is %.2f s old (> people_timeout %.2f s): people ignored",
                          age, settings_.people_timeout);
    controller_->setPeople({});
    return;
  }
  std::vector<PersonPrediction> people = people_;
  for (PersonPrediction& p : people)
    p.age = std::max(0.0, age);  // from the scan to now (~ the state the cycle solves from)
  controller_->setPeople(std::move(people));
}

void NmpcNodelet::onTimer(const ros::TimerEvent& event)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!supervisor_)
    return;
  updatePeople(clocksNow().ros);
  const SupervisedCycle c = supervisor_->cycle(clocksNow());
  switch (cycleLog(c.out))
  {
    case CycleLog::kStopWarning:
      NODELET_WARN_THROTTLE(2.0, "trolley_nmpc: %s -> coordinated stop (factor %.2f)", c.out.message.c_str(),
                            c.out.stop_factor);
      break;
    case CycleLog::kWarning:
      NODELET_WARN_THROTTLE(2.0, "trolley_nmpc: %s", c.out.message.c_str());
      break;
    case CycleLog::kNone:
      break;
  }
  last_cycle_time_ = event.current_expected;
  publish(c.out, ros::Time(c.state_stamp), event.current_expected);
}

void NmpcNodelet::onRepeat(const ros::TimerEvent&)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!supervisor_)
    return;
  // Only while the cycles run (CycleSupervisor::repeatCommand): then the drivers' watchdogs see the silence.
  const std::optional<Input> u = supervisor_->repeatCommand(ros::Time::now().toSec());
  if (u)
    publishCommand(*u);
}

void NmpcNodelet::publishCommand(const Input& u)
{
  geometry_msgs::Twist leader, follower;
  leader.linear.x = u[0];
  leader.angular.z = u[1];
  follower.linear.x = u[2];
  follower.angular.z = u[3];
  leader_cmd_pub_.publish(leader);
  follower_cmd_pub_.publish(follower);
}

void NmpcNodelet::publish(const CycleOutput& out, const ros::Time& stamp, const ros::Time& cycle_time)
{
  publishCommand(out.command);

  std_msgs::Header header;
  header.stamp = stamp;
  header.frame_id = settings_.frame_id;
  const auto& plan = out.plan;
  leader_plan_pub_.publish(trolley::toPathMsg(
      header, plan.size(), [&plan](std::size_t k) { return trolley::toPoseMsg(plan[k][0], plan[k][1], plan[k][2]); }));
  follower_plan_pub_.publish(trolley::toPathMsg(
      header, plan.size(), [&plan](std::size_t k) { return trolley::toPoseMsg(plan[k][3], plan[k][4], plan[k][5]); }));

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
  st.people = static_cast<uint32_t>(std::max(0, out.people));
  st.min_person_clearance = out.min_person_clearance;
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
  {
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "not configured");
    return;
  }
  const int max_failures = controller_->params().max_consecutive_failures;
  const std::string summary = cycleSummary(o, max_failures);
  switch (cycleHealth(o, max_failures))
  {
    case CycleHealth::kOk:
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, summary);
      break;
    case CycleHealth::kWarn:
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, summary);
      break;
    case CycleHealth::kError:
      stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, summary);
      break;
  }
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
  stat.add("people", o.people);
  stat.add("min_person_clearance", o.min_person_clearance);
}

}  // namespace trolley_nmpc

PLUGINLIB_EXPORT_CLASS(trolley_nmpc::NmpcNodelet, nodelet::Nodelet)
