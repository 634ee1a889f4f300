/// @file sim_nodelet.cpp
/// trolley_sim/SimNodelet: runs the simulator core on its own thread, publishes /clock at a
/// configurable real-time factor, and adapts the core's inputs and outputs to ROS (see
/// config/sim.yaml and the package README for topics and parameters). No physics here.

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2/utils.h>
#include <tf2_geometry_msgs/tf2_geometry_msgs.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <trolley_msgs/AssemblyState.h>
#include <trolley_msgs/NmpcStatus.h>
#include <trolley_msgs/ObstacleArray.h>
#include <trolley_msgs/SimEvent.h>
#include <visualization_msgs/MarkerArray.h>

#include <boost/make_shared.hpp>
#include <boost/shared_ptr.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

#include "trolley_common/ros_conversions.h"
#include "trolley_common/ros_params.h"
#include "trolley_sim/drive_lockstep.h"
#include "trolley_sim/setup.h"
#include "trolley_sim/simulator.h"

namespace trolley_sim
{

namespace
{
/// Typed reads of private parameters: a key set with the wrong type, or a non-finite number, throws
/// std::invalid_argument naming the key (ros::NodeHandle::param would silently keep the default);
/// a key that is not set keeps the value given.
class ParamReader
{
public:
  explicit ParamReader(const ros::NodeHandle& nh) : nh_(nh) {}

  /// trolley::readParam (trolley_common/ros_params.h) for double, int, bool and std::string.
  template <typename T>
  void operator()(const std::string& key, T& v) const
  {
    trolley::readParam(nh_, key, v);
  }

private:
  const ros::NodeHandle& nh_;
};

/// Reads every SimParams field (the table of sim_params.h, keys as in config/sim.yaml) and validates.
SimParams loadParams(const ros::NodeHandle& nh)
{
  SimParams p;
  const ParamReader read(nh);
  visitParams(p, read);
  p.validate();
  return p;
}

geometry_msgs::Quaternion yawToMsg(double yaw)
{
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, yaw);
  return tf2::toMsg(q);
}

tf2::Transform toTf(const Pose2& p)
{
  tf2::Quaternion q;
  q.setRPY(0.0, 0.0, p.yaw);
  return tf2::Transform(q, tf2::Vector3(p.x, p.y, 0.0));
}

geometry_msgs::Pose2D toPose2D(const Pose2& p)
{
  geometry_msgs::Pose2D m;
  m.x = p.x;
  m.y = p.y;
  m.theta = p.yaw;
  return m;
}

/// Steps between two publications of a stream at `rate` [Hz] (>= 1).
int periodSteps(double rate, double dt)
{
  return rate > 0.0 ? std::max(1, static_cast<int>(std::lround(1.0 / (rate * dt)))) : 0;
}

/// A localization message waiting for its latency to pass.
struct PendingPose
{
  double publish_at{ 0.0 };
  std::size_t robot{ 0 };
  geometry_msgs::PoseWithCovarianceStamped msg;
  bool have_odom{ false };
  tf2::Transform odom_base;  ///< odom -> base_link at the measurement time (direct mode)
};
}  // namespace

class SimNodelet : public nodelet::Nodelet
{
public:
  ~SimNodelet() override
  {
    stop_ = true;
    lockstep_cv_.notify_all();
    if (thread_.joinable())
      thread_.join();
  }

private:
  struct RobotIo
  {
    std::string name;
    ros::Subscriber cmd_sub;
    ros::Subscriber cmd_vel_sub, odom_sub;  ///< driver mode: the controller's signs of life (runaway)
    ros::Publisher odom_pub, wheels_pub, loc_pub, lidar_pub;
  };

  void onInit() override
  {
    ros::NodeHandle& nh = getMTNodeHandle();
    ros::NodeHandle& pnh = getMTPrivateNodeHandle();
    std::unique_ptr<Simulator> sim;
    // Any invalid configuration is fatal: FATAL naming the file or key, then the exception leaves
    // onInit, the manager's load_nodelet fails and the spawner exits non-zero (no /clock is ever
    // published, so nothing would run anyway).
    try
    {
      const ParamReader read(pnh);
      const SimParams params = loadParams(pnh);
      const trolley::AssemblyParams assembly = trolley::loadAssembly();
      std::string scenario_file, maps_dir, mode = "direct";
      read("scenario_file", scenario_file);
      read("maps_dir", maps_dir);
      SimSetup setup = loadSetup(scenario_file, maps_dir);
      scenario_ = setup.scenario;
      map_path_ = setup.map_path;
      if (scenario_.trolley_count != assembly.trolley_count)
        NODELET_WARN("scenario '%s' asks for %d trolleys but /trolley/assembly/trolley_count is %d: simulating %d "
                     "(set the assembly from the scenario at launch)",
                     scenario_.name.c_str(), scenario_.trolley_count, assembly.trolley_count,
                     assembly.trolley_count);
      sim = std::make_unique<Simulator>(params, assembly, scenario_, World(setup.grid, params.wall_height,
                                                                            params.occupied_threshold,
                                                                            params.unknown_is_obstacle));
      read("mode", mode);
      if (mode == "direct")
        sim->setActuation(ActuationMode::Direct);
      else if (mode == "driver")
        sim->setActuation(ActuationMode::Driver);
      else
        throw std::invalid_argument("parameter '~mode' must be 'direct' or 'driver', got '" + mode + "'");
      read("real_time_factor", rtf_);
      if (rtf_ < 0.0)
        throw std::invalid_argument("parameter '~real_time_factor' must be >= 0 (0 = as fast as possible)");
      read("start_time", start_time_);
      if (start_time_ < 0.0)
        throw std::invalid_argument("parameter '~start_time' must be >= 0");
      read("clock_rate", clock_rate_);
      read("odom_rate", odom_rate_);
      read("wheel_state_rate", wheel_rate_);
      read("ground_truth_rate", truth_rate_);
      read("pedestrians_rate", people_rate_);
      read("markers_rate", markers_rate_);
      read("transform_tolerance", transform_tolerance_);
      read("publish_map_odom_tf", publish_map_odom_);
      read("publish_goal", publish_goal_);
      read("goal_delay", goal_delay_);
      read("lockstep", lockstep_);
      read("lockstep_topic", lockstep_topic_);
      read("lockstep_timeout", lockstep_timeout_);
      read("lockstep_latency", lockstep_latency_);
      read("drive_lockstep", drive_lockstep_on_);
      DriveLockstep::Params dl;
      read("drive_lockstep_lag", dl.lag);
      read("drive_lockstep_timeout", dl.timeout);
      if (!(dl.lag > 0.0))
        throw std::invalid_argument("parameter '~drive_lockstep_lag' must be > 0 [s]");
      if (!(dl.timeout > 0.0))
        throw std::invalid_argument("parameter '~drive_lockstep_timeout' must be > 0 [s of wall time]");
      drive_lockstep_ = DriveLockstep(dl);
      read("check_map", check_map_);
      if (lockstep_latency_ < 0.0)
        throw std::invalid_argument("parameter '~lockstep_latency' must be >= 0 [s]");
      if (lockstep_timeout_ <= 0.0)
        throw std::invalid_argument("parameter '~lockstep_timeout' must be > 0 [s of wall time]");
      if (goal_delay_ < 0.0)
        throw std::invalid_argument("parameter '~goal_delay' must be >= 0");
      if (transform_tolerance_ < 0.0)
        throw std::invalid_argument("parameter '~transform_tolerance' must be >= 0 [s]");
      for (double r : { clock_rate_, odom_rate_, wheel_rate_, truth_rate_, people_rate_, markers_rate_ })
        if (r < 0.0)
          throw std::invalid_argument("the '~*_rate' parameters must be >= 0 (0 = off)");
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
    if (publish_goal_)
      goal_pub_ = nh.advertise<geometry_msgs::PoseStamped>("/trolley/goal", 1, true);
    if (lockstep_)
      lockstep_sub_ = nh.subscribe<trolley_msgs::NmpcStatus>(lockstep_topic_, 10,
                                                             [this](const trolley_msgs::NmpcStatusConstPtr& m) {
                                                               onControllerCycle(*m);
                                                             });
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
    if (check_map_)
      map_sub_ = nh.subscribe<nav_msgs::OccupancyGrid>("/map", 1, [this](const nav_msgs::OccupancyGridConstPtr& m) {
        onMap(*m);
      });
    diag_.setHardwareID("trolley_sim");
    diag_.add("simulator", this, &SimNodelet::diagnose);
    diag_timer_ = nh.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) { diag_.force_update(); });
    NODELET_INFO("trolley_sim: scenario '%s', %s mode, real-time factor %g, dt %g s, %d LiDAR rings, %zu people%s",
                 scenario_.name.c_str(), direct_ ? "direct" : "driver", rtf_, sim_->params().dt,
                 sim_->params().lidar.rings, sim_->people().size(),
                 lockstep_ ? (", lock-step with " + lockstep_topic_).c_str() : "");
    wall_start_ = ros::WallTime::now();
    thread_ = std::thread([this] { run(); });
  }

  /// Lock-step: a controller cycle (NmpcStatus.cycle_time, period) has finished.
  void onControllerCycle(const trolley_msgs::NmpcStatus& m)
  {
    if (!std::isfinite(m.period) || m.period <= 0.0 || m.cycle_time.isZero())
    {
      NODELET_WARN_THROTTLE(5.0, "trolley_sim: lock-step message on %s without cycle_time/period ignored",
                            lockstep_topic_.c_str());
      return;
    }
    {
      std::lock_guard<std::mutex> lock(lockstep_mutex_);
      if (lockstep_until_ < 0.0)
        NODELET_INFO("trolley_sim: lock-step engaged at t = %.2f s (%.2f s of wall time since the start)",
                     sim_time_.load(), (ros::WallTime::now() - wall_start_).toSec());
      // Sim-relative time until which the simulation may run before the controller's next cycle.
      lockstep_until_ = std::max(lockstep_until_, m.cycle_time.toSec() - start_time_ + m.period + lockstep_latency_);
    }
    lockstep_cv_.notify_all();
  }

  /// Lock-step: before stepping past sim time t, waits (wall time) until the controller has run the
  /// cycle due at t, so that its solve time does not count as sim time and the real-time factor can
  /// exceed what the controller's wall-clock budget allows. Engaged from the first cycle seen; when the
  /// controller stays silent for lockstep_timeout, the simulation runs free (warning, at most real
  /// time) until it reports.
  /// Returns whether lock-step is engaged (after the wait).
  bool waitForController(double t)
  {
    std::unique_lock<std::mutex> lock(lockstep_mutex_);
    if (lockstep_until_ < 0.0 || t < lockstep_until_ - 1e-9)
      return lockstep_until_ >= 0.0;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(lockstep_timeout_);
    while (t >= lockstep_until_ - 1e-9 && !stop_ && ros::ok())
      if (lockstep_cv_.wait_until(lock, deadline) == std::cv_status::timeout)
      {
        NODELET_WARN("trolley_sim: lock-step: no controller cycle on %s for %.1f s (wall) at t = %.2f s; "
                     "running free until it reports",
                     lockstep_topic_.c_str(), lockstep_timeout_, t);
        lockstep_until_ = -1.0;
        return false;
      }
    return true;
  }

  /// Drive lock-step (drive_lockstep.h): a base driver's odometry is its sign of progress in sim time.
  void onDriverOdometry(std::size_t i, const ros::Time& stamp)
  {
    {
      std::lock_guard<std::mutex> lock(lockstep_mutex_);
      drive_lockstep_.heard(i, stamp.toSec() - start_time_);
    }
    lockstep_cv_.notify_all();
  }

  /// Drive lock-step: before stepping past sim time t, waits (wall time, at most
  /// drive_lockstep_timeout per driver) until each live base driver's odometry is within
  /// drive_lockstep_lag of t, so that a starved driver process is not taken for a dead one by the
  /// drives' sim-time supervision. A driver that stays silent is given up on (warning) until it catches up.
  void waitForDrivers(double t)
  {
    std::unique_lock<std::mutex> lock(lockstep_mutex_);
    for (std::size_t i = 0; i < 2; ++i)
    {
      if (!drive_lockstep_.mustWait(i, t))
        continue;
      const auto deadline =
          std::chrono::steady_clock::now() + std::chrono::duration<double>(drive_lockstep_.params().timeout);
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

  void heard(std::size_t i, ControllerLink link)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    sim_->heardController(static_cast<RobotId>(i), link);
  }

  /// The map server's /map must be the scenario's map the simulator simulates: else the planner,
  /// the obstacle detector and the localizers see other walls than the simulated LiDARs and bodies.
  void onMap(const nav_msgs::OccupancyGrid& m)
  {
    // The simulator's grid is immutable after construction: no lock needed.
    const MapComparison c = compareMaps(sim_->world().grid(), trolley::fromMsg(m));
    {
      std::lock_guard<std::mutex> lock(map_mutex_);
      map_status_ = c.matches() ? "matches " + map_path_ : "differs from " + map_path_ + ": " + c.message;
    }
    map_mismatch_ = !c.matches();
    if (c.matches())
    {
      NODELET_INFO("trolley_sim: /map matches the scenario's map %s", map_path_.c_str());
      return;
    }
    NODELET_ERROR("trolley_sim: /map (from the map server) is not the scenario's map %s: %s. The simulated walls "
                  "differ from what the planner, detectors and localizers see: start the map server with the "
                  "scenario's map (sim.launch map:=...)",
                  map_path_.c_str(), c.message.c_str());
    trolley_msgs::SimEvent e;
    e.header.stamp = ros::Time(start_time_ + sim_time_.load());
    e.header.frame_id = "map";
    e.type = trolley_msgs::SimEvent::INFO;
    e.body_a = "map";
    e.description = "map mismatch: /map differs from the scenario's map " + map_path_ + ": " + c.message;
    events_pub_.publish(e);
  }

  void onCmdVel(std::size_t i, const geometry_msgs::Twist& m)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!sim_->commandVelocity(static_cast<RobotId>(i), m.linear.x, m.angular.z))
      NODELET_WARN_THROTTLE(1.0, "trolley_sim: non-finite cmd_vel for %s ignored", io_[i].name.c_str());
  }

  void onWheels(std::size_t i, const sensor_msgs::JointState& m)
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

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat)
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
    else if (rtf_ > 0.0 && achieved < 0.8 * rtf_)
      stat.summaryf(diagnostic_msgs::DiagnosticStatus::WARN, "running at %.2fx, below the requested %.2fx", achieved,
                    rtf_);
    else if (!quick_stop.empty())
      stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "drive quick stop (no wheel commands): " + quick_stop);
    else
      stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "running");
    stat.add("scenario", scenario_.name);
    stat.add("map", map_status);
    stat.add("sim time [s]", sim_time_.load());
    stat.add("requested real-time factor", rtf_);
    stat.add("achieved real-time factor", achieved);
    stat.add("lidar ms per scan", lidar_ms_.load());
    // Lock-step: share of wall time the simulation waited for the controller's cycles (see
    // lockstep_latency in config/sim.yaml: the larger, the more the two overlap).
    stat.add("controller wait [% of wall time]", 100.0 * controller_wait_share_.load());
  }

  ros::Time stamp(double t) const { return ros::Time(start_time_ + t); }

  /// The simulation loop (its own thread): step, publish, pace.
  void run()
  {
    const double dt = sim_->params().dt;
    const int n_lidar = periodSteps(sim_->params().lidar.rate, dt);
    const int n_loc = periodSteps(sim_->params().localization.rate, dt);
    const int n_clock = clock_rate_ > 0.0 ? periodSteps(clock_rate_, dt) : 1;
    const int n_odom = periodSteps(odom_rate_, dt);
    const int n_wheels = periodSteps(wheel_rate_, dt);
    const int n_truth = periodSteps(truth_rate_, dt);
    const int n_people = periodSteps(people_rate_, dt);
    const int n_markers = periodSteps(markers_rate_, dt);
    auto due = [](uint64_t step, int n) { return n > 0 && step % static_cast<uint64_t>(n) == 0; };
    std::vector<LidarPoint> points;
    ros::WallTime anchor_wall = ros::WallTime::now();
    double anchor_sim = 0.0;
    ros::WallTime rtf_wall = anchor_wall;
    double rtf_sim = 0.0;
    double t = 0.0;
    double waited = 0.0;  // wall time spent waiting for the controller in the current 1 s window [s]
    while (!stop_ && ros::ok())
    {
      const ros::WallTime wait_start = ros::WallTime::now();
      const bool engaged = lockstep_ && waitForController(t);
      if (lockstep_ && drive_lockstep_on_ && !direct_)
        waitForDrivers(t);
      waited += (ros::WallTime::now() - wait_start).toSec();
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
      if (publish_goal_ && !goal_sent_ && t >= goal_delay_)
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
      // Pace: sim time t should be reached at anchor + (t - anchor_sim) / rtf of wall time.
      const ros::WallTime now = ros::WallTime::now();
      if ((now - rtf_wall).toSec() >= 1.0)
      {
        achieved_rtf_ = (t - rtf_sim) / (now - rtf_wall).toSec();
        controller_wait_share_ = waited / (now - rtf_wall).toSec();
        waited = 0.0;
        rtf_wall = now;
        rtf_sim = t;
      }
      // Lock-step not engaged (the controller is not up yet, or silent): at most real time, so that
      // nodes starting up (nodelet loading, service calls with timeouts) are not outrun.
      const double rtf = lockstep_ && !engaged ? (rtf_ > 0.0 ? std::min(rtf_, 1.0) : 1.0) : rtf_;
      if (rtf != pace_rtf_)
      {
        pace_rtf_ = rtf;
        anchor_wall = now;
        anchor_sim = t;
      }
      if (rtf > 0.0)
      {
        const ros::WallTime target = anchor_wall + ros::WallDuration((t - anchor_sim) / rtf);
        if (target > now)
          (target - now).sleep();
        else if ((now - target).toSec() > 0.5)
        {
          // Far behind (the machine is loaded): re-anchor instead of sprinting to catch up.
          anchor_wall = now;
          anchor_sim = t;
        }
      }
    }
  }

  void publishEvent(const Event& e)
  {
    trolley_msgs::SimEvent m;
    m.header.stamp = stamp(e.time);
    m.header.frame_id = "map";
    switch (e.type)
    {
      case Event::Type::Collision:
        m.type = trolley_msgs::SimEvent::COLLISION;
        break;
      case Event::Type::Detached:
        m.type = trolley_msgs::SimEvent::DETACHED;
        break;
      case Event::Type::FaultInjected:
        m.type = trolley_msgs::SimEvent::FAULT_INJECTED;
        break;
      case Event::Type::Info:
        m.type = trolley_msgs::SimEvent::INFO;
        break;
      case Event::Type::DriveStopped:
        m.type = trolley_msgs::SimEvent::DRIVE_STOPPED;
        break;
      case Event::Type::Runaway:
        m.type = trolley_msgs::SimEvent::RUNAWAY;
        break;
    }
    m.body_a = e.body_a;
    m.body_b = e.body_b;
    m.position.x = e.where.x;
    m.position.y = e.where.y;
    m.value = e.value;
    m.description = e.description;
    events_pub_.publish(m);
    if (e.type == Event::Type::Runaway)
      NODELET_ERROR("trolley_sim: t = %.2f s: %s", e.time, e.description.c_str());
    else if (e.type == Event::Type::Collision || e.type == Event::Type::Detached ||
             e.type == Event::Type::DriveStopped)
      NODELET_WARN("trolley_sim: t = %.2f s: %s", e.time, e.description.c_str());
    else
      NODELET_INFO("trolley_sim: t = %.2f s: %s", e.time, e.description.c_str());
  }

  void publishGoal(double t)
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

  void publishOdometry(double t)
  {
    for (std::size_t i = 0; i < 2; ++i)
    {
      RobotState s;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        s = sim_->robot(static_cast<RobotId>(i));
      }
      const std::string odom = io_[i].name + "/odom", base = io_[i].name + "/base_link";
      nav_msgs::Odometry m;
      m.header.stamp = stamp(t);
      m.header.frame_id = odom;
      m.child_frame_id = base;
      m.pose.pose.position.x = s.odom.x;
      m.pose.pose.position.y = s.odom.y;
      m.pose.pose.orientation = yawToMsg(s.odom.yaw);
      m.twist.twist.linear.x = s.odom_v;
      m.twist.twist.angular.z = s.odom_omega;
      // Growing with distance in reality; constant small values as a driver would report.
      for (int k : { 0, 7, 14, 21, 28, 35 })
      {
        m.pose.covariance[static_cast<std::size_t>(k)] = 1e-3;
        m.twist.covariance[static_cast<std::size_t>(k)] = 1e-3;
      }
      io_[i].odom_pub.publish(m);
      geometry_msgs::TransformStamped tf;
      tf.header = m.header;
      tf.child_frame_id = base;
      tf.transform.translation.x = s.odom.x;
      tf.transform.translation.y = s.odom.y;
      tf.transform.rotation = m.pose.pose.orientation;
      tf_broadcaster_.sendTransform(tf);
    }
  }

  void publishWheels(double t)
  {
    for (std::size_t i = 0; i < 2; ++i)
    {
      RobotState s;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        s = sim_->robot(static_cast<RobotId>(i));
      }
      sensor_msgs::JointState m;
      m.header.stamp = stamp(t);
      m.name = { io_[i].name + "/left_wheel_joint", io_[i].name + "/right_wheel_joint" };
      m.position = { s.wheel_pos[0], s.wheel_pos[1] };
      m.velocity = { s.wheel_vel[0], s.wheel_vel[1] };
      io_[i].wheels_pub.publish(m);
    }
  }

  void publishTruth(double t)
  {
    RobotState L, F;
    StackState st;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      L = sim_->robot(RobotId::Leader);
      F = sim_->robot(RobotId::Follower);
      st = sim_->stack();
    }
    trolley_msgs::AssemblyState m;
    m.header.stamp = stamp(t);
    m.header.frame_id = "map";
    m.leader = toPose2D(L.pose);
    m.follower = toPose2D(F.pose);
    m.reference.x = 0.5 * (L.pose.x + F.pose.x);
    m.reference.y = 0.5 * (L.pose.y + F.pose.y);
    m.reference.theta = std::atan2(L.pose.y - F.pose.y, L.pose.x - F.pose.x);
    m.v_leader = L.v;
    m.omega_leader = L.omega;
    m.v_follower = F.v;
    m.omega_follower = F.omega;
    m.l = st.l;
    m.r = st.r;
    m.e_p = st.e_p;
    m.phi_leader = st.phi_leader;
    m.phi_follower = st.phi_follower;
    m.valid = true;
    m.status = st.attached ? "ground truth" : "ground truth: stack detached";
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

  void publishPeople(double t)
  {
    trolley_msgs::ObstacleArray m;
    m.header.stamp = stamp(t);
    m.header.frame_id = "map";
    std::lock_guard<std::mutex> lock(mutex_);
    for (const Person& p : sim_->people())
    {
      if (p.gone)
        continue;
      trolley_msgs::Obstacle o;
      o.id = static_cast<uint32_t>(p.id);
      o.classification = trolley_msgs::Obstacle::CLASS_PERSON;
      o.position.x = p.position.x;
      o.position.y = p.position.y;
      o.velocity.x = p.velocity.x;
      o.velocity.y = p.velocity.y;
      o.radius = sim_->params().people.radius;
      o.confidence = 1.0;
      m.obstacles.push_back(o);
    }
    people_pub_.publish(m);
  }

  void publishMarkers(double t)
  {
    if (markers_pub_.getNumSubscribers() == 0)
      return;
    visualization_msgs::MarkerArray arr;
    auto base = [&](const char* ns, int id, int type) {
      visualization_msgs::Marker mk;
      mk.header.stamp = stamp(t);
      mk.header.frame_id = "map";
      mk.ns = ns;
      mk.id = id;
      mk.type = type;
      mk.action = visualization_msgs::Marker::ADD;
      mk.lifetime = ros::Duration(3.0 / std::max(markers_rate_, 1e-3));
      mk.color.a = 0.8f;
      return mk;
    };
    std::lock_guard<std::mutex> lock(mutex_);
    const trolley::AssemblyParams& a = sim_->assembly();
    int id = 0;
    for (const Person& p : sim_->people())
    {
      auto mk = base("people", id++, visualization_msgs::Marker::CYLINDER);
      if (p.gone)
        mk.action = visualization_msgs::Marker::DELETE;
      mk.pose.position.x = p.position.x;
      mk.pose.position.y = p.position.y;
      mk.pose.position.z = 0.5 * sim_->params().people.height;
      mk.pose.orientation.w = 1.0;
      mk.scale.x = mk.scale.y = 2.0 * sim_->params().people.radius;
      mk.scale.z = sim_->params().people.height;
      mk.color.r = mk.color.g = mk.color.b = 0.5f;
      arr.markers.push_back(mk);
    }
    const StackState& st = sim_->stack();
    auto box = [&](const char* ns, int bid, const OrientedBox& b, double h, float r, float g, float bl) {
      auto mk = base(ns, bid, visualization_msgs::Marker::CUBE);
      mk.pose.position.x = b.centre.x;
      mk.pose.position.y = b.centre.y;
      mk.pose.position.z = 0.5 * h;
      mk.pose.orientation = yawToMsg(b.yaw);
      mk.scale.x = 2.0 * b.half_length;
      mk.scale.y = 2.0 * b.half_width;
      mk.scale.z = h;
      mk.color.r = r;
      mk.color.g = g;
      mk.color.b = bl;
      arr.markers.push_back(mk);
    };
    box("stack", 0, st.body, a.trolley_height, st.attached ? 0.1f : 1.0f, st.attached ? 0.8f : 0.1f, 0.1f);
    box("robots", 0, sim_->robotBody(RobotId::Leader), sim_->params().robot.height, 0.1f, 0.3f, 1.0f);
    box("robots", 1, sim_->robotBody(RobotId::Follower), sim_->params().robot.height, 1.0f, 0.2f, 0.2f);
    auto mk = base("marker", 0, visualization_msgs::Marker::CYLINDER);
    mk.pose.position.x = sim_->robot(RobotId::Leader).pose.x;
    mk.pose.position.y = sim_->robot(RobotId::Leader).pose.y;
    mk.pose.position.z = 0.5 * (a.marker_z_min + a.marker_z_max);
    mk.pose.orientation.w = 1.0;
    mk.scale.x = mk.scale.y = 2.0 * a.marker_radius;
    mk.scale.z = a.marker_z_max - a.marker_z_min;
    mk.color.r = mk.color.g = 1.0f;
    arr.markers.push_back(mk);
    markers_pub_.publish(arr);
  }

  void sampleLocalization(double t)
  {
    const LocalizationParams& lp = sim_->params().localization;
    for (std::size_t i = 0; i < 2; ++i)
    {
      Pose2 est;
      PendingPose pending;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!sim_->localize(static_cast<RobotId>(i), est))
          continue;
        const Pose2& o = sim_->robot(static_cast<RobotId>(i)).odom;
        pending.have_odom = direct_;
        pending.odom_base = toTf(o);
      }
      pending.publish_at = t + lp.latency;
      pending.robot = i;
      auto& m = pending.msg;
      m.header.stamp = stamp(t);
      m.header.frame_id = "map";
      m.pose.pose.position.x = est.x;
      m.pose.pose.position.y = est.y;
      m.pose.pose.orientation = yawToMsg(est.yaw);
      const double sp = std::max(lp.position_sigma, 1e-3), sy = std::max(lp.yaw_sigma, 1e-3);
      m.pose.covariance[0] = m.pose.covariance[7] = sp * sp;
      m.pose.covariance[14] = m.pose.covariance[21] = m.pose.covariance[28] = 1e6;  // z, roll, pitch unused
      m.pose.covariance[35] = sy * sy;
      pending_.push_back(pending);
    }
  }

  void publishPendingLocalization(double t)
  {
    while (!pending_.empty() && pending_.front().publish_at <= t + 1e-9)
    {
      const PendingPose p = pending_.front();
      pending_.pop_front();
      io_[p.robot].loc_pub.publish(p.msg);
      if (!publish_map_odom_)
        continue;
      // As AMCL: map -> odom = (map -> base_link estimate) * (odom -> base_link at that time)^-1.
      const std::string odom = io_[p.robot].name + "/odom", base = io_[p.robot].name + "/base_link";
      tf2::Transform odom_base = p.odom_base;
      if (!p.have_odom)
      {
        try
        {
          geometry_msgs::TransformStamped ob;
          if (tf_buffer_->canTransform(odom, base, p.msg.header.stamp))
            ob = tf_buffer_->lookupTransform(odom, base, p.msg.header.stamp);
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
      tf2::fromMsg(p.msg.pose.pose, map_base);
      const tf2::Transform map_odom = map_base * odom_base.inverse();
      geometry_msgs::TransformStamped tf;
      tf.header.stamp = stamp(t + transform_tolerance_);
      tf.header.frame_id = "map";
      tf.child_frame_id = odom;
      tf.transform = tf2::toMsg(map_odom);
      tf_broadcaster_.sendTransform(tf);
    }
  }

  void publishCloud(std::size_t i, double t, const std::vector<LidarPoint>& pts)
  {
    // Published as a shared pointer: zero-copy to nodelets in the same manager.
    boost::shared_ptr<sensor_msgs::PointCloud2> msg = boost::make_shared<sensor_msgs::PointCloud2>();
    sensor_msgs::PointCloud2& cloud = *msg;
    cloud.header.stamp = stamp(t);
    cloud.header.frame_id = io_[i].name + "/lidar";
    sensor_msgs::PointCloud2Modifier mod(cloud);
    mod.setPointCloud2Fields(5, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32,
                             "z", 1, sensor_msgs::PointField::FLOAT32, "intensity", 1,
                             sensor_msgs::PointField::FLOAT32, "ring", 1, sensor_msgs::PointField::UINT16);
    mod.resize(pts.size());
    cloud.height = 1;
    cloud.width = static_cast<uint32_t>(pts.size());
    cloud.is_dense = true;
    sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z"), in(cloud, "intensity");
    sensor_msgs::PointCloud2Iterator<uint16_t> ring(cloud, "ring");
    for (const LidarPoint& p : pts)
    {
      *x = p.x;
      *y = p.y;
      *z = p.z;
      *in = p.intensity;
      *ring = p.ring;
      ++x;
      ++y;
      ++z;
      ++in;
      ++ring;
    }
    io_[i].lidar_pub.publish(boost::shared_ptr<const sensor_msgs::PointCloud2>(msg));
  }

  std::unique_ptr<Simulator> sim_;
  Scenario scenario_;
  std::mutex mutex_;
  std::thread thread_;
  std::atomic<bool> stop_{ false };
  bool direct_{ true };
  double rtf_{ 1.0 }, start_time_{ 0.0 };
  double clock_rate_{ 0.0 };
  double odom_rate_{ 50.0 }, wheel_rate_{ 100.0 }, truth_rate_{ 50.0 }, people_rate_{ 10.0 }, markers_rate_{ 10.0 };
  double transform_tolerance_{ 0.1 };
  bool publish_map_odom_{ true };
  bool publish_goal_{ false }, goal_sent_{ false };
  double goal_delay_{ 2.0 };
  ros::Publisher goal_pub_;
  bool lockstep_{ false };
  std::string lockstep_topic_{ "/trolley/nmpc/status" };
  double lockstep_timeout_{ 1.0 }, lockstep_latency_{ 0.0 };
  ros::Subscriber lockstep_sub_;
  std::mutex lockstep_mutex_;
  std::condition_variable lockstep_cv_;
  bool drive_lockstep_on_{ true };  ///< driver mode with lockstep: also wait for the base drivers' odometry
  DriveLockstep drive_lockstep_;    ///< guarded by lockstep_mutex_
  double lockstep_until_{ -1.0 };  ///< sim time the controller has cleared; < 0: not engaged
  double pace_rtf_{ -1.0 };        ///< real-time factor the loop is pacing at
  std::array<RobotIo, 2> io_;
  ros::Publisher clock_pub_, truth_pub_, people_pub_, events_pub_, markers_pub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::deque<PendingPose> pending_;
  diagnostic_updater::Updater diag_;
  ros::WallTimer diag_timer_;
  std::atomic<double> achieved_rtf_{ 0.0 }, sim_time_{ 0.0 }, lidar_ms_{ 0.0 }, controller_wait_share_{ 0.0 };
  ros::WallTime wall_start_;  ///< when the simulation thread started
  std::atomic<bool> detached_{ false };
  bool check_map_{ true };          ///< compare /map with the scenario's map
  std::string map_path_;            ///< the scenario's map YAML
  ros::Subscriber map_sub_;
  std::mutex map_mutex_;
  std::string map_status_{ "no /map received" };
  std::atomic<bool> map_mismatch_{ false };
};

}  // namespace trolley_sim

PLUGINLIB_EXPORT_CLASS(trolley_sim::SimNodelet, nodelet::Nodelet)
