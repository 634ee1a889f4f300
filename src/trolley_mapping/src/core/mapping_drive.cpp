#include "trolley_mapping/mapping_drive.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "trolley_map_server/map_loader.h"
#include "trolley_sim/people.h"
#include "trolley_sim/scenario.h"
#include "trolley_sim/world.h"

namespace trolley_mapping
{

void DriveParams::validate() const
{
  const auto pos = [](double v, const char* k) {
    if (!std::isfinite(v) || v <= 0.0)
      throw std::invalid_argument(std::string("mapping drive parameter '") + k + "' must be > 0, got " +
                                  std::to_string(v));
  };
  if (route.size() < 2)
    throw std::invalid_argument("mapping drive parameter 'route' needs at least 2 waypoints");
  pos(speed, "speed");
  pos(yaw_rate_max, "yaw_rate_max");
  pos(lookahead, "lookahead");
  pos(odom_rate, "odom_rate");
  pos(slip_time_constant, "slip_time_constant");
  pos(max_duration, "max_duration");
  pos(lidar.rate, "lidar/rate");
  if (lidar.rings < 1 || lidar.columns < 8)
    throw std::invalid_argument("mapping drive parameter 'lidar/rings' must be >= 1 and 'lidar/columns' >= 8");
}

DriveParams loadDriveParams(const std::string& path)
{
  DriveParams p;
  YAML::Node root;
  try
  {
    root = YAML::LoadFile(path);
  }
  catch (const std::exception& e)
  {
    throw std::runtime_error(path + ": " + e.what());
  }
  const YAML::Node m = root["mapping"];
  if (!m || !m.IsMap())
    throw std::runtime_error(path + ": top-level key 'mapping' is missing");
  try
  {
    const auto num = [&](const char* key, double& v) {
      if (m[key])
        v = m[key].as<double>();
    };
    if (m["robot"])
      p.robot = m["robot"].as<std::string>();
    num("speed", p.speed);
    num("yaw_rate_max", p.yaw_rate_max);
    num("lookahead", p.lookahead);
    num("stop_distance", p.stop_distance);
    num("odom_scale_error", p.odom_scale_error);
    num("odom_yaw_scale_error", p.odom_yaw_scale_error);
    num("slip_sigma", p.slip_sigma);
    num("yaw_slip_sigma", p.yaw_slip_sigma);
    num("slip_time_constant", p.slip_time_constant);
    num("odom_rate", p.odom_rate);
    num("lidar_x", p.lidar_x);
    num("lidar_z", p.lidar_z);
    num("max_duration", p.max_duration);
    if (m["lidar_rings"])
      p.lidar.rings = m["lidar_rings"].as<int>();
    for (const YAML::Node& w : m["route"])
    {
      if (!w.IsSequence() || w.size() != 2)
        throw std::runtime_error("each waypoint must be [x, y]");
      p.route.emplace_back(w[0].as<double>(), w[1].as<double>());
    }
  }
  catch (const std::exception& e)
  {
    throw std::runtime_error(path + ": key 'mapping': " + e.what());
  }
  try
  {
    p.validate();
  }
  catch (const std::exception& e)
  {
    throw std::runtime_error(path + ": " + e.what());
  }
  return p;
}

DriveSummary runDrive(const std::string& scenario_path, const std::string& maps_dir, const DriveParams& p,
                      const DriveSink& sink)
{
  const trolley_sim::Scenario sc = trolley_sim::loadScenario(scenario_path);
  const trolley::Grid grid = trolley::loadMap(maps_dir + "/" + sc.map);
  trolley_sim::World world(grid, 2.0);
  world.buildDistanceField(3.0);
  std::mt19937_64 rng(sc.seed);
  trolley_sim::Crowd crowd;
  crowd.spawn(sc.people, rng);
  trolley_sim::LidarCaster caster(p.lidar);
  std::normal_distribution<double> normal(0.0, 1.0);

  const double dt = 0.01;
  const Pose2 start{ sc.start.x, sc.start.y, sc.start.yaw };
  Pose2 truth = start, odom;  // odometry starts at zero, as a base driver's
  double slip_v = 0.0, slip_w = 0.0;
  std::size_t target = 1;  // next waypoint
  DriveSummary out;
  const long odom_every = std::max(1L, std::lround(1.0 / (p.odom_rate * dt)));
  const long lidar_every = std::max(1L, std::lround(1.0 / (p.lidar.rate * dt)));
  std::vector<trolley_sim::LidarPoint> points;
  std::vector<trolley_sim::LidarObject> objects;
  for (long step = 0;; ++step)
  {
    const double t = step * dt;
    if (t > p.max_duration)
      break;
    // Pure pursuit toward the lookahead point on the route.
    while (target < p.route.size() && (p.route[target] - truth.translation()).norm() < p.lookahead)
      ++target;
    if (target >= p.route.size())
    {
      out.completed = true;
      break;
    }
    const Eigen::Vector2d aim = p.route[target] - truth.translation();
    const double err = trolley::wrapAngle(std::atan2(aim.y(), aim.x()) - truth.yaw);
    double v = std::fabs(err) > M_PI / 3.0 ? 0.0 : p.speed * std::cos(err);
    double w = std::clamp(2.0 * err, -p.yaw_rate_max, p.yaw_rate_max);
    for (const trolley_sim::Person& h : crowd.people())
    {
      const Eigen::Vector2d d(h.position.x - truth.x, h.position.y - truth.y);
      const double ahead = d.x() * std::cos(truth.yaw) + d.y() * std::sin(truth.yaw);
      if (!h.gone && d.norm() < p.stop_distance && ahead > 0.0)
        v = 0.0;
    }
    // Truth and odometry (scale errors + OU slip).
    const double a = std::exp(-dt / p.slip_time_constant), b = std::sqrt(1.0 - a * a);
    slip_v = a * slip_v + b * p.slip_sigma * normal(rng);
    slip_w = a * slip_w + b * p.yaw_slip_sigma * normal(rng);
    truth = truth * Pose2{ v * dt, 0.0, w * dt };
    const double vo = v * (1.0 + p.odom_scale_error + slip_v), wo = w * (1.0 + p.odom_yaw_scale_error + slip_w);
    odom = odom * Pose2{ vo * dt, 0.0, wo * dt };
    out.distance += std::fabs(v) * dt;
    // People.
    trolley_sim::OrientedBox body;
    body.centre = { truth.x, truth.y };
    body.yaw = truth.yaw;
    body.half_length = 0.3;
    body.half_width = 0.25;
    crowd.step(dt, world, { body }, { { v * std::cos(truth.yaw), v * std::sin(truth.yaw) } });
    if (step % odom_every == 0 && sink.odometry)
      sink.odometry(t, odom, vo, wo);
    if (step % lidar_every == 0)
    {
      objects.clear();
      for (const trolley_sim::Person& h : crowd.people())
      {
        if (h.gone)
          continue;
        trolley_sim::LidarObject o;
        o.centre = h.position;
        o.radius = crowd.params().radius;
        o.z_max = crowd.params().height;
        objects.push_back(o);
      }
      const Pose2 sensor = truth * Pose2{ p.lidar_x, 0.0, 0.0 };
      caster.scan(world, { sensor.x, sensor.y, p.lidar_z, sensor.yaw }, objects, rng, points);
      if (sink.truth)
        sink.truth(t, truth);
      if (sink.cloud)
        sink.cloud(t, points);
      ++out.scans;
    }
    out.duration = t;
  }
  out.odom_end_error = between(truth, start * odom);
  return out;
}

}  // namespace trolley_mapping
