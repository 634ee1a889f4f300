#include "trolley_sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace trolley_sim
{

namespace
{
/// Exact unicycle motion over dt at constant (v, omega) [m/s, rad/s].
void integrateArc(Pose2& p, double v, double omega, double dt)
{
  if (std::fabs(omega) < 1e-9)
  {
    p.x += v * dt * std::cos(p.yaw);
    p.y += v * dt * std::sin(p.yaw);
  }
  else
  {
    const double th1 = p.yaw + omega * dt;
    p.x += v / omega * (std::sin(th1) - std::sin(p.yaw));
    p.y -= v / omega * (std::cos(th1) - std::cos(p.yaw));
    p.yaw = th1;
  }
  p.yaw = trolley::wrapAngle(p.yaw);
}

std::mt19937_64 stream(unsigned int seed, unsigned int k)
{
  std::seed_seq seq{ seed, k, 0x7f4a7c15u };
  return std::mt19937_64(seq);
}
}  // namespace

const char* robotName(RobotId id)
{
  return id == RobotId::Leader ? "leader" : "follower";
}

void SimParams::validate() const
{
  auto pos = [](double v, const char* name) {
    if (!std::isfinite(v) || v <= 0.0)
      throw std::invalid_argument(std::string("sim parameter '") + name + "' must be > 0, got " + std::to_string(v));
  };
  auto nonneg = [](double v, const char* name) {
    if (!std::isfinite(v) || v < 0.0)
      throw std::invalid_argument(std::string("sim parameter '") + name + "' must be >= 0, got " + std::to_string(v));
  };
  pos(dt, "dt");
  if (dt > 0.05)
    throw std::invalid_argument("sim parameter 'dt' must be <= 0.05 s, got " + std::to_string(dt));
  pos(wall_height, "wall_height");
  if (occupied_threshold < 1 || occupied_threshold > 100)
    throw std::invalid_argument("sim parameter 'occupied_threshold' must be in [1, 100]");
  nonneg(robot.velocity_lag, "robot/velocity_lag");
  pos(robot.max_accel, "robot/max_accel");
  pos(robot.max_angular_accel, "robot/max_angular_accel");
  pos(robot.max_wheel_speed, "robot/max_wheel_speed");
  nonneg(robot.slip_sigma, "robot/slip_sigma");
  nonneg(robot.yaw_slip_sigma, "robot/yaw_slip_sigma");
  pos(robot.slip_time_constant, "robot/slip_time_constant");
  pos(robot.height, "robot/height");
  pos(robot.command_timeout, "robot/command_timeout");
  pos(robot.quick_stop_deceleration, "robot/quick_stop_deceleration");
  pos(stack.stiffness, "stack/stiffness");
  nonneg(stack.damping, "stack/damping");
  nonneg(stack.longitudinal_admittance, "stack/longitudinal_admittance");
  nonneg(stack.lateral_admittance, "stack/lateral_admittance");
  pos(stack.detach_distance, "stack/detach_distance");
  pos(stack.detach_bearing, "stack/detach_bearing");
  pos(people.radius, "people/radius");
  nonneg(people.entry_clearance, "people/entry_clearance");
  pos(people.height, "people/height");
  pos(people.relaxation_time, "people/relaxation_time");
  nonneg(people.person_strength, "people/person_strength");
  pos(people.person_range, "people/person_range");
  nonneg(people.wall_strength, "people/wall_strength");
  pos(people.wall_range, "people/wall_range");
  nonneg(people.robot_strength, "people/robot_strength");
  pos(people.robot_range, "people/robot_range");
  pos(people.interaction_distance, "people/interaction_distance");
  if (!std::isfinite(people.anisotropy) || people.anisotropy < 0.0 || people.anisotropy > 1.0)
    throw std::invalid_argument("sim parameter 'people/anisotropy' must be in [0, 1]");
  nonneg(people.deflection, "people/deflection");
  nonneg(people.anticipation_time, "people/anticipation_time");
  pos(people.max_speed_factor, "people/max_speed_factor");
  pos(people.waypoint_tolerance, "people/waypoint_tolerance");
  nonneg(people.follow_lookahead, "people/follow_lookahead");
  nonneg(people.follow_gap, "people/follow_gap");
  pos(people.follow_time, "people/follow_time");
  nonneg(people.pass_clearance, "people/pass_clearance");
  if (lidar.rings < 1 || lidar.rings > 256)
    throw std::invalid_argument("sim parameter 'lidar/rings' must be in [1, 256], got " + std::to_string(lidar.rings));
  if (lidar.columns < 16 || lidar.columns > 4096)
    throw std::invalid_argument("sim parameter 'lidar/columns' must be in [16, 4096], got " +
                                std::to_string(lidar.columns));
  pos(lidar.vertical_fov, "lidar/vertical_fov");
  if (lidar.vertical_fov >= M_PI)
    throw std::invalid_argument("sim parameter 'lidar/vertical_fov' must be < pi");
  nonneg(lidar.min_range, "lidar/min_range");
  pos(lidar.max_range, "lidar/max_range");
  if (lidar.max_range <= lidar.min_range)
    throw std::invalid_argument("sim parameter 'lidar/max_range' must exceed 'lidar/min_range'");
  nonneg(lidar.range_sigma, "lidar/range_sigma");
  pos(lidar.rate, "lidar/rate");
  nonneg(lidar.intensity_sigma, "lidar/intensity_sigma");
  for (double v : { lidar.intensity_floor, lidar.intensity_wall, lidar.intensity_person, lidar.intensity_robot,
                    lidar.intensity_stack, lidar.intensity_marker })
    nonneg(v, "lidar/intensity_*");
  pos(localization.rate, "localization/rate");
  nonneg(localization.position_sigma, "localization/position_sigma");
  nonneg(localization.yaw_sigma, "localization/yaw_sigma");
  nonneg(localization.latency, "localization/latency");
  pos(runaway.speed, "runaway/speed");
  pos(runaway.yaw_rate, "runaway/yaw_rate");
  pos(runaway.controller_timeout, "runaway/controller_timeout");
  pos(runaway.time, "runaway/time");
}

Simulator::Simulator(const SimParams& params, const trolley::AssemblyParams& assembly, const Scenario& scenario,
                     const World& world)
  : p_(params)
  , a_(assembly)
  , scenario_(scenario)
  , world_(world)
  , crowd_(params.people)
  , lidar_(params.lidar)
  , rng_physics_(stream(scenario.seed, 1))
  , rng_people_(stream(scenario.seed, 2))
  , rng_localization_(stream(scenario.seed, 3))
  , rng_lidar_(stream(scenario.seed, 4))
{
  p_.validate();
  a_.validate();
  scenario_.validate();
  world_.buildDistanceField(std::max(p_.people.interaction_distance, 0.5 * a_.stackLength() + 1.0));
  stack_.l = a_.stackLength();
  placeAssembly(scenario_.start);
  crowd_.spawn(scenario_.people, rng_people_);
  fault_phase_.assign(scenario_.faults.size(), FaultPhase::Pending);
  updateObjects();
}

void Simulator::placeAssembly(const Pose2& q)
{
  const double h = 0.5 * a_.stackLength();
  robots_[0] = RobotState{};
  robots_[1] = RobotState{};
  robots_[0].pose = { q.x + h * std::cos(q.yaw), q.y + h * std::sin(q.yaw), trolley::wrapAngle(q.yaw) };
  robots_[1].pose = { q.x - h * std::cos(q.yaw), q.y - h * std::sin(q.yaw), trolley::wrapAngle(q.yaw) };
  stack_.attached = p_.stack.enabled;
  updateStackGeometry();
}

void Simulator::placeRobot(RobotId id, const Pose2& pose)
{
  robots_[static_cast<std::size_t>(id)].pose = pose;
  updateStackGeometry();
}

void Simulator::addPerson(const Vec2& position, const std::vector<Vec2>& route, double speed)
{
  crowd_.add(position, route, speed);
}

bool Simulator::commandVelocity(RobotId id, double v, double omega)
{
  if (!std::isfinite(v) || !std::isfinite(omega))
    return false;
  Drive& d = drives_[static_cast<std::size_t>(id)];
  d.cmd_v = v;
  d.cmd_omega = omega;
  d.cmd_time = time_;
  d.cmd_vel_heard = time_;
  return true;
}

void Simulator::heardController(RobotId id, ControllerLink link)
{
  Drive& d = drives_[static_cast<std::size_t>(id)];
  (link == ControllerLink::CmdVel ? d.cmd_vel_heard : d.odom_heard) = time_;
}

bool Simulator::commandWheels(RobotId id, double left, double right)
{
  if (!std::isfinite(left) || !std::isfinite(right))
    return false;
  Drive& d = drives_[static_cast<std::size_t>(id)];
  d.wheel_cmd = { left, right };
  d.wheel_cmd_time = time_;
  return true;
}

OrientedBox Simulator::robotBody(RobotId id) const
{
  const Pose2& p = robot(id).pose;
  const trolley::Box b = a_.robotBox();
  const double cx = 0.5 * (b.x_min + b.x_max), cy = 0.5 * (b.y_min + b.y_max);
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  return {
    { p.x + c * cx - s * cy, p.y + s * cx + c * cy }, p.yaw, 0.5 * (b.x_max - b.x_min), 0.5 * (b.y_max - b.y_min)
  };
}

void Simulator::updateStackGeometry()
{
  const Pose2 &L = robots_[0].pose, &F = robots_[1].pose;
  const double dx = L.x - F.x, dy = L.y - F.y;
  stack_.r = std::hypot(dx, dy);
  stack_.e_p = stack_.r - stack_.l;
  const double axis = std::atan2(dy, dx);
  stack_.phi_leader = trolley::wrapAngle(L.yaw - axis);
  stack_.phi_follower = trolley::wrapAngle(F.yaw - axis);
  if (stack_.attached || !p_.stack.enabled)
  {
    const trolley::Box b = a_.stackBox();
    stack_.body = {
      { 0.5 * (L.x + F.x), 0.5 * (L.y + F.y) }, axis, 0.5 * (b.x_max - b.x_min), 0.5 * (b.y_max - b.y_min)
    };
  }
}

bool Simulator::faultActive(Fault::Type type, RobotId id, const Fault** which) const
{
  for (const Fault& f : scenario_.faults)
  {
    if (f.type != type || f.robot != robotName(id))
      continue;
    if (reached(f.time) && (f.duration <= 0.0 || !reached(f.time + f.duration)))
    {
      if (which)
        *which = &f;
      return true;
    }
  }
  return false;
}

void Simulator::step()
{
  const double dt = p_.dt;
  const double r = a_.wheel_radius, sep = a_.wheel_separation;
  const double lag = p_.robot.velocity_lag > 0.0 ? 1.0 - std::exp(-dt / p_.robot.velocity_lag) : 1.0;
  std::normal_distribution<double> normal(0.0, 1.0);

  announceFaults();
  updateObjects();

  // Wheels and ground velocities.
  std::array<double, 2> vg{}, wg{};
  for (std::size_t i = 0; i < 2; ++i)
  {
    RobotState& s = robots_[i];
    Drive& d = drives_[i];
    std::array<double, 2> target{};
    if (mode_ == ActuationMode::Direct)
    {
      const bool fresh = time_ - d.cmd_time <= p_.robot.command_timeout;
      const double tv = fresh ? d.cmd_v : 0.0, tw = fresh ? d.cmd_omega : 0.0;
      const double dv = p_.robot.max_accel * dt, dw = p_.robot.max_angular_accel * dt;
      d.ramp_v += std::clamp(tv - d.ramp_v, -dv, dv);
      d.ramp_omega += std::clamp(tw - d.ramp_omega, -dw, dw);
      target = { (d.ramp_v - 0.5 * sep * d.ramp_omega) / r, (d.ramp_v + 0.5 * sep * d.ramp_omega) / r };
    }
    else
    {
      target = driverTargets(i);
    }
    for (std::size_t k = 0; k < 2; ++k)
    {
      target[k] = std::clamp(target[k], -p_.robot.max_wheel_speed, p_.robot.max_wheel_speed);
      s.wheel_vel[k] += lag * (target[k] - s.wheel_vel[k]);
      s.wheel_pos[k] += s.wheel_vel[k] * dt;
    }
    const double v = 0.5 * r * (s.wheel_vel[0] + s.wheel_vel[1]);
    const double w = r * (s.wheel_vel[1] - s.wheel_vel[0]) / sep;
    s.odom_v = v;
    s.odom_omega = w;
    integrateArc(s.odom, v, w, dt);
    // Slip: Ornstein-Uhlenbeck relative noise.
    const Fault* burst = nullptr;
    const double scale = faultActive(Fault::Type::SlipBurst, static_cast<RobotId>(i), &burst) ? burst->factor : 1.0;
    const double T = p_.robot.slip_time_constant;
    const double kdiff = std::sqrt(2.0 * dt / T);
    d.slip_v += -d.slip_v * dt / T + scale * p_.robot.slip_sigma * kdiff * normal(rng_physics_);
    d.slip_omega += -d.slip_omega * dt / T + scale * p_.robot.yaw_slip_sigma * kdiff * normal(rng_physics_);
    vg[i] = v * (1.0 + d.slip_v);
    wg[i] = w * (1.0 + d.slip_omega);
  }

  // Stack coupling.
  std::array<Vec2, 2> drag{};
  stack_.force = 0.0;
  if (p_.stack.enabled && stack_.attached && stack_.r > 1e-6)
  {
    const Pose2 &L = robots_[0].pose, &F = robots_[1].pose;
    const Vec2 u{ (L.x - F.x) / stack_.r, (L.y - F.y) / stack_.r };
    auto uAu = [&](const Pose2& p) {
      const double c = u.x * std::cos(p.yaw) + u.y * std::sin(p.yaw);  // u . h
      return p_.stack.longitudinal_admittance * c * c + p_.stack.lateral_admittance * (1.0 - c * c);
    };
    auto applyA = [&](const Pose2& p, double fx, double fy) {
      const double hx = std::cos(p.yaw), hy = std::sin(p.yaw);
      const double fh = fx * hx + fy * hy, fn = -fx * hy + fy * hx;
      const double al = p_.stack.longitudinal_admittance * fh, an = p_.stack.lateral_admittance * fn;
      return Vec2{ al * hx - an * hy, al * hy + an * hx };
    };
    const double d0 = u.x * (vg[0] * std::cos(L.yaw) - vg[1] * std::cos(F.yaw)) +
                      u.y * (vg[0] * std::sin(L.yaw) - vg[1] * std::sin(F.yaw));
    const double a = uAu(L) + uAu(F);
    const double force = (p_.stack.stiffness * stack_.e_p + p_.stack.damping * d0) / (1.0 + p_.stack.damping * a);
    stack_.force = force;
    drag[0] = applyA(L, -force * u.x, -force * u.y);
    drag[1] = applyA(F, force * u.x, force * u.y);
  }

  // Integrate the true poses.
  for (std::size_t i = 0; i < 2; ++i)
  {
    RobotState& s = robots_[i];
    integrateArc(s.pose, vg[i], wg[i], dt);
    s.pose.x += drag[i].x * dt;
    s.pose.y += drag[i].y * dt;
    s.v = vg[i] + drag[i].x * std::cos(s.pose.yaw) + drag[i].y * std::sin(s.pose.yaw);
    s.omega = wg[i];
  }
  updateStackGeometry();

  // People.
  std::vector<OrientedBox> bodies{ robotBody(RobotId::Leader), robotBody(RobotId::Follower) };
  std::vector<Vec2> velocities;
  for (const RobotState& r : robots_)
    velocities.push_back({ r.v * std::cos(r.pose.yaw), r.v * std::sin(r.pose.yaw) });
  if (p_.stack.enabled)
  {
    bodies.push_back(stack_.body);
    velocities.push_back({ 0.5 * (velocities[0].x + velocities[1].x), 0.5 * (velocities[0].y + velocities[1].y) });
  }
  for (const SceneObject& o : presentObjects())  // bodies standing still: people walk around them
  {
    bodies.push_back(objectBox(o));
    velocities.push_back(Vec2{});
  }
  crowd_.step(dt, world_, bodies, velocities);

  time_ += dt;
  ++steps_;
  checkDetachment();
  checkCollisions();
  checkRunaway();
}

std::array<double, 2> Simulator::driverTargets(std::size_t i)
{
  Drive& d = drives_[i];
  RobotState& s = robots_[i];
  const bool commanded = d.wheel_cmd_time > -1e8;  // (before the first command the wheels stand)
  if (commanded && time_ - d.wheel_cmd_time <= p_.robot.command_timeout)
  {
    if (s.quick_stop)
    {
      Event e;
      e.time = time_;
      e.type = Event::Type::Info;
      e.body_a = robotName(static_cast<RobotId>(i));
      e.where = { s.pose.x, s.pose.y };
      e.description = std::string("drive quick stop of the ") + e.body_a + " ended: wheel commands are back";
      events_.push_back(e);
    }
    s.quick_stop = false;
    d.stopping = false;
    return d.wheel_cmd;
  }
  // No fresh wheel command: each drive ramps its own speed to zero at the quick-stop deceleration
  // (CiA 402 quick stop on an RPDO/heartbeat timeout), from the speed it had.
  if (!d.stopping)
  {
    d.stopping = true;
    d.quick_stop_target = s.wheel_vel;
    if (commanded)
    {
      s.quick_stop = true;
      Event e;
      e.time = time_;
      e.type = Event::Type::DriveStopped;
      e.body_a = robotName(static_cast<RobotId>(i));
      e.where = { s.pose.x, s.pose.y };
      e.value = std::max(std::fabs(s.wheel_vel[0]), std::fabs(s.wheel_vel[1]));
      std::ostringstream os;
      os << "drive quick stop of the " << e.body_a << ": no wheel command for " << p_.robot.command_timeout
         << " s (the drive emulator is gone); wheels at " << e.value << " rad/s decelerate at "
         << p_.robot.quick_stop_deceleration << " rad/s^2";
      e.description = os.str();
      events_.push_back(e);
    }
  }
  const double dw = p_.robot.quick_stop_deceleration * p_.dt;
  for (double& w : d.quick_stop_target)
    w -= std::clamp(w, -dw, dw);
  return d.quick_stop_target;
}

bool Simulator::localize(RobotId id, Pose2& out)
{
  std::normal_distribution<double> normal(0.0, 1.0);
  // Draw the noise even in a dropout so the random sequence does not depend on faults.
  const double nx = normal(rng_localization_), ny = normal(rng_localization_), nth = normal(rng_localization_);
  if (faultActive(Fault::Type::LocalizationDropout, id))
    return false;
  out = robot(id).pose;
  const Fault* jump = nullptr;
  if (faultActive(Fault::Type::LocalizationJump, id, &jump))
  {
    out.x += jump->dx;
    out.y += jump->dy;
    out.yaw += jump->dyaw;
  }
  out.x += p_.localization.position_sigma * nx;
  out.y += p_.localization.position_sigma * ny;
  out.yaw = trolley::wrapAngle(out.yaw + p_.localization.yaw_sigma * nth);
  return true;
}

LidarPose Simulator::lidarPose(RobotId id) const
{
  const Pose2& p = robot(id).pose;
  const double mx = id == RobotId::Leader ? a_.leader_lidar_x : a_.follower_lidar_x;
  const double mz = id == RobotId::Leader ? a_.leader_lidar_z : a_.follower_lidar_z;
  return { p.x + mx * std::cos(p.yaw), p.y + mx * std::sin(p.yaw), mz, p.yaw };
}

bool Simulator::scan(RobotId id, std::vector<LidarPoint>& out)
{
  out.clear();
  if (faultActive(Fault::Type::LidarDropout, id))
    return false;
  std::vector<LidarObject> objects;
  objects.reserve(crowd_.people().size() + 4);
  const RobotId other = id == RobotId::Leader ? RobotId::Follower : RobotId::Leader;
  LidarObject o;
  o.is_circle = false;
  o.box = robotBody(other);
  o.z_min = 0.0;
  o.z_max = p_.robot.height;
  o.material = Material::Robot;
  objects.push_back(o);
  if (p_.stack.enabled)
  {
    o.box = stack_.body;
    o.z_max = a_.trolley_height;
    o.material = Material::Stack;
    objects.push_back(o);
  }
  if (!faultActive(Fault::Type::MarkerOcclusion, id))  // occluded: the marker returns nothing
  {
    LidarObject m;
    m.is_circle = true;
    m.centre = { robot(RobotId::Leader).pose.x, robot(RobotId::Leader).pose.y };
    m.radius = a_.marker_radius;
    m.z_min = a_.marker_z_min;
    m.z_max = a_.marker_z_max;
    m.material = Material::Marker;
    objects.push_back(m);
  }
  for (const SceneObject& so : presentObjects())
  {
    LidarObject ob;
    ob.is_circle = so.shape == SceneObject::Shape::Disc;
    ob.centre = { so.pose.x, so.pose.y };
    ob.radius = so.radius;
    ob.box = objectBox(so);
    ob.z_min = 0.0;
    ob.z_max = so.height;
    ob.material = Material::Object;
    objects.push_back(ob);
  }
  for (const Person& p : crowd_.people())
  {
    LidarObject c;
    c.is_circle = true;
    c.centre = p.position;
    c.radius = p_.people.radius;
    c.z_min = 0.0;
    c.z_max = p_.people.height;
    c.material = Material::Person;
    objects.push_back(c);
  }
  lidar_.scan(world_, lidarPose(id), objects, rng_lidar_, out);
  return true;
}

}  // namespace trolley_sim
