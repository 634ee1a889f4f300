/// @file sim_loop.cpp
/// SimNodelet's simulation loop (its own thread): waits for the controller and the drivers
/// (lock-step), steps the core, publishes the streams at their rates and paces the wall clock.

#include "sim_nodelet.h"

namespace trolley_sim
{

void SimNodelet::run()
{
  const double dt = sim_->params().dt;
  const int n_lidar = periodSteps(sim_->params().lidar.rate, dt);
  const int n_loc = periodSteps(sim_->params().localization.rate, dt);
  const int n_clock = node_.clock_rate > 0.0 ? periodSteps(node_.clock_rate, dt) : 1;
  const int n_odom = periodSteps(node_.odom_rate, dt);
  const int n_wheels = periodSteps(node_.wheel_state_rate, dt);
  const int n_truth = periodSteps(node_.ground_truth_rate, dt);
  const int n_people = periodSteps(node_.pedestrians_rate, dt);
  const int n_markers = periodSteps(node_.markers_rate, dt);
  auto due = [](uint64_t step, int n) { return n > 0 && step % static_cast<uint64_t>(n) == 0; };
  std::vector<LidarPoint> points;
  Pacer pacer(node_.real_time_factor);
  pacer.start(wallSeconds());
  double t = 0.0;
  while (!stop_ && ros::ok())
  {
    const ros::WallTime wait_start = ros::WallTime::now();
    const bool engaged = node_.lockstep && waitForController(t);
    if (node_.lockstep && node_.drive_lockstep && !direct_)
      waitForDrivers(t);
    pacer.waited((ros::WallTime::now() - wait_start).toSec());
    std::vector<Event> events;
    uint64_t step;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      sim_->step();
      step = sim_->steps();
      t = sim_->time();
      events = sim_->takeEvents();
    }
    if (due(step, n_clock))
    {
      rosgraph_msgs::Clock clock;
      clock.clock = stamp(t);
      clock_pub_.publish(clock);
    }
    sim_time_ = t;
    detached_ = !sim_->stack().attached && sim_->params().stack.enabled;
    for (const Event& e : events)
      publishEvent(e);
    if (direct_ && due(step, n_odom))
      publishOdometry(t);
    if (due(step, n_wheels))
      publishWheels(t);
    if (due(step, n_truth))
      publishTruth(t);
    if (due(step, n_people))
      publishPeople(t);
    if (due(step, n_markers))
      publishMarkers(t);
    if (due(step, n_loc))
      sampleLocalization(t);
    publishPendingLocalization(t);
    if (node_.publish_goal && !goal_sent_ && t >= node_.goal_delay)
      publishGoal(t);
    if (due(step, n_lidar))
    {
      const ros::WallTime w0 = ros::WallTime::now();
      for (std::size_t i = 0; i < 2; ++i)
      {
        bool ok;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          ok = sim_->scan(static_cast<RobotId>(i), points);
        }
        if (ok && io_[i].lidar_pub.getNumSubscribers() > 0)
          publishCloud(i, t, points);
      }
      lidar_ms_ = 0.5 * (ros::WallTime::now() - w0).toSec() * 1000.0;
    }
    // Pace: sim time t should be reached at anchor + (t - anchor_sim) / rtf of wall time (pacing.h).
    const double now = wallSeconds();
    const Pacer::Window w = pacer.window(now, t);
    if (w.closed)
    {
      achieved_rtf_ = w.achieved_rtf;
      controller_wait_share_ = w.wait_share;
    }
    const Pacer::Decision d = pacer.pace(now, t, node_.lockstep, engaged);
    if (d.action == Pacer::Action::kSleep)
      ros::WallDuration(d.sleep).sleep();
  }
}

void SimNodelet::publishEvent(const Event& e)
{
  events_pub_.publish(toMsg(e, stamp(e.time)));
  if (e.type == Event::Type::Runaway)
    NODELET_ERROR("trolley_sim: t = %.2f s: %s", e.time, e.description.c_str());
  else if (e.type == Event::Type::Collision || e.type == Event::Type::Detached || e.type == Event::Type::DriveStopped)
    NODELET_WARN("trolley_sim: t = %.2f s: %s", e.time, e.description.c_str());
  else
    NODELET_INFO("trolley_sim: t = %.2f s: %s", e.time, e.description.c_str());
}

void SimNodelet::publishGoal(double t)
{
  geometry_msgs::PoseStamped g;
  g.header.stamp = stamp(t);
  g.header.frame_id = "map";
  g.pose.position.x = scenario_.goal.x;
  g.pose.position.y = scenario_.goal.y;
  g.pose.orientation = yawToMsg(scenario_.goal.yaw);
  goal_pub_.publish(g);
  goal_sent_ = true;
  NODELET_INFO("trolley_sim: sent the scenario goal (%.2f, %.2f, %.3f) on /trolley/goal", scenario_.goal.x,
               scenario_.goal.y, scenario_.goal.yaw);
}

void SimNodelet::publishOdometry(double t)
{
  for (std::size_t i = 0; i < 2; ++i)
  {
    RobotState s;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      s = sim_->robot(static_cast<RobotId>(i));
    }
    const nav_msgs::Odometry m = toOdometry(s, io_[i].name, stamp(t));
    io_[i].odom_pub.publish(m);
    geometry_msgs::TransformStamped tf;
    tf.header = m.header;
    tf.child_frame_id = m.child_frame_id;
    tf.transform.translation.x = s.odom.x;
    tf.transform.translation.y = s.odom.y;
    tf.transform.rotation = m.pose.pose.orientation;
    tf_broadcaster_.sendTransform(tf);
  }
}

void SimNodelet::publishWheels(double t)
{
  for (std::size_t i = 0; i < 2; ++i)
  {
    RobotState s;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      s = sim_->robot(static_cast<RobotId>(i));
    }
    io_[i].wheels_pub.publish(toWheelState(s, io_[i].name, stamp(t)));
  }
}

void SimNodelet::publishTruth(double t)
{
  RobotState L, F;
  StackState st;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    L = sim_->robot(RobotId::Leader);
    F = sim_->robot(RobotId::Follower);
    st = sim_->stack();
  }
  const trolley_msgs::AssemblyState m = toTruth(L, F, st, stamp(t));
  truth_pub_.publish(m);
  // The stack as a tf link (truth) for rviz.
  geometry_msgs::TransformStamped tf;
  tf.header = m.header;
  tf.child_frame_id = "sim/stack";
  tf.transform.translation.x = st.body.centre.x;
  tf.transform.translation.y = st.body.centre.y;
  tf.transform.rotation = yawToMsg(st.body.yaw);
  tf_broadcaster_.sendTransform(tf);
}

void SimNodelet::publishPeople(double t)
{
  std::lock_guard<std::mutex> lock(mutex_);
  people_pub_.publish(toObstacles(sim_->people(), sim_->params().people.radius, stamp(t)));
}

void SimNodelet::publishMarkers(double t)
{
  if (markers_pub_.getNumSubscribers() == 0)
    return;
  std::lock_guard<std::mutex> lock(mutex_);
  markers_pub_.publish(toMarkers(*sim_, stamp(t), 3.0 / std::max(node_.markers_rate, 1e-3)));
}

void SimNodelet::sampleLocalization(double t)
{
  const LocalizationParams& lp = sim_->params().localization;
  for (std::size_t i = 0; i < 2; ++i)
  {
    PendingLocalization pending;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!sim_->localize(static_cast<RobotId>(i), pending.estimate))
        continue;
      pending.have_odom = direct_;
      pending.odom = sim_->robot(static_cast<RobotId>(i)).odom;
    }
    pending.publish_at = t + lp.latency;
    pending.stamp = t;
    pending.robot = i;
    pending_.push(pending);
  }
}

void SimNodelet::publishPendingLocalization(double t)
{
  const LocalizationParams& lp = sim_->params().localization;
  PendingLocalization p;
  while (pending_.pop(t, p) == LocalizationQueue::Pop::kDue)
  {
    const geometry_msgs::PoseWithCovarianceStamped msg = toLocalization(p, lp, stamp(p.stamp));
    io_[p.robot].loc_pub.publish(msg);
    if (!node_.publish_map_odom_tf)
      continue;
    // As AMCL: map -> odom = (map -> base_link estimate) * (odom -> base_link at that time)^-1.
    const std::string odom = io_[p.robot].name + "/odom", base = io_[p.robot].name + "/base_link";
    tf2::Transform odom_base = toTf(p.odom);
    if (!p.have_odom)
    {
      try
      {
        geometry_msgs::TransformStamped ob;
        if (tf_buffer_->canTransform(odom, base, msg.header.stamp))
          ob = tf_buffer_->lookupTransform(odom, base, msg.header.stamp);
        else
          ob = tf_buffer_->lookupTransform(odom, base, ros::Time(0));  // latest: the driver lags
        tf2::fromMsg(ob.transform, odom_base);
      }
      catch (const tf2::TransformException& e)
      {
        NODELET_WARN_THROTTLE(2.0, "trolley_sim: no %s -> %s from the base driver yet (%s); map -> odom not published",
                              odom.c_str(), base.c_str(), e.what());
        continue;
      }
    }
    tf2::Transform map_base;
    tf2::fromMsg(msg.pose.pose, map_base);
    const tf2::Transform map_odom = map_base * odom_base.inverse();
    geometry_msgs::TransformStamped tf;
    tf.header.stamp = stamp(t + node_.transform_tolerance);
    tf.header.frame_id = "map";
    tf.child_frame_id = odom;
    tf.transform = tf2::toMsg(map_odom);
    tf_broadcaster_.sendTransform(tf);
  }
}

void SimNodelet::publishCloud(std::size_t i, double t, const std::vector<LidarPoint>& pts)
{
  // Published as a shared pointer: zero-copy to nodelets in the same manager.
  boost::shared_ptr<sensor_msgs::PointCloud2> msg = boost::make_shared<sensor_msgs::PointCloud2>();
  toCloud(pts, io_[i].name + "/lidar", stamp(t), *msg);
  io_[i].lidar_pub.publish(boost::shared_ptr<const sensor_msgs::PointCloud2>(msg));
}

}  // namespace trolley_sim
