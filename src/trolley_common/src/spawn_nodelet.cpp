/// spawn_nodelet TYPE MANAGER [ARGS...]: loads a nodelet into a running manager, as `nodelet load`
/// does, then exits instead of staying alive as a loader process. Remappings and the node name given
/// to this process (roslaunch's <node name=... > and <remap>) become the nodelet's; its private
/// parameters are those set under the same name. No bond: the nodelet lives as long as its manager.
///
/// Why: with /use_sim_time every ROS process receives /clock (100 Hz of sim time), and a loader per
/// nodelet that does nothing else cost 14 % of the CPU of a simulated run on 2 cores (ten loaders).
///
/// Exit status 0 when the manager loaded the nodelet, 1 otherwise. A nodelet signals a start-up
/// failure by throwing from onInit() after a NODELET_FATAL naming the key. nodelet's Loader catches
/// it; nodelet 1.10 (Debian 12) drops the text and load_nodelet's call just fails, newer versions log
/// "Failed to initialize nodelet <name>: <what>" and answer success=false. Either way, so that a
/// component that cannot start never leaves a launch waiting forever:
/// - the reason (the manager's log line: the Loader's, else the nodelet's FATAL from onInit(), taken
///   from /rosout_agg during the call) is printed as
///   "spawn_nodelet: <name> (<type>) failed to start: <reason>; ending the launch";
/// - the reason is stored on the parameter server as /trolley/startup/failures<name>/reason, with
///   .../launch_pid = this process's parent (the metrics recorder ends the run of the same launch with
///   it; a later successful load of the same name deletes the entry);
/// - with ~end_launch_on_failure (bool, default true) and when the parent process is roslaunch
///   (checked by its command line), SIGINT is sent to it: roslaunch then shuts everything down as on
///   Ctrl-C. roslaunch's required="true" does not fit a one-shot loader (it exits 0 right after
///   loading, which would end the launch); rostest is never signalled (its tests report the failure).
/// Other private parameters: ~spawn_timeout [s of wall time] for the manager to come up (default 60).
#include <nodelet/NodeletLoad.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include "trolley_common/ros_conversions.h"
#include "trolley_common/ros_param_table.h"

#include <errno.h>
#include <signal.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

namespace
{

/// The manager's ERROR/FATAL log lines during the load, from /rosout_agg (or /rosout without a
/// rosout node, as under rostest): the nodelet's own FATAL
/// before it throws (nodelet 1.10, Debian 12, drops the exception's text: load_nodelet just fails),
/// or, with newer nodelet versions, the Loader's "Failed to initialize nodelet <name>: <what>".
/// Loads into one manager are serialized (nodelet's Loader holds a lock), so lines logged by that
/// manager while our call runs are about our nodelet (unless another nodelet of it logs an error at
/// the same moment: then the FATAL from an onInit() is preferred).
class ManagerLog
{
public:
  ManagerLog(ros::NodeHandle& nh, const std::string& manager, const std::string& nodelet)
    : manager_(ros::names::resolve(manager))
    , nodelet_(nodelet)
  {
    // rosout's aggregate when the rosout node runs (roslaunch); rostest starts none, so then every
    // node's own /rosout (the manager's among them)
    ros::master::V_TopicInfo topics;
    direct_ = true;
    if (ros::master::getTopics(topics))
      for (const auto& t : topics)
        if (t.name == "/rosout_agg")
          direct_ = false;
    sub_ = nh.subscribe(direct_ ? "/rosout" : "/rosout_agg", 100, &ManagerLog::onLog, this);
  }

  /// Waits (wall time) until the log is connected, so that no line emitted during the load is lost.
  void waitConnected(double timeout)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    while (sub_.getNumPublishers() == 0 && ros::WallTime::now() < end && ros::ok())
      ros::WallDuration(0.01).sleep();
    if (direct_)  // many publishers, connected one by one: give the others a moment
      ros::WallDuration(0.3).sleep();
  }

  /// From now on, lines count.
  void arm()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    armed_ = true;
  }

  /// The best reason, waiting up to `timeout` wall seconds for a first line (then 0.3 s for more);
  /// empty when none came.
  std::string reason(double timeout)
  {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(timeout);
    bool seen = false;
    ros::WallTime settle;
    while (ros::ok() && ros::WallTime::now() < end)
    {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (!loader_.empty())
          return loader_;
        if (!seen && !(fatal_init_.empty() && fatal_.empty() && error_.empty()))
        {
          seen = true;
          settle = ros::WallTime::now() + ros::WallDuration(0.3);
        }
      }
      if (seen && ros::WallTime::now() >= settle)
        break;
      ros::WallDuration(0.02).sleep();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (!loader_.empty())
      return loader_;
    if (!fatal_init_.empty())
      return fatal_init_;
    return fatal_.empty() ? error_ : fatal_;
  }

private:
  void onLog(const rosgraph_msgs::Log& m)
  {
    if (ros::names::resolve(m.name) != manager_ || m.level < rosgraph_msgs::Log::ERROR)
      return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (!armed_)
      return;
    const std::string init = "Failed to initialize nodelet " + nodelet_ + ": ";
    const std::string load = "Failed to load nodelet [" + nodelet_ + "]";
    if (m.msg.compare(0, init.size(), init) == 0)
      loader_ = m.msg.substr(init.size());
    else if (m.msg.compare(0, load.size(), load) == 0)
      loader_ = m.msg;
    else if (m.level >= rosgraph_msgs::Log::FATAL && m.function.find("onInit") != std::string::npos)
      fatal_init_ = m.msg;
    else if (m.level >= rosgraph_msgs::Log::FATAL)
      fatal_ = m.msg;
    else
      error_ = m.msg;
  }

  std::string manager_, nodelet_;
  ros::Subscriber sub_;
  std::mutex mutex_;
  bool armed_{ false };
  bool direct_{ true };  ///< subscribed to /rosout itself (no rosout node)
  std::string loader_, fatal_init_, fatal_, error_;
};

/// The command line of a process, arguments separated by spaces ("" when unreadable).
std::vector<std::string> commandLine(pid_t pid)
{
  std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  const std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::string> args;
  std::string cur;
  for (char c : raw)
  {
    if (c == '\0')
    {
      args.push_back(cur);
      cur.clear();
    }
    else
      cur += c;
  }
  if (!cur.empty())
    args.push_back(cur);
  return args;
}

std::string baseName(const std::string& path)
{
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

/// True when the process is roslaunch itself (`roslaunch ...` or `python3 /usr/bin/roslaunch ...`),
/// not rostest nor a shell.
bool isRoslaunch(pid_t pid)
{
  const std::vector<std::string> args = commandLine(pid);
  for (std::size_t i = 0; i < args.size() && i < 2; ++i)
    if (baseName(args[i]) == "roslaunch")
      return true;
  return false;
}

/// Reports the failure, records it and (when allowed) ends the launch. Returns the exit status.
int fail(const std::string& name, const std::string& type, const std::string& reason, bool end_launch)
{
  const pid_t parent = getppid();
  // {reason, launch_pid}: the recorder only counts failures of its own launch (same parent process),
  // not ones left on a long-running master by an earlier launch
  XmlRpc::XmlRpcValue entry;
  entry["reason"] = name + " (" + type + ") failed to start: " + reason;
  entry["launch_pid"] = static_cast<int>(parent);
  ros::param::set("/trolley/startup/failures" + name, entry);
  const bool signal_parent = end_launch && parent > 1 && isRoslaunch(parent);
  ROS_FATAL("spawn_nodelet: %s (%s) failed to start: %s; %s", name.c_str(), type.c_str(), reason.c_str(),
            signal_parent ? "ending the launch"
                          : (end_launch ? "not started by roslaunch, so the launch is left to its owner"
                                        : "~end_launch_on_failure is false, so the launch goes on"));
  if (signal_parent)
  {
    ros::WallDuration(0.2).sleep();  // let the FATAL line reach /rosout before the shutdown
    if (kill(parent, SIGINT) != 0)
      ROS_ERROR("spawn_nodelet: could not signal roslaunch (pid %d): %s", static_cast<int>(parent),
                std::strerror(errno));
  }
  return 1;
}

}  // namespace

/// The spawner's own private parameters.
struct SpawnSettings
{
  double spawn_timeout{ 60.0 };        ///< wall time for the manager to come up [s]
  bool end_launch_on_failure{ true };  ///< SIGINT to a parent roslaunch when the load fails
};

const trolley::ParamTable<SpawnSettings>& spawnSettingsTable()
{
  using S = SpawnSettings;
  static const auto t = trolley::ParamTable<S>()
                            .add("spawn_timeout", &S::spawn_timeout, "s", "wall time for the manager to come up",
                                 trolley::Bounds::positive())
                            .add("end_launch_on_failure", &S::end_launch_on_failure,
                                 "end a parent roslaunch when the load fails");
  return t;
}

int main(int argc, char** argv)
{
  ros::init(argc, argv, "spawn_nodelet");
  std::vector<std::string> args;
  ros::removeROSArgs(argc, argv, args);
  if (args.size() < 3)
  {
    ROS_FATAL("usage: spawn_nodelet pkg/Type manager [args...] (got %zu arguments)", args.size() - 1);
    return 1;
  }
  const std::string type = args[1], manager = args[2];
  ros::NodeHandle nh;
  nodelet::NodeletLoad srv;
  srv.request.name = ros::this_node::getName();
  srv.request.type = type;
  srv.request.my_argv.assign(args.begin() + 3, args.end());
  for (const auto& remap : ros::names::getRemappings())
  {
    srv.request.remap_source_args.push_back(remap.first);
    srv.request.remap_target_args.push_back(remap.second);
  }
  const std::string& name = srv.request.name;
  SpawnSettings own;
  try
  {
    own = trolley::loadParams(ros::NodeHandle("~"), spawnSettingsTable());
  }
  catch (const trolley::ParamError& e)
  {
    return fail(name, type, e.what(), own.end_launch_on_failure);
  }
  const double timeout = own.spawn_timeout;
  const bool end_launch = own.end_launch_on_failure;

  ros::AsyncSpinner spinner(1);  // the manager's log arrives while the service call blocks
  spinner.start();
  ManagerLog log(nh, manager, name);
  ros::ServiceClient client = nh.serviceClient<nodelet::NodeletLoad>(manager + "/load_nodelet");
  if (!client.waitForExistence(ros::Duration(timeout)))
  {
    std::ostringstream why;
    why << "no manager '" << manager << "' (service " << manager << "/load_nodelet) within " << timeout << " s";
    return fail(name, type, why.str(), end_launch);
  }
  log.waitConnected(1.0);
  log.arm();
  const bool called = client.call(srv);
  if (!called || !srv.response.success)
  {
    // nodelet 1.10 answers a throwing onInit() with a failed call, newer versions with success=false
    std::string reason = log.reason(2.0);
    if (reason.empty())
      reason = called ? "manager '" + manager + "' answered success=false (the reason is in the manager's log)"
                      : "the call of " + manager +
                            "/load_nodelet failed (the reason is in the manager's log; "
                            "did the manager die?)";
    return fail(name, type, reason, end_launch);
  }
  if (ros::param::has("/trolley/startup/failures" + name))
    ros::param::del("/trolley/startup/failures" + name);
  ROS_INFO("spawn_nodelet: %s (%s) loaded into %s", name.c_str(), type.c_str(), manager.c_str());
  return 0;
}
