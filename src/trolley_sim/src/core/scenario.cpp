#include "trolley_sim/scenario.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace trolley_sim
{

namespace
{
template <typename T>
T get(const YAML::Node& n, const char* key, const T& fallback, const std::string& where)
{
  const YAML::Node v = n[key];
  if (!v)
    return fallback;
  try
  {
    return v.as<T>();
  }
  catch (const YAML::Exception& e)
  {
    throw ScenarioError(where + ": field '" + key + "' has a bad value (" + e.what() + ")");
  }
}

Pose2 getPose(const YAML::Node& n, const char* key, const std::string& where)
{
  const YAML::Node p = n[key];
  if (!p || !p.IsMap())
    throw ScenarioError(where + ": field '" + key + "' (a map {x, y, yaw}) is missing");
  Pose2 out;
  const std::string w = where + "/" + key;
  out.x = get<double>(p, "x", 0.0, w);
  out.y = get<double>(p, "y", 0.0, w);
  out.yaw = get<double>(p, "yaw", 0.0, w);
  return out;
}

/// Fault types and their scenario names, in the order of Fault::Type.
struct FaultTypeName
{
  Fault::Type type;
  const char* name;
};
constexpr FaultTypeName kFaultTypes[] = {
  { Fault::Type::LocalizationJump, "localization_jump" }, { Fault::Type::LocalizationDropout, "localization_dropout" },
  { Fault::Type::LidarDropout, "lidar_dropout" },         { Fault::Type::SlipBurst, "slip_burst" },
  { Fault::Type::MarkerOcclusion, "marker_occlusion" },
};

std::string faultTypeList()
{
  std::string out;
  for (const FaultTypeName& f : kFaultTypes)
    out += (out.empty() ? "" : ", ") + std::string(f.name);
  return out;
}

/// Parses one entry of `objects`; unknown keys are errors (a typo would silently change the scene).
SceneObject parseObject(const YAML::Node& o, const std::string& where)
{
  if (!o.IsMap())
    throw ScenarioError(where + ": must be a map {name, shape, x, y, yaw, ...}");
  static const char* const kKeys[] = { "name",  "shape",  "x",      "y",           "yaw",        "length",
                                       "width", "radius", "height", "appear_time", "remove_time" };
  for (const auto& kv : o)
  {
    const std::string key = kv.first.as<std::string>();
    bool known = false;
    for (const char* k : kKeys)
      known = known || key == k;
    if (!known)
      throw ScenarioError(where + ": unknown field '" + key +
                          "' (known: name, shape, x, y, yaw, length, width, radius, height, appear_time, remove_time)");
  }
  SceneObject out;
  out.name = get<std::string>(o, "name", "", where);
  if (out.name.empty())
    throw ScenarioError(where + ": field 'name' is missing");
  const std::string shape = get<std::string>(o, "shape", "box", where);
  if (shape == "box")
    out.shape = SceneObject::Shape::Box;
  else if (shape == "disc")
    out.shape = SceneObject::Shape::Disc;
  else
    throw ScenarioError(where + ": field 'shape' = '" + shape + "' is not one of box, disc");
  if (!o["x"] || !o["y"])
    throw ScenarioError(where + ": fields 'x' and 'y' (the centre in the map frame [m]) are missing");
  out.pose.x = get<double>(o, "x", 0.0, where);
  out.pose.y = get<double>(o, "y", 0.0, where);
  out.pose.yaw = get<double>(o, "yaw", 0.0, where);
  out.length = get<double>(o, "length", out.length, where);
  out.width = get<double>(o, "width", out.width, where);
  out.radius = get<double>(o, "radius", out.radius, where);
  out.height = get<double>(o, "height", out.height, where);
  out.appear_time = get<double>(o, "appear_time", out.appear_time, where);
  out.remove_time = get<double>(o, "remove_time", out.remove_time, where);
  return out;
}

Fault::Type faultType(const std::string& s, const std::string& where)
{
  Fault::Type t;
  if (!parseFaultType(s, t))
    throw ScenarioError(where + ": field 'type' = '" + s + "' is not one of " + faultTypeList());
  return t;
}
}  // namespace

const char* faultTypeName(Fault::Type type)
{
  for (const FaultTypeName& f : kFaultTypes)
    if (f.type == type)
      return f.name;
  return "unknown_fault";
}

bool parseFaultType(const std::string& name, Fault::Type& type)
{
  for (const FaultTypeName& f : kFaultTypes)
    if (name == f.name)
    {
      type = f.type;
      return true;
    }
  return false;
}

void Scenario::validate() const
{
  auto finite = [](double v) { return std::isfinite(v); };
  if (trolley_count < 1)
    throw std::invalid_argument("scenario field 'trolley_count' must be >= 1, got " + std::to_string(trolley_count));
  for (double v : { start.x, start.y, start.yaw, goal.x, goal.y, goal.yaw })
    if (!finite(v))
      throw std::invalid_argument("scenario fields 'start'/'goal' must be finite");
  for (double v : { limits.leader_v_max, limits.follower_v_max, limits.w_max, limits.a_max, limits.alpha_max })
    if (!finite(v) || v <= 0.0)
      throw std::invalid_argument("scenario field 'speed_limits' must hold positive values");
  if (!finite(duration) || duration <= 0.0)
    throw std::invalid_argument("scenario field 'duration' must be > 0");
  for (std::size_t i = 0; i < people.size(); ++i)
  {
    const PersonGroup& g = people[i];
    const std::string w = "scenario field 'people[" + std::to_string(i) + "]";
    if (g.count < 0)
      throw std::invalid_argument(w + ".count' must be >= 0");
    if (g.count > 0 && g.route.size() < 2)
      throw std::invalid_argument(w + ".route' needs at least 2 waypoints");
    if (!finite(g.speed) || g.speed <= 0.0 || !finite(g.speed_sigma) || g.speed_sigma < 0.0)
      throw std::invalid_argument(w + ".speed' must be > 0 (speed_sigma >= 0)");
    if (!finite(g.spacing) || g.spacing < 0.0 || !finite(g.start_offset))
      throw std::invalid_argument(w + ".spacing' must be >= 0");
    if (!finite(g.start_time) || g.start_time < 0.0)
      throw std::invalid_argument(w + ".start_time' must be >= 0");
    for (const Vec2& p : g.route)
      if (!finite(p.x) || !finite(p.y))
        throw std::invalid_argument(w + ".route' has a non-finite waypoint");
  }
  for (std::size_t i = 0; i < faults.size(); ++i)
  {
    const Fault& f = faults[i];
    const std::string w = "scenario field 'faults[" + std::to_string(i) + "]";
    if (f.robot != "leader" && f.robot != "follower")
      throw std::invalid_argument(w + ".robot' must be leader or follower, got '" + f.robot + "'");
    if (f.type == Fault::Type::MarkerOcclusion && f.robot != "follower")
      throw std::invalid_argument(w +
                                  ".robot' of a marker_occlusion must be follower (the robot whose LiDAR "
                                  "loses the leader's marker), got '" +
                                  f.robot + "'");
    if (!finite(f.time) || f.time < 0.0 || !finite(f.duration) || f.duration < 0.0)
      throw std::invalid_argument(w + ".time/duration' must be >= 0");
    if (!finite(f.dx) || !finite(f.dy) || !finite(f.dyaw) || !finite(f.factor) || f.factor < 0.0)
      throw std::invalid_argument(w + "' has a non-finite offset or a negative factor");
  }
  for (std::size_t i = 0; i < objects.size(); ++i)
  {
    const SceneObject& o = objects[i];
    const std::string w = "scenario field 'objects[" + std::to_string(i) + "]";
    if (o.name.empty())
      throw std::invalid_argument(w + ".name' must not be empty");
    for (std::size_t j = 0; j < i; ++j)
      if (objects[j].name == o.name)
        throw std::invalid_argument(w + ".name' = '" + o.name + "' is used twice (objects[" + std::to_string(j) + "])");
    if (!finite(o.pose.x) || !finite(o.pose.y) || !finite(o.pose.yaw))
      throw std::invalid_argument(w + ".x/y/yaw' must be finite");
    const bool box = o.shape == SceneObject::Shape::Box;
    if (box && (!finite(o.length) || o.length <= 0.0 || !finite(o.width) || o.width <= 0.0))
      throw std::invalid_argument(w + ".length/width' of a box must be > 0");
    if (!box && (!finite(o.radius) || o.radius <= 0.0))
      throw std::invalid_argument(w + ".radius' of a disc must be > 0");
    if (!finite(o.height) || o.height <= 0.0)
      throw std::invalid_argument(w + ".height' must be > 0");
    if (!finite(o.appear_time) || o.appear_time < 0.0)
      throw std::invalid_argument(w + ".appear_time' must be >= 0");
    if (!finite(o.remove_time) || (o.remove_time >= 0.0 && o.remove_time <= o.appear_time))
      throw std::invalid_argument(w + ".remove_time' must be after appear_time (or left out: the object stays)");
  }
}

Scenario parseScenario(const std::string& yaml_text, const std::string& source)
{
  YAML::Node root;
  try
  {
    root = YAML::Load(yaml_text);
  }
  catch (const YAML::Exception& e)
  {
    throw ScenarioError(source + ": not valid YAML (" + e.what() + ")");
  }
  const YAML::Node s = root["scenario"];
  if (!s || !s.IsMap())
    throw ScenarioError(source + ": top-level key 'scenario' is missing");
  const std::string w = source + ": scenario";
  Scenario out;
  out.name = get<std::string>(s, "name", out.name, w);
  out.map = get<std::string>(s, "map", "", w);
  if (out.map.empty())
    throw ScenarioError(w + ": field 'map' is missing");
  out.trolley_count = get<int>(s, "trolley_count", out.trolley_count, w);
  out.start = getPose(s, "start", w);
  out.goal = getPose(s, "goal", w);
  out.seed = get<unsigned int>(s, "seed", out.seed, w);
  out.duration = get<double>(s, "duration", out.duration, w);
  if (const YAML::Node l = s["speed_limits"])
  {
    const std::string wl = w + "/speed_limits";
    out.limits.leader_v_max = get<double>(l, "leader_v_max", out.limits.leader_v_max, wl);
    out.limits.follower_v_max = get<double>(l, "follower_v_max", out.limits.follower_v_max, wl);
    out.limits.w_max = get<double>(l, "w_max", out.limits.w_max, wl);
    out.limits.a_max = get<double>(l, "a_max", out.limits.a_max, wl);
    out.limits.alpha_max = get<double>(l, "alpha_max", out.limits.alpha_max, wl);
  }
  if (const YAML::Node people = s["people"])
  {
    if (!people.IsSequence())
      throw ScenarioError(w + ": field 'people' must be a list");
    for (std::size_t i = 0; i < people.size(); ++i)
    {
      const YAML::Node g = people[i];
      const std::string wg = w + "/people[" + std::to_string(i) + "]";
      PersonGroup pg;
      pg.count = get<int>(g, "count", pg.count, wg);
      pg.speed = get<double>(g, "speed", pg.speed, wg);
      pg.speed_sigma = get<double>(g, "speed_sigma", pg.speed_sigma, wg);
      pg.spacing = get<double>(g, "spacing", pg.spacing, wg);
      pg.start_offset = get<double>(g, "start_offset", pg.start_offset, wg);
      pg.loop = get<bool>(g, "loop", pg.loop, wg);
      pg.start_time = get<double>(g, "start_time", pg.start_time, wg);
      const YAML::Node r = g["route"];
      if (!r || !r.IsSequence())
        throw ScenarioError(wg + ": field 'route' (a list of [x, y]) is missing");
      for (std::size_t k = 0; k < r.size(); ++k)
      {
        const std::string wr = wg + ": field 'route[" + std::to_string(k) + "]' must be [x, y]";
        if (!r[k].IsSequence() || r[k].size() != 2)
          throw ScenarioError(wr);
        std::vector<double> xy;
        try
        {
          xy = r[k].as<std::vector<double>>();
        }
        catch (const YAML::Exception& e)
        {
          throw ScenarioError(wr + " (" + e.what() + ")");
        }
        pg.route.push_back({ xy[0], xy[1] });
      }
      out.people.push_back(pg);
    }
  }
  if (const YAML::Node faults = s["faults"])
  {
    if (!faults.IsSequence())
      throw ScenarioError(w + ": field 'faults' must be a list");
    for (std::size_t i = 0; i < faults.size(); ++i)
    {
      const YAML::Node f = faults[i];
      const std::string wf = w + "/faults[" + std::to_string(i) + "]";
      Fault ft;
      ft.type = faultType(get<std::string>(f, "type", "", wf), wf);
      if (ft.type == Fault::Type::MarkerOcclusion)
        ft.robot = "follower";  // the observer: only the follower's LiDAR sees the leader's marker
      ft.robot = get<std::string>(f, "robot", ft.robot, wf);
      ft.time = get<double>(f, "time", ft.time, wf);
      ft.duration = get<double>(f, "duration", ft.duration, wf);
      ft.dx = get<double>(f, "dx", ft.dx, wf);
      ft.dy = get<double>(f, "dy", ft.dy, wf);
      ft.dyaw = get<double>(f, "dyaw", ft.dyaw, wf);
      ft.factor = get<double>(f, "factor", ft.factor, wf);
      out.faults.push_back(ft);
    }
  }
  if (const YAML::Node objects = s["objects"])
  {
    if (!objects.IsSequence())
      throw ScenarioError(w + ": field 'objects' must be a list");
    for (std::size_t i = 0; i < objects.size(); ++i)
      out.objects.push_back(parseObject(objects[i], w + "/objects[" + std::to_string(i) + "]"));
  }
  try
  {
    out.validate();
  }
  catch (const std::invalid_argument& e)
  {
    throw ScenarioError(source + ": " + e.what());
  }
  return out;
}

Scenario loadScenario(const std::string& path)
{
  std::ifstream in(path);
  if (!in)
    throw ScenarioError(path + ": cannot open the scenario file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseScenario(ss.str(), path);
}

}  // namespace trolley_sim
