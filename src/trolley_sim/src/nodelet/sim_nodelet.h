#ifndef TROLLEY_SIM_NODELET_SIM_NODELET_H
#define TROLLEY_SIM_NODELET_SIM_NODELET_H

/// @file sim_nodelet.h
/// trolley_sim/SimNodelet: the node (parameters, subscriptions, diagnostics: sim_nodelet.cpp) and its
/// simulation loop (stepping, pacing, publishing: sim_loop.cpp). Message conversions are in
/// sim_conversions.h, the pacing decisions in the core (pacing.h, drive_lockstep.h).

#include <diagnostic_updater/diagnostic_updater.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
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
#include "sim_conversions.h"
#include "trolley_sim/drive_lockstep.h"
#include "trolley_sim/pacing.h"
#include "trolley_sim/setup.h"
#include "trolley_sim/simulator.h"

namespace trolley_sim
{

/// The nodelet's own parameters (run, rates, lock-step), defaults as in config/sim.yaml; read
/// through nodeParamTable() (sim_nodelet.cpp) with the ranges there.
struct SimNodeParams
{
  std::string scenario_file;          ///< scenario YAML (config/scenarios)
  std::string maps_dir;               ///< where the scenario's map is looked up
  std::string mode{ "direct" };       ///< "direct" (cmd_vel moves the robots) or "driver" (wheel commands)
  double real_time_factor{ 1.0 };     ///< sim time per wall time [-]; 0 = as fast as possible
  double start_time{ 0.0 };           ///< ROS time of the scenario start [s]
  double clock_rate{ 0.0 };           ///< /clock rate [Hz]; 0 = every step
  double odom_rate{ 50.0 };           ///< direct mode odometry [Hz]; 0 = off
  double wheel_state_rate{ 100.0 };   ///< [Hz]
  double ground_truth_rate{ 50.0 };   ///< [Hz]
  double pedestrians_rate{ 10.0 };    ///< [Hz]
  double markers_rate{ 10.0 };        ///< [Hz]
  double transform_tolerance{ 0.1 };  ///< map -> odom stamped this far ahead [s]
  bool publish_map_odom_tf{ true };
  bool publish_goal{ false };  ///< send the scenario's goal on /trolley/goal
  bool built_map{ false };     ///< /map is a map built from a drive (trolley_mapping): a mismatch is expected
  double goal_delay{ 2.0 };    ///< ... after this much sim time [s]
  bool lockstep{ false };      ///< lock-step with the controller's cycles
  std::string lockstep_topic{ "/trolley/nmpc/status" };
  double lockstep_timeout{ 1.0 };  ///< wall time without a cycle before running free [s]
  double lockstep_latency{ 0.0 };  ///< sim time allowed past the controller's next cycle [s]
  bool drive_lockstep{ true };     ///< driver mode with lockstep: also wait for the base drivers
  DriveLockstep::Params drive;     ///< drive_lockstep_lag, drive_lockstep_timeout
  bool check_map{ true };          ///< compare /map with the scenario's map
};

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

  void onInit() override;

  /// Lock-step: a controller cycle (NmpcStatus.cycle_time, period) has finished.
  void onControllerCycle(const trolley_msgs::NmpcStatus& m);

  /// Lock-step: before stepping past sim time t, waits (wall time) until the controller has run the
  /// cycle due at t, so that its solve time does not count as sim time and the real-time factor can
  /// exceed what the controller's wall-clock budget allows. Engaged from the first cycle seen; when the
  /// controller stays silent for lockstep_timeout, the simulation runs free (warning, at most real
  /// time) until it reports.
  /// Returns whether lock-step is engaged (after the wait).
  bool waitForController(double t);

  /// Drive lock-step (drive_lockstep.h): a base driver's odometry is its sign of progress in sim time.
  void onDriverOdometry(std::size_t i, const ros::Time& stamp);

  /// Drive lock-step: before stepping past sim time t, waits (wall time, at most
  /// drive_lockstep_timeout per driver) until each live base driver's odometry is within
  /// drive_lockstep_lag of t, so that a starved driver process is not taken for a dead one by the
  /// drives' sim-time supervision. A driver that stays silent is given up on (warning) until it catches up.
  void waitForDrivers(double t);

  void heard(std::size_t i, ControllerLink link);

  /// The map server's /map must be the scenario's map the simulator simulates: else the planner,
  /// the obstacle detector and the localizers see other walls than the simulated LiDARs and bodies.
  void onMap(const nav_msgs::OccupancyGrid& m);

  void onCmdVel(std::size_t i, const geometry_msgs::Twist& m);

  void onWheels(std::size_t i, const sensor_msgs::JointState& m);

  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);

  ros::Time stamp(double t) const { return ros::Time(node_.start_time + t); }

  /// The simulation loop (its own thread): step, publish, pace.
  void run();

  /// Wall time since the nodelet's start [s].
  double wallSeconds() const { return (ros::WallTime::now() - wall_start_).toSec(); }

  void publishEvent(const Event& e);

  void publishGoal(double t);

  void publishOdometry(double t);

  void publishWheels(double t);

  void publishTruth(double t);

  void publishPeople(double t);

  void publishMarkers(double t);

  void sampleLocalization(double t);

  void publishPendingLocalization(double t);

  void publishCloud(std::size_t i, double t, const std::vector<LidarPoint>& pts);

  std::unique_ptr<Simulator> sim_;
  Scenario scenario_;
  std::mutex mutex_;
  std::thread thread_;
  std::atomic<bool> stop_{ false };
  bool direct_{ true };
  SimNodeParams node_;  ///< the nodelet's own parameters
  bool goal_sent_{ false };
  ros::Publisher goal_pub_;
  ros::Subscriber lockstep_sub_;
  std::mutex lockstep_mutex_;
  std::condition_variable lockstep_cv_;
  DriveLockstep drive_lockstep_;  ///< guarded by lockstep_mutex_
  ControllerLockstep
      controller_lockstep_;  ///< the controller's cleared sim time (pacing.h); guarded by lockstep_mutex_
  std::array<RobotIo, 2> io_;
  ros::Publisher clock_pub_, truth_pub_, people_pub_, events_pub_, markers_pub_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  LocalizationQueue pending_;  ///< localization estimates waiting for their latency (pacing.h)
  diagnostic_updater::Updater diag_;
  ros::WallTimer diag_timer_;
  std::atomic<double> achieved_rtf_{ 0.0 }, sim_time_{ 0.0 }, lidar_ms_{ 0.0 }, controller_wait_share_{ 0.0 };
  ros::WallTime wall_start_;  ///< when the simulation thread started
  std::atomic<bool> detached_{ false };
  std::string map_path_;  ///< the scenario's map YAML
  ros::Subscriber map_sub_;
  std::mutex map_mutex_;
  std::string map_status_{ "no /map received" };
  std::atomic<bool> map_mismatch_{ false };
};

}  // namespace trolley_sim

#endif  // TROLLEY_SIM_NODELET_SIM_NODELET_H
