/// @file fsa_nodelet.cpp
/// Adapter of the behavior selector: converts /trolley/obstacles, /trolley/state, the NMPC's predicted
/// plans, the planner's goal status and the static map (/map, latched; for passing people) into a
/// SelectorInput, runs the automaton at `rate` (ROS time)
/// and publishes /trolley/behavior plus the ROI sectors on /trolley/fsa/roi_markers. No algorithm here.
/// Bad parameters (a key of the wrong type, NaN, inconsistent values) or a bad /trolley/assembly at
/// start-up: NODELET_FATAL naming the key, then onInit() throws (the loader reports the failure).

#include <actionlib_msgs/GoalStatusArray.h>
#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_reconfigure/server.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/Behavior.h>
#include <trolley_msgs/ObstacleArray.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "trolley_common/ros_conversions.h"
#include "trolley_common/ros_param_table.h"
#include "trolley_fsa/FsaConfig.h"
#include "trolley_fsa/behavior_selector.h"

namespace trolley_fsa
{
namespace
{
/// geometry_msgs/Pose -> Pose2 (yaw of the quaternion).
Pose2 toPose2(const geometry_msgs::Pose& p)
{
  return { p.position.x, p.position.y, tf2::getYaw(p.orientation) };
}
}  // namespace

class FsaNodelet : public nodelet::Nodelet
{
public:
  ~FsaNodelet() override = default;

private:
  void onInit() override
  {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    SelectorParams params;
    NodeSettings settings;
    try
    {
      // Refuse to start with bad parameters (common rule): FATAL naming the key, then throw. The tables
      // check each key's type and bounds; SelectorParams::validate() (shared with dynamic_reconfigure)
      // the rest.
      params = trolley::loadParams(pnh, selectorParamTable());
      selector_.setParams(params);
      selector_.setGeometry(BodyGeometry::fromAssembly(trolley::loadAssembly()));
      settings = trolley::loadParams(pnh, nodeSettingsTable());
      marker_frame_ = settings.marker_frame;
    }
    catch (const std::exception& e)
    {
      NODELET_FATAL("trolley_fsa: invalid configuration: %s", e.what());
      throw std::invalid_argument(std::string("trolley_fsa: ") + e.what());
    }

    behavior_pub_ = nh.advertise<trolley_msgs::Behavior>("/trolley/behavior", 10);
    marker_pub_ = nh.advertise<visualization_msgs::MarkerArray>("/trolley/fsa/roi_markers", 1);
    obstacles_sub_ = nh.subscribe("/trolley/obstacles", 5, &FsaNodelet::obstaclesCb, this);
    state_sub_ = nh.subscribe("/trolley/state", 5, &FsaNodelet::stateCb, this);
    status_sub_ = nh.subscribe("/trolley/transport/status", 5, &FsaNodelet::statusCb, this);
    map_sub_ = nh.subscribe("/map", 1, &FsaNodelet::mapCb, this);  // latched by the map server
    leader_plan_sub_ = nh.subscribe<nav_msgs::Path>(
        "/trolley/nmpc/leader_plan", 2, [this](const nav_msgs::Path::ConstPtr& m) { planCb(m, leader_plan_); });
    follower_plan_sub_ = nh.subscribe<nav_msgs::Path>(
        "/trolley/nmpc/follower_plan", 2, [this](const nav_msgs::Path::ConstPtr& m) { planCb(m, follower_plan_); });
    route_sub_ = nh.subscribe("/trolley/global_path", 1, &FsaNodelet::routeCb, this);  // latched by the planner

    updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh);
    updater_->setHardwareID("trolley_fsa");
    updater_->add("behavior selector", this, &FsaNodelet::diagnose);

    reconfigure_ = std::make_unique<dynamic_reconfigure::Server<FsaConfig>>(reconfigure_mutex_, pnh);
    FsaConfig initial = FsaConfig::__getDefault__();
    trolley::toConfig(selectorParamTable(), params, initial);  // start from the values loaded above
    reconfigure_->updateConfig(initial);
    reconfigure_->setCallback([this](FsaConfig& config, uint32_t level) { reconfigureCb(config, level); });

    timer_ = nh.createTimer(ros::Duration(1.0 / settings.rate), &FsaNodelet::timerCb, this);
  }

  // ---- parameters ------------------------------------------------------------------------------

  /// Every key of cfg/Fsa.cfg is an entry of selectorParamTable(): the changed ones are applied, each
  /// checked as at start-up, then SelectorParams::validate() (BehaviorSelector::setParams); a refused
  /// key keeps its value (WARN, reported back).
  void reconfigureCb(FsaConfig& config, uint32_t /*level*/)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    SelectorParams p = selector_.params();
    const trolley::ReconfigureResult r = trolley::reconfigure(
        selectorParamTable(), config, p, [](const SelectorParams& q) { q.validate(); }, "trolley_fsa");
    if (!r.applied.empty())
      selector_.setParams(p);  // validated above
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
      oi.vx = o.velocity.x;
      oi.vy = o.velocity.y;
      input_.obstacles.push_back(oi);
    }
  }

  /// The static map for the room beside the path when passing a person (none yet: never pass).
  void mapCb(const nav_msgs::OccupancyGrid::ConstPtr& msg)
  {
    auto grid = std::make_shared<trolley::Grid>(trolley::fromMsg(*msg));
    std::lock_guard<std::mutex> lock(mutex_);
    if ((!msg->header.frame_id.empty() && msg->header.frame_id != "map") || grid->empty() ||
        grid->data.size() != static_cast<std::size_t>(grid->width) * grid->height || !(grid->resolution > 0.0))
    {
      NODELET_WARN("trolley_fsa: /map in frame '%s' (%d x %d cells, %zu values) is unusable; people are not passed",
                   msg->header.frame_id.c_str(), grid->width, grid->height, grid->data.size());
      input_.map.reset();
      return;
    }
    input_.map = grid;
    NODELET_INFO("trolley_fsa: map %d x %d cells at %.3f m for passing people", grid->width, grid->height,
                 grid->resolution);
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
    input_.theta_leader = msg->leader.theta;
    input_.theta_follower = msg->follower.theta;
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
    // A goal the planner rejected (invalid) or recalled never ran: it says nothing about where the
    // assembly stands, so a rejected goal after a SUCCEEDED transport keeps at_goal.
    for (const actionlib_msgs::GoalStatus& s : msg->status_list)
      if (s.status != actionlib_msgs::GoalStatus::REJECTED && s.status != actionlib_msgs::GoalStatus::RECALLED &&
          (!latest || s.goal_id.stamp >= latest->goal_id.stamp))
        latest = &s;
    if (!latest)
      return;
    input_.at_goal = latest->status == actionlib_msgs::GoalStatus::SUCCEEDED;
  }

  /// One robot's predicted plan (nav_msgs/Path in map): kept until the other robot's plan of the same
  /// stamp arrives (the NMPC publishes both per cycle).
  struct PlanMsg
  {
    double stamp{ 0.0 };
    std::vector<Pose2> poses;
    std::vector<double> times;  ///< per-pose stamps after the header's, if the publisher sets them
  };

  void planCb(const nav_msgs::Path::ConstPtr& msg, PlanMsg& plan)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!msg->header.frame_id.empty() && msg->header.frame_id != "map")
    {
      NODELET_WARN_THROTTLE(5.0, "trolley_fsa: NMPC plan in frame '%s', expected 'map'; ignored",
                            msg->header.frame_id.c_str());
      plan.poses.clear();
      return;
    }
    plan.stamp = msg->header.stamp.toSec();
    plan.poses.clear();
    plan.times.clear();
    bool stamped = msg->poses.size() >= 2;
    for (std::size_t k = 0; k < msg->poses.size(); ++k)
    {
      const geometry_msgs::PoseStamped& ps = msg->poses[k];
      plan.poses.push_back(toPose2(ps.pose));
      const double t = ps.header.stamp.toSec() - plan.stamp;
      stamped = stamped && (k == 0 ? std::fabs(t) < 1e-6 : t > plan.times.back());
      plan.times.push_back(t);
    }
    if (!stamped)
      plan.times.clear();  // all poses share the header's stamp: the selector spaces them by plan_dt
  }

  /// The planner's route for the front test (path_front.h); an empty path (withdrawn), another frame
  /// or a non-finite point: no route (O1 as the paper).
  void routeCb(const nav_msgs::Path::ConstPtr& msg)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    input_.route.reset();
    if (!msg->header.frame_id.empty() && msg->header.frame_id != "map")
    {
      NODELET_WARN("trolley_fsa: route in frame '%s', expected 'map'; the front is the paper's sector",
                   msg->header.frame_id.c_str());
      return;
    }
    auto route = std::make_shared<std::vector<PathPoint>>();
    route->reserve(msg->poses.size());
    for (const geometry_msgs::PoseStamped& ps : msg->poses)
    {
      if (!std::isfinite(ps.pose.position.x) || !std::isfinite(ps.pose.position.y))
      {
        NODELET_WARN("trolley_fsa: route with a non-finite point; the front is the paper's sector");
        return;
      }
      route->push_back({ ps.pose.position.x, ps.pose.position.y });
    }
    if (route->size() >= 2)
      input_.route = route;
  }

  /// Hands the latest pair of plans (same stamp) to the selector.
  void takePlans()
  {
    input_.have_plan = !leader_plan_.poses.empty() && leader_plan_.stamp == follower_plan_.stamp &&
                       leader_plan_.poses.size() == follower_plan_.poses.size();
    if (!input_.have_plan)
      return;
    input_.plan_stamp = leader_plan_.stamp;
    input_.leader_plan = leader_plan_.poses;
    input_.follower_plan = follower_plan_.poses;
    input_.plan_times = leader_plan_.times.size() == follower_plan_.times.size() ? leader_plan_.times
                                                                                 : std::vector<double>();
  }

  // ---- output ----------------------------------------------------------------------------------

  void timerCb(const ros::TimerEvent&)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::Time now = ros::Time::now();
    input_.now = now.toSec();
    takePlans();
    const Decision d = selector_.update(input_);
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

  /// Annulus sector [d0, d1] x [rho_min, rho_max] about the leader (the follower when reversing) as a triangle list.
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
    // About the leader, or mirrored onto the follower while reversing (as the selector looks).
    const bool rev = selector_.lastReversing();
    const double ox = rev ? input_.xf : input_.xl, oy = rev ? input_.yf : input_.yl;
    const double back = std::atan2((rev ? input_.yl : input_.yf) - oy, (rev ? input_.xl : input_.xf) - ox);
    const int n = 24;
    auto pt = [&](double rho, double delta) {
      geometry_msgs::Point q;
      q.x = ox + rho * std::cos(back + delta);
      q.y = oy + rho * std::sin(back + delta);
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
    // Colour by mode: Navigation green, Limited yellow, Deceleration orange, Waiting red, Passing blue.
    static const double kColour[5][3] = {
      { 0.1, 0.8, 0.1 }, { 0.9, 0.8, 0.1 }, { 1.0, 0.45, 0.0 }, { 0.9, 0.1, 0.1 }, { 0.1, 0.5, 1.0 }
    };
    const double* c = kColour[std::min(static_cast<int>(d.mode), 4)];
    const bool front_active = d.mode == Mode::kDeceleration || d.mode == Mode::kWaiting || d.mode == Mode::kPassing;
    const bool side_active = d.mode == Mode::kLimitedNavigation;
    const SelectorParams& p = selector_.params();
    visualization_msgs::MarkerArray arr;
    arr.markers.push_back(sector(now, 0, p.front_delta_min, 2.0 * M_PI - p.front_delta_min, c[0], c[1], c[2],
                                 front_active ? 0.45 : 0.15));
    arr.markers.push_back(
        sector(now, 1, p.roi_delta_min, p.front_delta_min, c[0], c[1], c[2], side_active ? 0.45 : 0.15));
    arr.markers.push_back(sector(now, 2, 2.0 * M_PI - p.front_delta_min, 2.0 * M_PI - p.roi_delta_min, c[0], c[1], c[2],
                                 side_active ? 0.45 : 0.15));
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
    if (d.mode == Mode::kPassing && d.obstacle_id >= 0)
      text.text += std::string(d.pass_side > 0 ? " (left of " : " (right of ") + std::to_string(d.obstacle_id) + ")";
    arr.markers.push_back(text);
    marker_pub_.publish(arr);
  }

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
  {
    // Called from timerCb with mutex_ held.
    using diagnostic_msgs::DiagnosticStatus;
    if (last_.input_problem != InputProblem::kNone)  // failing safe on missing, stale or unusable inputs
      stat.summary(DiagnosticStatus::WARN, last_.reason);
    else
      stat.summary(DiagnosticStatus::OK, last_.reason);
    stat.add("mode", modeName(last_.mode));
    stat.add("speed_scale", last_.speed_scale);
    stat.add("hold", last_.hold);
    stat.add("obstacle_id", last_.obstacle_id);
    stat.add("field", fieldName(last_.field));
    stat.add("nearest obstacle to a swept body [m]", last_.body_distance);
    stat.add("sweep from", last_.swept_plan ? "NMPC plan" : "velocities");
    stat.add("passing side",
             last_.pass_side > 0 ? "left of the person" : (last_.pass_side < 0 ? "right of the person" : "-"));
    stat.add("passing room [m]", last_.pass_room);
    stat.add("map for passing", input_.map
                                    ? std::to_string(input_.map->width) + " x " + std::to_string(input_.map->height)
                                    : std::string("none (people are not passed)"));
    stat.add("obstacle age [s]", input_.have_obstacles ? input_.now - input_.obstacles_stamp : -1.0);
    stat.add("state age [s]", input_.have_state ? input_.now - input_.state_stamp : -1.0);
  }

  std::mutex mutex_;
  BehaviorSelector selector_;
  SelectorInput input_;
  Decision last_;
  Mode published_mode_{ static_cast<Mode>(255) };
  std::string marker_frame_;
  ros::Publisher behavior_pub_, marker_pub_;
  ros::Subscriber obstacles_sub_, state_sub_, status_sub_, leader_plan_sub_, follower_plan_sub_, map_sub_, route_sub_;
  PlanMsg leader_plan_, follower_plan_;
  ros::Timer timer_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<FsaConfig>> reconfigure_;
};

}  // namespace trolley_fsa

PLUGINLIB_EXPORT_CLASS(trolley_fsa::FsaNodelet, nodelet::Nodelet)
