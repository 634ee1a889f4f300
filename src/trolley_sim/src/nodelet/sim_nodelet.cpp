/// @file sim_nodelet.cpp
/// trolley_sim/SimNodelet: runs the simulator core on its own thread, publishes /clock at a
/// configurable real-time factor, and adapts the core's inputs and outputs to ROS (see
/// config/sim.yaml and the package README for topics and parameters). No physics here.

#include "sim_nodelet.h"

#include "trolley_common/ros_param_table.h"

#include <pluginlib/class_list_macros.hpp>

namespace trolley_sim
{

namespace
{
/// The nodelet's own keys (config/sim.yaml, beside the SimParams table of sim_params.h).
const trolley::ParamTable<SimNodeParams>& nodeParamTable()
{
  using N = SimNodeParams;
  using L = DriveLockstep::Params;
  using trolley::Bounds;
  static const auto t =
      trolley::ParamTable<N>()
          .add("scenario_file", &N::scenario_file, "scenario YAML")
          .add("maps_dir", &N::maps_dir, "where the scenario's map is looked up")
          .add("mode", &N::mode, "direct: cmd_vel moves the robots; driver: the drive emulators' wheel commands",
               trolley::oneOf({ "direct", "driver" }))
          .add("real_time_factor", &N::real_time_factor, "-", "sim time per wall time, 0 = as fast as possible",
               Bounds::nonNegative())
          .add("start_time", &N::start_time, "s", "ROS time of the scenario start", Bounds::nonNegative())
          .add("clock_rate", &N::clock_rate, "Hz", "/clock rate, 0 = every step", Bounds::nonNegative())
          .add("odom_rate", &N::odom_rate, "Hz", "direct mode odometry, 0 = off", Bounds::nonNegative())
          .add("wheel_state_rate", &N::wheel_state_rate, "Hz", "wheels/state, 0 = off", Bounds::nonNegative())
          .add("ground_truth_rate", &N::ground_truth_rate, "Hz", "/sim/ground_truth, 0 = off", Bounds::nonNegative())
          .add("pedestrians_rate", &N::pedestrians_rate, "Hz", "/sim/pedestrians, 0 = off", Bounds::nonNegative())
          .add("markers_rate", &N::markers_rate, "Hz", "/sim/markers, 0 = off", Bounds::nonNegative())
          .add("transform_tolerance", &N::transform_tolerance, "s", "map -> odom stamped this far ahead",
               Bounds::nonNegative())
          .add("publish_map_odom_tf", &N::publish_map_odom_tf, "publish map -> <robot>/odom")
          .add("publish_goal", &N::publish_goal, "send the scenario's goal on /trolley/goal")
          .add("built_map", &N::built_map,
               "/map was built from a drive (trolley_mapping): it differs from the scenario's map by design")
          .add("goal_delay", &N::goal_delay, "s", "sim time before the goal is sent", Bounds::nonNegative())
          .add("lockstep", &N::lockstep, "lock-step with the controller's cycles")
          .add("lockstep_topic", &N::lockstep_topic, "the controller's cycle messages (NmpcStatus)")
          .add("lockstep_timeout", &N::lockstep_timeout, "s", "wall time without a cycle before running free",
               Bounds::positive())
          .add("lockstep_latency", &N::lockstep_latency, "s", "sim time allowed past the controller's next cycle",
               Bounds::nonNegative())
          .add("drive_lockstep", &N::drive_lockstep, "driver mode with lockstep: also wait for the base drivers")
          .add("drive_lockstep_lag", &N::drive, &L::lag, "s", "sim time allowed past a live driver's odometry",
               Bounds::positive())
          .add("drive_lockstep_timeout", &N::drive, &L::timeout, "s", "wall time before a silent driver is given up",
               Bounds::positive())
          .add("check_map", &N::check_map, "compare /map with the scenario's map");
  return t;
}

}  // namespace

void SimNodelet::onInit()
{
  ros::NodeHandle& nh = getMTNodeHandle();
  ros::NodeHandle& pnh = getMTPrivateNodeHandle();
  std::unique_ptr<Simulator> sim;
  // Any invalid configuration is fatal: FATAL naming the file or key, then the exception leaves
  // onInit, the manager's load_nodelet fails and the spawner exits non-zero (no /clock is ever
  // published, so nothing would run anyway).
  try
  {
    SimParams params = trolley::loadParams(pnh, simParamTable());
    params.validate();
    node_ = trolley::loadParams(pnh, nodeParamTable());
    const trolley::AssemblyParams assembly = trolley::loadAssembly();
    SimSetup setup = loadSetup(node_.scenario_file, node_.maps_dir);
    scenario_ = setup.scenario;
    map_path_ = setup.map_path;
    if (scenario_.trolley_count != assembly.trolley_count)
      NODELET_WARN("scenario '%s' asks for %d trolleys but /trolley/assembly/trolley_count is %d: simulating %d "
                   "(set the assembly from the scenario at launch)",
                   scenario_.name.c_str(), scenario_.trolley_count, assembly.trolley_count, assembly.trolley_count);
    sim = std::make_unique<Simulator>(
        params, assembly, scenario_,
        World(setup.grid, params.wall_height, params.occupied_threshold, params.unknown_is_obstacle));
    sim->setActuation(node_.mode == "driver" ? ActuationMode::Driver : ActuationMode::Direct);
    drive_lockstep_ = DriveLockstep(node_.drive);
    controller_lockstep_ = ControllerLockstep(node_.lockstep_latency);
  }
  catch (const std::exception& e)
  {
    NODELET_FATAL("trolley_sim: not starting: %s", e.what());
    throw std::runtime_error(std::string("trolley_sim: invalid configuration: ") + e.what());
  }
  sim_ = std::move(sim);
  direct_ = sim_->actuation() == ActuationMode::Direct;

  clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  truth_pub_ = nh.advertise<trolley_msgs::AssemblyState>("/sim/ground_truth", 10);
  people_pub_ = nh.advertise<trolley_msgs::ObstacleArray>("/sim/pedestrians", 10);
  events_pub_ = nh.advertise<trolley_msgs::SimEvent>("/sim/events", 100);
  markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("/sim/markers", 2);
  if (node_.publish_goal)
    goal_pub_ = nh.advertise<geometry_msgs::PoseStamped>("/trolley/goal", 1, true);
  if (node_.lockstep)
    lockstep_sub_ = nh.subscribe<trolley_msgs::NmpcStatus>(
        node_.lockstep_topic, 10, [this](const trolley_msgs::NmpcStatusConstPtr& m) { onControllerCycle(*m); });
  if (!direct_)
  {
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(10.0));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
  }
  for (std::size_t i = 0; i < 2; ++i)
  {
    RobotIo& io = io_[i];
    io.name = robotName(static_cast<RobotId>(i));
    const std::string ns = "/" + io.name + "/";
    io.loc_pub = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>(ns + "localization/pose", 10);
    io.lidar_pub = nh.advertise<sensor_msgs::PointCloud2>(ns + "lidar/points", 2);
    // wheels/state in both modes: the drive emulator's encoders (driver mode) and the URDF's
    // wheel joints (trolley_description's joint_state_bridge) read it.
    io.wheels_pub = nh.advertise<sensor_msgs::JointState>(ns + "wheels/state", 20);
    if (direct_)
    {
      io.odom_pub = nh.advertise<nav_msgs::Odometry>(ns + "odom", 20);
      io.cmd_sub = nh.subscribe<geometry_msgs::Twist>(
          ns + "cmd_vel", 5, [this, i](const geometry_msgs::TwistConstPtr& m) { onCmdVel(i, *m); });
    }
    else
    {
      io.cmd_sub = nh.subscribe<sensor_msgs::JointState>(
          ns + "wheels/command", 5, [this, i](const sensor_msgs::JointStateConstPtr& m) { onWheels(i, *m); });
      // Runaway detection: the motion planner's commands and the base driver's odometry show
      // that the robot still has a controller (the wheels are moved by the drive emulator).
      io.cmd_vel_sub = nh.subscribe<geometry_msgs::Twist>(
          ns + "cmd_vel", 5, [this, i](const geometry_msgs::TwistConstPtr&) { heard(i, ControllerLink::CmdVel); });
      io.odom_sub = nh.subscribe<nav_msgs::Odometry>(ns + "odom", 5, [this, i](const nav_msgs::OdometryConstPtr& m) {
        heard(i, ControllerLink::DriverOdom);
        onDriverOdometry(i, m->header.stamp);
      });
    }
  }
  if (node_.check_map)
    map_sub_ = nh.subscribe<nav_msgs::OccupancyGrid>("/map", 1,
                                                     [this](const nav_msgs::OccupancyGridConstPtr& m) { onMap(*m); });
  diag_.setHardwareID("trolley_sim");
  diag_.add("simulator", this, &SimNodelet::diagnose);
  diag_timer_ = nh.createWallTimer(ros::WallDuration(1.0),
                                   [this](const ros::WallTimerEvent&) { diag_.force_update(); });
  NODELET_INFO("trolley_sim: scenario '%s', %s mode, real-time factor %g, dt %g s, %d LiDAR rings, %zu people%s",
               scenario_.name.c_str(), direct_ ? "direct" : "driver", node_.real_time_factor, sim_->params().dt,
               sim_->params().lidar.rings, sim_->people().size(),
               node_.lockstep ? (", lock-step with " + node_.lockstep_topic).c_str() : "");
  wall_start_ = ros::WallTime::now();
  thread_ = std::thread([this] { run(); });
}

void SimNodelet::onControllerCycle(const trolley_msgs::NmpcStatus& m)
{
  ControllerLockstep::Cycle c;
  {
    std::lock_guard<std::mutex> lock(lockstep_mutex_);
    c = controller_lockstep_.onCycle(!m.cycle_time.isZero(), m.cycle_time.toSec() - node_.start_time, m.period);
  }
  switch (c)
  {
    case ControllerLockstep::Cycle::kIgnored:
      NODELET_WARN_THROTTLE(5.0, "trolley_sim: lock-step message on %s without cycle_time/period ignored",
                            node_.lockstep_topic.c_str());
      return;
    case ControllerLockstep::Cycle::kEngaged:
      NODELET_INFO("trolley_sim: lock-step engaged at t = %.2f s (%.2f s of wall time since the start)",
                   sim_time_.load(), (ros::WallTime::now() - wall_start_).toSec());
      break;
    case ControllerLockstep::Cycle::kAdvanced:
      break;
  }
  lockstep_cv_.notify_all();
}

bool SimNodelet::waitForController(double t)
{
  std::unique_lock<std::mutex> lock(lockstep_mutex_);
  const ControllerLockstep::Gate g = controller_lockstep_.gate(t);
  if (g != ControllerLockstep::Gate::kWait)
    return g == ControllerLockstep::Gate::kClear;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(node_.lockstep_timeout);
  while (controller_lockstep_.gate(t) == ControllerLockstep::Gate::kWait && !stop_ && ros::ok())
    if (lockstep_cv_.wait_until(lock, deadline) == std::cv_status::timeout)
    {
      NODELET_WARN("trolley_sim: lock-step: no controller cycle on %s for %.1f s (wall) at t = %.2f s; "
                   "running free until it reports",
                   node_.lockstep_topic.c_str(), node_.lockstep_timeout, t);
      controller_lockstep_.giveUp();
      return false;
    }
  return true;
}

void SimNodelet::onDriverOdometry(std::size_t i, const ros::Time& stamp)
{
  {
    std::lock_guard<std::mutex> lock(lockstep_mutex_);
    drive_lockstep_.heard(i, stamp.toSec() - node_.start_time);
  }
  lockstep_cv_.notify_all();
}

void SimNodelet::waitForDrivers(double t)
{
  std::unique_lock<std::mutex> lock(lockstep_mutex_);
  for (std::size_t i = 0; i < 2; ++i)
  {
    if (!drive_lockstep_.mustWait(i, t))
      continue;
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration<double>(drive_lockstep_.params().timeout);
    while (drive_lockstep_.mustWait(i, t) && !stop_ && ros::ok())
      if (lockstep_cv_.wait_until(lock, deadline) == std::cv_status::timeout)
      {
        NODELET_WARN("trolley_sim: drive lock-step: no odometry from the %s base driver for %.2f s (wall) at "
                     "t = %.2f s; not waiting for it until it catches up",
                     io_[i].name.c_str(), drive_lockstep_.params().timeout, t);
        drive_lockstep_.giveUp(i);
        break;
      }
  }
}

void SimNodelet::heard(std::size_t i, ControllerLink link)
{
  std::lock_guard<std::mutex> lock(mutex_);
  sim_->heardController(static_cast<RobotId>(i), link);
}

void SimNodelet::onMap(const nav_msgs::OccupancyGrid& m)
{
  // The simulator's grid is immutable after construction: no lock needed.
  const MapComparison c = compareMaps(sim_->world().grid(), trolley::fromMsg(m));
  {
    std::lock_guard<std::mutex> lock(map_mutex_);
    map_status_ = c.matches() ? "matches " + map_path_ : "differs from " + map_path_ + ": " + c.message;
  }
  map_mismatch_ = !c.matches() && !node_.built_map;
  if (c.matches())
  {
    NODELET_INFO("trolley_sim: /map matches the scenario's map %s", map_path_.c_str());
    return;
  }
  if (node_.built_map)
  {
    // A map built from a drive: the simulator keeps the scenario's true walls, the stack runs on /map.
    NODELET_INFO("trolley_sim: /map is a built map (built_map true); it differs from the scenario's map %s: %s",
                 map_path_.c_str(), c.message.c_str());
    return;
  }
  NODELET_ERROR("trolley_sim: /map (from the map server) is not the scenario's map %s: %s. The simulated walls "
                "differ from what the planner, detectors and localizers see: start the map server with the "
                "scenario's map (sim.launch map:=...)",
                map_path_.c_str(), c.message.c_str());
  trolley_msgs::SimEvent e;
  e.header.stamp = ros::Time(node_.start_time + sim_time_.load());
  e.header.frame_id = "map";
  e.type = trolley_msgs::SimEvent::INFO;
  e.body_a = "map";
  e.description = "map mismatch: /map differs from the scenario's map " + map_path_ + ": " + c.message;
  events_pub_.publish(e);
}

void SimNodelet::onCmdVel(std::size_t i, const geometry_msgs::Twist& m)
{
  std::lock_guard<std::mutex> lock(mutex_);
  if (!sim_->commandVelocity(static_cast<RobotId>(i), m.linear.x, m.angular.z))
    NODELET_WARN_THROTTLE(1.0, "trolley_sim: non-finite cmd_vel for %s ignored", io_[i].name.c_str());
}

void SimNodelet::onWheels(std::size_t i, const sensor_msgs::JointState& m)
{
  const std::string left = io_[i].name + "/left_wheel_joint", right = io_[i].name + "/right_wheel_joint";
  int il = -1, ir = -1;
  for (std::size_t k = 0; k < m.name.size(); ++k)
  {
    if (m.name[k] == left)
      il = static_cast<int>(k);
    else if (m.name[k] == right)
      ir = static_cast<int>(k);
  }
  if (m.name.empty() && m.velocity.size() == 2)
  {
    il = 0;
    ir = 1;
  }
  if (il < 0 || ir < 0 || static_cast<std::size_t>(std::max(il, ir)) >= m.velocity.size())
  {
    NODELET_WARN_THROTTLE(1.0, "trolley_sim: %s/wheels/command needs velocities for %s and %s; ignored",
                          io_[i].name.c_str(), left.c_str(), right.c_str());
    return;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (!sim_->commandWheels(static_cast<RobotId>(i), m.velocity[static_cast<std::size_t>(il)],
                           m.velocity[static_cast<std::size_t>(ir)]))
    NODELET_WARN_THROTTLE(1.0, "trolley_sim: non-finite wheel command for %s ignored", io_[i].name.c_str());
}

void SimNodelet::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
{
  const double achieved = achieved_rtf_.load();
  std::string runaway, quick_stop;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t i = 0; i < 2; ++i)
    {
      const RobotState& r = sim_->robot(static_cast<RobotId>(i));
      if (r.runaway)
        runaway += (runaway.empty() ? "" : ", ") + io_[i].name;
      if (r.quick_stop && !direct_)
        quick_stop += (quick_stop.empty() ? "" : ", ") + io_[i].name;
    }
  }
  std::string map_status;
  {
    std::lock_guard<std::mutex> lock(map_mutex_);
    map_status = map_status_;
  }
  if (map_mismatch_.load())
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "/map is not the scenario's map");
  else if (!runaway.empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "runaway: " + runaway + " moving without a controller");
  else if (detached_.load())
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "the trolley stack detached");
  else if (node_.real_time_factor > 0.0 && achieved < 0.8 * node_.real_time_factor)
    stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "running at %.2fx, below the requested %.2fx", achieved,
                  node_.real_time_factor);
  else if (!quick_stop.empty())
    stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "drive quick stop (no wheel commands): " + quick_stop);
  else
    stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "running");
  stat.add("scenario", scenario_.name);
  stat.add("map", map_status);
  stat.add("sim time [s]", sim_time_.load());
  stat.add("requested real-time factor", node_.real_time_factor);
  stat.add("achieved real-time factor", achieved);
  stat.add("lidar ms per scan", lidar_ms_.load());
  // Lock-step: share of wall time the simulation waited for the controller's cycles (see
  // lockstep_latency in config/sim.yaml: the larger, the more the two overlap).
  stat.add("controller wait [% of wall time]", 100.0 * controller_wait_share_.load());
}

}  // namespace trolley_sim

PLUGINLIB_EXPORT_CLASS(trolley_sim::SimNodelet, nodelet::Nodelet)
