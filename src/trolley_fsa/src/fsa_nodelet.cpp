/// @file fsa_nodelet.cpp
/// Adapter of the behavior selector: converts /trolley/obstacles, /trolley/state and the planner's
/// goal status into a SelectorInput, runs the automaton at `rate` (ROS time) and publishes
/// /trolley/behavior plus the ROI sectors on /trolley/fsa/roi_markers. No algorithm here.

#include <actionlib_msgs/GoalStatusArray.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/Behavior.h>
#include <trolley_msgs/ObstacleArray.h>
#include <visualization_msgs/MarkerArray.h>

#include <cmath>
#include <memory>
#include <mutex>
#include <string>

#include "trolley_fsa/FsaConfig.h"
#include "trolley_fsa/behavior_selector.h"

namespace trolley_fsa
{

class FsaNodelet : public nodelet::Nodelet
{
public:
  ~FsaNodelet() override = default;

private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    const SelectorParams params = loadParams(pnh);
    try
    {
      selector_.setParams(params);
      params_ok_ = true;
    }
    catch (const std::invalid_argument& e)
    {
      // Refuse to run with bad parameters: the output stays "Deceleration, hold" until fixed.
      params_error_ = e.what();
      NODELET_ERROR("trolley_fsa: %s; publishing Deceleration (hold) until fixed via dynamic_reconfigure",
                    e.what());
    }
    double rate = pnh.param("rate", 10.0);
    if (!std::isfinite(rate) || rate <= 0.0)
    {
      NODELET_ERROR("trolley_fsa: parameter 'rate' must be > 0, got %f; using 10 Hz", rate);
      rate = 10.0;
    }
    marker_frame_ = pnh.param<std::string>("marker_frame", "map");

    behavior_pub_ = nh.advertise<trolley_msgs::Behavior>("/trolley/behavior", 10);
    marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("/trolley/fsa/roi_markers", 1);
    obstacles_sub_ = nh.subscribe("/trolley/obstacles", 5, &FsaNodelet::obstaclesCb, this);
    state_sub_ = nh.subscribe("/trolley/state", 5, &FsaNodelet::stateCb, this);
    status_sub_ = nh.subscribe("/trolley/transport/status", 5, &FsaNodelet::statusCb, this);

    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh);
    updater_->setHardwareID("trolley_fsa");
    updater_->add("behavior selector", this, &FsaNodelet::diagnose);

    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<FsaConfig>>(reconfigure_mutex_, pnh);
    last_good_ = toConfig(params);
    reconfigure_->updateConfig(last_good_);
    reconfigure_->setCallback([this](FsaConfig& config, uint32_t level) { reconfigureCb(config, level); });

    timer_ = nh.createTimer(ros::Duration(1.0 / rate), &FsaNodelet::timerCb, this);
  }

  // ---- parameters ------------------------------------------------------------------------------

  static SelectorParams loadParams(const ros::NodeHandle& pnh)
  {
    SelectorParams p;
    pnh.param("rho_min", p.rho_min, p.rho_min);
    pnh.param("rho_max", p.rho_max, p.rho_max);
    pnh.param("roi_delta_min", p.roi_delta_min, p.roi_delta_min);
    pnh.param("front_delta_min", p.front_delta_min, p.front_delta_min);
    pnh.param("hysteresis_rho", p.hysteresis_rho, p.hysteresis_rho);
    pnh.param("hysteresis_delta", p.hysteresis_delta, p.hysteresis_delta);
    pnh.param("min_dwell", p.min_dwell, p.min_dwell);
    pnh.param("clear_time", p.clear_time, p.clear_time);
    pnh.param("obstacle_timeout", p.obstacle_timeout, p.obstacle_timeout);
    pnh.param("state_timeout", p.state_timeout, p.state_timeout);
    pnh.param("limited_speed_scale", p.limited_speed_scale, p.limited_speed_scale);
    pnh.param("decel_ramp_time", p.decel_ramp_time, p.decel_ramp_time);
    pnh.param("stop_speed", p.stop_speed, p.stop_speed);
    pnh.param("stop_omega", p.stop_omega, p.stop_omega);
    pnh.param("ignore_static", p.ignore_static, p.ignore_static);
    return p;
  }

  static FsaConfig toConfig(const SelectorParams& p)
  {
    FsaConfig c;
    c.rho_min = p.rho_min;
    c.rho_max = p.rho_max;
    c.roi_delta_min = p.roi_delta_min;
    c.front_delta_min = p.front_delta_min;
    c.hysteresis_rho = p.hysteresis_rho;
    c.hysteresis_delta = p.hysteresis_delta;
    c.min_dwell = p.min_dwell;
    c.clear_time = p.clear_time;
    c.obstacle_timeout = p.obstacle_timeout;
    c.state_timeout = p.state_timeout;
    c.limited_speed_scale = p.limited_speed_scale;
    c.decel_ramp_time = p.decel_ramp_time;
    c.stop_speed = p.stop_speed;
    c.stop_omega = p.stop_omega;
    c.ignore_static = p.ignore_static;
    return c;
  }

  static SelectorParams fromConfig(const FsaConfig& c)
  {
    SelectorParams p;
    p.rho_min = c.rho_min;
    p.rho_max = c.rho_max;
    p.roi_delta_min = c.roi_delta_min;
    p.front_delta_min = c.front_delta_min;
    p.hysteresis_rho = c.hysteresis_rho;
    p.hysteresis_delta = c.hysteresis_delta;
    p.min_dwell = c.min_dwell;
    p.clear_time = c.clear_time;
    p.obstacle_timeout = c.obstacle_timeout;
    p.state_timeout = c.state_timeout;
    p.limited_speed_scale = c.limited_speed_scale;
    p.decel_ramp_time = c.decel_ramp_time;
    p.stop_speed = c.stop_speed;
    p.stop_omega = c.stop_omega;
    p.ignore_static = c.ignore_static;
    return p;
  }

  void reconfigureCb(FsaConfig& config, uint32_t /*level*/)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    try
    {
      selector_.setParams(fromConfig(config));  // same validate() as at start-up
      last_good_ = config;
      params_ok_ = true;
      params_error_.clear();
    }
    catch (const std::invalid_argument& e)
    {
      NODELET_ERROR("trolley_fsa: reconfigure rejected: %s; keeping the previous parameters", e.what());
      config = last_good_;  // the server publishes what we leave here
    }
  }

  // ---- inputs ----------------------------------------------------------------------------------

  void obstaclesCb(const trolley_msgs::ObstacleArray::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!msg->header.frame_id.empty() && msg->header.frame_id != "map")
    {
      NODELET_WARN_THROTTLE(5.0, "trolley_fsa: /trolley/obstacles in frame '%s', expected 'map'; ignored",
                            msg->header.frame_id.c_str());
      return;
    }
    input_.have_obstacles = true;
    // Age from the scan time when it is set and not in the future, else from reception.
    const ros::Time now = ros::Time::now();
    const ros::Time stamp = msg->header.stamp.isZero() || msg->header.stamp > now ? now : msg->header.stamp;
    input_.obstacles_stamp = stamp.toSec();
    input_.obstacles.clear();
    input_.obstacles.reserve(msg->obstacles.size());
    for (const trolley_msgs::Obstacle& o : msg->obstacles)
    {
      ObstacleInput oi;
      oi.id = static_cast<int>(o.id);
      oi.classification = o.classification;
      oi.x = o.position.x;
      oi.y = o.position.y;
      oi.radius = o.radius;
      input_.obstacles.push_back(oi);
    }
  }

  void stateCb(const trolley_msgs::AssemblyState::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    input_.have_state = true;
    input_.state_valid = msg->valid;
    input_.state_status = msg->status;
    const ros::Time now = ros::Time::now();
    const ros::Time stamp = msg->header.stamp.isZero() || msg->header.stamp > now ? now : msg->header.stamp;
    input_.state_stamp = stamp.toSec();
    input_.xl = msg->leader.x;
    input_.yl = msg->leader.y;
    input_.xf = msg->follower.x;
    input_.yf = msg->follower.y;
    input_.v_leader = msg->v_leader;
    input_.omega_leader = msg->omega_leader;
    input_.v_follower = msg->v_follower;
    input_.omega_follower = msg->omega_follower;
  }

  /// The latest goal (by goal_id stamp) decides: SUCCEEDED -> at goal; PENDING/ACTIVE (a new goal)
  /// or any other terminal state -> not at goal. An empty list (finished goals expire from the
  /// status after a few seconds) keeps the previous value.
  void statusCb(const actionlib_msgs::GoalStatusArray::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const actionlib_msgs::GoalStatus* latest = nullptr;
    for (const actionlib_msgs::GoalStatus& s : msg->status_list)
      if (!latest || s.goal_id.stamp >= latest->goal_id.stamp)
        latest = &s;
    if (!latest)
      return;
    input_.at_goal = latest->status == actionlib_msgs::GoalStatus::SUCCEEDED;
  }

  // ---- output ----------------------------------------------------------------------------------

  void timerCb(const ros::TimerEvent&)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::Time now = ros::Time::now();
    input_.now = now.toSec();
    Decision d;
    if (params_ok_)
      d = selector_.update(input_);
    else
      d.reason = "Deceleration: invalid parameters: " + params_error_;  // Decision's default: stop, hold
    last_ = d;

    trolley_msgs::Behavior b;
    b.header.stamp = now;
    b.mode = static_cast<uint8_t>(d.mode);
    b.speed_scale = d.speed_scale;
    b.hold = d.hold;
    b.obstacle_id = d.obstacle_id;
    b.reason = d.reason;
    behavior_pub_.publish(b);
    if (d.mode != published_mode_)
    {
      NODELET_INFO("trolley_fsa: %s", d.reason.c_str());
      published_mode_ = d.mode;
    }
    if (marker_pub_.getNumSubscribers() > 0)
      publishMarkers(now, d);
    updater_->update();
  }

  /// Annulus sector [d0, d1] x [rho_min, rho_max] about the leader as a triangle list.
  visualization_msgs::Marker sector(const ros::Time& now, int id, double d0, double d1, double r, double g, double b,
                                    double a) const
  {
    visualization_msgs::Marker m;
    m.header.frame_id = marker_frame_;
    m.header.stamp = now;
    m.ns = "fsa_roi";
    m.id = id;
    m.type = visualization_msgs::Marker::TRIANGLE_LIST;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = 1.0;
    m.color.r = static_cast<float>(r);
    m.color.g = static_cast<float>(g);
    m.color.b = static_cast<float>(b);
    m.color.a = static_cast<float>(a);
    const SelectorParams& p = selector_.params();
    const double back = std::atan2(input_.yf - input_.yl, input_.xf - input_.xl);
    const int n = 24;
    auto pt = [&](double rho, double delta) {
      geometry_msgs::Point q;
      q.x = input_.xl + rho * std::cos(back + delta);
      q.y = input_.yl + rho * std::sin(back + delta);
      q.z = 0.02;
      return q;
    };
    for (int i = 0; i < n; ++i)
    {
      const double a0 = d0 + (d1 - d0) * i / n, a1 = d0 + (d1 - d0) * (i + 1) / n;
      m.points.push_back(pt(p.rho_min, a0));
      m.points.push_back(pt(p.rho_max, a0));
      m.points.push_back(pt(p.rho_max, a1));
      m.points.push_back(pt(p.rho_min, a0));
      m.points.push_back(pt(p.rho_max, a1));
      m.points.push_back(pt(p.rho_min, a1));
    }
    return m;
  }

  void publishMarkers(const ros::Time& now, const Decision& d) const
  {
    if (!input_.have_state || !std::isfinite(input_.xl) || !std::isfinite(input_.yl) || !std::isfinite(input_.xf) ||
        !std::isfinite(input_.yf))
      return;
    // Colour by mode: Navigation green, Limited yellow, Deceleration orange, Waiting red.
    static const double kColour[4][3] = { { 0.1, 0.8, 0.1 }, { 0.9, 0.8, 0.1 }, { 1.0, 0.45, 0.0 }, { 0.9, 0.1, 0.1 } };
    const double* c = kColour[static_cast<int>(d.mode)];
    const bool front_active = d.mode == Mode::DECELERATION || d.mode == Mode::WAITING;
    const bool side_active = d.mode == Mode::LIMITED_NAVIGATION;
    const SelectorParams& p = selector_.params();
    visualization_msgs::MarkerArray arr;
    arr.markers.push_back(sector(now, 0, p.front_delta_min, 2.0 * M_PI - p.front_delta_min, c[0], c[1], c[2],
                                 front_active ? 0.45 : 0.15));
    arr.markers.push_back(
        sector(now, 1, p.roi_delta_min, p.front_delta_min, c[0], c[1], c[2], side_active ? 0.45 : 0.15));
    arr.markers.push_back(sector(now, 2, 2.0 * M_PI - p.front_delta_min, 2.0 * M_PI - p.roi_delta_min, c[0], c[1],
                                 c[2], side_active ? 0.45 : 0.15));
    visualization_msgs::Marker text;
    text.header.frame_id = marker_frame_;
    text.header.stamp = now;
    text.ns = "fsa_mode";
    text.id = 3;
    text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
    text.action = visualization_msgs::Marker::ADD;
    text.pose.position.x = input_.xl;
    text.pose.position.y = input_.yl;
    text.pose.position.z = 2.0;
    text.pose.orientation.w = 1.0;
    text.scale.z = 0.3;
    text.color.r = static_cast<float>(c[0]);
    text.color.g = static_cast<float>(c[1]);
    text.color.b = static_cast<float>(c[2]);
    text.color.a = 1.0f;
    text.text = modeName(d.mode);
    arr.markers.push_back(text);
    marker_pub_.publish(arr);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
  {
    // Called from timerCb with mutex_ held.
    using diagnostic_msgs::DiagnosticStatus;
    if (!params_ok_)
      stat.summary(DiagnosticStatus::ERROR, "invalid parameters: " + params_error_);
    else if (last_.reason.find("stale") != std::string::npos || last_.reason.find("no ") != std::string::npos ||
             last_.reason.find("invalid") != std::string::npos)
      stat.summary(DiagnosticStatus::WARN, last_.reason);
    else
      stat.summary(DiagnosticStatus::OK, last_.reason);
    stat.add("mode", modeName(last_.mode));
    stat.add("speed_scale", last_.speed_scale);
    stat.add("hold", last_.hold);
    stat.add("obstacle_id", last_.obstacle_id);
    stat.add("obstacle age [s]", input_.have_obstacles ? input_.now - input_.obstacles_stamp : -1.0);
    stat.add("state age [s]", input_.have_state ? input_.now - input_.state_stamp : -1.0);
  }

  std::mutex mutex_;
  BehaviorSelector selector_;
  SelectorInput input_;
  Decision last_;
  bool params_ok_{ false };
  std::string params_error_;
  Mode published_mode_{ static_cast<Mode>(255) };
  std::string marker_frame_;
  FsaConfig last_good_;
  ros::Publisher behavior_pub_, marker_pub_;
  ros::Subscriber obstacles_sub_, state_sub_, status_sub_;
  ros::Timer timer_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<FsaConfig>> reconfigure_;
};

}  // namespace trolley_fsa

PLUGINLIB_EXPORT_CLASS(trolley_fsa::FsaNodelet, nodelet::Nodelet)
